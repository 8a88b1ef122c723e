"""The command's process settings (reports.entry): made before numpy is imported, so that numpy
reads them, and left to the environment where it sets them."""
from __future__ import annotations

import os
import subprocess
import sys

import pytest

PROBE = ("import os, sys; from nanoptera.reports import entry; assert 'numpy' not in sys.modules; "
         "entry.main(['scenes']); import numpy._core.multiarray as m; "
         "print(m._get_madvise_hugepage(), os.environ['OPENBLAS_NUM_THREADS'])")


@pytest.mark.parametrize("given,huge", [(None, "False"), ("1", "True")])
def test_the_command_sets_one_blas_thread_and_no_huge_pages_unless_told(given, huge):
    """Unset, the command gives numpy no huge pages and BLAS one thread a process; a user's
    NUMPY_MADVISE_HUGEPAGE=1 is kept. (The private getter is numpy's own record of what it read.)"""
    env = {k: v for k, v in os.environ.items() if k not in ("NUMPY_MADVISE_HUGEPAGE", "OPENBLAS_NUM_THREADS")}
    if given is not None:
        env["NUMPY_MADVISE_HUGEPAGE"] = given
    out = subprocess.run([sys.executable, "-c", PROBE], env=env, capture_output=True, text=True, check=True).stdout
    assert out.strip().splitlines()[-1] == f"{huge} 1"

"""The ``nanoptera`` command's entry point: the process settings that belong to the command, not to
the library, made before numpy is first imported; then :func:`nanoptera.reports.cli.main`.

The command runs its work in processes, one a core (:mod:`nanoptera.reports.sweep`, the bench), and
BLAS threads on top of them oversubscribe the cores: one BLAS thread a process, unless the
environment says otherwise. Worker processes are forked from the command or spawned with its
environment, so they inherit the setting. Importing :mod:`nanoptera` as a library changes nothing.
"""
from __future__ import annotations

import os

BLAS_THREADS = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")


def main(argv: list[str] | None = None) -> int:
    """Set one BLAS thread a process (where unset), then run the command line."""
    for name in BLAS_THREADS:
        os.environ.setdefault(name, "1")
    from .cli import main as cli_main
    return cli_main(argv)

"""Importing the package changes nothing in the user's process: no environment variable (BLAS
threads are the command's, reports.entry), no matplotlib backend chosen and no pyplot state (scenes
draw on figures of their own), no warnings hook replaced (the command line shows its warnings as
one line inside its own warnings context)."""
from __future__ import annotations

import subprocess
import sys

PROBE = """
import os, sys, warnings
env, shown, formatted = dict(os.environ), warnings.showwarning, warnings.formatwarning
import nanoptera, nanoptera.reports.cli, nanoptera.reports.scenes, nanoptera.reports.report, nanoptera.reports.bench
import matplotlib
changed = sorted(k for k in set(env) | set(os.environ) if env.get(k) != os.environ.get(k))
assert not changed, changed
assert warnings.showwarning is shown and warnings.formatwarning is formatted
assert "matplotlib.pyplot" not in sys.modules
assert matplotlib.rcParams._get_backend_or_none() is None, matplotlib.rcParams._get_backend_or_none()
"""


def test_importing_the_package_sets_nothing():
    done = subprocess.run([sys.executable, "-c", PROBE], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr


def test_the_command_line_restores_the_warnings_hooks(capsys):
    import warnings
    from nanoptera.reports import cli
    shown = warnings.showwarning
    assert cli.main(["scenes"]) == 0
    assert warnings.showwarning is shown


def test_the_parser_is_built_without_the_numerical_stack():
    """``nanoptera --help`` builds the parser only: no numpy, SciPy or SymPy imported for it (its time
    is in ``nanoptera bench``'s costs, not asserted here)."""
    probe = ("import sys; from nanoptera.reports import cli; cli.build_parser().format_help(); "
             "heavy = sorted({'numpy', 'scipy', 'sympy'} & set(sys.modules)); assert not heavy, heavy")
    done = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr

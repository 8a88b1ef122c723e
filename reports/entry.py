"""The ``nanoptera`` command's entry point: the process settings that belong to the command, not to
the library, made before numpy is first imported; then :func:`nanoptera.reports.cli.main`.

The command runs its work in processes, one a core (:mod:`nanoptera.reports.sweep`, the bench), and
BLAS threads on top of them oversubscribe the cores: one BLAS thread a process, unless the
environment says otherwise. Worker processes are forked from the command or spawned with its
environment, so they inherit the setting. SIGTERM unwinds the command like Ctrl-C
(:mod:`nanoptera.reports.interrupts`), and either signal while the modules are still being imported
gives the same one line as later. Importing :mod:`nanoptera` as a library changes none of this.
"""
from __future__ import annotations

import os

from .interrupts import INTERRUPTED, TERMINATED, Terminated, raise_on_sigterm, stopped

BLAS_THREADS = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")


def main(argv: list[str] | None = None) -> int:
    """Set one BLAS thread a process (where unset) and SIGTERM's handler, then run the command line."""
    for name in BLAS_THREADS:
        os.environ.setdefault(name, "1")
    raise_on_sigterm()
    try:
        from .cli import main as cli_main
    except KeyboardInterrupt:
        stopped("interrupted")
        return INTERRUPTED
    except Terminated:
        stopped("terminated")
        return TERMINATED
    return cli_main(argv)

"""The ``nanoptera`` command's entry point: the process settings that belong to the command, not to
the library, made before numpy is first imported; then :func:`nanoptera.reports.cli.main`.

The command runs its work in processes, one a core (:mod:`nanoptera.reports.sweep`, the bench), and
BLAS threads on top of them oversubscribe the cores: one BLAS thread a process, unless the
environment says otherwise. Worker processes are forked from the command or spawned with its
environment, so they inherit the setting. NumPy's transparent huge pages (``madvise`` of every
array of 4 MB or more, NUMPY_MADVISE_HUGEPAGE) are off unless the environment sets them: a run's
largest arrays, its sample record and the band-pass's transforms, are written once and read a few
times, so a huge page saves few TLB misses, while a kernel that compacts memory to fault one in
(``/sys/kernel/mm/transparent_hugepage/defrag`` at ``madvise``) stalls each fresh array for it.
SIGTERM unwinds the command like Ctrl-C
(:mod:`nanoptera.reports.interrupts`), and either signal while the modules are still being imported
gives the same one line as later. Importing :mod:`nanoptera` as a library changes none of this.
"""
from __future__ import annotations

import os

from .interrupts import INTERRUPTED, TERMINATED, Terminated, raise_on_sigterm, stopped

BLAS_THREADS = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")
HUGE_PAGES = "NUMPY_MADVISE_HUGEPAGE"  # read once, when numpy is imported


def main(argv: list[str] | None = None) -> int:
    """Set one BLAS thread a process and no huge pages (where unset) and SIGTERM's handler, then run
    the command line."""
    for name in BLAS_THREADS:
        os.environ.setdefault(name, "1")
    os.environ.setdefault(HUGE_PAGES, "0")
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

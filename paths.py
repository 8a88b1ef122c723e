"""Where the workbench keeps what it stores between runs: one cache root for every kind of entry
(derived functions, simulations and the checks joined to them, numba's compiled kernels), and the
one check that a folder it is to write can be written.

The root is ``$NANOPTERA_CACHE``; unset or empty, the user's cache directory
(``$XDG_CACHE_HOME/nanoptera``, else ``~/.cache/nanoptera``), so that results are shared by every
working directory and never left beside the installed sources.
"""
from __future__ import annotations

import os
import tempfile
from pathlib import Path

CACHE_ENV = "NANOPTERA_CACHE"


def cache_root() -> Path:
    """``$NANOPTERA_CACHE``, else ``$XDG_CACHE_HOME/nanoptera``, else ``~/.cache/nanoptera``."""
    chosen = os.environ.get(CACHE_ENV)
    if chosen:
        return Path(chosen)
    return Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "nanoptera"


def cache_setting() -> str:
    """How the root was chosen, for a message about it."""
    chosen = os.environ.get(CACHE_ENV)
    return f"{CACHE_ENV} is {chosen!r}" if chosen else f"{CACHE_ENV} is unset, so it is {cache_root()}"


def probe_writable(folder: Path) -> None:
    """Make ``folder``, create a file in it and remove it: the one test of whether it can be written
    that is right for every cause, root included (OSError where it cannot)."""
    folder.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=folder, suffix=".tmp")
    os.close(fd)
    os.unlink(tmp)

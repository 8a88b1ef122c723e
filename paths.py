"""Where the workbench keeps what it stores between runs: one cache root for every kind of entry
(derived functions, simulations and the checks joined to them, numba's compiled kernels), and the
one check that a folder it is to write can be written.

The root is ``$NANOPTERA_CACHE``; unset or empty, the user's cache directory
(``$XDG_CACHE_HOME/nanoptera``, else ``~/.cache/nanoptera``), so that results are shared by every
working directory and never left beside the installed sources.
"""
from __future__ import annotations

import contextlib
import functools
import os
import tempfile
import threading
from pathlib import Path
from typing import Iterator

try:
    import fcntl
except ImportError:  # not POSIX: nothing is locked
    fcntl = None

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


@contextlib.contextmanager
def exclusive(lock: Path) -> Iterator[None]:
    """Hold an exclusive lock on the file ``lock`` (made, with its folder, where missing) for the
    block, so that processes doing the same work at once (a report's workers, parallel tests) do it
    once: the others wait, then read what it left. Where the file cannot be made or locks are not
    POSIX, nothing is locked."""
    _forget_held_at_fork()
    try:
        lock.parent.mkdir(parents=True, exist_ok=True)
        with _OPENING:
            handle = open(lock, "a")
            _HELD.add(handle)
    except OSError:
        yield
        return
    with handle:
        try:
            if fcntl is not None:
                fcntl.flock(handle, fcntl.LOCK_EX)
            yield
        finally:
            _HELD.discard(handle)


_HELD: set = set()  # the lock files this process has open: held, or waited for
_OPENING = threading.Lock()  # held while a lock file is opened and recorded, and across a fork


def _forget_held() -> None:
    """In a child just forked: close its copies of the parent's lock files, held or waited for. A
    flock belongs to the open file, which a fork shares, so a copy left open would hold the parent's
    lock after the parent let it go, and every process would wait on it (a report's workers are
    forked while its own process builds a derived entry); closing the copy leaves the parent's lock
    as it is."""
    for handle in list(_HELD):
        handle.close()
    _HELD.clear()
    _OPENING.release()


@functools.lru_cache(maxsize=1)
def _forget_held_at_fork() -> None:
    """:func:`_forget_held` in every child this process forks, registered by its first lock (not
    at import: importing the package sets nothing in the process)."""
    if hasattr(os, "register_at_fork"):
        os.register_at_fork(before=_OPENING.acquire, after_in_parent=_OPENING.release, after_in_child=_forget_held)

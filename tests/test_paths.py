"""The one file lock (nanoptera.paths.exclusive) that a derived entry and a compiled kernel are built
under: it excludes other processes, and a process forked while it is held does not keep it."""
from __future__ import annotations

import multiprocessing
import sys
import time

import pytest

from nanoptera.paths import exclusive

fcntl = pytest.importorskip("fcntl")


def _taken(lock) -> bool:
    """Whether another open file of ``lock`` can take it at once."""
    with open(lock, "a") as handle:
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            return False
        fcntl.flock(handle, fcntl.LOCK_UN)
        return True


def test_the_lock_excludes_while_held_and_is_free_after(tmp_path):
    lock = tmp_path / "entry.lock"
    with exclusive(lock):
        assert not _taken(lock)
    assert _taken(lock)


@pytest.mark.skipif(sys.platform != "linux", reason="a forked child: the report's local pool on Linux")
def test_a_child_forked_while_the_lock_is_held_does_not_keep_it(tmp_path):
    """A report forks its workers while its own process may be building a derived entry: a flock
    belongs to the open file, which the fork shares, so a child that kept its copy would hold the
    lock after the parent let it go, and every process would wait on it for ever."""
    lock = tmp_path / "entry.lock"
    with exclusive(lock):
        child = multiprocessing.get_context("fork").Process(target=time.sleep, args=(30,))
        child.start()
    try:  # the child closes its copy as soon as it runs: within a second, where it would keep it for 30 s
        deadline = time.monotonic() + 5
        while not _taken(lock) and time.monotonic() < deadline:
            time.sleep(0.01)
        assert _taken(lock)
    finally:
        child.terminate()
        child.join()

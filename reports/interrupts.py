"""Stops by signal, said as one line: Ctrl-C (SIGINT, ``KeyboardInterrupt``) and SIGTERM (raised as
:class:`Terminated` once :func:`raise_on_sigterm` is installed) unwind the command like an
exception, so that pools shut down and results already stored stay cached, and exit with the
shell's statuses for those signals."""
from __future__ import annotations

import signal
import sys

INTERRUPTED, TERMINATED = 130, 143  # 128 + SIGINT, 128 + SIGTERM


class Terminated(BaseException):
    """SIGTERM, raised where the process is, like KeyboardInterrupt for SIGINT."""


def _terminate(signum: int, frame) -> None:
    raise Terminated


def raise_on_sigterm() -> None:
    """From now on SIGTERM raises :class:`Terminated` in the main thread."""
    signal.signal(signal.SIGTERM, _terminate)


def stopped(what: str) -> None:
    """The one line for a stop by signal, on a line of its own (a progress bar may hold the cursor)."""
    lead = "\n" if sys.stderr is not None and sys.stderr.isatty() else ""
    print(f"{lead}nanoptera: {what}", file=sys.stderr)

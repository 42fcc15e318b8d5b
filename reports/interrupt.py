"""The signals that end a command (SIGINT, SIGTERM, SIGHUP), remembered as
well as raised where the command is. Python drops an exception raised where
it cannot propagate (a finaliser, a callback: "Exception ignored in ..."), and
a command that went on from there would put its output in place after the
user asked it to stop; so every step that replaces what the user had first
calls check(), and the process, once its command returns, still ends by the
signal. Inside deferred(), a signal is only recorded: for a loop over code
that an exception at any instruction could leave holding a lock (a process
pool's), which polls check() instead."""

from __future__ import annotations

import contextlib
import signal

_received: int | None = None
_deferring = 0


class Signalled(BaseException):
    """SIGTERM or SIGHUP, raised as Python raises KeyboardInterrupt for
    SIGINT: the cleanup of the atomic writes (the temporary files and folders
    beside their targets) then runs."""

    def __init__(self, signum):
        super().__init__(signum)
        self.signum = signum


def _raise(signum: int):
    raise KeyboardInterrupt if signum == signal.SIGINT else Signalled(signum)


def _handler(signum, _frame):
    global _received
    _received = signum
    if not _deferring:
        _raise(signum)


@contextlib.contextmanager
def deferred():
    """Signals inside the block are recorded, and raised by the block's next
    check()."""
    global _deferring
    _deferring += 1
    try:
        yield
    finally:
        _deferring -= 1


def install():
    """Handles the three signals, except one the parent ignores (nohup)."""
    for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
        if signal.getsignal(sig) is not signal.SIG_IGN:
            signal.signal(sig, _handler)


def check():
    """Raises the signal received, if one was: before an output replaces
    what was there."""
    if _received is not None:
        _raise(_received)

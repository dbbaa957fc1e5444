"""Interrupts that are never swallowed: SIGINT and SIGTERM stop the whole command.

CasADi turns a Ctrl-C inside Ipopt into Ipopt's ``User_Requested_Stop`` and returns
normally, and a compiler killed by the same signal looks like a failed compile; code that
then carries on would run the next solve or quietly switch the JIT off. The handlers
installed by :func:`install` record the signal before raising, and :func:`check`
re-raises it wherever a solver or a subprocess may have absorbed it: after every Ipopt
solve and after every compile.
"""

from __future__ import annotations

import signal

__all__ = ["Interrupted", "install", "interrupted", "check", "reset"]


class Interrupted(KeyboardInterrupt):
    """SIGINT or SIGTERM received; ``signum`` says which (exit 128 + signum)."""

    def __init__(self, signum: int = signal.SIGINT):
        super().__init__(signal.Signals(signum).name)
        self.signum = signum


_RECEIVED: list[int] = []


def _handler(signum, frame):  # noqa: ARG001 - signal handler signature
    _RECEIVED.append(signum)
    raise Interrupted(signum)


def install() -> None:
    """Install the SIGINT and SIGTERM handlers (the command line does this at start)."""
    signal.signal(signal.SIGINT, _handler)
    signal.signal(signal.SIGTERM, _handler)


def interrupted() -> int | None:
    """The first signal received since :func:`reset`, or ``None``.

    Returns
    -------
    int or None
        ``signal.SIGINT``, ``signal.SIGTERM`` or ``None``.
    """
    return _RECEIVED[0] if _RECEIVED else None


def check(status: str | None = None) -> None:
    """Raise :class:`Interrupted` if a signal arrived (or a solver reports one).

    Parameters
    ----------
    status : str, optional
        A solver's return status; Ipopt's ``"User_Requested_Stop"`` counts as an
        interrupt (CasADi stops Ipopt that way on Ctrl-C).

    Raises
    ------
    Interrupted
        When a signal was received.
    """
    if _RECEIVED:
        raise Interrupted(_RECEIVED[0])
    if status == "User_Requested_Stop":
        raise Interrupted(signal.SIGINT)


def reset() -> None:
    """Forget received signals (for tests that run several commands in one process)."""
    _RECEIVED.clear()

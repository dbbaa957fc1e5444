"""Size guards: every command estimates its work before it starts and refuses what is too big.

The limits are documented defaults that a flag raises (``--max-points``,
``--max-samples``); memory estimates are compared with the machine's physical memory.
A refusal comes in well under a second with the estimate and the limit in one line.
"""

from __future__ import annotations

import os

from trimopt.errors import InputError

__all__ = ["MAX_POINTS", "MAX_SAMPLES", "physical_memory", "check_work"]

MAX_POINTS = 2_000_000
"""Default largest number of grid points of one command (``--max-points`` raises it)."""
MAX_SAMPLES = 5_000_000
"""Default largest number of output time samples (``--max-samples`` raises it)."""


def physical_memory() -> int:
    """The machine's physical memory in bytes (0 when unknown).

    Returns
    -------
    int
        ``SC_PHYS_PAGES * SC_PAGE_SIZE``.
    """
    try:
        return int(os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE"))
    except (ValueError, OSError, AttributeError):  # pragma: no cover - non-POSIX
        return 0


def check_work(what: str, count: float, limit: int, flag: str, *,
               bytes_each: float = 0.0) -> None:
    """Refuse work larger than ``limit`` items or than half the machine's memory.

    Parameters
    ----------
    what : str
        What is counted, for the message (``"table points"``).
    count : float
        The estimate (may be huge or non-integer: it is not allocated).
    limit : int
        The largest count allowed.
    flag : str
        The option that raises the limit.
    bytes_each : float
        Estimated memory per item held at once; 0 when results stream.

    Raises
    ------
    InputError
        With the estimate and the limit.
    """
    if count > limit:
        raise InputError(f"{what}: {count:,.0f} requested, more than the limit {limit:,} "
                         f"(raise it with {flag} N)")
    mem = physical_memory()
    need = count * bytes_each
    if mem and need > 0.5 * mem:
        raise InputError(f"{what}: {count:,.0f} would need about {need / 2**30:.1f} GiB, more "
                         f"than half of this machine's {mem / 2**30:.1f} GiB")

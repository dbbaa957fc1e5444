"""Pieces shared by the sub-commands: condition options, number parsing, safe writes."""

from __future__ import annotations

import json
import math
from pathlib import Path

from trimopt.errors import InputError

__all__ = ["add_condition_options", "positive_float", "dump_json",
           "parse_range"]


def finite_float(text: str) -> float:
    import argparse

    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not math.isfinite(v):
        raise argparse.ArgumentTypeError(f"{text!r} is not a finite number")
    return v


def positive_float(text: str) -> float:
    return finite_float(text)


def parse_range(text: str, name: str) -> list[float]:
    """``"20:40:1"`` (start:stop:step, stop included), ``"20,25,30"`` or ``"30"``."""
    try:
        parts = [float(t) for t in text.split(":")] if ":" in text else None
        values = None if parts else [float(t) for t in text.split(",")]
    except ValueError:
        raise InputError(f"{name} {text!r}: use start:stop:step, a comma list or a number") \
            from None
    if parts is None:
        if not all(math.isfinite(v) for v in values):
            raise InputError(f"{name} {text!r}: values must be finite")
        return values
    if len(parts) != 3:
        raise InputError(f"{name} {text!r}: a range is start:stop:step (three numbers)")
    a, b, s = parts
    if not all(math.isfinite(v) for v in parts) or s <= 0 or b < a:
        raise InputError(f"{name} {text!r}: need finite start <= stop and step > 0")
    n = int(math.floor((b - a) / s + 1e-9)) + 1
    return [a + i * s for i in range(n)]


def add_condition_options(p, *, speed_help="airspeed V in m/s", speed_required=True):
    """The options that set a flight condition (shared by trim, linearize, schedule, ...).

    ``speed_required=False`` for commands that can take the condition from a problem file.
    """
    p.add_argument("--model", default="aerosonde",
                   help="embedded model name or path to a model file (default aerosonde)")
    p.add_argument("--speed", required=speed_required, type=str, default=None,
                   help=speed_help)
    p.add_argument("--altitude", type=finite_float, default=0.0, help="altitude in m (ISA)")
    p.add_argument("--gamma-deg", type=finite_float, default=0.0,
                   help="flight-path angle in deg (climb positive)")
    p.add_argument("--load-factor", type=finite_float, default=1.0,
                   help="load factor of a steady symmetric pull-up (1 = straight flight)")
    p.add_argument("--flap-deg", type=str, default="0",
                   help="flap angle in deg, trailing edge down positive, 'free' or 'law' (Eq. 4.1)")
    p.add_argument("--mass", type=finite_float, default=None,
                   help="mass in kg (default: the model's)")
    p.add_argument("--propulsion", choices=["thrust", "engine"], default=None,
                   help="thrust as an input, or the propeller and piston engine")


def dump_json(obj) -> str:
    """JSON with NaN/inf refused (they are not JSON)."""
    return json.dumps(obj, indent=2, allow_nan=False)

"""Pieces shared by the sub-commands: condition options, number parsing, safe writes."""

from __future__ import annotations

import argparse
import json
import math

from trimopt.errors import InputError

__all__ = ["load_model_for", "add_condition_options", "finite_float", "positive_float",
           "dump_json",
           "parse_range"]


def finite_float(text: str) -> float:
    """An ``argparse`` type: a finite float.

    Parameters
    ----------
    text : str
        The option's text.

    Returns
    -------
    float
        The number (NaN and inf refused with ``ArgumentTypeError``).
    """
    import argparse

    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not math.isfinite(v):
        raise argparse.ArgumentTypeError(f"{text!r} is not a finite number")
    return v


def positive_float(text: str) -> float:
    """An ``argparse`` type: a finite float greater than zero.

    Parameters
    ----------
    text : str
        The option's text.

    Returns
    -------
    float
        The number (zero, negative, NaN and inf refused with ``ArgumentTypeError``).
    """
    import argparse

    v = finite_float(text)
    if v <= 0:
        raise argparse.ArgumentTypeError(f"{text!r} must be greater than zero")
    return v


def parse_range(text: str, name: str) -> list[float]:
    """Parse a range of values given on the command line.

    Parameters
    ----------
    text : str
        ``"20:40:1"`` (start:stop:step, stop included), ``"20,25,30"`` or ``"30"``.
    name : str
        The option's name, for messages.

    Returns
    -------
    list of float
        The values in the order given.
    """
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


def add_condition_options(p: argparse.ArgumentParser, *, speed_help: str = "airspeed V in m/s",
                          speed_required: bool = True) -> None:
    """Add the options that set a flight condition (shared by trim, linearize, schedule).

    Parameters
    ----------
    p : argparse.ArgumentParser
        The sub-command's parser.
    speed_help : str
        Help text of ``--speed``.
    speed_required : bool
        ``False`` for commands that can take the condition from a problem file.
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


def dump_json(obj: object) -> str:
    """JSON text of a result dict, NaN and inf refused (they are not JSON).

    Parameters
    ----------
    obj : object
        JSON-ready data (see :func:`trimopt.results.json_ready`).

    Returns
    -------
    str
        Indented JSON.
    """
    return json.dumps(obj, indent=2, allow_nan=False)


def load_model_for(name_or_path: str, command: str, kind: str = "longitudinal_aircraft",
                   **options: object) -> object:
    """Load the model a command was given, refusing a model of the wrong kind by name.

    Parameters
    ----------
    name_or_path : str
        ``--model``: an embedded name, a path, or ``jsbsim:NAME``.
    command : str
        The sub-command, for the message.
    kind : str
        The model kind the command needs (``"longitudinal_aircraft"`` or
        ``"airfoil_flap"``).
    **options
        Passed to :func:`trimopt.load_model` (``None`` values are dropped).

    Returns
    -------
    object
        The loaded model.

    Raises
    ------
    InputError
        If the model is of another kind.
    """
    from trimopt.io.catalog import list_models, load_model
    from trimopt.model import Model

    model = load_model(name_or_path, **{k: v for k, v in options.items() if v is not None})
    is_aircraft = isinstance(model, Model)
    if (kind == "longitudinal_aircraft") != is_aircraft:
        fits = [n for n, k, _ in list_models() if k == kind]
        got = "an aircraft" if is_aircraft else "an airfoil"
        raise InputError(f"--model {name_or_path!r} is {got} model; '{command}' needs a "
                         f"{kind.replace('_', ' ')} model ({', '.join(fits)} or a path)")
    return model

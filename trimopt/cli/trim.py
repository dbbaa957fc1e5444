"""``trimopt trim``: trim one flight condition and print it (text or ``--json``)."""

from __future__ import annotations

import math

from ..catalog import load_model
from ..errors import InputError
from .common import add_condition_options, dump_json

DEG = math.pi / 180


def register(sub) -> None:
    p = sub.add_parser("trim", help="trim one flight condition")
    add_condition_options(p)
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=run)


def condition_from_args(args):
    """``(model, kwargs for trimopt.trim.trim)`` from the shared condition options."""
    try:
        speed = float(args.speed)
    except ValueError:
        raise InputError(f"--speed {args.speed!r} must be a number (m/s)") from None
    model = load_model(args.model, propulsion=args.propulsion)
    if args.flap_deg.strip().lower() == "free":
        flap = None
    else:
        try:
            flap = float(args.flap_deg) * DEG
        except ValueError:
            raise InputError(f"--flap-deg {args.flap_deg!r} must be a number or 'free'") \
                from None
        if not math.isfinite(flap):
            raise InputError(f"--flap-deg {args.flap_deg!r} must be finite")
    lf = None if args.load_factor == 1.0 else args.load_factor
    kw = dict(speed=speed, altitude=args.altitude, gamma=args.gamma_deg * DEG,
              load_factor=lf, flap=flap, mass=args.mass)
    if flap is None:
        kw["objective"] = "drag"
    return model, kw


def run(args) -> int:
    from ..trim import trim

    model, kw = condition_from_args(args)
    res = trim(model, kw.pop("speed"), kw.pop("altitude"), **kw)
    d = res.to_dict()
    if args.json:
        print(dump_json(d))
        return 0
    print(f"{model.name}: trimmed at V = {d['speed_m_s']:g} m/s, h = {d['altitude_m']:g} m, "
          f"gamma = {d['gamma_deg']:g} deg, mass = {d['mass_kg']:g} kg "
          f"({res.solver}, {res.iterations} iterations, residual {res.residual:.1e})")
    rows = [("alpha", "alpha_deg", "deg"), ("theta", "theta_deg", "deg"),
            ("elevator", "elevator_deg", "deg"), ("flap", "flap_deg", "deg")]
    rows += [("thrust", "thrust_N", "N")]
    if "throttle" in d:
        rows += [("throttle", "throttle", "-"), ("engine speed", "omega_rad_s", "rad/s"),
                 ("fuel flow", "fuel_flow_kg_s", "kg/s")]
    rows += [("CL", "CL", "-"), ("CD", "CD", "-"), ("L/D", "L_D", "-"),
             ("drag", "drag_N", "N"), ("load factor", "load_factor", "-")]
    for label, key, unit in rows:
        if key in d:
            print(f"  {label:<13} {d[key]:>12.6g} {unit}")
    return 0

"""``trimopt simulate``: closed-loop flight with the thesis's controllers and cruise flap.

``trimopt simulate [PROBLEM] --speed 30 --altitude 200 --flap-on-at 120 --json`` trims
the engine model, closes the airspeed PID (elevator) and altitude loop (throttle), runs
the flap law (Eq. 4.1, an optimal schedule, or off) and prints the final state. A
problem file of kind ``closed_loop`` sets the scenario (explicit options win); with
several ``[[case]]`` tables every case runs (``--case LABEL`` picks one) and ``--json``
prints the first case's keys with all cases under ``cases``.
"""

from __future__ import annotations

import math

from trimopt.cli.common import dump_json, finite_float
from trimopt.errors import InputError

__all__ = ["register", "run", "parse_command"]

DEG = math.pi / 180


def parse_command(text: str, option: str) -> tuple[float, float]:
    """``"33@200"`` -> ``(200.0, 33.0)`` (time, value).

    Parameters
    ----------
    text : str
        ``VALUE@TIME``.
    option : str
        Option name for the error message.

    Returns
    -------
    (float, float)
        ``(time s, value)``.
    """
    try:
        v, t = text.split("@")
        v, t = float(v), float(t)
    except ValueError:
        raise InputError(f"{option} {text!r} must be VALUE@TIME, e.g. 33@200") from None
    if not (math.isfinite(v) and math.isfinite(t) and t >= 0):
        raise InputError(f"{option} {text!r}: value and time must be finite, time >= 0")
    return t, v


def register(sub) -> None:
    """Add the ``simulate`` parser.

    Parameters
    ----------
    sub : argparse._SubParsersAction
        The sub-command parsers.
    """
    p = sub.add_parser("simulate", help="closed-loop simulation with the cruise-flap law")
    p.add_argument("problem", nargs="?", default=None,
                   help="problem file of kind closed_loop (embedded name or path)")
    p.add_argument("--model", default=None, help="model (default aerosonde-adaptive)")
    p.add_argument("--speed", type=finite_float, default=None, help="airspeed m/s (30)")
    p.add_argument("--altitude", type=finite_float, default=None, help="altitude m (200)")
    p.add_argument("--mass", type=finite_float, default=None, help="mass kg (model's)")
    p.add_argument("--duration", type=finite_float, default=None, help="seconds (300)")
    p.add_argument("--flap-law", choices=["eq41", "schedule", "off"], default=None,
                   help="flap controller (eq41)")
    p.add_argument("--flap-on-at", type=finite_float, default=None,
                   help="switch-on time of the flap controller, s (0)")
    p.add_argument("--flap-period", type=finite_float, default=None,
                   help="flap actuation period, s (1)")
    p.add_argument("--coupling", choices=["on", "off"], default=None,
                   help="flap-to-elevator coupling (on)")
    p.add_argument("--speed-command", action="append", default=None, metavar="V@T",
                   help="airspeed command V m/s from time T s (repeatable)")
    p.add_argument("--altitude-command", action="append", default=None, metavar="H@T",
                   help="altitude command H m from time T s (repeatable)")
    p.add_argument("--turbulence", choices=["light", "moderate", "severe"], default=None,
                   help="Dryden turbulence (MIL-F-8785C)")
    p.add_argument("--seed", type=int, default=None, help="turbulence seed (0)")
    p.add_argument("--dt", type=finite_float, default=None,
                   help="controller step s (0.01 = 100 Hz)")
    p.add_argument("--substeps", type=int, default=None, help="RK4 steps per tick (1)")
    p.add_argument("--case", default=None, help="run only this case of the problem file")
    p.add_argument("--jit", action="store_true", help="JIT-compile the run Function")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--csv", default=None, metavar="FILE", help="write the time histories")
    p.add_argument("--plot", default=None, metavar="FILE", help="write a figure (PNG)")
    p.set_defaults(func=run)


def _cases(args) -> tuple[dict, list[dict]]:
    base = {"model": "aerosonde-adaptive", "speed": 30.0, "altitude": 200.0, "mass": None,
            "flap_deg": 0.0}
    cases = [{}]
    if args.problem:
        from trimopt.io.closed_loop_problem import read_closed_loop_problem

        pr = read_closed_loop_problem(args.problem)
        base["model"] = pr["model"].get("name", base["model"])
        c = pr["condition"]
        base.update({k2: c[k1] for k1, k2 in (("speed_m_s", "speed"),
                                               ("altitude_m", "altitude"),
                                               ("mass_kg", "mass"), ("flap_deg", "flap_deg"))
                     if k1 in c})
        cases = pr["cases"]
        if args.case is not None:
            cases = [c for c in cases if c.get("label") == args.case]
            if not cases:
                raise InputError(f"--case {args.case!r}: the problem file's cases are "
                                 + ", ".join(repr(c.get("label")) for c in pr["cases"]))
    elif args.case is not None:
        raise InputError("--case needs a problem file")
    for k in ("model", "speed", "altitude", "mass"):
        if getattr(args, k) is not None:
            base[k] = getattr(args, k)
    return base, cases


def _settings(args, case: dict) -> dict:
    opt = {"duration_s": 300.0, "flap_law": "eq41", "flap_on_at_s": 0.0,
           "flap_period_s": 1.0, "coupling": True, "speed_commands": [],
           "altitude_commands": [], "turbulence": None, "seed": 0, "speed_loop": True,
           "altitude_loop": True, "schedule_objective": "fuel", "schedule_variable": "CL",
           "dt_s": 0.01, "substeps": 1}
    opt.update({k: v for k, v in case.items() if k != "label"})
    cli = {"duration_s": args.duration, "flap_law": args.flap_law,
           "flap_on_at_s": args.flap_on_at, "flap_period_s": args.flap_period,
           "coupling": None if args.coupling is None else args.coupling == "on",
           "turbulence": args.turbulence, "seed": args.seed, "dt_s": args.dt,
           "substeps": args.substeps}
    opt.update({k: v for k, v in cli.items() if v is not None})
    if args.speed_command:
        opt["speed_commands"] = [parse_command(c, "--speed-command")
                                 for c in args.speed_command]
    if args.altitude_command:
        opt["altitude_commands"] = [parse_command(c, "--altitude-command")
                                    for c in args.altitude_command]
    opt["speed_commands"] = [tuple(c) for c in opt["speed_commands"]]
    opt["altitude_commands"] = [tuple(c) for c in opt["altitude_commands"]]
    return opt


def run(args) -> int:
    """Run the command.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed options.

    Returns
    -------
    int
        Exit status.
    """
    from trimopt.closed_loop.simulation import LoopSettings, optimal_schedule, simulate
    from trimopt.io.catalog import load_model

    base, cases = _cases(args)
    model = load_model(base["model"], propulsion="engine")
    if base["mass"] is None:
        base["mass"] = model.nominal["mass"]
    if args.duration is not None and not args.duration > 0:
        raise InputError(f"--duration {args.duration:g} must be > 0 s")
    results = []
    for case in cases:
        o = _settings(args, case)
        sched = None
        if o["flap_law"] == "schedule":
            sched = optimal_schedule(model, base["altitude"], base["mass"],
                                     objective=o["schedule_objective"],
                                     variable=o["schedule_variable"])
        st = LoopSettings(dt=float(o["dt_s"]), substeps=int(o["substeps"]),
                          flap_law=o["flap_law"], flap_on_at=float(o["flap_on_at_s"]),
                          flap_period=float(o["flap_period_s"]), coupling=bool(o["coupling"]),
                          speed_loop=bool(o["speed_loop"]),
                          altitude_loop=bool(o["altitude_loop"]), schedule=sched,
                          schedule_variable=o["schedule_variable"],
                          turbulence=o["turbulence"], jit=bool(args.jit),
                          record_every=max(1, int(round(0.1 / float(o["dt_s"])))))
        res = simulate(model, float(base["speed"]), float(base["altitude"]),
                       mass=float(base["mass"]), duration=float(o["duration_s"]),
                       flap0=float(base["flap_deg"]) * DEG, settings=st,
                       speed_commands=o["speed_commands"],
                       altitude_commands=o["altitude_commands"], seed=o["seed"])
        results.append((case.get("label", ""), res))
    first = results[0][1]
    if args.csv:
        first.to_csv(args.csv)
    if args.plot:
        from trimopt.report.closed_loop import plot_runs

        plot_runs([(lab or "run", r) for lab, r in results], args.plot)
    if args.json:
        d = first.to_dict()
        if len(results) > 1:
            d["cases"] = [{"label": lab, **r.to_dict()} for lab, r in results]
        print(dump_json(d))
        return 0
    for lab, r in results:
        f = r.final_dict()
        head = f"{lab}: " if lab else ""
        print(f"{head}{r.model} closed loop, {r.duration:g} s: {r.status}"
              + (f" ({r.message})" if r.message else "")
              + f", realtime x{r.realtime_factor:.0f}")
        print(f"  final V {f['speed_m_s']:.4f} m/s, h {f['altitude_m']:.3f} m, "
              f"alpha {f['alpha_deg']:.3f} deg, elevator {f['elevator_deg']:.3f} deg, "
              f"flap {f['flap_deg']:.3f} deg, throttle {f['throttle']:.4f}, "
              f"mass {f['mass_kg']:.4f} kg")
        print(f"  CL {f['CL']:.4f}, CD {f['CD']:.5f}, drag {f['drag_N']:.3f} N; peak |V - V_cmd|"
              f" after flap on {r.peak_speed_deviation:.3f} m/s; fuel burned "
              f"{r.fuel_burned * 1000:.2f} g")
    if args.csv:
        print(f"  wrote {args.csv}")
    return 0

"""``trimopt linearize``: trim, linearise and analyse one flight condition, or a grid.

Prints A, B, C, D with their names, the eigenvalues, the modes (short period, phugoid and
any real modes), the MIL-F-8785C levels, controllability and observability, as text or as
one JSON object (``--json``). The condition comes from the options of ``trimopt trim`` or
from a problem file of kind ``linearize`` (``--problem FILE``); options given on the
command line (values other than their defaults) override the file.

With ``--out DIR`` and a problem file of kind ``trim_table`` it trims and linearises
every point of the file's grid in one pass of the batch engine and writes a CSV, a JSON
and a plot (:mod:`trimopt.cli.linearize_grid`).
"""

from __future__ import annotations

import argparse

import numpy as np

from trimopt.cli.common import add_condition_options, add_limit_options, dump_json, finish
from trimopt.cli.lateral import add_lateral_options
from trimopt.errors import InputError, ProblemFileError
from trimopt.results import RAD_TO_DEG
from trimopt.results import format_number as fmt

__all__ = ["register", "run", "read_condition_problem", "CONDITION_KEYS",
           "MODEL_KEYS"]

# problem-file [condition] key -> command-line dest ([model] name/propulsion as in the
# trim-table problem files)
CONDITION_KEYS = {"speed_m_s": "speed", "altitude_m": "altitude", "gamma_deg": "gamma_deg",
                  "load_factor": "load_factor", "flap_deg": "flap_deg", "mass_kg": "mass"}
MODEL_KEYS = {"name": "model", "propulsion": "propulsion"}
LINEARIZE_KEYS = ("states", "inputs", "outputs", "sensors", "axes", "category")

EPILOG = """\
example:
  trimopt linearize --speed 30 --altitude 200 --propulsion thrust
  trimopt linearize --problem linearize_thesis --json
  trimopt linearize --speed 25 --altitude 200 --lateral          (Dutch roll, roll, spiral)
  trimopt linearize --speed 25 --altitude 200 --full --axes body  (12 states)
  trimopt linearize --problem aerosonde_table --out lin/           (every grid point)

Units: speed m/s, altitude m, angles deg, mass kg; matrices in SI and rad. Exit 0 when
the trim converged, 1 when not, 2 for bad input.

Grid mode (--out DIR, --problem FILE of kind trim_table, optional [linearize] section
with states, inputs, outputs, axes = "wind"): writes NAME_linear.csv (one row per point:
the trimopt table columns, every matrix entry A_<row>_<col> such as A_V_alpha, the
eigenvalues, short-period and phugoid wn/zeta, stable), NAME_linear.json (matrices per
point up to 20,000 points, else a summary) and NAME_linear.png (modes against speed).
Exit 1 when some points did not trim (count on stderr)."""


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``linearize`` sub-command.

    Parameters
    ----------
    sub : argparse._SubParsersAction
        The sub-parsers of the ``trimopt`` parser.
    """
    p = sub.add_parser("linearize", help="linearise at a trimmed condition: A, B, C, D, modes, "
                                         "handling qualities, controllability",
                       description=__doc__.split("\n\n")[1], epilog=EPILOG)
    add_condition_options(p, speed_required=False)  # --speed may come from --problem
    p.add_argument("--states", default=None,
                   help="comma list of states (default V,alpha,q,theta; body axes u,w,q,theta)")
    p.add_argument("--inputs", default=None, help="comma list of inputs (default all)")
    p.add_argument("--outputs", default=None, help="comma list of outputs (default the states)")
    p.add_argument("--sensors", default=None,
                   help="sensor set for observability: a preset (all_states, "
                        "airspeed_pitch_rate, pitch_rate, airspeed, ...) or a comma list "
                        "(default all_states)")
    p.add_argument("--axes", default=None, choices=["wind", "body", "stability"],
                   help="state coordinates (default wind: V, alpha, q, theta)")
    p.add_argument("--category", default=None, choices=["A", "B", "C"],
                   help="MIL-F-8785C flight-phase category (default B)")
    p.add_argument("--problem", default=None, metavar="FILE",
                   help="problem file of kind 'linearize' (embedded name or path); with "
                        "--out, of kind 'trim_table' (a grid)")
    p.add_argument("--out", default=None, metavar="DIR",
                   help="linearise every point of the --problem file's grid (kind "
                        "trim_table) and write NAME_linear.csv, .json and .png here")
    p.add_argument("--no-plot", action="store_true", help="with --out: skip the figure")
    add_limit_options(p)
    g = p.add_mutually_exclusive_group()
    g.add_argument("--lateral", action="store_true",
                   help="the lateral-directional model of the 6-DOF aircraft (states beta, "
                        "p, r, phi; inputs aileron, rudder): Dutch roll, roll and spiral "
                        "modes and their MIL-F-8785C levels")
    g.add_argument("--full", action="store_true",
                   help="the full 12-state 6-DOF model with every input")
    p.add_argument("--psi", action="store_true",
                   help="with --lateral: keep the heading psi as a fifth state")
    add_lateral_options(p)
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=run, _parser=p)


def _given(args, dest) -> bool:
    """Whether an option was given a value other than its default."""
    p = getattr(args, "_parser", None)
    default = p.get_default(dest) if p is not None else None
    return getattr(args, dest, None) != default


def read_condition_problem(path_or_name: str, kind: str, extra: str,
                           extra_keys: tuple[str, ...]) -> tuple[dict, dict, object]:
    """Read a one-condition problem file (kinds ``linearize`` and ``step``).

    Parameters
    ----------
    path_or_name : str
        Embedded problem name or file path.
    kind : str
        The ``problem.kind`` the file must have.
    extra : str
        Name of the command's own section (``"linearize"``, ``"step"``).
    extra_keys : tuple of str
        Keys allowed in that section.

    Returns
    -------
    tuple
        ``(condition dict by CLI dest, extra section dict, path)``.

    Raises
    ------
    ProblemFileError
        Unknown or missing keys, values of the wrong type (the message names them).
    """
    from pathlib import Path

    from trimopt.io.problems.condition import read_condition_problem as read

    prob = read(path_or_name, kind)  # the one problem-file reader (trimopt.io)
    return prob.options(), dict(prob.settings), Path(prob.path)


def _merge_problem(args, kind: str, extra: str, extra_keys) -> dict:
    """Fill ``args`` from ``--problem`` (explicit options win); returns the extra section."""
    sec: dict = {}
    if args.problem:
        try:
            cond, sec, path = read_condition_problem(args.problem, kind, extra, extra_keys)
        except ProblemFileError as exc:
            if kind == "linearize" and "problem.kind = 'trim_table'" in str(exc):
                raise ProblemFileError(f"{exc} (a trim_table file is a grid: add --out "
                                       "DIR to linearise every point)") from None
            raise
        for dest, val in cond.items():
            if not _given(args, dest):
                setattr(args, dest, val)
        sec["_path"] = str(path)
    if args.speed is None:
        raise InputError("--speed is required (or give --problem FILE with "
                         "condition.speed_m_s)")
    return sec


def _names(v, where: str):
    if v is None:
        return None
    if isinstance(v, str):
        return v
    if isinstance(v, list) and all(isinstance(s, str) for s in v):
        return ",".join(v)
    raise ProblemFileError(f"{where} = {v!r} must be a list of names or a comma string")


def run(args: argparse.Namespace) -> int:
    """Trim, linearise and analyse one condition; print text or one JSON object.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed options.

    Returns
    -------
    int
        Exit status 0, 1 when the trim (or a grid point) did not converge (errors are
        raised as typed errors).
    """
    if args.out is not None:
        from trimopt.cli.linearize_grid import run_grid

        return run_grid(args, _given)
    for dest in ("no_plot", "max_points"):
        if _given(args, dest):
            raise InputError(f"--{dest.replace('_', '-')} belongs to the grid mode: give "
                             "--out DIR with --problem FILE of kind trim_table")
    from trimopt.steady.trimming import trim
    from trimopt.cli.trim import condition_from_args

    sec = _merge_problem(args, "linearize", "linearize", LINEARIZE_KEYS)
    where = sec.get("_path", "")
    opts = {}
    for key in ("states", "inputs", "outputs", "sensors"):
        cli = getattr(args, key)
        opts[key] = cli if cli is not None else _names(sec.get(key), f"{where}: linearize.{key}")
    opts["axes"] = args.axes or sec.get("axes", "wind")
    opts["category"] = args.category or sec.get("category", "B")
    if args.psi and not args.lateral:
        raise InputError("--psi needs --lateral")
    model, kw = condition_from_args(args)
    res = trim(model, kw.pop("speed"), kw.pop("altitude"), **kw)
    if args.lateral or args.full:
        an = _lateral_analysis(args, model, res, opts)
        d = an.to_dict()
    else:
        from trimopt.linear.analysis import analyse  # python-control: imported when used

        an = None
        d = analyse(model, res, **opts).to_dict()
    d["trim"] = res.to_dict()
    status = finish("trimopt linearize", 0 if res.ok else 1, 1, "trims",
                    f"status {res.status}")
    if args.json:
        print(dump_json(d))
    elif an is None:
        _print_text(model, res, d)
    else:
        _print_lateral(an, d)
    return status


def _lateral_analysis(args, model, res, opts):
    """``--lateral`` / ``--full``: the lateral analysis of the 6-DOF model."""
    from trimopt.linear.lateral_analysis import analyse_lateral

    if opts["states"] is not None or opts["outputs"] is not None:
        raise InputError("--states and --outputs are fixed by --lateral/--full (beta, p, r, "
                         "phi [, psi] or the 12 states)")
    return analyse_lateral(model, res, axes=opts["axes"], psi=args.psi, full=args.full,
                           inputs=opts["inputs"], sensors=opts["sensors"],
                           category=opts["category"])


def _print_lateral(an, d: dict) -> None:
    """The text report of the lateral analysis ``an`` (``d``: its dictionary)."""
    lines = [an.summary_table().text()]
    A, B = np.array(d["A"]), np.array(d["B"])
    lines += _matrix("A", A, d["states"], d["states"])
    lines += _matrix("B", B, d["states"], d["inputs"])
    hq = d["handling_qualities"]
    lines.append(f"handling qualities (MIL-F-8785C, Class {hq['class']}, Category "
                 f"{hq['category']}): overall Level {hq['level']}")
    for r in hq["requirements"]:
        v = "-" if r["value"] is None else format(r["value"], ".4g")
        lines.append(f"  {r['name']:<30} {v:>8}  Level {r['level']}  ({r['clause']}: "
                     f"{r['limits']})")
    print("\n".join(lines))


def _matrix(name, M, rows, cols) -> list[str]:
    out = [f"{name} (rows {', '.join(rows)}; columns {', '.join(cols)}):"]
    w = max([len(r) for r in rows] + [4])
    out.append(" " * (w + 2) + "".join(f"{c:>13}" for c in cols))
    for r, row in zip(rows, M):
        out.append(f"  {r:<{w}}" + "".join(f"{v:>13.5g}" for v in row))
    return out


def _print_text(model, res, d) -> None:
    c = res.conditions
    lines = [f"{model.name}: linearised at V = {c['speed']:g} m/s, h = {c['altitude']:g} m, "
             f"gamma = {c['gamma'] * RAD_TO_DEG:g} deg, mass = {c['mass']:g} kg, flap = "
             f"{res.inputs['flap'] * RAD_TO_DEG:g} deg ({d['axes']} axes"
             + (f"; residualised {', '.join(d['residualized'])}" if d["residualized"] else "")
             + ")"]
    A, B, C, D = (np.array(d[k]) for k in "ABCD")
    lines += _matrix("A", A, d["states"], d["states"])
    lines += _matrix("B", B, d["states"], d["inputs"])
    lines += _matrix("C", C, d["outputs"], d["states"])
    lines += _matrix("D", D, d["outputs"], d["inputs"])
    lines.append("eigenvalues: " + ", ".join(fmt(complex(e['re'], e['im']))
                                             for e in d["eigenvalues"]))
    lines.append(f"modes ({'stable' if d['stable'] else 'UNSTABLE'}):")

    def f(v):
        return "-" if v is None else fmt(v)

    for m in d["modes"]:
        lines.append(f"  {m['name']:<20} wn {f(m['wn_rad_s']):>8} rad/s  zeta "
                     f"{f(m['zeta']):>8}  period {f(m['period_s']):>8} s  "
                     f"t_half {f(m['t_half_s']):>8} s  t_double "
                     f"{f(m['t_double_s']):>6} s")
    hq = d["handling_qualities"]
    lines.append(f"handling qualities (MIL-F-8785C, Class {hq.get('class', 'I')}, "
                 f"Category {hq['category']}): "
                 f"overall Level {hq['level']}")
    for r in hq["requirements"]:
        lines.append(f"  {r['name']:<22} {f(r['value']):>8}  Level {r['level']}  "
                     f"({r['clause']}: {r['limits']})")
    ct = d["controllability"]
    lines.append(f"controllability: {'yes' if ct['controllable'] else 'NO'} (scaled rank "
                 f"{ct['rank']}/{ct['n']}, singular values "
                 + ", ".join(f"{fmt(s)}" for s in ct["singular_values"]) + ")")
    for mode, cos in ct["pbh"].items():
        lines.append(f"  modal input gain {mode:<16} "
                     + "  ".join(f"{k} {fmt(v)}" for k, v in cos.items())
                     + f"  (weakest: {ct['weakest_input'][mode]})")
    ob = d["observability"]
    lines.append(f"observability from {ob['sensor_set']} ({', '.join(ob['sensors'])}): "
                 f"{'yes' if ob['observable'] else 'NO'} (scaled rank {ob['rank']}/{ob['n']}, "
                 "singular values " + ", ".join(f"{fmt(s)}" for s in ob["singular_values"])
                 + ")")
    for mode, cos in ob["pbh"].items():
        lines.append(f"  modal output gain {mode:<15} "
                     + "  ".join(f"{k} {fmt(v)}" for k, v in cos.items()))
    print("\n".join(lines))

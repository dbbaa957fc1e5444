"""``trimopt linearize --problem FILE --out DIR``: trim and linearise every grid point.

FILE is a problem of kind ``trim_table`` (the grid grammar of ``trimopt table``) with an
optional ``[linearize]`` section (``states``, ``inputs``, ``outputs``, ``axes = "wind"``);
``--states``, ``--inputs``, ``--outputs`` and ``--axes`` override it. The grid is trimmed
and linearised in one pass of the batch engine
(:func:`trimopt.linear.linear_table.linear_table`) and written atomically:

- ``NAME_linear.csv``: one row per point, the columns of ``trimopt table`` (conditions,
  trim, residual, iterations, status, reason), then every matrix entry ``A_<row>_<col>``
  (``A_V_alpha`` = dV_dot/dalpha), ``B_<state>_<input>``, ``C_<output>_<state>``,
  ``D_<output>_<input>``, the eigenvalues ``eig_k_re`` / ``eig_k_im`` (by real part), the
  short period's and phugoid's ``wn_rad_s`` and ``zeta`` and ``stable``;
- ``NAME_linear.json``: every point's matrices and modes up to ``JSON_MAX_ROWS`` points,
  else a summary;
- ``NAME_linear.png``: the modes against speed (unless ``--no-plot``).

Exit 0 when every point trimmed, 1 when some did not (their rows carry no matrices; the
count on stderr), 2 for bad input (nothing written).
"""

from __future__ import annotations

import argparse
import json
import math
import time
from collections.abc import Callable

import numpy as np

from trimopt.cli.common import (
    JSON_MAX_ROWS,
    check_dir_files,
    check_points,
    finish,
    load_model_for,
    prepare_outputs,
    progress_for,
)
from trimopt.errors import InputError
from trimopt.io.problems.table import read_table_problem
from trimopt.io.writers import atomic_path, write_atomic

__all__ = ["run_grid", "GRID_OPTIONS"]

GRID_OPTIONS = ("problem", "out", "no_plot", "max_points", "states", "inputs", "outputs",
                "axes")
"""The options of the grid mode (the others belong to the one-condition mode)."""

BYTES_PER_POINT = 3000.0
"""Memory estimate per grid point (trim table, matrices, modes) for ``--max-points``."""


def _refuse_point_options(args: argparse.Namespace,
                          given: Callable[[argparse.Namespace, str], bool]) -> None:
    """Refuse one-condition options in the grid mode, naming the first one given."""
    parser = getattr(args, "_parser", None)
    for action in parser._actions if parser is not None else ():
        if action.dest in GRID_OPTIONS or action.dest == "help" or not action.option_strings:
            continue
        if given(args, action.dest):
            raise InputError(
                f"{action.option_strings[0]}: with --out the grid, the model and the "
                "condition come from the problem file (kind trim_table); the grid mode "
                "takes " + ", ".join("--" + o.replace("_", "-") for o in GRID_OPTIONS))


def run_grid(args: argparse.Namespace,
             given: Callable[[argparse.Namespace, str], bool]) -> int:
    """Trim and linearise the problem's grid; write CSV, JSON and (unless ``--no-plot``)
    a PNG.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed options of ``trimopt linearize`` with ``--out``.
    given : callable
        ``given(args, dest)``: whether an option was given a value other than its
        default.

    Returns
    -------
    int
        0 when every point trimmed and linearised, 1 when some did not.

    Raises
    ------
    InputError
        Bad options, a problem file of another kind, unknown names, a grid above
        ``--max-points`` (before anything is computed or written).
    """
    out = prepare_outputs(args, dirs=("out",))["out"]
    if not args.problem:
        raise InputError("--out linearises a grid: give --problem FILE of kind trim_table "
                         "(the grid grammar of trimopt table)")
    _refuse_point_options(args, given)
    prob = read_table_problem(args.problem)
    if prob.lateral:
        keys = {"bank": "bank_deg", "turn_rate": "turn_rate_deg_s", "sideslip": "sideslip_deg"}
        raise InputError(f"{prob.path}: a turn table ("
                         + ", ".join(f"grid.{keys[k]}" for k in prob.lateral)
                         + ") is not linearised on a grid: the grid linearisation is "
                         "longitudinal only (trim it with trimopt table)")
    sec = prob.linearize
    opts = {k: getattr(args, k) if getattr(args, k) is not None else sec.get(k)
            for k in ("states", "inputs", "outputs")}
    axes = args.axes or sec.get("axes", "wind")
    if axes != "wind":
        raise InputError(f"--axes {axes}: a grid is linearised in wind axes (V, alpha, q, "
                         "theta); allowed: wind (body or stability axes: trimopt linearize "
                         "at one condition)")
    base = f"{prob.name}_linear"
    names = [f"{base}.csv", f"{base}.json", f"{base}.png"]
    check_dir_files(out, names)
    sizes = [len(v) for v in prob.grid.values() if np.ndim(v) > 0]
    n = math.prod(sizes)
    check_points(args, n, "grid points", bytes_each=BYTES_PER_POINT)
    model = load_model_for(prob.model, "linearize", propulsion=prob.propulsion)
    from trimopt.linear.linear_table import linear_table
    from trimopt.steady.engine import CHUNK_SIZE
    from trimopt.sweeps.grid import make_grid

    grid = make_grid(**prob.grid, load_factor=prob.load_factor, model=model)
    t0 = time.perf_counter()
    done = [0, 0]

    def advance(update) -> None:
        done[0] += 1
        points = min(done[0] * CHUNK_SIZE, grid.size)
        update(points - done[1])
        done[1] = points

    with progress_for(args, grid.size, base) as update:
        lt = linear_table(model, grid, **opts, progress=lambda k, total: advance(update))
    dt = time.perf_counter() - t0
    csv_path, json_path = out / names[0], out / names[1]
    counts = {str(s): int(c) for s, c in zip(*np.unique(lt.status, return_counts=True))}
    with atomic_path(csv_path) as tmp, open(tmp, "w", newline="") as fh:
        lt.write_csv(fh, header=True)
    if n <= JSON_MAX_ROWS:
        d = lt.to_dict()
        d.update(problem=prob.name, n_points=n, status_counts=counts)
        write_atomic(json_path, json.dumps(d, indent=1, allow_nan=False))
    else:
        write_atomic(json_path, json.dumps({
            "problem": prob.name, "model": model.name, "n_points": n,
            "states": list(lt.linear.states), "inputs": list(lt.linear.inputs),
            "outputs": list(lt.linear.outputs),
            "axes": {k: list(map(float, v)) for k, v in prob.grid.items() if np.ndim(v) > 0},
            "status_counts": counts, "csv": str(csv_path), "seconds": dt,
            "note": f"more than {JSON_MAX_ROWS:,} points: the matrices are in the CSV only"},
            indent=2, allow_nan=False))
    converged = counts.get("converged", 0)
    msg = [f"{prob.name}: {n} points trimmed and linearised in {dt:.2f} s: {converged} "
           f"linearised, {counts.get('bound', 0)} outside a bound, "
           f"{n - converged - counts.get('bound', 0)} not converged "
           f"(states {', '.join(lt.linear.states)}; inputs {', '.join(lt.linear.inputs)})",
           f"  wrote {csv_path} and {json_path}"]
    if not args.no_plot:
        if "speed" in lt.table.axes:
            from trimopt.plots.linear import plot_linear_table

            msg.append(f"  wrote {plot_linear_table(lt, out / names[2])}")
        else:
            msg.append("  (no plot: speed is not an axis of the grid)")
    print("\n".join(msg))
    detail = ", ".join(f"{c} {st}" for st, c in counts.items() if st != "converged")
    return finish("trimopt linearize", n - converged, n, "points", detail)

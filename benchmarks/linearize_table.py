"""Benchmark: linearise a 10,000-point trim table in one batch vs python-control.

Both linearise the same equations (the model's CasADi ``f``) at every trimmed point of a
speed x altitude x flap table of the Aerosonde:

* **trimopt**: :func:`trimopt.linear.linearization.linearize_table`, exact Jacobians, one mapped
  CasADi Function over all points (all six states, all inputs), evaluated on 256-point
  chunks (the default) and, for comparison, in a single call (``chunk=None``);
* **baseline**: ``control.linearize`` (forward differences, eps = 1e-6) on a
  ``control.NonlinearIOSystem`` whose update function evaluates the same ``f``, point by
  point.

Timings are medians over repeats measured in this run; the ratio is baseline/trimopt.
"cold" includes building and mapping the Jacobian Function (done once per model and
table size), "warm" is a repeat on an already built Function. The Jacobian difference is
``max |J_trimopt - J_control| / max |J_trimopt|`` per point (matrix-relative, because
entries that are zero analytically are ~1e-9 in the differences), maximised over points.

``--cli``: the command line instead, in new processes, warm (the compiled cache filled by
a first round that is not timed), interleaved in the same run: ``trimopt linearize
--problem FILE --out DIR --no-plot`` on a small grid (``--cli-speeds`` x 2 altitudes,
Aerosonde, 11 kg) against one ``trimopt linearize --speed V --altitude H --json`` per
point, medians of ``--repeats``; the ratio is the N single commands over the grid command.

Run:  .venv/bin/python benchmarks/linearize_table.py [--speeds 100 --altitudes 10
      --flaps 10] [--repeats 5] [--json]
      .venv/bin/python benchmarks/linearize_table.py --cli [--cli-speeds 6] [--repeats 3]
"""

from __future__ import annotations

import argparse
import json
import statistics
import time

import numpy as np


def _time_trimopt(model, table, states, repeats: int, chunk):
    """Cold (fresh Function) then warm medians of ``linearize_table``: (batch, cold, warm)."""
    from trimopt.linear.linearization import _CACHE, _MAP_CACHE, linearize_table

    cold, warm = [], []
    for _ in range(repeats):
        _CACHE.clear()
        _MAP_CACHE.clear()
        t0 = time.perf_counter()
        b = linearize_table(model, table, states=states, chunk=chunk)
        cold.append(time.perf_counter() - t0)
    for _ in range(repeats):
        t0 = time.perf_counter()
        b = linearize_table(model, table, states=states, chunk=chunk)
        warm.append(time.perf_counter() - t0)
    return b, statistics.median(cold), statistics.median(warm)


def _baseline(model, table, batch, ok, n_chunks: int):
    """``control.linearize`` on a NonlinearIOSystem of the same f, point by point:
    (median time per point, worst matrix-relative and entry-relative differences)."""
    import control

    f = model.f

    def updfcn(t, x, u, params):
        return np.array(f(x, u, params["p"])).ravel()

    sys = control.NonlinearIOSystem(updfcn, None, inputs=model.nu, outputs=model.nx,
                                    states=model.nx, params={"p": table.p[ok[0]]},
                                    name="aerosonde")
    per_point, worst_rel, worst_entry = [], 0.0, 0.0
    for chunk in np.array_split(ok, n_chunks):
        t0 = time.perf_counter()
        mats = [control.linearize(sys, table.x[i], table.u[i], params={"p": table.p[i]})
                for i in chunk]
        per_point.append((time.perf_counter() - t0) / len(chunk))
        for i, lin in zip(chunk, mats):
            J = np.hstack([batch.A[i], batch.B[i]])
            Jc = np.hstack([np.asarray(lin.A), np.asarray(lin.B)])
            scale = np.max(np.abs(J))
            worst_rel = max(worst_rel, float(np.max(np.abs(J - Jc)) / scale))
            big = np.abs(J) > 1e-3 * scale
            worst_entry = max(worst_entry,
                              float(np.max(np.abs(J - Jc)[big] / np.abs(J[big]))))
    return statistics.median(per_point), worst_rel, worst_entry


def _print(out: dict, repeats: int, n_chunks: int) -> None:
    print(f"trim table: {out['points']} points ({out['trimmed_points']} trimmed) in "
          f"{out['trim_table_s']:.2f} s")
    print(f"trimopt linearize_table (map(256) over chunks): cold "
          f"{out['trimopt_batch_cold_s'] * 1e3:.1f} ms, warm "
          f"{out['trimopt_batch_warm_s'] * 1e3:.1f} ms (median of {repeats})")
    print(f"trimopt linearize_table (one call, chunk=None): cold "
          f"{out['trimopt_single_call_cold_s'] * 1e3:.1f} ms, warm "
          f"{out['trimopt_single_call_warm_s'] * 1e3:.1f} ms")
    print(f"control.linearize: {out['control_linearize_per_point_us']:.0f} us per point, "
          f"{out['control_linearize_s']:.2f} s for the table (median over {n_chunks} chunks)")
    print(f"speed ratio: {out['speed_ratio_cold']:.0f}x cold, {out['speed_ratio_warm']:.0f}x "
          f"warm (one call: {out['speed_ratio_single_call_cold']:.0f}x cold, "
          f"{out['speed_ratio_single_call_warm']:.0f}x warm)")
    print(f"largest relative Jacobian difference: "
          f"{out['max_matrix_relative_difference']:.2e} of the matrix, "
          f"{out['max_entry_relative_difference']:.2e} of an entry above 1e-3 of the matrix")


_CLI_GRID = """\
[problem]
kind = "trim_table"
name = "bench_grid"
description = "linearize grid benchmark"

[model]
name = "aerosonde"
propulsion = "thrust"

[grid]
speed_m_s = {speeds}
altitude_m = {altitudes}
flap_deg = 0.0
mass_kg = 11.0
"""


def cli_ratio(n_speeds: int, repeats: int) -> dict:
    """The grid command against one single-point command per grid point (see above)."""
    import subprocess
    import sys
    import tempfile
    from pathlib import Path

    exe = str(Path(sys.executable).with_name("trimopt"))
    speeds = [float(v) for v in np.linspace(20.0, 40.0, n_speeds)]
    altitudes = [0.0, 1000.0]
    with tempfile.TemporaryDirectory(prefix="trimopt-bench-") as tmp:
        f = Path(tmp) / "grid.toml"
        f.write_text(_CLI_GRID.format(speeds=speeds, altitudes=altitudes))
        grid_cmd = [exe, "linearize", "--problem", str(f), "--out", str(Path(tmp) / "o"),
                    "--no-plot"]
        singles = [[exe, "linearize", "--model", "aerosonde", "--speed", str(v),
                    "--altitude", str(h), "--mass", "11", "--flap-deg", "0", "--json"]
                   for v in speeds for h in altitudes]
        t_grid, t_single = [], []
        for k in range(repeats + 1):
            t0 = time.perf_counter()
            r = subprocess.run(grid_cmd, capture_output=True, text=True, check=False)
            t1 = time.perf_counter()
            codes = [subprocess.run(c, capture_output=True, check=False).returncode
                     for c in singles]
            t2 = time.perf_counter()
            if r.returncode != 0 or any(codes):
                raise RuntimeError(f"a command failed: {r.stderr} {codes}")
            if k:  # the first round warms the compiled cache and the file cache
                t_grid.append(t1 - t0)
                t_single.append(t2 - t1)
    g, s1 = statistics.median(t_grid), statistics.median(t_single)
    return {"points": len(singles), "grid_command_s": g, "single_commands_s": s1,
            "single_command_s": s1 / len(singles), "ratio": s1 / g, "repeats": repeats}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cli", action="store_true",
                    help="time the grid command against single-point commands")
    ap.add_argument("--cli-speeds", type=int, default=6)
    ap.add_argument("--speeds", type=int, default=100)
    ap.add_argument("--altitudes", type=int, default=10)
    ap.add_argument("--flaps", type=int, default=10)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--baseline-chunks", type=int, default=5,
                    help="the baseline is timed over this many equal chunks of the points")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    if args.cli:
        out = cli_ratio(args.cli_speeds, args.repeats)
        if args.json:
            print(json.dumps(out, indent=2))
        else:
            print(f"trimopt linearize over a {out['points']}-point grid (one command) vs "
                  f"{out['points']} single trimopt linearize commands, warm, medians of "
                  f"{out['repeats']}: grid {out['grid_command_s']:.2f} s, singles "
                  f"{out['single_commands_s']:.2f} s ({out['single_command_s']:.2f} s "
                  f"each): x{out['ratio']:.1f}")
        return 0

    from trimopt import load_model
    from trimopt.steady.tables import trim_table

    model = load_model("aerosonde")
    t0 = time.perf_counter()
    table = trim_table(model, speed=np.linspace(18.0, 48.0, args.speeds),
                       altitude=np.linspace(0.0, 3000.0, args.altitudes),
                       flap=np.radians(np.linspace(-10.0, 10.0, args.flaps)), mass=11.0)
    t_trim = time.perf_counter() - t0
    ok_mask = np.asarray(table.status, dtype=object) == "converged"
    ok = np.flatnonzero(ok_mask)
    states = list(model.states)
    batch, t_cold, t_warm = _time_trimopt(model, table, states, args.repeats, 256)
    single, t_cold1, t_warm1 = _time_trimopt(model, table, states, args.repeats, None)
    assert np.array_equal(np.isnan(batch.A), np.isnan(single.A))
    assert np.allclose(batch.A[ok_mask], single.A[ok_mask], rtol=1e-14, atol=0)
    per_point, worst_rel, worst_entry = _baseline(model, table, batch, ok,
                                                  args.baseline_chunks)
    t_base = per_point * len(ok)
    out = {
        "points": int(table.n), "trimmed_points": int(len(ok)),
        "trim_table_s": t_trim,
        "trimopt_batch_cold_s": t_cold, "trimopt_batch_warm_s": t_warm,
        "control_linearize_s": t_base,
        "control_linearize_per_point_us": per_point * 1e6,
        "speed_ratio_cold": t_base / t_cold, "speed_ratio_warm": t_base / t_warm,
        "trimopt_single_call_cold_s": t_cold1, "trimopt_single_call_warm_s": t_warm1,
        "speed_ratio_single_call_cold": t_base / t_cold1,
        "speed_ratio_single_call_warm": t_base / t_warm1,
        "max_matrix_relative_difference": worst_rel,
        "max_entry_relative_difference": worst_entry,
        "repeats": args.repeats,
    }
    if args.json:
        print(json.dumps(out, indent=2))
    else:
        _print(out, args.repeats, args.baseline_chunks)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

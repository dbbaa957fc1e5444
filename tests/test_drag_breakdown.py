"""The drag's parts in every result, and every flap benefit split by them (issue 17, items 3
and 4): trim JSON, trim tables (in memory and through the store), schedules (breakdown,
bound relief, band), OCP histories and comparisons, mission benefits, closed-loop cases.

The references are independent of the code under test: the lifting-line induced drag
``CL^2/(pi e_span AR)``, the steady trims of the compared configurations, the trapezoid of
the recorded drag, and a model file written with the band's end value in place of
``e_span`` (a second path to the band's models).
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from trimopt import load_model
from trimopt.physics.drag import DRAG_TERMS

E_SPAN, AR = 0.88602, 0.55 ** -1 * 2.8956 ** 2
MODELS = Path(__file__).resolve().parents[1] / "models"


@pytest.fixture(scope="module")
def adaptive():
    return load_model("aerosonde-adaptive")


def _check_parts(row, rtol=1e-12):
    """The four parts sum to CD, and the induced part is the lifting line's."""
    parts = np.array([row[k] for k in DRAG_TERMS], dtype=float)
    assert np.sum(parts, axis=0) == pytest.approx(np.asarray(row["CD"], float), rel=rtol,
                                                  abs=1e-15)
    CL = np.asarray(row["CL"], float)
    np.testing.assert_allclose(row["CD_induced"], CL**2 / (math.pi * E_SPAN * AR),
                               rtol=max(rtol, 1e-11))


def test_trim_json_drag_breakdown(capsys):
    # acceptance: drag_N 13.22 (Eq. 2.7 kept exactly at zero flap) and the breakdown sums
    # to CD to 1e-12
    from trimopt.cli import main

    rc = main(["trim", "--model", "aerosonde-adaptive", "--speed", "30", "--altitude", "200",
               "--mass", "11", "--flap-deg", "0", "--json"])
    d = json.loads(capsys.readouterr().out)
    assert rc == 0 and d["status"] == "converged"
    assert d["drag_N"] == pytest.approx(13.22, abs=0.01)
    b = d["drag_breakdown"]
    assert set(b) == set(DRAG_TERMS)
    assert abs(sum(b.values()) - d["CD"]) <= 1e-12
    _check_parts({**b, "CD": d["CD"], "CL": d["CL"]})


def test_trim_table_in_memory_and_through_the_store(adaptive, tmp_path):
    from trimopt import trim_table

    kw = dict(speed=np.array([20.0, 30.0]), altitude=200.0, flap=np.radians([-5.0, 0, 5.0]),
              mass=11.0)
    mem = trim_table(adaptive, **kw)
    cols = mem.table_columns()
    ok = np.asarray(cols["status"]) == "converged"
    assert ok.all()
    _check_parts(cols)
    stored = trim_table(adaptive, **kw, store=tmp_path / "s.sqlite")
    scol = stored.table_columns()
    for k in (*DRAG_TERMS, "CD"):
        np.testing.assert_array_equal(np.asarray(scol[k], float), np.asarray(cols[k], float))
    # the CSV (12 significant digits) carries the columns
    header, *rows = stored.to_csv().splitlines()
    names = header.split(",")
    assert all(k in names for k in DRAG_TERMS)
    first = dict(zip(names, rows[0].split(",")))
    assert sum(float(first[k]) for k in DRAG_TERMS) == pytest.approx(float(first["CD"]),
                                                                      rel=1e-10)


def _band_end_model(tmp_path, e):
    """The model file with its e_span replaced: the band's end built from a file."""
    text = (MODELS / "aerosonde-adaptive.toml").read_text()
    old = "e_span = { value = 0.88602,"
    assert old in text
    p = tmp_path / f"aerosonde-e{e:g}.toml"
    p.write_text(text.replace(old, f"e_span = {{ value = {e!r},"))
    return load_model(str(p))


def test_schedule_breakdown_band_and_bound_relief(adaptive, tmp_path):
    from trimopt.optimal.schedule import flap_schedule

    V = [16.0, 20.0, 30.0]
    s = flap_schedule(adaptive, V, 200.0, mass=11.0, band=True, scan=0)
    assert all(s.point_ok)
    pts = s.to_dict()["points"]
    # the parts at the optimum sum to its CD; the saving's parts sum to the saving
    _check_parts(s.table_columns(), rtol=1e-10)
    for i, p in enumerate(pts[1:], start=1):
        sb = p["saving_breakdown"]["zero"]
        assert sum(sb[k] for k in ("profile", "induced", "trim", "other")) == \
            pytest.approx(sb["total"], rel=1e-12)
        assert sb["total"] == pytest.approx(s.saving_zero[i], rel=1e-9)
        # at the same speed the flap leaves CD_other alone; the induced part moves only
        # through the thrust's share of the lift (2 % of the induced drag, the acceptance)
        assert abs(sb["other"]) < 1e-9 * p["drag_N"]
        assert abs(sb["induced"]) < 0.02 * s.drag_parts_zero[i, DRAG_TERMS.index("CD_induced")]
    # 16 m/s: zero flap cannot trim within the -25 deg elevator: the benefit is bound relief
    assert "untrimmable within the bounds" in pts[0]["active_bounds_zero_flap"]
    zero_active = s.table_columns()["active_bounds_zero_flap"]  # the CSV/DataFrame column
    assert "untrimmable within the bounds" in zero_active[0] and len(zero_active) == 3
    assert "bound relief" in pts[0]["bound_relief"][0]
    # the band's ends agree with schedules of model files written at the band's ends
    assert "e_span 0.86" in s.to_dict()["band_source"]
    for e in (0.86, 0.96):
        ref = flap_schedule(_band_end_model(tmp_path, e), V[1:], 200.0, mass=11.0, scan=0)
        ends = np.array([p["saving_vs_zero_flap_pct_band"] for p in pts[1:]], float)
        assert np.any(np.isclose(ends, ref.saving_zero_pct[:, None], atol=1e-6), axis=1).all()
    lo, hi = np.array([p["saving_vs_zero_flap_pct_band"] for p in pts[1:]], float).T
    assert np.all(lo <= hi)


def test_ocp_histories_carry_the_drag_parts(adaptive):
    from trimopt.optimal.ocp_problem import SpeedChange
    from trimopt.optimal.ocp_solver import solve_ocp

    r = solve_ocp(SpeedChange(propulsion="thrust", objective="drag", horizon=20.0,
                              intervals=10, flap="zero"), adaptive)
    assert r.ok
    _check_parts(r.table_columns(), rtol=1e-10)


def test_mission_benefit_split_band_and_bounds(tmp_path, capsys):
    from trimopt.cli import main

    p = tmp_path / "m.toml"
    p.write_text('[problem]\nkind = "mission"\nname = "t"\ndescription = "t"\n\n'
                 '[model]\nname = "aerosonde-adaptive"\n\n[mission]\n'
                 'fuel_model = "sfc_power"\nsfc_kg_J = 2.5e-7\nflap = "compare"\n'
                 'elevator_sign = "best"\nfuel_kg = 1.0\n')
    rc = main(["ocp", str(p), "--json", "--out", str(tmp_path / "out")])
    out = json.loads(capsys.readouterr().out)
    assert rc == 0 and out["status"] == "converged"
    b = out["benefit_of_free_flap"]["zero"]
    sb = b["saving_breakdown"]
    assert sum(sb["N"][k] for k in ("profile", "induced", "trim", "other")) == \
        pytest.approx(sb["N"]["total"], rel=1e-12)
    m = sb["mean_drag_N"]
    assert sb["N"]["total"] == pytest.approx(m["reference"] - m["candidate"], rel=1e-12)
    for key in ("range_pct", "endurance_pct", "fuel_pct"):
        lo, hi = b[f"{key}_band"]
        assert lo <= hi and all(math.isfinite(x) for x in (lo, hi))
    assert "e_span" in b["band_source"]
    assert set(b["active_bounds"]) == {"free", "zero"}
    # this light aircraft's zero-flap optimum wants more CL than the -25 deg elevator trims:
    # it rides the bound the whole way, the free flap does not (bound relief, named)
    assert b["active_bounds"]["zero"].get("elevator:lower") == 1.0
    assert "elevator:lower" not in b["active_bounds"]["free"]
    assert any(r.startswith("elevator:lower") and "bound relief" in r
               for r in b["bound_relief"])
    # every run's history (CSV) carries the parts, summing to CD
    for mode in ("free", "zero", "law"):
        h = np.genfromtxt(tmp_path / "out" / f"mission_{mode}.csv", delimiter=",",
                          names=True)
        _check_parts({k: h[k] for k in (*DRAG_TERMS, "CD", "CL")}, rtol=1e-9)


def test_closed_loop_case_saving_matches_the_steady_trims():
    # flap switched on at 20 s, settled in the window (the last 70 s): the window-mean
    # saving by part equals the difference of the steady trims at the final states
    # (independent Newton trims); measured 2e-4 N per part, asserted at 1e-3 N
    from trimopt.closed_loop.simulation import optimal_schedule, simulate
    from trimopt.optimal.flap_benefit import case_savings
    from trimopt.steady.trimming import trim

    eng = load_model("aerosonde-adaptive", propulsion="engine")
    sched = optimal_schedule(eng, 200.0, 11.0)
    kw = dict(mass=11.0, duration=160.0, flap_on_at=20.0)
    runs = [(law, simulate(eng, 30.0, 200.0, flap_law=law, schedule=sched, **kw))
            for law in ("off", "schedule")]
    sv = case_savings(runs, eng.bounds)["schedule"]
    assert sv["window_s"] == [90.0, 160.0]
    # at 30 m/s neither run rides a bound (elevator 2.4 and 0 deg, throttle 0.88): no relief
    assert sv["active_bounds"] == {"zero flap": {}, "schedule": {}}
    assert sv["bound_relief"] == []
    S = eng.data.sections["geometry"]["S"]
    parts = {}
    for law, r in runs:
        f = r.final
        t = trim(eng, f["V"], f["h"], mass=f["mass"], flap=f["flap"]).outputs
        parts[law] = {k: t["qbar"] * S * t[k] for k in DRAG_TERMS}
    for name, term in zip(("induced", "profile", "trim", "other"), DRAG_TERMS):
        assert sv["N"][name] == pytest.approx(parts["off"][term] - parts["schedule"][term],
                                              abs=1e-3)
    # the total is the trapezoid of the recorded drag over the window
    mean = []
    for _, r in runs:
        t, D = np.asarray(r.columns["t"]), np.asarray(r.columns["drag"])
        k = t >= 90.0
        mean.append(np.sum(0.5 * (D[k][1:] + D[k][:-1]) * np.diff(t[k])) / (t[k][-1] - t[k][0]))
    assert sv["N"]["total"] == pytest.approx(mean[0] - mean[1], rel=1e-9)
    # the schedule's saving at 30 m/s is the elevator's trim drag and the reflexed
    # flap's profile drag, both positive
    assert sv["N"]["trim"] > 0 and sv["N"]["profile"] > 0
    _check_parts({k: np.asarray(runs[1][1].columns[k]) for k in (*DRAG_TERMS, "CD", "CL")},
                 rtol=1e-10)


def test_flapped_polar_envelope_and_floor(adaptive, tmp_path):
    # the split polar: the best flap never goes below induced + other (the profile part is
    # a square), touches it where the profile optimum (CL - CL_b)/(2 sin theta_f) lies
    # inside the travel, and the envelope's flap is that optimum (grid step 0.25 deg)
    from trimopt.physics.drag import profile_split
    from trimopt.plots.flapped_polar import flapped_polar, plot_flapped_polars

    CL = np.linspace(-0.2, 1.6, 37)
    p = flapped_polar(adaptive, CL, (-10.0, 0.0, 10.0))
    assert np.all(p["envelope"] >= p["floor"] - 1e-15)
    d, a = adaptive.data, adaptive.data.sections["aero"]
    sp = profile_split(CLmind=a["CLmind"], osw=a["osw"], AR=d.AR,
                       e_span=d.sections["span_loading"]["e_span"])
    th = math.acos(1 - 2 * 0.8)  # hinge at 80 % chord: theta_f = 2.2143 rad
    opt = np.degrees((CL - sp["CL_bucket0"]) / (2 * math.sin(th)))
    inside = np.abs(opt) < 19.0
    assert inside.any() and (~inside).any()
    np.testing.assert_allclose(p["envelope_flap_deg"], np.clip(opt, -20, 20), atol=0.13)
    np.testing.assert_allclose(p["envelope"][inside], p["floor"][inside], atol=2e-7)
    out = np.abs(opt) > 21.0
    assert out.any() and np.all(p["envelope"][out] > p["floor"][out] + 1e-6)
    # zero flap is Eq. 2.7 (AeroSim's polar, elevator 0)
    e7 = (a["CDmin"] + (CL - a["CLmind"]) ** 2 / (math.pi * a["osw"] * d.AR))
    np.testing.assert_allclose(p["curves"][0.0], e7, rtol=1e-12)
    assert plot_flapped_polars([adaptive], tmp_path / "p.png").stat().st_size > 0


def test_report_polar_part(tmp_path):
    # the report's Fig. 2.3 part: the figure is written, and the table's best-flap saving at
    # CL 1.0 is the split polar's 0.00106 (docs/model.md: 0.001-0.002 at CL 0.8-1.0) against
    # the old calibration's 0.0153 (issue 17's figure for that fit)
    from trimopt.report.trim import _polar

    (tmp_path / "figures").mkdir()
    figs: list = []
    md = "\n".join(_polar(tmp_path, figs))
    assert Path(figs[0]).stat().st_size > 0
    rows = {line.split("|")[1].strip(): line for line in md.splitlines()
            if line.startswith("| aerosonde-adaptive")}
    assert "0.00106" in rows["aerosonde-adaptive"].split("|")[5]
    assert "0.01526" in rows["aerosonde-adaptive-eq28"].split("|")[5]
    assert "drag 13.22 N" in md  # the report rounds as the CLI and the docs (format_number)

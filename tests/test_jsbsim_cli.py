"""The CLI on imported JSBSim aircraft: trim --json (the contract), models --jsbsim, table,
linearize, schedule."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import pytest

pytest.importorskip("jsbsim")
pytest.importorskip("defusedxml")

sys.path.insert(0, str(Path(__file__).parent))
from jsbsim_reference import JSBSimReference, jsbsim_trim  # noqa: E402

EXE = [str(Path(sys.executable).parent / "trimopt")]


def run(*args, timeout=300):
    p = subprocess.run(EXE + list(args), capture_output=True, text=True, timeout=timeout)
    return p.returncode, p.stdout, p.stderr


def test_trim_json_equals_jsbsim_polished_trim():
    rc, out, err = run("trim", "--model", "jsbsim:c172x", "--speed", "50", "--altitude",
                       "1500", "--json")
    assert rc == 0, err
    d = json.loads(out)
    for k in ("alpha_deg", "elevator_rad", "thrust_N", "residual", "status"):
        assert k in d
    assert d["status"] == "converged" and d["residual"] < 1e-9
    ref = JSBSimReference("c172x", gear=1.0)
    a, de, T, resid = jsbsim_trim(ref, 50.0, 1500.0)
    ref.close()
    assert abs(d["alpha_deg"] - math.degrees(a)) < 1e-4
    assert abs(d["elevator_rad"] - de) < 1e-5
    assert abs(d["thrust_N"] - T) / T < 1e-4


def test_trim_737_cruise_json():
    rc, out, err = run("trim", "--model", "jsbsim:737", "--speed", "230", "--altitude",
                       "10668", "--json")
    assert rc == 0, err
    d = json.loads(out)
    ref = JSBSimReference("737", gear=0.0, flap_norm_per_deg=1 / 40)
    a, de, T, resid = jsbsim_trim(ref, 230.0, 10668.0)
    ref.close()
    assert abs(d["alpha_deg"] - math.degrees(a)) < 1e-4
    assert abs(d["elevator_rad"] - de) < 1e-5
    assert abs(d["thrust_N"] - T) / T < 1e-4


def test_models_jsbsim_lists_and_bad_names_fail_in_one_line():
    rc, out, err = run("models", "--jsbsim")
    assert rc == 0, err
    assert "jsbsim:c172x" in out and "jsbsim:mk82" in out
    line = [ln for ln in out.splitlines() if ln.startswith("jsbsim:mk82 ")][0]
    assert "refused" in line and "no elevator" in line
    rc, out, err = run("trim", "--model", "jsbsim:no-such", "--speed", "50")
    assert rc == 2 and "Traceback" not in err and len(err.strip().splitlines()) == 1


def test_table_on_c172x(tmp_path):
    prob = tmp_path / "t.toml"
    prob.write_text('[problem]\nkind = "trim_table"\nname = "c172x_t"\n'
                    'description = "c172x"\n[model]\nname = "jsbsim:c172x"\n'
                    '[grid]\nspeed_m_s = [40.0, 50.0]\naltitude_m = 1500.0\n'
                    'flap_deg = [0.0, 10.0]\n')
    rc, out, err = run("table", str(prob), "--out", str(tmp_path / "out"), "--no-plot")
    assert rc == 0, err
    import csv

    rows = list(csv.DictReader(open(tmp_path / "out" / "c172x_t.csv")))
    assert len(rows) == 4 and all(r["status"] == "converged" for r in rows)
    r50 = [r for r in rows if float(r["speed_m_s"]) == 50 and float(r["flap_deg"]) == 0][0]
    # the same point as the single trim above (JSBSim-validated)
    rc, out, err = run("trim", "--model", "jsbsim:c172x", "--speed", "50", "--altitude",
                       "1500", "--json")
    assert float(r50["alpha_deg"]) == pytest.approx(json.loads(out)["alpha_deg"], abs=1e-9)


def test_linearize_on_c172x():
    rc, out, err = run("linearize", "--model", "jsbsim:c172x", "--speed", "50",
                       "--altitude", "1500", "--json")
    assert rc == 0, err
    d = json.loads(out)
    names = {m["name"] for m in d["modes"]}
    assert {"short_period", "phugoid"} <= names
    sp = [m for m in d["modes"] if m["name"] == "short_period"][0]
    assert 3 < sp["wn_rad_s"] < 10  # checked against JSBSim in test_jsbsim_import


def test_schedule_on_c172x():
    rc, out, err = run("schedule", "--model", "jsbsim:c172x", "--speed", "40,50",
                       "--altitude", "1500", "--objective", "drag", "--scan-points", "21",
                       "--json")
    assert rc == 0, err
    pts = json.loads(out)["points"]
    assert len(pts) == 2
    for p in pts:
        # the optimum is no worse than the dense scan of the flap (an independent search)
        assert p["objective_N"] <= p["scan_objective_N"] * (1 + 1e-6)
        assert p["residual"] < 1e-8


def test_glider_trims_in_a_steady_glide_from_the_cli():
    """No engine: the CLI solves the flight-path angle with zero thrust; JSBSim itself is
    in equilibrium at the answer."""
    rc, out, err = run("trim", "--model", "jsbsim:sgs126", "--speed", "25", "--altitude",
                       "1000", "--json")
    assert rc == 0, err
    d = json.loads(out)
    assert d["status"] == "converged" and d["gamma_deg"] < 0 and d["thrust_N"] == 0.0
    ref = JSBSimReference("sgs126", gear=d["gear"])
    try:
        acc = ref.accelerations([d["V_m_s"], d["alpha_rad"], 0.0, d["theta_rad"],
                                 d["h_m"]], [d["elevator_rad"], d["flap_rad"], 0.0])
    finally:
        ref.close()
    assert max(abs(acc)) < 1e-6
    # L/D of a steady glide: tan(-gamma) = D/L
    assert math.tan(-math.radians(d["gamma_deg"])) == pytest.approx(1 / d["L_D"], rel=1e-6)


def test_schedule_labels_a_normalised_elevator(capsys):
    # T38's elevator input is the normalised position: never shown as degrees
    from trimopt.cli import main

    assert main(["schedule", "--model", "jsbsim:T38", "--speed", "110:130:10", "--altitude",
                 "1000", "--scan-points", "0", "--json"]) == 0
    pts = json.loads(capsys.readouterr().out)["points"]
    assert all("elevator" in p and "elevator_deg" not in p for p in pts)
    assert all(-1.0 <= p["elevator"] <= 0.583 for p in pts)

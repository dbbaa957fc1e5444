"""``trimopt linearize --problem FILE --out DIR``: every grid point trimmed and linearised.

The grid's matrices and modes are checked against the one-point ``trimopt.linearize`` /
``trimopt.analyse`` and the one-point command at the same conditions (1e-10: both trims
converge to a residual below 1e-10 on the same equations, the one-point by its own
Newton, the grid by the engine's fused steps; the Jacobians are exact at either answer);
the trim columns against ``trimopt table`` on the same file; points that do not trim;
bad input.
"""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest

from trimopt import analyse, linearize, load_model, trim
from trimopt.cli import main

GRID = """\
[problem]
kind = "trim_table"
name = "small"
description = "3 speeds x 2 altitudes, Aerosonde, 11 kg"

[model]
name = "aerosonde"
propulsion = "thrust"

[grid]
speed_m_s = [20.0, 30.0, 40.0]
altitude_m = [0.0, 2000.0]
flap_deg = 0.0
mass_kg = 11.0
{linearize}"""

# a 60 deg dive the piston engine cannot hold (no negative thrust): Newton does not
# converge at 20 m/s and the trim needs a negative throttle at 30 m/s
DIVE = """\
[problem]
kind = "trim_table"
name = "dive"
description = "level flight and a 60 deg dive, engine model"

[model]
name = "aerosonde"
propulsion = "engine"

[grid]
speed_m_s = [20.0, 30.0]
gamma_deg = [-60.0, 0.0]
altitude_m = 200.0
mass_kg = 11.0
"""


def _rows(path):
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


@pytest.fixture(scope="module")
def grid_run(tmp_path_factory):
    d = tmp_path_factory.mktemp("lingrid")
    f = d / "small.toml"
    f.write_text(GRID.format(linearize='\n[linearize]\nstates = ["V", "alpha", "q", '
                             '"theta"]\noutputs = "V,alpha,q,theta,CL"\n'))
    out = d / "out"
    code = main(["linearize", "--problem", str(f), "--out", str(out)])
    return {"code": code, "file": f, "out": out, "dir": d,
            "rows": _rows(out / "small_linear.csv"),
            "json": json.loads((out / "small_linear.json").read_text())}


def test_grid_matrices_and_modes_equal_the_one_point_linearisation(grid_run):
    assert grid_run["code"] == 0
    m = load_model("aerosonde")
    pts = grid_run["json"]["points"]
    assert [p["conditions"]["speed"] for p in pts] == [20.0, 20.0, 30.0, 30.0, 40.0, 40.0]
    assert grid_run["json"]["outputs"] == ["V", "alpha", "q", "theta", "CL"]
    for i in (0, 3, 5):  # a few points: both altitudes, three speeds
        c = pts[i]["conditions"]
        res = trim(m, c["speed"], c["altitude"], mass=c["mass"], flap=c["flap"])
        lin = linearize(m, res, outputs="V,alpha,q,theta,CL")
        for k in "ABCD":
            got, want = np.array(pts[i][k]), np.asarray(getattr(lin, k))
            np.testing.assert_allclose(got, want, rtol=1e-10,
                                       atol=1e-10 * np.abs(want).max(), err_msg=k)
        modes = analyse(m, res).modes
        for name in ("short_period", "phugoid"):
            assert pts[i]["modes"][name]["wn_rad_s"] == pytest.approx(modes[name].wn,
                                                                      rel=1e-10)
            assert pts[i]["modes"][name]["zeta"] == pytest.approx(modes[name].zeta,
                                                                  rel=1e-10)
        assert pts[i]["stable"] is True
        # the CSV carries the JSON's numbers (12 significant digits), named M_row_col
        row, p = grid_run["rows"][i], pts[i]
        assert float(row["A_V_alpha"]) == pytest.approx(p["A"][0][1], rel=1e-11)
        assert float(row["B_q_elevator"]) == pytest.approx(p["B"][2][0], rel=1e-11)
        assert float(row["C_CL_alpha"]) == pytest.approx(p["C"][4][1], rel=1e-11)
        assert float(row["short_period_zeta"]) == pytest.approx(
            p["modes"]["short_period"]["zeta"], rel=1e-11)
        assert row["stable"] == "true" and row["status"] == "converged"


def test_grid_point_equals_the_one_point_command(grid_run, capsys):
    code = main(["linearize", "--model", "aerosonde", "--speed", "30", "--altitude", "2000",
                 "--mass", "11", "--flap-deg", "0", "--outputs", "V,alpha,q,theta,CL",
                 "--json"])
    one = json.loads(capsys.readouterr().out)
    assert code == 0
    pt = grid_run["json"]["points"][3]  # 30 m/s, 2000 m
    assert pt["conditions"]["altitude"] == 2000.0
    for k in "ABCD":
        want = np.array(one[k])
        np.testing.assert_allclose(np.array(pt[k]), want, rtol=1e-10,
                                   atol=1e-10 * np.abs(want).max())
    by_name = {md["name"]: md for md in one["modes"]}
    for name in ("short_period", "phugoid"):
        assert pt["modes"][name]["wn_rad_s"] == pytest.approx(by_name[name]["wn_rad_s"],
                                                              rel=1e-10)
    def roots(es):
        return sorted((e["re"], e["im"]) for e in es)

    np.testing.assert_allclose(roots(pt["eigenvalues"]), roots(one["eigenvalues"]),
                               rtol=1e-10)


def test_trim_columns_are_those_of_trimopt_table(grid_run, capsys):
    out = grid_run["dir"] / "table"
    assert main(["table", str(grid_run["file"]), "--out", str(out), "--no-plot"]) == 0
    capsys.readouterr()
    table = _rows(out / "small.csv")
    lin = grid_run["rows"]
    keys = list(table[0])
    assert list(lin[0])[:len(keys)] == keys  # the same columns first, in order
    for a, b in zip(table, lin):
        for k in keys:
            if k not in ("iterations",):
                assert a[k] == b[k], k
    assert (grid_run["out"] / "small_linear.png").stat().st_size > 10_000


def test_points_that_do_not_trim_have_a_status_and_no_matrices(tmp_path, capsys):
    f = tmp_path / "dive.toml"
    f.write_text(DIVE)
    code = main(["linearize", "--problem", str(f), "--out", str(tmp_path / "o"),
                 "--no-plot"])
    err = capsys.readouterr().err
    assert code == 1
    assert "2 of 4 points did not converge" in err and "1 not converged" in err
    rows = _rows(tmp_path / "o" / "dive_linear.csv")
    status = {(float(r["speed_m_s"]), float(r["gamma_deg"])): r for r in rows}
    bad, bound = status[(20.0, -60.0)], status[(30.0, -60.0)]
    assert bad["status"] == "not converged" and bound["status"] == "bound"
    assert "throttle" in bound["reason"]
    for r in (bad, bound):
        assert r["A_V_alpha"] == "" and r["short_period_wn_rad_s"] == "" and r["stable"] == ""
    for g in (20.0, 30.0):
        ok = status[(g, 0.0)]
        assert ok["status"] == "converged" and float(ok["A_V_alpha"]) > 0
    d = json.loads((tmp_path / "o" / "dive_linear.json").read_text())
    assert d["status_counts"] == {"bound": 1, "converged": 2, "not converged": 1}
    first = d["points"][0]  # 20 m/s, -60 deg
    assert first["status"] == "not converged" and first["A"][0][0] is None
    assert not (tmp_path / "o" / "dive_linear.png").exists()


@pytest.mark.parametrize("section, flags, words", [
    ('\n[linearize]\naxes = "body"\n', [], ["linearize.axes", "'body'", "wind"]),
    ('\n[linearize]\nsensors = "pitch_rate"\n', [], ["linearize.sensors", "allowed keys"]),
    ('\n[linearize]\nstates = 3\n', [], ["linearize.states", "list of names"]),
    ('\n[linearize]\nstates = ["V", "nope"]\n', [], ["'nope'", "states are"]),
    ("", ["--axes", "body"], ["--axes body", "allowed: wind"]),
    ("", ["--speed", "30"], ["--speed", "problem file"]),
    ("", ["--json"], ["--json", "grid mode takes"]),
    ("", ["--max-points", "5"], ["6 requested", "--max-points"]),
], ids=["axes-body", "sensors", "states-number", "unknown-state", "cli-axes", "speed",
        "json", "max-points"])
def test_bad_input_exits_2_and_writes_nothing(tmp_path, capsys, section, flags, words):
    f = tmp_path / "g.toml"
    f.write_text(GRID.format(linearize=section))
    out = tmp_path / "o"
    assert main(["linearize", "--problem", str(f), "--out", str(out), *flags]) == 2
    err = capsys.readouterr().err
    for w in words:
        assert w in err, (w, err)
    assert not out.exists() or not any(out.iterdir())


@pytest.mark.parametrize("argv, words", [
    (["--out", "{out}"], ["--out linearises a grid", "trim_table"]),
    (["--problem", "linearize_thesis", "--out", "{out}"], ["problem.kind = 'linearize'",
                                                           "trim_table"]),
    (["--problem", "aerosonde_turn_table", "--out", "{out}"], ["grid.bank_deg",
                                                               "longitudinal"]),
    (["--problem", "aerosonde_table"], ["add --out DIR"]),
    (["--speed", "30", "--no-plot"], ["--no-plot belongs to the grid mode"]),
], ids=["no-problem", "kind-linearize", "turn-table", "grid-without-out", "no-plot-alone"])
def test_mode_mismatches_exit_2(tmp_path, capsys, argv, words):
    out = tmp_path / "o"
    argv = [a.replace("{out}", str(out)) for a in argv]
    assert main(["linearize", *argv]) == 2
    err = capsys.readouterr().err
    for w in words:
        assert w in err, (w, err)
    assert not out.exists()


def test_json_is_a_summary_above_the_row_cap(grid_run, tmp_path, capsys, monkeypatch):
    import trimopt.cli.linearize_grid as lg

    monkeypatch.setattr(lg, "JSON_MAX_ROWS", 5)  # the 6-point grid is then "large"
    out = tmp_path / "o"
    assert main(["linearize", "--problem", str(grid_run["file"]), "--out", str(out),
                 "--no-plot"]) == 0
    capsys.readouterr()
    d = json.loads((out / "small_linear.json").read_text())
    assert "points" not in d and d["n_points"] == 6
    assert d["status_counts"] == {"converged": 6}
    assert d["axes"]["speed"] == [20.0, 30.0, 40.0] and "CSV only" in d["note"]
    # the CSV still has every row, the same as the small run's
    assert (out / "small_linear.csv").read_text() == \
        (grid_run["out"] / "small_linear.csv").read_text()

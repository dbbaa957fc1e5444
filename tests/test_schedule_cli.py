"""``trimopt schedule``: JSON contract, inclusive ranges, files written, one-line errors."""

import json

import pytest

from trimopt.cli import main


def _run(capsys, argv):
    rc = main(argv)
    out, err = capsys.readouterr()
    return rc, out, err


def test_json_points_inclusive_range(capsys):
    rc, out, _ = _run(capsys, ["schedule", "--model", "aerosonde-adaptive", "--speed",
                               "24:30:3", "--altitude", "200", "--mass", "11",
                               "--objective", "drag", "--json"])
    assert rc == 0
    pts = json.loads(out)["points"]
    assert [round(p["speed_m_s"]) for p in pts] == [24, 27, 30]  # stop included
    for p in pts:
        assert {"speed_m_s", "flap_deg", "CD", "drag_N", "status"} <= set(p)
        assert p["status"] == "converged"
        # drag = qbar S CD with rho(200 m) = 1.2017 kg/m^3, S = 0.55 m^2 (closed form)
        qS = 0.5 * 1.2017 * p["speed_m_s"] ** 2 * 0.55
        assert abs(p["drag_N"] - qS * p["CD"]) < 1e-4 * p["drag_N"]


def test_out_dir_and_problem_file(capsys, tmp_path):
    rc, out, _ = _run(capsys, ["schedule", "schedule_aerosonde_drag", "--speed", "28:32:2",
                               "--out", str(tmp_path)])
    assert rc == 0
    for f in ("schedule.csv", "schedule.json", "schedule_flap.png"):
        assert (tmp_path / f).stat().st_size > 0
    d = json.loads((tmp_path / "schedule.json").read_text())
    assert len(d["points"]) == 3 and d["model"] == "aerosonde-adaptive"
    assert "converged" in out


@pytest.mark.parametrize("argv, words", [
    (["--speed", "-5"], ["speed", "-5"]),
    (["--speed", "30:20:1"], ["--speed", "30:20:1"]),
    (["--speed", "30", "--mass", "40"], ["mass", "40"]),
    (["--speed", "30", "--model", "no-such-aircraft"], ["no-such-aircraft"]),
    (["--speed", "30", "--load-factor", "2"], ["--load-factor", "only 1"]),
    (["--speed", "30", "--flap-deg", "5"], ["--flap-deg", "optimises"]),
    ([], ["--speed"]),
], ids=["negative-speed", "empty-range", "mass", "model", "load-factor", "flap", "no-speed"])
def test_bad_input_one_line(capsys, argv, words):
    rc, _, err = _run(capsys, ["schedule", "--model", "aerosonde-adaptive"] + argv)
    assert rc == 2
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
    for w in words:
        assert w in err


def test_problem_file_unknown_key(capsys, tmp_path):
    f = tmp_path / "bad.toml"
    f.write_text('[problem]\nkind = "schedule"\nname = "bad"\n\n[schedule]\n'
                 'model = "aerosonde-adaptive"\nspeed_m_s = { value = [20.0, 30.0, 5.0], '
                 'unit = "m/s" }\nspeeed = 3\n')
    rc, _, err = _run(capsys, ["schedule", str(f)])
    assert rc == 2 and "speeed" in err and "allowed keys" in err
    f.write_text('[problem]\nkind = "schedule"\nname = "bad"\n\n[schedule]\n'
                 'model = "aerosonde-adaptive"\nspeed_m_s = { value = [20.0, 30.0, 5.0], '
                 'unit = "km/h" }\n')
    rc, _, err = _run(capsys, ["schedule", str(f)])
    assert rc == 2 and "speed_m_s" in err and "'m/s'" in err

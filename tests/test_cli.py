"""The command-line contracts of issue 2, run through ``trimopt.cli.main`` in-process and
once through the installed ``trimopt`` script."""

import json
import shutil
import subprocess
import sys

import pytest

from trimopt.cli import main

COND = ["--model", "aerosonde", "--speed", "30", "--altitude", "200", "--mass", "11",
        "--flap-deg", "0"]


def run(capsys, args):
    code = main(args)
    out, err = capsys.readouterr()
    return code, out, err


def test_models_lists_both_aerosonde_models(capsys):
    code, out, _ = run(capsys, ["models"])
    assert code == 0 and "aerosonde " in out and "aerosonde-adaptive" in out


@pytest.mark.parametrize("prop,power_key", [("thrust", "thrust_N"), ("engine", "throttle")])
def test_trim_json_keys_and_values(capsys, prop, power_key):
    code, out, _ = run(capsys, ["trim", *COND, "--propulsion", prop, "--json"])
    assert code == 0
    d = json.loads(out)
    for k in ("alpha_deg", "elevator_rad", "elevator_deg", "throttle" if prop == "engine"
              else "thrust_N", "thrust_N", "theta_deg", "CL", "CD", "residual", "status"):
        assert k in d
    assert d["alpha_deg"] == pytest.approx(1.31, abs=0.05)
    assert d["elevator_rad"] == pytest.approx(0.0404, abs=0.002)
    assert d["status"] == "converged" and d["residual"] < 1e-9
    assert power_key in d


@pytest.mark.parametrize("args,pattern", [
    (["trim", "--speed", "-5", "--altitude", "200", "--json"], "positive"),
    (["trim", "--model", "no-such-aircraft", "--speed", "30", "--altitude", "200"],
     "unknown model"),
    (["trim", "--speed", "30", "--altitude", "200", "--mass", "40"], "mass = 40"),
    (["trim", "--speed", "16", "--altitude", "3000", "--mass", "13.5", "--flap-deg", "-20"],
     "outside its bound"),
    (["trim", "--speed", "abc", "--altitude", "0"], "must be a number"),
    (["table", "no_such_problem", "--out", "x"], "unknown problem"),
], ids=["negative speed", "unknown model", "mass above gross", "untrimmable", "not a number",
        "unknown problem"])
def test_bad_input_is_one_line_and_nonzero(capsys, args, pattern):
    code, out, err = run(capsys, args)
    assert code != 0
    assert pattern in err and len(err.strip().splitlines()) == 1 and "Traceback" not in err


def test_table_writes_csv_json_and_plot(tmp_path, capsys):
    prob = tmp_path / "t.toml"
    prob.write_text("""
[problem]
kind = "trim_table"
name = "small"
description = "test"
[model]
name = "aerosonde"
[grid]
speed_m_s = { start = 20.0, stop = 30.0, step = 5.0 }
altitude_m = [0.0, 1000.0]
""")
    code, out, _ = run(capsys, ["table", str(prob), "--out", str(tmp_path / "out")])
    assert code == 0
    lines = (tmp_path / "out" / "small.csv").read_text().splitlines()
    assert len(lines) == 1 + 3 * 2  # stop is included
    assert json.loads((tmp_path / "out" / "small.json").read_text())["summary"]["points"] == 6
    assert (tmp_path / "out" / "small.png").stat().st_size > 1000


def test_table_problem_errors_name_the_key(tmp_path, capsys):
    prob = tmp_path / "t.toml"
    prob.write_text('[problem]\nkind = "trim_table"\nname = "x"\n[model]\nname = "aerosonde"\n'
                    '[grid]\nspeed_m_s = [20.0]\nflaps_deg = [0.0]\n')
    code, _, err = run(capsys, ["table", str(prob), "--out", str(tmp_path)])
    assert code == 2 and "unknown key grid.flaps_deg" in err


@pytest.mark.skipif(shutil.which("trimopt") is None and not
                    (__import__("pathlib").Path(sys.executable).parent / "trimopt").exists(),
                    reason="console script not installed")
def test_installed_script_runs_from_another_folder(tmp_path):
    exe = __import__("pathlib").Path(sys.executable).parent / "trimopt"
    p = subprocess.run([str(exe), "trim", *COND, "--json"], cwd=tmp_path, capture_output=True,
                       text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    assert json.loads(p.stdout)["status"] == "converged"

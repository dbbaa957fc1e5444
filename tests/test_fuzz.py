"""Property-based fuzzing of the command line, model files and problem files (hypothesis).

Generated inputs, valid and broken (wrong types, units, NaN, huge, empty, reversed ranges,
missing keys, bad paths), must give one of the documented exit statuses (0 all converged,
1 some results not converged, 2 could not run), a one-line message on stderr when not 0,
never a traceback (an exception escaping ``main``) and never a partial or temporary file.
The runs are derandomised with a fixed number of examples, so the suite's time is bounded
and a failure reproduces. Every command is fuzzed (``models``, ``trim``, ``table``,
``linearize``, ``step``, ``loads``, ``schedule``, ``ocp``, ``demo``), with problem files of
every kind mutated key by key and output paths that are folders, files, unwritable or of
the wrong format. ``test_fuzz_summary`` prints how many generated cases ran.
"""

from __future__ import annotations

import contextlib
import functools
import io
import json
import math
import tomllib
from pathlib import Path

import pytest

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, example, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from trimopt.cli import main  # noqa: E402
from trimopt.io.schema import embedded_path  # noqa: E402

EXITS = {0, 1, 2}
FUZZ = settings(max_examples=25, derandomize=True, deadline=None, database=None,
                suppress_health_check=[HealthCheck.too_slow,
                                       HealthCheck.function_scoped_fixture])

numbers = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True, width=32).map(repr),
    st.integers(-10**12, 10**12).map(str),
    st.sampled_from(["", "abc", "1e309", "-0", "30,31", "nan", "inf", "1:2:3", "0x1e", " "]),
)


CASES: dict[str, int] = {}


def run_cli(argv: list[str]) -> tuple[int, str, str]:
    CASES[argv[0]] = CASES.get(argv[0], 0) + 1
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = main(argv)
        except SystemExit as exc:  # argparse
            code = exc.code if isinstance(exc.code, int) else 2
    return code, out.getvalue(), err.getvalue()


def assert_clean(code: int, out: str, err: str, argv) -> None:
    assert code in EXITS, (argv, code, err)
    assert "Traceback" not in err, (argv, err)
    if code == 2:
        lines = [ln for ln in err.strip().splitlines() if not ln.startswith("trimopt: warning")]
        assert 1 <= len(lines) <= 2, (argv, err)  # argparse: usage line + error line
    if code != 0:
        lines = [ln for ln in err.strip().splitlines()
                 if not ln.startswith("trimopt: warning") and ": warning:" not in ln]
        assert lines, (argv, code, "no message on stderr")
    if code in (0, 1) and "--json" in argv and out.strip():
        doc = json.loads(out)  # strict JSON: no NaN
        assert isinstance(doc, dict)


def no_partial_files(folder: Path) -> None:
    left = [p for p in folder.rglob("*") if ".tmp" in p.name or p.name.startswith(".")]
    assert not left, f"temporary files left: {left}"


CODES: dict[int, int] = {}
PATHS = ["ok", "file", "proc", "under-file", "folder-as-file", "bad-suffix"]


def out_path(folder: Path, kind: str, name: str = "out") -> Path:
    """An output path of one kind: fine, an existing file, unwritable, under a file, ..."""
    (folder / "afile").write_text("x")
    (folder / "adir.csv").mkdir(exist_ok=True)
    return {"ok": folder / name, "file": folder / "afile", "proc": Path("/proc/x"),
            "under-file": folder / "afile" / name, "folder-as-file": folder / "adir.csv",
            "bad-suffix": folder / f"{name}.xyz"}[kind]
VALID = {"--speed": ["30", "22", "38", "15", "50"], "--altitude": ["0", "200", "3000"],
         "--mass": ["11", "9", "13.5"], "--flap-deg": ["0", "5", "-5", "free", "law"],
         "--gamma-deg": ["0", "2", "-3"], "--propulsion": ["thrust", "engine"],
         "--model": ["aerosonde", "aerosonde-adaptive", "naca0012_flap"]}


# ---------------------------------------------------------------------- the oracle
# What a command line is: valid (exit 0 or 1, a parsable result) or known invalid (exit 2),
# decided from the declared limits, independently of the code under test: the model
# files' [bounds] (speed_m_s, flap_deg) and mass range, the atmosphere's altitude range,
# the open interval of the flight-path angle, and the models' kinds.

@functools.lru_cache(maxsize=None)
def declared_limits(model: str, propulsion: str = "thrust") -> dict:
    """The declared limits of the trim options for an aircraft model, SI and degrees."""
    from trimopt import load_model
    from trimopt.physics.atmosphere import ALTITUDE_RANGE

    m = load_model(model, propulsion=propulsion)
    rad = 180.0 / math.pi
    return {"--speed": m.bounds["V"], "--altitude": ALTITUDE_RANGE,
            "--mass": m.bounds["mass"],
            "--flap-deg": tuple(v * rad for v in m.bounds["flap"]),
            "--gamma-deg": (-90.0, 90.0, "open")}


AIRCRAFT = {"aerosonde": False, "aerosonde-adaptive": True}  # name -> has a flap polar
#: a declared bound is compared after unit conversions (a bound in deg against a value in
#: rad), so within this relative band of a bound either answer is right
SLACK = 1e-9
EDGE = "<at a bound, within the rounding band>"


def parse_number(text: str):
    """A finite float parsed the way Python reads one, else None."""
    try:
        v = float(text)
    except ValueError:
        return None
    return v if math.isfinite(v) else None


def trim_is_invalid(values: dict) -> str | None:
    """Why the trim command line is known invalid (None: valid; EDGE: a value within the
    rounding band of a bound, either answer is right)."""
    model, prop = values.get("--model", "aerosonde-adaptive"), values.get("--propulsion",
                                                                          "thrust")
    if model not in AIRCRAFT:
        return f"model {model!r} is not an aircraft"
    if prop not in ("thrust", "engine"):
        return f"propulsion {prop!r}"
    limits = declared_limits(model, prop)
    edge = None
    for key, lim in limits.items():
        if key not in values:
            continue
        text = values[key]
        if key == "--flap-deg" and text.strip().lower() in ("free", "law"):
            if text.strip().lower() == "law" and not AIRCRAFT[model]:
                return "the flap law on a model without a flap polar"
            continue
        v = parse_number(text)
        if v is None:
            return f"{key} {text!r} is not a finite number"
        lo, hi = lim[:2]
        band = SLACK * max(1.0, abs(lo), abs(hi))
        if v < lo - band or v > hi + band:
            return f"{key} {v} outside the declared [{lo}, {hi}]"
        if min(abs(v - lo), abs(v - hi)) <= band:
            edge = EDGE
    return edge


def refused_or_edge(code: int, out: str, err: str, argv, why: str | None) -> bool:
    """The oracle's shared half: no traceback; a known-invalid input (``why`` names what
    is wrong) exits 2 with nothing on stdout; True when nothing more is to be checked
    (refused, or a value on a declared bound's edge, where either answer is right)."""
    assert_clean(code, out, err, argv)
    if why == EDGE:
        return True
    if why is not None:
        assert code == 2, (argv, why, code, err)
        assert not out.strip(), (argv, "a result printed for bad input")
        return True
    return False


def assert_result(code: int, out: str, err: str, argv, why: str | None) -> None:
    """The oracle: a known-invalid command line exits 2; a valid one exits 0 or 1 with a
    result that parses (strict JSON, a status) and a message on stderr when 1."""
    if refused_or_edge(code, out, err, argv, why):
        return
    assert code in (0, 1), (argv, code, err)
    doc = json.loads(out)
    assert isinstance(doc, dict) and "status" in doc, (argv, out[:200])
    assert (doc["status"] == "converged") == (code == 0), (argv, code, doc["status"])


broken_values = st.one_of(numbers, st.sampled_from(["nope", "FREE", "Law", "jet", "1e-300"]),
                          st.floats(-200.0, 200.0).map(repr))


@settings(FUZZ, max_examples=40)
@given(values=st.fixed_dictionaries({k: st.sampled_from(v) for k, v in VALID.items()}),
       broken=st.dictionaries(st.sampled_from(sorted(VALID)), broken_values, max_size=2))
def test_trim_command_line(values, broken):
    values = {**values, **broken}
    # --key=value: a value that starts with '-' is the option's value, not an option
    argv = ["trim", *[f"{k}={v}" for k, v in values.items()], "--json"]
    code, out, err = run_cli(argv)
    CODES[code] = CODES.get(code, 0) + 1
    assert_result(code, out, err, argv, trim_is_invalid(values))


def test_the_oracle_classifies_by_the_declared_limits():
    """The classifier itself, on hand-picked lines (so a permissive oracle fails here)."""
    ok = {"--model": "aerosonde-adaptive", "--speed": "30"}
    assert trim_is_invalid(ok) is None
    assert trim_is_invalid({**ok, "--speed": "49.5"}) is None
    assert trim_is_invalid({**ok, "--speed": "50"}) == EDGE  # the bound itself
    assert trim_is_invalid({**ok, "--speed": "50.00000000000001"}) == EDGE
    assert trim_is_invalid({**ok, "--flap-deg": "law"}) is None
    for bad in ({"--speed": "50.001"}, {"--speed": "14.9"}, {"--speed": "nan"},
                {"--speed": "30,31"}, {"--altitude": "20001"}, {"--mass": "8.4"},
                {"--flap-deg": "20.01"}, {"--flap-deg": "inf"}, {"--gamma-deg": "90"},
                {"--model": "naca0012_flap"}, {"--propulsion": "jet"},
                {"--model": "aerosonde", "--flap-deg": "law"}):
        assert trim_is_invalid({**ok, **bad}) is not None, bad


def test_the_step_and_schedule_oracles_classify_by_the_declared_limits():
    """The step and schedule classifiers on hand-picked lines (a permissive one fails)."""
    ok = {k: v[0] for k, v in STEP_VALID.items()}
    assert step_is_invalid(ok, "ok") is None
    assert step_is_invalid({**ok, "--input": "thrust", "--amplitude-deg": "90"}, "ok") is None
    assert step_is_invalid({**ok, "--amplitude-deg": "10"}, "ok") == EDGE  # trim-dependent
    for bad, out in (({"--speed": "60"}, "ok"), ({"--speed": "nan"}, "ok"),
                     ({"--input": "rudder"}, "ok"), ({"--amplitude-deg": "41"}, "ok"),
                     ({"--input": "thrust", "--amplitude": "40.1"}, "ok"),
                     ({"--amplitude": "x"}, "ok"), ({"--duration": "0"}, "ok"),
                     ({"--samples": "1"}, "ok"), ({"--samples": "5000001"}, "ok"),
                     ({"--samples": "2.5"}, "ok"), ({}, "file"), ({}, "under-file")):
        assert step_is_invalid({**ok, **bad}, out) not in (None, EDGE), (bad, out)
    good = ("25,30", "200", "drag", "aerosonde-adaptive", "none", [])
    assert schedule_is_invalid(*good) is None
    assert schedule_is_invalid("30", *good[1:5], ["--max-points", "1"]) is None
    for i, bad in ((0, "10,30"), (0, "30:20:1"), (1, "20001"), (3, "naca0012_flap"),
                   (4, "proc"), (5, ["--max-points", "1"]), (5, ["--scan-points", "-1"])):
        line = list(good)
        line[i] = bad
        assert schedule_is_invalid(*line) is not None, (i, bad)


def test_the_ocp_oracle_classifies_by_the_declared_limits():
    """The ocp classifier on hand-picked lines."""
    assert ocp_is_invalid("4", "free", "none", "ocp_speed_change") is None
    assert ocp_is_invalid("2000", "compare", "ok", "ocp_speed_change") is None
    for bad in (("1", "free", "none", "ocp_speed_change"), ("2001", "free", "none",
                "ocp_speed_change"), ("x", "free", "none", "ocp_speed_change"),
                ("4", "open", "none", "ocp_speed_change"), ("4", "free", "proc",
                "ocp_speed_change"), ("4", "free", "none", "aerosonde_table"),
                ("4", "free", "none", "nope")):
        assert ocp_is_invalid(*bad) is not None, bad


def test_the_loads_oracle_classifies_by_the_declared_limits():
    """The loads classifier on hand-picked lines, from the model file's declared values."""
    ok = {k: v[0] for k, v in LOAD_OPTS.items()}
    line = (set(), "ok", "none", [])
    assert loads_is_invalid(ok, *line) is None
    assert loads_is_invalid({**ok, "--mach": "0.7", "--f-alpha": "400"}, *line) is None  # k 0.96
    for outside in ({"--alpha0-deg": "12", "--dalpha-deg": "6"}, {"--alpha0-deg": "-20"},
                    {"--f-alpha": "400"}):  # k = 2.24 at M 0.3
        assert loads_is_invalid({**ok, **outside}, *line) == OUTSIDE, outside
    for bad in ({"--mach": "0.71"}, {"--mach": "0"}, {"--f-delta": "0"}, {"--f-alpha": "1e6"},
                {"--delta0-deg": "19"}, {"--ddelta-deg": "21"}, {"--phase-deg": "inf"}):
        assert loads_is_invalid({**ok, **bad}, *line) not in (None, OUTSIDE), bad
    for bad_line in (({"--mach"}, "ok", "none", []), (set(), "file", "none", []),
                     (set(), "ok", "proc", []), (set(), "ok", "none", ["--periods", "0"])):
        assert loads_is_invalid(ok, *bad_line) not in (None, OUTSIDE), bad_line


def test_fuzz_reached_both_outcomes():
    """The generator is not all garbage: some command lines ran, some were refused."""
    if sum(CODES.values()) < 40:  # run alone (-k, random order): generate the cases here
        CODES.clear()
        test_trim_command_line()
    assert CODES.get(0, 0) + CODES.get(1, 0) >= 5 and CODES.get(2, 0) >= 5, CODES


# One known-invalid value put into an otherwise valid command line of each command:
# out of the declared limits, of the wrong type, or not finite. Every one must exit 2.
BASE = {
    "trim": ["trim", "--speed=30", "--altitude=200", "--mass=11"],
    "linearize": ["linearize", "--speed=30", "--altitude=200", "--mass=11"],
    "step": ["step", "--speed=30", "--altitude=200", "--mass=11", "--duration=2",
             "--samples=11"],
    "schedule": ["schedule", "--speed=25,30", "--altitude=200", "--mass=11",
                 "--scan-points=0"],
    "simulate": ["simulate", "--speed=30", "--altitude=200", "--mass=11", "--duration=1"],
}
LIMITED = {  # option -> declared limits (aerosonde-adaptive); commands that take it
    "--speed": ((15.0, 50.0), ("trim", "linearize", "step", "simulate")),
    "--altitude": ((-500.0, 20000.0), ("trim", "linearize", "step", "schedule",
                                       "simulate")),
    "--mass": ((8.5, 13.5), ("trim", "linearize", "step", "schedule", "simulate")),
    "--flap-deg": ((-20.0, 20.0), ("trim", "linearize", "step")),
    "--gamma-deg": ((-90.0, 90.0), ("trim", "linearize", "step", "schedule")),
}


def _known_invalid(lo: float, hi: float):
    band = 2 * SLACK * max(1.0, abs(lo), abs(hi))  # clear of the rounding band
    outside = st.one_of(st.floats(hi + band, 1e12), st.floats(-1e12, lo - band))
    wrong_type = st.one_of(st.text(min_size=0, max_size=6).filter(
        lambda s: parse_number(s) is None and "\x00" not in s),
        st.sampled_from(["30,31", "1:2:3", "0x1e", "true", "[30]", "30 m/s", "3O"]))
    nonfinite = st.sampled_from(["nan", "inf", "-inf", "1e309", "-1e999", "NaN"])
    return st.one_of(outside.map(repr), wrong_type, nonfinite)


@settings(FUZZ, max_examples=40)
@given(data=st.data())
def test_known_invalid_values_exit_2(data):
    opt = data.draw(st.sampled_from(sorted(LIMITED)))
    (lo, hi), commands = LIMITED[opt]
    cmd = data.draw(st.sampled_from(commands))
    value = data.draw(_known_invalid(lo, hi))
    argv = [a for a in BASE[cmd] if not a.startswith(opt + "=")] + [f"{opt}={value}"]
    code, out, err = run_cli(argv)
    assert code == 2, (argv, code, err)
    assert_clean(code, out, err, argv)


def _mutations():
    """(dotted key, new value) edits of the embedded Aerosonde model file."""
    values = st.one_of(
        st.floats(allow_nan=True, allow_infinity=True),
        st.sampled_from(["x", "", -1.0, 0.0, 1e300, [1.0, 2.0], {"value": 1.0, "unit": "ft"},
                         {"value": "a"}, {"unit": "1/rad"}, True, [], [[1.0]]]),
    )
    table = tomllib.loads(embedded_path("models", "aerosonde").read_text())
    keys = [f"{s}.{k}" for s, sec in table.items() if isinstance(sec, dict)
            for k in sec if s not in ("model",)]
    return st.tuples(st.sampled_from(sorted(keys)), st.one_of(values, st.just("<delete>")))


def _toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return "nan" if math.isnan(v) else ("inf" if v > 0 else "-inf") if math.isinf(v) \
            else repr(v)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, list):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{k} = {_toml_value(x)}" for k, x in v.items()) + " }"
    return repr(v)


def _dump(table: dict) -> str:
    lines = []
    for sec, body in table.items():
        subs = {k: v for k, v in body.items() if isinstance(v, dict) and sec == "model"}
        lines.append(f"[{sec}]")
        for k, v in body.items():
            if k in subs:
                continue
            lines.append(f"{k} = {_toml_value(v)}")
        for k, v in subs.items():
            lines.append(f"[{sec}.{k}]")
            lines += [f"{kk} = {_toml_value(vv)}" for kk, vv in v.items()]
    return "\n".join(lines) + "\n"


@FUZZ
@given(edits=st.lists(_mutations(), min_size=1, max_size=3))
def test_mutated_model_files(tmp_path_factory, edits):
    from trimopt import ModelFileError, load_model

    table = tomllib.loads(embedded_path("models", "aerosonde").read_text())
    for key, value in edits:
        sec, k = key.split(".", 1)
        if value == "<delete>":
            table[sec].pop(k, None)
        else:
            table[sec][k] = value
    folder = tmp_path_factory.mktemp("model")
    path = folder / "fuzzed.toml"
    path.write_text(_dump(table))
    why = model_edit_is_invalid(edits)
    try:
        load_model(path)
    except ModelFileError as exc:
        assert str(path) in str(exc) or "fuzzed" in str(exc)
    else:
        assert why is None, (edits, why, "loaded")
    argv = ["trim", "--model", str(path), "--speed", "30", "--altitude", "200", "--json"]
    code, out, err = run_cli(argv)
    assert_clean(code, out, err, argv)
    if why is not None:
        assert code == 2 and not out.strip(), (edits, why, code, err)


def model_edit_is_invalid(edits) -> str | None:
    """Why edits of the embedded Aerosonde file make it known invalid, from the file's own
    shape: a quantity (a number, or a table with a numeric ``value``) replaced by something
    that is not a finite number or a quantity table with one, a scalar quantity replaced by
    a list, an option's string by a non-string. None: not known (a deleted key may be
    optional, a bare or negative number or another unit may be allowed)."""
    table = tomllib.loads(embedded_path("models", "aerosonde").read_text())
    for key, value in edits:  # the last edit of a key wins; so classify each key's last
        sec, k = key.split(".", 1)
        last = [v for kk, v in edits if kk == key][-1]
        if last is not value:
            continue
        orig = table[sec][k]
        ov = orig.get("value") if isinstance(orig, dict) else orig
        if value == "<delete>":
            continue
        if isinstance(ov, str):
            if not isinstance(value, str):
                return f"{key}: {value!r} for the option {ov!r}"
            continue
        scalar = isinstance(ov, (int, float)) and not isinstance(ov, bool)
        if isinstance(value, float) and not math.isfinite(value):
            return f"{key}: {value!r} is not finite"
        if isinstance(value, (bool, str)) or value == [] or value == [[1.0]]:
            return f"{key}: {value!r} is not a quantity"
        if isinstance(value, dict) and not isinstance(value.get("value"), (int, float)):
            return f"{key}: {value!r} has no numeric value"
        if scalar and isinstance(value, list):
            return f"{key}: a list {value!r} for a scalar"
    return None


TABLE_SPEEDS = {  # grid.speed_m_s as TOML -> known invalid (None: valid)
    "{ start = 20.0, stop = 40.0, step = 10.0 }": None, "[20.0, 30.0]": None, "30.0": None,
    "{ start = 40.0, stop = 20.0, step = 1.0 }": "a reversed range",
    "{ start = 20.0, stop = 40.0, step = 0.0 }": "a range of step 0",
    "{ start = 20.0, stop = 40.0, step = -1.0 }": "a range of negative step",
    "{ start = 20.0, stop = 40.0, step = 1e-7 }": "2e8 points, above the default limit",
    "{ start = nan, stop = 40.0, step = 1.0 }": "a range from NaN",
    '"20:40:1"': "a string", '"a:b:c"': "a string", "[]": "no speeds", "true": "a bool"}
#: a grid point outside a model bound is a result of status ``bound`` (docs/cli.md): exit 1
BOUND = "<a grid point outside a bound: exit 1>"
TABLE_ALTITUDES = {"200.0": None, "[0.0, 1000.0]": None, "-1e9": BOUND,
                   "nan": "NaN", "{ start = 1000.0, stop = 0.0, step = 10.0 }": "reversed"}


@FUZZ
@given(speed=st.sampled_from(sorted(TABLE_SPEEDS)),
       altitude=st.sampled_from(sorted(TABLE_ALTITUDES)),
       out=st.sampled_from(["ok", "ok", "file", "proc", "under-file"]))
def test_table_problem_files_and_outputs(tmp_path_factory, speed, altitude, out):
    """A trim_table problem file with a generated grid: a known-invalid grid or output
    folder exits 2 and writes nothing; a valid one exits 0 or 1 and writes the CSV and a
    strict-JSON summary whose status is ``converged`` exactly when the exit is 0."""
    folder = tmp_path_factory.mktemp("table")
    (folder / "afile").write_text("x")
    target = {"ok": folder / "out", "file": folder / "afile", "proc": Path("/proc/x"),
              "under-file": folder / "afile" / "sub"}[out]
    problem = folder / "p.toml"
    problem.write_text(
        '[problem]\nkind = "trim_table"\nname = "t"\ndescription = "fuzzed"\n'
        '[model]\nname = "aerosonde"\n[grid]\n'
        f"speed_m_s = {speed}\naltitude_m = {altitude}\n")
    argv = ["table", str(problem), "--out", str(target), "--no-plot"]
    code, o, e = run_cli(argv)
    assert_clean(code, o, e, argv)
    why = TABLE_SPEEDS[speed] or (f"--out of kind {out!r}" if out in BAD_DIRS else None) \
        or TABLE_ALTITUDES[altitude]
    if why is not None and why != BOUND:
        assert code == 2, (argv, why, code, e)
        assert not (folder / "out").exists(), (argv, "written for bad input")
    else:
        assert code in ((1,) if why == BOUND else (0, 1)), (argv, code, e)
        doc = json.loads((folder / "out" / "t.json").read_text())
        assert (doc["status"] == "converged") == (code == 0), (argv, code, doc["status"])
        assert (folder / "out" / "t.csv").exists()
    no_partial_files(folder)


# ---------------------------------------------------------------------- every command


@FUZZ
@given(values=st.fixed_dictionaries({k: st.sampled_from(v) for k, v in VALID.items()
                                     if k != "--flap-deg"}),
       broken=st.dictionaries(st.sampled_from(["--speed", "--altitude", "--states",
                                               "--inputs", "--axes", "--category",
                                               "--sensors"]),
                              st.one_of(numbers, st.sampled_from(["V,alpha", "u,w,q,theta",
                                                                  "nope", "body", "A"])),
                              max_size=2))
def test_linearize_command_line(values, broken):
    values = {**values, **broken}
    argv = ["linearize", *[f"{k}={v}" for k, v in values.items()], "--json"]
    code, out, err = run_cli(argv)
    assert_clean(code, out, err, argv)
    # the trim condition is classified like trim's (the other options are free text here)
    why = trim_is_invalid({k: v for k, v in values.items() if k in VALID})
    if why not in (None, EDGE):
        assert code == 2, (argv, why, code, err)
    elif why is None and not set(broken) - set(VALID):  # only trim options: fully valid
        assert_result(code, out, err, argv, None)


#: output paths of each kind that a command taking an output *folder* refuses (a file,
#: unwritable, under a file); a folder named ``adir.csv`` or ``out.xyz`` is still a folder
BAD_DIRS = {"file", "proc", "under-file"}


def _out_of_bounds(v: float, lo: float, hi: float) -> str | None:
    """Why ``v`` is outside ``[lo, hi]`` (None inside; EDGE within the rounding band)."""
    band = SLACK * max(1.0, abs(lo), abs(hi))
    if v < lo - band or v > hi + band:
        return f"{v} outside the declared [{lo}, {hi}]"
    if min(abs(v - lo), abs(v - hi)) <= band:
        return EDGE
    return None


def _integer(text: str) -> int | None:
    try:
        return int(text)
    except ValueError:
        return None


#: a step this large (deg for surfaces, N for thrust) or smaller stays inside the input's
#: declared bounds from the trims the step fuzzer starts from (25 and 30 m/s: elevator
#: about -3 deg of [-25, 25], flap 0..3 deg of [-20, 20], thrust 5..15 N of [0, 40]); a
#: step between this and the bound's width depends on the trim and is not classified
STEP_SAFE = {"rad": 5.0, "N": 1.0}


def step_is_invalid(opts: dict, out: str) -> str | None:
    """Why a ``step`` command line of :func:`test_step_command_line` is known invalid.

    From the declared limits: the model's speed bounds and inputs and the bounds of each
    input (a step wider than an input's whole declared range leaves it from any trim),
    duration > 0 and finite, 2 <= samples <= the default ``--max-samples``, an output
    folder that can be one. None: valid; EDGE: either answer is right.
    """
    from trimopt import load_model
    from trimopt.cli.limits import MAX_SAMPLES

    m = load_model("aerosonde-adaptive")
    speed = parse_number(opts["--speed"])
    if speed is None:
        return "--speed not a finite number"
    why = _out_of_bounds(speed, *m.bounds["V"])
    if why:
        return why
    if parse_number(opts["--amplitude-deg"]) is None \
            or parse_number(opts["--amplitude"]) is None:
        return "an amplitude that is not a finite number"
    duration = parse_number(opts["--duration"])
    if duration is None or duration <= 0:
        return f"--duration {opts['--duration']!r} must be a positive number"
    samples = _integer(opts["--samples"])
    if samples is None or not 2 <= samples <= MAX_SAMPLES:
        return f"--samples {opts['--samples']!r} must be an integer in [2, {MAX_SAMPLES}]"
    if out in BAD_DIRS:
        return f"--out of kind {out!r} cannot be a folder"
    name = opts["--input"]
    if name not in m.inputs:
        return f"--input {name!r} is not one of {m.inputs}"
    unit = m.units.get(name, "-")
    lo, hi = m.bounds[name]
    amp = float(opts["--amplitude-deg"]) * math.pi / 180 if unit == "rad" \
        else float(opts["--amplitude"])
    if abs(amp) > (hi - lo) * (1 + SLACK):
        return f"a {name} step of {amp} is wider than its declared range [{lo}, {hi}]"
    safe = STEP_SAFE[unit] * (math.pi / 180 if unit == "rad" else 1.0)
    return None if abs(amp) <= safe else EDGE


def assert_step_result(code: int, out: str, err: str, argv, why: str | None,
                       cont: bool) -> None:
    """The step's oracle: known invalid exits 2 with nothing on stdout; valid exits 0 (or
    1 when the run left the model's validity, ``diverged``, without ``--continue-outside``)
    with strict JSON whose ``outside_validity`` matches."""
    if refused_or_edge(code, out, err, argv, why):
        return
    assert code in ((0,) if cont else (0, 1)), (argv, code, err)
    doc = json.loads(out)
    assert isinstance(doc, dict) and "status" in doc, (argv, out[:200])
    assert (code == 1) == (doc["status"] == "diverged"), (argv, code, doc["status"])
    assert bool(doc["outside_validity"]) == (doc["status"] == "diverged"), (argv, doc)


STEP_VALID = {"--speed": ["30", "25"], "--input": ["flap", "elevator", "thrust"],
              "--amplitude-deg": ["2", "-5"], "--amplitude": ["1", "-1"],
              "--duration": ["20"], "--samples": ["51"]}
STEP_BROKEN = {"--speed": ["nan", "-3", "60"], "--input": ["rudder", "Flap"],
               "--amplitude-deg": ["90", "1e309", "x"], "--amplitude": ["1e6", "nan"],
               "--duration": ["0", "-5", "inf", "1e400"],
               "--samples": ["1", "0", "-4", "100000000", "2.5"]}


@settings(FUZZ, max_examples=14)
@given(opts=st.fixed_dictionaries({k: st.sampled_from(v) for k, v in STEP_VALID.items()}),
       pick=st.lists(st.tuples(st.sampled_from(sorted(STEP_BROKEN)),
                               st.integers(0, 4)), max_size=2),
       out=st.sampled_from(PATHS), cont=st.booleans())
def test_step_command_line(tmp_path_factory, opts, pick, out, cont):
    opts = {**opts, **{k: STEP_BROKEN[k][i % len(STEP_BROKEN[k])] for k, i in pick}}
    folder = tmp_path_factory.mktemp("step")
    argv = ["step", *[f"{k}={v}" for k, v in opts.items()], "--out",
            str(out_path(folder, out)), "--json"] + (["--continue-outside"] if cont else [])
    code, o, e = run_cli(argv)
    assert_step_result(code, o, e, argv, step_is_invalid(opts, out), cont)
    no_partial_files(folder)


LOAD_OPTS = {"--mach": ["0.3", "0.6", "0.7"], "--alpha0-deg": ["0", "4", "-9", "12"],
             "--dalpha-deg": ["2", "6", "0"], "--f-alpha": ["5", "0.5", "60"],
             "--delta0-deg": ["0", "0.5", "-14"], "--ddelta-deg": ["2", "5.4", "6"],
             "--f-delta": ["5", "10"], "--phase-deg": ["0", "148", "1e9", "-30"]}


#: the loads of a valid motion outside the model file's [validity] (attached-flow alpha
#: range, reduced frequency above its maximum): computed, refused with exit 1
OUTSIDE = "<outside the declared validity: exit 1>"


def loads_is_invalid(opts: dict, drop: set, csv: str, plot: str, extra: list) -> str | None:
    """Why a ``loads`` line of :func:`test_loads_command_line` is known invalid.

    From the model file's declared values read here with ``tomllib`` (chord, speed of
    sound, ``[validity]``) and the documented Mach range 0 < M <= ``MACH_LIMIT``: every
    option of the case given and finite, frequencies > 0, the flap motion
    ``delta0 +- ddelta`` inside ``validity.flap_deg``, the reduced frequency
    ``k = pi f c / (M a)`` at most 100 times ``validity.reduced_frequency_max``, a ``.csv``
    file and a figure path that can be written, at least one period of at least two
    samples, an airfoil model. :data:`OUTSIDE` when valid but outside the attached-flow
    angle range or above the maximum reduced frequency (exit 1); None inside (exit 0).
    """
    from trimopt.airfoil.geometry import MACH_LIMIT

    if drop:
        return f"{sorted(drop)} missing"
    if "--model" in extra:
        return "an aircraft model for loads"
    if "--periods" in extra or "--samples-per-period" in extra:
        return "fewer than one period or two samples per period"
    if csv != "ok":
        return f"--csv of kind {csv!r}"
    if plot in ("bad-suffix", "proc"):
        return f"--plot of kind {plot!r}"
    v = {k: parse_number(x) for k, x in opts.items()}
    if None in v.values():
        return "a value that is not a finite number"
    if not 0 < v["--mach"] <= MACH_LIMIT:
        return f"Mach {v['--mach']} outside (0, {MACH_LIMIT}]"
    if v["--f-alpha"] <= 0 or v["--f-delta"] <= 0:
        return "a frequency <= 0"
    table = tomllib.loads(embedded_path("models", "naca0012_flap").read_text())
    c, a = table["geometry"]["chord"]["value"], table["flow"]["speed_of_sound"]["value"]
    val = table["validity"]
    lo, hi = val["flap_deg"]["value"]
    d0, dd = v["--delta0-deg"], abs(v["--ddelta-deg"])
    if d0 - dd < lo or d0 + dd > hi:
        return f"flap {d0} +- {dd} deg outside [{lo}, {hi}]"
    k = math.pi * max(v["--f-alpha"], v["--f-delta"]) * c / (v["--mach"] * a)
    kmax = val["reduced_frequency_max"]["value"]
    if k > 100 * kmax:
        return f"reduced frequency {k} > 100 x {kmax}"
    alo, ahi = val["alpha_deg"]["value"]
    a0, da = v["--alpha0-deg"], abs(v["--dalpha-deg"])
    return OUTSIDE if k > kmax or a0 - da < alo or a0 + da > ahi else None


LOAD_BAD = {"--mach": ["0", "0.9", "-1", "nan"], "--alpha0-deg": ["80", "-20", "x"],
            "--dalpha-deg": ["45", "inf"], "--f-alpha": ["0", "-5", "400", "1e6"],
            "--delta0-deg": ["25", "19"], "--ddelta-deg": ["90", "21"],
            "--f-delta": ["0", ""], "--phase-deg": ["1e309"]}


@settings(FUZZ, max_examples=20)
@given(opts=st.fixed_dictionaries({k: st.sampled_from(v) for k, v in LOAD_OPTS.items()}),
       pick=st.lists(st.tuples(st.sampled_from(sorted(LOAD_BAD)), st.integers(0, 3)),
                     max_size=1),
       drop=st.sampled_from([""] * 12 + sorted(LOAD_OPTS)).map(lambda k: {k} - {""}),
       csv=st.sampled_from(["ok"] * 8 + PATHS[1:]),
       plot=st.sampled_from(["none"] * 5 + ["ok", "bad-suffix", "proc"]),
       extra=st.sampled_from([[]] * 5 + [["--approximation", "jones"]] * 3 + [
           ["--periods", "0"], ["--samples-per-period", "1"], ["--model", "aerosonde"]]))
@example(opts={**{k: v[0] for k, v in LOAD_OPTS.items()}, "--alpha0-deg": "12",
               "--dalpha-deg": "6"}, pick=[], drop=set(), csv="ok", plot="none", extra=[])
def test_loads_command_line(tmp_path_factory, opts, pick, drop, csv, plot, extra):
    opts = {**opts, **{k: LOAD_BAD[k][i % len(LOAD_BAD[k])] for k, i in pick}}
    folder = tmp_path_factory.mktemp("loads")
    argv = ["loads", *[f"{k}={v}" for k, v in opts.items() if k not in drop],
            "--csv", str(out_path(folder, csv, "l.csv") if csv != "ok" else folder / "l.csv")]
    if plot != "none":
        argv += ["--plot", str(folder / "p.png") if plot == "ok" else
                 str(out_path(folder, plot, "p"))]
    argv += extra + ["--json"]
    code, out, err = run_cli(argv)
    why = loads_is_invalid(opts, drop, csv, plot, extra)
    if why == OUTSIDE:
        assert_clean(code, out, err, argv)
        assert code == 1 and not out.strip(), (argv, code, err)
        assert not (folder / "l.csv").exists(), argv
    else:
        assert_result(code, out, err, argv, why)
    no_partial_files(folder)


SCHED_SPEEDS = {"25:30:5": 2, "30": 1, "25,30": 2}  # valid --speed -> number of speeds
SCHED_BAD_SPEEDS = ["30:20:1", "20:40:0", "20:40:1e-9", "a", "", "nan", "200", "10,30"]


def schedule_is_invalid(speed: str, altitude: str, objective: str, model: str, out: str,
                        limit: list) -> str | None:
    """Why a ``schedule`` command line of :func:`test_schedule_command_line` is known
    invalid: a speed outside the model's declared bounds or not a range (start <= stop,
    step > 0), more speeds than ``--max-points``, an altitude outside the atmosphere's
    range, a model that is not an aircraft, a negative ``--scan-points``, an output
    folder that cannot be one. None: valid."""
    from trimopt.physics.atmosphere import ALTITUDE_RANGE

    if model not in AIRCRAFT:
        return f"model {model!r} is not an aircraft"
    if speed not in SCHED_SPEEDS:
        return f"--speed {speed!r}: not a range of speeds inside [15, 50] m/s"
    a = parse_number(altitude)
    if a is None or _out_of_bounds(a, *ALTITUDE_RANGE) not in (None, EDGE):
        return f"--altitude {altitude!r} outside {ALTITUDE_RANGE}"
    if "--scan-points" in limit and int(limit[1]) < 0:
        return "--scan-points < 0"
    if "--max-points" in limit and SCHED_SPEEDS[speed] > int(limit[1]):
        return "more speeds than --max-points"
    if out in BAD_DIRS:
        return f"--out of kind {out!r}"
    return None


SCHED_CHOICES = {  # valid choices, then known-invalid ones (at most two per line)
    "speed": (sorted(SCHED_SPEEDS), SCHED_BAD_SPEEDS),
    "altitude": (["200", "0", "3000"], ["-1e9", "nan", "20001", "1km"]),
    "objective": (["drag", "thrust", "fuel"], []),
    "model": (["aerosonde-adaptive", "aerosonde"], ["naca0012_flap", "nope"]),
    "out": (["none", "ok"], PATHS[1:4]),
    "limit": ([[], ["--max-points", "2"]], [["--max-points", "1"], ["--scan-points", "-1"]]),
}


@settings(FUZZ, max_examples=10)
@given(data=st.data())
def test_schedule_command_line(tmp_path_factory, data):
    broken = data.draw(st.sets(st.sampled_from(
        sorted(k for k, (_, bad) in SCHED_CHOICES.items() if bad)), max_size=2))
    v = {k: data.draw(st.sampled_from(bad if k in broken else good))
         for k, (good, bad) in SCHED_CHOICES.items()}
    speed, altitude, objective, model, out, limit = (
        v["speed"], v["altitude"], v["objective"], v["model"], v["out"], v["limit"])
    folder = tmp_path_factory.mktemp("sched")
    argv = ["schedule", "--model", model, f"--speed={speed}", f"--altitude={altitude}",
            "--objective", objective, "--scan-points", "0", *limit, "--json"]
    if out != "none":
        argv += ["--out", str(out_path(folder, out))]
    code, o, e = run_cli(argv)
    assert_result(code, o, e, argv,
                  schedule_is_invalid(speed, altitude, objective, model, out, limit))
    no_partial_files(folder)


@settings(FUZZ, max_examples=12)
@given(intervals=st.sampled_from(["0", "1", "-3", "x", "50000", "4"]),
       flap=st.sampled_from(["free", "zero", "law", "compare", "open"]),
       out=st.sampled_from(["none"] + PATHS[:4]),
       problem=st.sampled_from(["ocp_speed_change", "nope", "aerosonde_table"]))
def test_ocp_command_line(tmp_path_factory, intervals, flap, out, problem):
    folder = tmp_path_factory.mktemp("ocp")
    argv = ["ocp", problem, "--intervals", intervals, "--flap", flap, "--json"]
    if out != "none":
        argv += ["--out", str(out_path(folder, out))]
    code, o, e = run_cli(argv)
    assert_result(code, o, e, argv, ocp_is_invalid(intervals, flap, out, problem))
    no_partial_files(folder)


def ocp_is_invalid(intervals: str, flap: str, out: str, problem: str) -> str | None:
    """Why an ``ocp`` line of :func:`test_ocp_command_line` is known invalid: a problem
    that is not an embedded ``ocp`` problem, intervals not an integer in [2, the default
    ``--max-intervals``], a flap mode that is not one of the documented choices for an ocp
    problem, an output folder that cannot be one. None: valid (exit 0 or 1, JSON)."""
    from trimopt.cli.ocp import MAX_INTERVALS

    table = tomllib.loads(embedded_path("problems", "ocp_speed_change").read_text())
    if problem != "ocp_speed_change":  # the one embedded problem of kind ocp sampled here
        return f"problem {problem!r} is not of kind {table['problem']['kind']!r}"
    n = _integer(intervals)
    if n is None or not 2 <= n <= MAX_INTERVALS:
        return f"--intervals {intervals!r} not an integer in [2, {MAX_INTERVALS}]"
    if flap not in ("free", "zero", "law", "compare"):
        return f"--flap {flap!r}"
    if out in BAD_DIRS:
        return f"--out of kind {out!r}"
    return None


@settings(FUZZ, max_examples=8)
@given(out=st.sampled_from(PATHS[1:4] + ["figures-file"]))
def test_demo_bad_outputs(tmp_path_factory, out):
    """Only broken --out (a valid demo takes a minute; test_signals runs it)."""
    folder = tmp_path_factory.mktemp("demo")
    if out == "figures-file":
        (folder / "rep").mkdir()
        (folder / "rep" / "figures").write_text("x")
        target = folder / "rep"
    else:
        target = out_path(folder, out)
    argv = ["demo", "--out", str(target)]
    code, o, e = run_cli(argv)
    assert code == 2
    assert_clean(code, o, e, argv)
    no_partial_files(folder)


def test_models_command():
    code, out, err = run_cli(["models"])
    assert code == 0 and "naca0012_flap" in out


@FUZZ
@given(edits=st.lists(st.tuples(
    st.sampled_from(["geometry.chord", "geometry.pitch_axis_x_c", "geometry.hinge_x_c",
                     "flow.speed_of_sound", "validity.alpha_deg", "validity.flap_deg",
                     "validity.reduced_frequency_max", "model.kind"]),
    st.sampled_from([0.0, -1.0, 1.5, 1e300, "x", [1.0], [5.0, -5.0], True, "<delete>",
                     {"value": [-1.0, 1.0], "unit": "deg"}, {"value": 0.3, "unit": "ft"},
                     {"value": 0.5}])), min_size=1, max_size=3))
def test_mutated_airfoil_model_files(tmp_path_factory, edits):
    table = tomllib.loads(embedded_path("models", "naca0012_flap").read_text())
    for key, value in edits:
        sec, k = key.split(".", 1)
        if value == "<delete>":
            table[sec].pop(k, None)
        else:
            table[sec][k] = value
    folder = tmp_path_factory.mktemp("airfoil")
    path = folder / "fuzzed_airfoil.toml"
    path.write_text(_dump(table))
    argv = ["loads", "--model", str(path), "--mach", "0.3", "--alpha0-deg", "4",
            "--dalpha-deg", "2", "--f-alpha", "5", "--delta0-deg", "0", "--ddelta-deg", "2",
            "--f-delta", "5", "--phase-deg", "0", "--csv", str(folder / "l.csv"), "--json"]
    code, out, err = run_cli(argv)
    assert_clean(code, out, err, argv)
    why = airfoil_edit_is_invalid(edits)
    if why is not None:
        assert code == 2 and not out.strip(), (edits, why, code, err)
        assert not (folder / "l.csv").exists(), edits
    no_partial_files(folder)


def airfoil_edit_is_invalid(edits) -> str | None:
    """Why edits of the embedded airfoil file make it known invalid, from the file's own
    shape: ``model.kind`` changed; a scalar quantity replaced by a string, a bool, a list or
    a table whose ``value`` is a list; a ``[low, high]`` range replaced by anything that is
    not a pair of numbers with low <= high. None: not known (another unit may convert, a
    key may be optional, a number's sign or size is not judged here)."""
    table = tomllib.loads(embedded_path("models", "naca0012_flap").read_text())
    for key, value in dict(edits).items():  # the last edit of a key wins
        sec, k = key.split(".", 1)
        if isinstance(value, str) and value == "<delete>":
            continue
        orig = table[sec][k]
        if key == "model.kind":
            if value != orig:
                return f"kind {value!r}"
            continue
        ov = orig.get("value") if isinstance(orig, dict) else orig
        inner = value.get("value") if isinstance(value, dict) else value
        if isinstance(ov, list):
            pair = isinstance(inner, list) and len(inner) == 2 and all(
                isinstance(x, (int, float)) and not isinstance(x, bool) for x in inner)
            if not pair or inner[0] > inner[1]:
                return f"{key}: {value!r} is not a range [low, high]"
        elif isinstance(inner, (bool, str, list)):
            return f"{key}: {value!r} for a number"
    return None


# ---------------------------------------------------------------------- problem files


def _problem_mutations(name: str):
    table = tomllib.loads(embedded_path("problems", name).read_text())
    keys = [f"{s}.{k}" for s, sec in table.items() if isinstance(sec, dict) for k in sec
            if s != "problem" or k == "kind"]
    values = st.one_of(st.sampled_from(["x", "", -1.0, 0.0, 1e300, [], [1.0, 2.0], True,
                                        {"start": 40.0, "stop": 20.0, "step": 1.0},
                                        {"start": 20.0, "stop": 40.0, "step": 0.0},
                                        {"start": 20.0, "stop": 40.0, "step": 1e-9},
                                        {"value": 1.0, "unit": "ft"}, "<delete>"]),
                       st.floats(allow_nan=True, allow_infinity=True, width=32))
    return table, st.lists(st.tuples(st.sampled_from(sorted(keys)), values), min_size=1,
                           max_size=2)


PROBLEM_RUNS = {
    "step_flap_thesis": lambda p, o: ["step", "--problem", p, "--out", o, "--samples", "41",
                                      "--duration", "20", "--json"],
    "linearize_thesis": lambda p, o: ["linearize", "--problem", p, "--json"],
    "schedule_aerosonde_drag": lambda p, o: ["schedule", p, "--scan-points", "0",
                                             "--speed", "25,30", "--json"],
    "loads_fig12_14": lambda p, o: ["loads", p, "--out", o, "--no-plot", "--periods", "2",
                                    "--json"],
    "aerosonde_table": lambda p, o: ["table", p, "--out", o, "--no-plot"],
    "ocp_speed_change": lambda p, o: ["ocp", p, "--intervals", "50000"],
}


@settings(FUZZ, max_examples=8)
@pytest.mark.parametrize("name", sorted(PROBLEM_RUNS))
@given(data=st.data())
def test_mutated_problem_files(tmp_path_factory, name, data):
    table, edits = _problem_mutations(name)
    edits_made = data.draw(edits)
    for key, value in edits_made:
        sec, k = key.split(".", 1)
        if value == "<delete>":
            table[sec].pop(k, None)
        else:
            table[sec][k] = value
    folder = tmp_path_factory.mktemp("prob")
    path = folder / f"{name}_fuzzed.toml"
    path.write_text(_dump_problem(table))
    argv = PROBLEM_RUNS[name](str(path), str(folder / "out"))
    code, out, err = run_cli(argv)
    assert_clean(code, out, err, argv)
    why = problem_edit_is_invalid(name, edits_made)
    if why is not None:
        assert code == 2 and not out.strip(), (name, edits_made, why, code, err)
    no_partial_files(folder)


def problem_edit_is_invalid(name: str, edits) -> str | None:
    """Why edits of an embedded problem file make it known invalid, from the file's own
    shape: ``problem.kind`` changed, a number (or list of numbers, or a table with a
    numeric ``value``) replaced by a value that is not finite, a bool or a string, a string
    replaced by a non-string. None: not known (a key may be optional, a list or a range
    table may be allowed where the file has one number)."""
    table = tomllib.loads(embedded_path("problems", name).read_text())
    last = dict(edits)  # the last edit of a key wins
    for key, value in last.items():
        sec, k = key.split(".", 1)
        orig = table[sec][k]
        if isinstance(value, str) and value == "<delete>":
            continue
        if key == "problem.kind":
            if value != orig:
                return f"kind {value!r} for a {orig!r} problem"
            continue
        ov = orig.get("value", orig) if isinstance(orig, dict) else orig
        numeric = (isinstance(ov, (int, float)) and not isinstance(ov, bool)) or (
            isinstance(ov, list) and ov and all(isinstance(x, (int, float)) for x in ov))
        if isinstance(ov, str) and not isinstance(value, str):
            return f"{key}: {value!r} for the string {ov!r}"
        if numeric and (isinstance(value, (bool, str)) or (
                isinstance(value, float) and not math.isfinite(value))):
            return f"{key}: {value!r} for the number(s) {ov!r}"
    return None


def _dump_problem(table: dict) -> str:
    lines = []
    for sec, body in table.items():
        lines.append(f"[{sec}]")
        for k, v in body.items():
            if isinstance(v, dict) and not v:
                continue
            lines.append(f"{k} = {_toml_value(v)}")
    return "\n".join(lines) + "\n"


def _coverage() -> dict:
    """The generated tests that exercise each command, as calls of a tmp_path_factory."""
    return {
        "trim": [lambda f: test_trim_command_line(),
                 lambda f: test_mutated_model_files(f)],
        "table": [lambda f: test_table_problem_files_and_outputs(f)],
        "linearize": [lambda f: test_linearize_command_line()],
        "step": [lambda f: test_step_command_line(f)],
        "loads": [lambda f: test_loads_command_line(f),
                  lambda f: test_mutated_airfoil_model_files(f)],
        "schedule": [lambda f: test_schedule_command_line(f)],
        "ocp": [lambda f: test_ocp_command_line(f)],
        "demo": [lambda f: test_demo_bad_outputs(f)],
    }


def test_fuzz_summary(tmp_path_factory):
    """How many generated command lines ran (printed; ``pytest -s`` shows it).

    Independent of the order: the generated tests of a command that no earlier test ran
    (this test alone, ``-k``, a random order) are run here first.
    """
    for cmd, runs in _coverage().items():
        if not CASES.get(cmd):
            for call in runs:
                call(tmp_path_factory)
    total = sum(CASES.values())
    print(f"\nfuzz: {total} generated command lines: "
          + ", ".join(f"{k} {v}" for k, v in sorted(CASES.items())))
    assert total >= 200 and set(_coverage()) <= set(CASES), CASES

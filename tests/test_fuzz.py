"""Property-based fuzzing of the command line, model files and problem files (hypothesis).

Generated inputs, valid and broken (wrong types, units, NaN, huge, empty, reversed ranges,
missing keys, bad paths), must give one of the documented exit statuses (0 all converged,
1 some results not converged, 2 could not run), a one-line message on stderr when not 0,
never a traceback (an exception escaping ``main``) and never a partial or temporary file.
The runs are derandomised with a fixed number of examples, so the suite's time is bounded
and a failure reproduces.
"""

from __future__ import annotations

import contextlib
import io
import json
import math
import tomllib
from pathlib import Path

import pytest

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, given, settings  # noqa: E402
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


def run_cli(argv: list[str]) -> tuple[int, str, str]:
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
    if code in (0, 1) and "--json" in argv:
        doc = json.loads(out)  # strict JSON: no NaN
        assert isinstance(doc, dict)


def no_partial_files(folder: Path) -> None:
    left = [p for p in folder.rglob("*") if ".tmp" in p.name or p.name.startswith(".")]
    assert not left, f"temporary files left: {left}"


CODES: dict[int, int] = {}
VALID = {"--speed": ["30", "22", "38", "15", "80"], "--altitude": ["0", "200", "3000"],
         "--mass": ["11", "9", "13.5"], "--flap-deg": ["0", "5", "-5", "free", "law"],
         "--gamma-deg": ["0", "2", "-3"], "--propulsion": ["thrust", "engine"],
         "--model": ["aerosonde", "aerosonde-adaptive", "naca0012_flap"]}


@settings(FUZZ, max_examples=60)
@given(values=st.fixed_dictionaries({k: st.sampled_from(v) for k, v in VALID.items()}),
       broken=st.dictionaries(st.sampled_from(sorted(VALID)),
                              st.one_of(numbers, st.sampled_from(["nope", "FREE", "jet"])),
                              max_size=2))
def test_trim_command_line(values, broken):
    values = {**values, **broken}
    argv = ["trim", *[x for kv in values.items() for x in kv], "--json"]
    code, out, err = run_cli(argv)
    CODES[code] = CODES.get(code, 0) + 1
    assert_clean(code, out, err, argv)


def test_fuzz_reached_both_outcomes():
    """The generator is not all garbage: some command lines ran, some were refused."""
    assert CODES.get(0, 0) + CODES.get(1, 0) >= 5 and CODES.get(2, 0) >= 5, CODES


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
    try:
        load_model(path)
    except ModelFileError as exc:
        assert str(path) in str(exc) or "fuzzed" in str(exc)
    argv = ["trim", "--model", str(path), "--speed", "30", "--altitude", "200", "--json"]
    assert_clean(*run_cli(argv), argv)


@FUZZ
@given(speed=st.sampled_from(["20:40:1", "40:20:1", "20:40:0", "20:40:-1", "a:b:c", "30",
                              "nan:40:1", "20:40:1e-7", ""]),
       altitude=st.sampled_from(["200", "0,1000", "-1e9", "nan", "1000:0:10"]),
       out=st.sampled_from(["ok", "file", "proc", "under-file"]))
def test_table_problem_files_and_outputs(tmp_path_factory, speed, altitude, out):
    folder = tmp_path_factory.mktemp("table")
    (folder / "afile").write_text("x")
    target = {"ok": folder / "out", "file": folder / "afile", "proc": Path("/proc/x"),
              "under-file": folder / "afile" / "sub"}[out]
    problem = folder / "p.toml"
    problem.write_text(
        'kind = "table"\n[model]\nname = "aerosonde"\n[grid]\n'
        f'speed_m_s = {json.dumps(speed)}\naltitude_m = {json.dumps(altitude)}\n')
    argv = ["table", str(problem), "--out", str(target)]
    assert_clean(*run_cli(argv), argv)
    no_partial_files(folder)

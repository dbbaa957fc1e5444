"""Compiled by default (issue 18, item 3): ``trimopt ocp`` (speed changes and missions) and
``trimopt simulate`` compile their Functions through the disk cache unless ``--no-compile``
or ``TRIMOPT_NO_COMPILE=1`` says otherwise, and the compiled and uncompiled runs agree
(the closed loop bit for bit, the NLPs to the solver's tolerance)."""

from __future__ import annotations

from dataclasses import replace

import casadi as ca
import numpy as np
import pytest

from trimopt import load_model
from trimopt.sweeps import cache

needs_cc = pytest.mark.skipif(cache.compiler() is None, reason="needs a C compiler")


def _parse(argv):
    from trimopt.cli import build_parser

    return build_parser().parse_args(argv)


def _captured_ocp(monkeypatch, argv):
    """The SpeedChange `trimopt ocp ARGV` would solve (the solve itself stubbed out)."""
    import trimopt.cli.ocp as cli_ocp

    seen = {}

    def fake(prob, model, modes, progress=None):
        seen["prob"] = prob
        raise SystemExit(0)

    monkeypatch.setattr(cli_ocp, "compare_flap_modes", fake)
    with pytest.raises(SystemExit):
        cli_ocp._solve(_parse(argv))
    return seen["prob"]


def test_ocp_is_compiled_unless_no_compile(monkeypatch):
    assert _captured_ocp(monkeypatch, ["ocp", "ocp_speed_change", "--json"]).compiled is None
    prob = _captured_ocp(monkeypatch, ["ocp", "ocp_speed_change", "--no-compile", "--json"])
    assert prob.compiled is False


def test_mission_no_compile_reaches_the_problem(monkeypatch):
    import trimopt.optimal.mission as mission

    seen = {}

    def fake(prob, model, log=None):
        seen["prob"] = prob
        raise SystemExit(0)

    monkeypatch.setattr(mission, "solve_mission", fake)
    from trimopt.cli.mission import run_mission

    for argv, want in ((["ocp", "mission_max_range", "--json"], None),
                       (["ocp", "mission_max_range", "--json", "--no-compile"], False)):
        with pytest.raises(SystemExit):
            run_mission(_parse(argv))
        assert seen["prob"].compiled is want


def test_simulate_flags(monkeypatch, capsys):
    import trimopt.closed_loop.scenarios as scenarios
    from trimopt.cli import main

    seen = []

    def fake(scenario, overrides=None, jit=None, record_dt=0.1):
        seen.append(jit)
        raise SystemExit(0)

    monkeypatch.setattr(scenarios, "run_scenario", fake)
    for argv in ([], ["--jit"], ["--no-compile"]):
        with pytest.raises(SystemExit):
            main(["simulate", "--duration", "1", *argv])
    assert seen == [None, None, False]
    assert main(["simulate", "--duration", "1", "--jit", "--no-compile"]) == 2
    assert "--no-compile" in capsys.readouterr().err


@pytest.mark.parametrize("field, bad", [("compiled", "yes"), ("compiled", 1.5)])
def test_compiled_field_is_checked(field, bad):
    from trimopt.errors import InputError
    from trimopt.optimal.mission_problem import Mission
    from trimopt.optimal.ocp_problem import SpeedChange

    with pytest.raises(InputError, match="compiled"):
        SpeedChange(**{field: bad}).validate()
    with pytest.raises(InputError, match="compiled"):
        Mission(**{field: bad}).validate()


@needs_cc
def test_interval_is_compiled_by_default_and_the_environment_opts_out(tmp_path, monkeypatch):
    from trimopt.optimal.ocp_problem import SpeedChange
    from trimopt.optimal.transcription import _compiled

    monkeypatch.setenv("TRIMOPT_CACHE_DIR", str(tmp_path / "c"))
    monkeypatch.setattr(cache, "_LOADED", {})  # nothing loaded by earlier tests
    x = ca.SX.sym("x", 2)
    fn = ca.Function("radau_interval", [x], [ca.sin(x) * x[0]])
    assert _compiled(fn, SpeedChange()).is_a("External")
    assert _compiled(fn, SpeedChange(compiled=False)) is fn
    monkeypatch.setenv("TRIMOPT_NO_COMPILE", "1")
    assert not _compiled(fn, SpeedChange()).is_a("External")


@needs_cc
def test_mission_compiled_gives_the_vm_solution(tmp_path, monkeypatch):
    from trimopt.optimal.mission import solve_mission
    from trimopt.optimal.mission_problem import Mission

    monkeypatch.setenv("TRIMOPT_CACHE_DIR", str(tmp_path / "c"))
    monkeypatch.setattr(cache, "_LOADED", {})  # nothing loaded by earlier tests
    m = load_model("aerosonde-adaptive", propulsion="thrust")
    prob = Mission(model=m, fuel_model="sfc_power", flap="zero", mass=11.0, fuel=1.0,
                   elevator_sign="negative", intervals=4, max_refinements=1)
    vm = solve_mission(replace(prob, compiled=False), m)
    keys = []
    orig = cache.compile_cached

    def spy(fn, options=None, **kw):
        r = orig(fn, options, **kw)
        if (options or {}).get("interval") == "mission_interval":
            keys.append(r.key)
        return r

    monkeypatch.setattr(cache, "compile_cached", spy)
    fast = solve_mission(prob, m)
    assert len(keys) == 2 and len(set(keys)) == 1  # two meshes, one library: the mesh
    libs = sorted((tmp_path / "c").glob("*.so"))  # enters as inputs
    monkeypatch.setattr(cache, "_LOADED", {})  # as a new process: loaded, not compiled
    again = solve_mission(prob, m)
    assert sorted((tmp_path / "c").glob("*.so")) == libs
    assert again.range_m == fast.range_m
    assert vm.status == fast.status == "converged"
    # the same NLP; the compiled derivatives round differently only in the last bits
    assert fast.range_m == pytest.approx(vm.range_m, rel=1e-10)
    np.testing.assert_allclose(fast.histories["V"], vm.histories["V"], rtol=1e-8)


@needs_cc
def test_closed_loop_default_is_compiled_and_bit_identical(tmp_path, monkeypatch):
    from trimopt.closed_loop.simulation import LoopSettings, simulate

    monkeypatch.setenv("TRIMOPT_CACHE_DIR", str(tmp_path / "c"))
    monkeypatch.setattr(cache, "_LOADED", {})  # nothing loaded by earlier tests
    m = load_model("aerosonde-adaptive", propulsion="engine")
    kw = dict(mass=11.0, duration=10.0, speed_commands=[(5.0, 31.0)])
    vm = simulate(m, 30.0, 200.0, settings=LoopSettings(flap_on_at=2.0, jit=False), **kw)
    fast = simulate(m, 30.0, 200.0, settings=LoopSettings(flap_on_at=2.0), **kw)
    libs = list((tmp_path / "c").glob("*.so"))
    assert len(libs) == 1
    for k in vm.columns:
        assert np.array_equal(vm.columns[k], fast.columns[k]), k
    # a longer run of the same loop reuses the library: the key has no run length
    longer = simulate(m, 30.0, 200.0, settings=LoopSettings(flap_on_at=2.0),
                      **{**kw, "duration": 20.0})
    assert list((tmp_path / "c").glob("*.so")) == libs
    n = len(vm.columns["V"])
    assert np.array_equal(longer.columns["V"][:n], vm.columns["V"])
    # TRIMOPT_NO_COMPILE=1: the virtual machine, the same numbers
    monkeypatch.setenv("TRIMOPT_NO_COMPILE", "1")
    env = simulate(m, 30.0, 200.0, settings=LoopSettings(flap_on_at=2.0), **kw)
    assert np.array_equal(env.columns["V"], vm.columns["V"])


def test_a_compiler_killed_by_a_signal_is_an_interrupt(tmp_path, monkeypatch):
    # Ctrl-C while a command compiles (gcc is in the terminal's process group): the
    # command stops with the interrupt, it does not log "compilation failed" and go on
    import os
    import signal
    import sys

    import trimopt.interrupts as interrupts

    cc = tmp_path / "cc"
    # a compiler that dies of SIGINT: Python resets the disposition first, as a shell
    # cannot when it starts with SIGINT ignored (a test worker or a background job may
    # hand that on)
    cc.write_text(f"#!{sys.executable}\nimport os, signal\n"
                  "signal.signal(signal.SIGINT, signal.SIG_DFL)\n"
                  "os.kill(os.getpid(), signal.SIGINT)\n")
    os.chmod(cc, 0o755)
    monkeypatch.setenv("CC", str(cc))
    monkeypatch.setenv("TRIMOPT_CACHE_DIR", str(tmp_path / "c"))
    monkeypatch.setattr(cache, "_LOADED", {})  # nothing loaded by earlier tests
    x = ca.SX.sym("x")
    with pytest.raises(interrupts.Interrupted) as err:
        cache.compile_cached(ca.Function("f", [x], [x * 3.0]))
    assert err.value.signum == signal.SIGINT
    # an ordinary failure still falls back to the virtual machine
    cc.write_text("#!/bin/sh\nexit 1\n")
    r = cache.compile_cached(ca.Function("g", [x], [x * 5.0]))
    assert not r.compiled and "compilation failed" in r.reason

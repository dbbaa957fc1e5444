"""The OCP with its interval Function compiled through the cache (``compiled=True``): the
same solution as the virtual machine's, and the library reused from the disk cache."""

from __future__ import annotations

from dataclasses import replace

import pytest

from trimopt.io.problems.ocp import problem_with_model, read_ocp_problem
from trimopt.optimal.ocp_solver import solve_ocp
from trimopt.sweeps import cache

pytestmark = pytest.mark.skipif(cache.compiler() is None, reason="needs a C compiler")


def test_compiled_interval_gives_the_same_ocp_solution(tmp_path, monkeypatch):
    monkeypatch.setenv("TRIMOPT_CACHE_DIR", str(tmp_path / "c"))
    prob = replace(problem_with_model(read_ocp_problem("ocp_speed_change_drag").problem),
                   intervals=12)
    plain = solve_ocp(replace(prob, compiled=False))
    intervals = []
    orig = cache.compile_cached

    def interval_spy(fn, options=None, **kw):
        r = orig(fn, options, **kw)
        if "interval" in (options or {}):
            intervals.append(r)
        return r

    monkeypatch.setattr(cache, "compile_cached", interval_spy)
    fast = solve_ocp(replace(prob, compiled=True))
    monkeypatch.setattr(cache, "compile_cached", orig)
    assert plain.ok and fast.ok
    assert fast.iterations == plain.iterations
    assert abs(fast.objective_value - plain.objective_value) <= 1e-9 * abs(plain.objective_value)
    # one library: the radau interval with jac, adj1 and jac_adj1 (the trims' engine
    # Functions of the initial guess have libraries of their own)
    assert len(intervals) == 1 and intervals[0].compiled and not intervals[0].hit
    assert (tmp_path / "c" / f"{intervals[0].key}.so").exists()
    # the structured Jacobian and Hessian from the library's jac and jac_adj1 equal
    # CasADi's own differentiation of the same graph
    from test_ocp import _derivatives_agree_with_casadi

    from trimopt.optimal.ocp_problem import OCP
    from trimopt.optimal.transcription import TRANSCRIPTIONS

    cprob = replace(prob, compiled=True)
    _derivatives_agree_with_casadi(TRANSCRIPTIONS[cprob.transcription](OCP(cprob)))
    # a new process finds it: forget what this one loaded and ask again
    monkeypatch.setattr(cache, "_LOADED", {})
    loaded = []
    orig = cache.compile_cached

    def spy(fn, options=None, **kw):
        r = orig(fn, options, **kw)
        if "interval" in (options or {}):
            loaded.append(r)
        return r

    monkeypatch.setattr(cache, "compile_cached", spy)
    again = solve_ocp(replace(prob, compiled=True))
    assert [r.hit for r in loaded] == [True]
    assert again.objective_value == fast.objective_value


def test_shooting_step_compiled_as_calls_equals_the_inlined_vm_step():
    # The RK4 shooting step is inlined into one SX graph for the virtual machine but
    # compiled as an MX graph of calls to F and Q (the inlined form's derivatives were
    # 15.7 MB of C and 6 minutes of gcc). The same operations in the same order: the two
    # steps agree to rounding, and so do the solutions (the same problem as test_ocp's).
    import numpy as np

    from test_ocp import BASE

    from trimopt import load_model

    model = load_model("aerosonde-adaptive-eq28")
    prob = replace(BASE, transcription="multiple_shooting")
    plain = solve_ocp(replace(prob, compiled=False), model)
    fast = solve_ocp(replace(prob, compiled=True), model)
    assert plain.ok and fast.ok and fast.iterations == plain.iterations
    # measured: objective 7.2e-16 relative, histories 7.5e-14 relative (h 1.5e-11 m): the
    # tolerances are 10x that (the two forms round differently only in the last bits)
    assert fast.objective_value == pytest.approx(plain.objective_value, rel=7e-15)
    for name in ("V", "h", "x"):
        np.testing.assert_allclose(fast.states[name], plain.states[name], rtol=7.5e-13,
                                   atol=1.5e-10)

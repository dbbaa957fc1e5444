"""Speed-change OCP: two transcriptions agree, the grid converges, the answer is physical."""

import json
import math
import dataclasses
from dataclasses import replace

import numpy as np
import pytest

from trimopt import load_model
from trimopt.physics.thin_airfoil import cruise_flap_law
from trimopt.errors import InputError, ProblemFileError
from trimopt.io.problems.ocp import problem_with_model, read_ocp_problem
from trimopt.optimal.ocp_problem import SpeedChange
from trimopt.optimal.ocp_solver import solve_ocp
from trimopt.optimal.schedule import law_constants

# The fast variant: thrust as an input, integrated drag, 60 s horizon.
BASE = SpeedChange(propulsion="thrust", objective="drag", horizon=60.0, intervals=40)


@pytest.fixture(scope="module")
def model():
    # The transcription, grid and mode checks use the thesis-faithful Eq. 2.8 variant:
    # there the free flap's optimum is well defined along the whole manoeuvre. With the
    # physical polar the free-flap drag is flat in the altitude path inside its band, so
    # histories are not unique (test_physical_polar_ocp_saving_by_part checks that model).
    return load_model("aerosonde-adaptive-eq28")


@pytest.fixture(scope="module")
def runs(model):
    out = {"coll40": solve_ocp(BASE, model),
           "ms40": solve_ocp(replace(BASE, transcription="multiple_shooting"), model),
           "coll20": solve_ocp(replace(BASE, intervals=20), model),
           "coll80": solve_ocp(replace(BASE, intervals=80), model)}
    for mode in ("zero", "law"):
        out[mode] = solve_ocp(replace(BASE, flap=mode), model)
    return out


def test_all_converged(runs):
    for k, r in runs.items():
        assert r.ok, (k, r.message)
        assert r.constraint_violation < 1e-4, k  # 1e-4 m in h (bound relaxation 1e-8 x scale)


def test_transcriptions_agree(runs):
    c, s = runs["coll40"], runs["ms40"]
    # same controls (piecewise constant on the same grid); only the integrator differs
    assert abs(c.objective_value - s.objective_value) < 0.005 * c.objective_value
    # histories: within the discretisation error, measured as the change from N = 40 to 80
    f = runs["coll80"]
    # (x: the distance, each transcription's own quadrature of the same stages)
    for name in ("V", "h", "x"):
        disc = np.max(np.abs(np.interp(c.t, f.t, f.states[name]) - c.states[name]))
        assert np.max(np.abs(c.states[name] - s.states[name])) <= disc + 1e-6, name
    # alpha also carries the short period (time scale ~0.1 s): RK4's 0.125 s sub-steps
    # resolve it, 1.5 s Radau intervals damp it; they differ by well under 1 deg
    assert np.max(np.abs(c.states["alpha"] - s.states["alpha"])) < math.radians(1.0)


def test_grid_refinement_converges(runs):
    J = [runs[k].objective_value for k in ("coll20", "coll40", "coll80")]
    d1, d2 = abs(J[0] - J[1]), abs(J[1] - J[2])
    assert d2 < d1
    # piecewise-constant controls make the objective first order in 1/N: halving the
    # interval about halves the change (ratio 2; allow 1.3..4 for the pre-asymptotic grid)
    assert 1.3 < d1 / d2 < 4


def test_solution_is_physical(model, runs):
    r = runs["coll40"]
    m = model
    T = r.t[-1]
    # starts at the trim, ends trimmed at the end speed: rates from the model's own f
    x_end = np.array([r.states[n][-1] for n in m.states])
    u_end = np.array([r.controls["elevator"][-1], r.states["flap"][-1],
                      r.controls["thrust"][-1]])
    xdot = m.xdot(x_end, u_end, [BASE.mass])
    for n in ("V", "alpha", "q", "h"):
        assert abs(xdot[m.states.index(n)]) < 1e-6, n
    assert abs(r.states["V"][-1] - BASE.speed_end) < 1e-8
    # constraints: speed band (with its 0.05 m/s margin), altitude band, flap-rate limit
    assert r.states["V"].min() >= BASE.speed_start - 0.05 - 1e-6
    assert np.all(np.abs(r.states["h"] - BASE.altitude) <= BASE.altitude_band + 1e-4)
    assert np.max(np.abs(np.diff(r.states["flap"]) / np.diff(r.t))) \
        <= BASE.flap_rate_max + 1e-8
    # the cost state is the integral of the drag: Simpson's rule on the node drags
    # (piecewise-constant controls make drag jump at nodes: 1 % covers it at N = 40)
    D = r.outputs["drag"]
    trap = np.sum(0.5 * (D[1:] + D[:-1]) * np.diff(r.t))
    assert abs(trap - r.objective_value) < 0.01 * r.objective_value
    # and lies between the steady drags of the start and end speeds times the horizon
    assert D[0] * T * 0.95 < r.objective_value < D[-1] * T


def test_flap_modes(runs):
    free, zero, law = runs["coll40"], runs["zero"], runs["law"]
    # fixing the flap or tying it to Eq. 4.1 only removes freedom: free is best
    assert free.objective_value <= zero.objective_value + 1e-6
    assert free.objective_value <= law.objective_value + 1e-6
    assert np.all(zero.states["flap"] == 0.0)
    CLi0, thf = law_constants(load_model("aerosonde-adaptive"))
    np.testing.assert_allclose(law.states["flap"][:-1],
                               cruise_flap_law(law.outputs["CL"][:-1], CLi0, thf), atol=1e-8)


def test_fuel_objective_is_fuel_burned():
    # engine model: the cost state integrates the fuel flow; the model's own m_fuel state
    # integrates -fuel_flow with the same collocation, so they agree to the NLP tolerance
    prob = SpeedChange(propulsion="engine", objective="fuel", horizon=40.0, intervals=20,
                       speed_end=31.0)
    r = solve_ocp(problem_with_model(prob))
    assert r.ok, r.message
    burned = r.states["m_fuel"][0] - r.states["m_fuel"][-1]
    assert abs(burned - r.objective_value) < 1e-7 * max(burned, 1e-3)
    # ~ 0.22 kg/h at 30 m/s (the static trim): 40 s burn 2.2-3 g
    assert 2.0e-3 < burned < 3.5e-3


def test_infeasible_names_constraint_group(model):
    # 30 -> 40 m/s in 1 s needs ~10 m/s^2, far beyond 40 N of thrust
    r = solve_ocp(replace(BASE, horizon=1.0, speed_end=40.0, intervals=10), model)
    assert not r.ok
    assert any(g in r.message for g in ("terminal speed", "continuity", "terminal trim",
                                        "dynamics"))
    assert "violated" in r.message


@pytest.mark.parametrize("field, value, words", [
    ("objective", "lift", ["objective", "'lift'"]),
    ("flap", "up", ["flap", "free, zero, law"]),
    ("intervals", 1, ["intervals"]),
    ("speed_end", 30.0, ["speed_end", "differ"]),
    ("propulsion", "thrust", ["propulsion", "fuel"]),
], ids=["objective", "flap", "intervals", "speed", "fuel-needs-engine"])
def test_bad_input(field, value, words):
    kw = {"objective": "fuel", "propulsion": "engine", field: value}
    with pytest.raises(InputError) as e:
        SpeedChange(**kw).validate()
    for w in words:
        assert w in str(e.value)


def test_problem_files(tmp_path):
    pf = read_ocp_problem("ocp_speed_change")
    p = pf.problem
    assert (p.speed_start, p.speed_end, p.objective) == (30.0, 33.0, "fuel")
    assert pf.flap_modes == ("free", "zero", "law")
    assert math.isclose(p.flap_rate_max, math.radians(10.0))
    bad = tmp_path / "bad.toml"
    bad.write_text('[problem]\nkind = "ocp"\nname = "x"\n\n[ocp]\nhorizon_s = '
                   '{ value = 100.0, unit = "min" }\n')
    with pytest.raises(ProblemFileError, match="horizon_s.*'s'"):
        read_ocp_problem(bad)
    bad.write_text('[problem]\nkind = "ocp"\nname = "x"\n\n[ocp]\nhorizon = 3\n')
    with pytest.raises(ProblemFileError, match="horizon.*allowed keys"):
        read_ocp_problem(bad)


def test_cli(tmp_path, capsys):
    from trimopt.cli import main

    rc = main(["ocp", "ocp_speed_change_drag", "--intervals", "20", "--flap", "free",
               "--out", str(tmp_path)])
    assert rc == 0
    d = json.loads((tmp_path / "ocp_summary.json").read_text())
    assert d["runs"]["free"]["status"] == "converged"
    head = (tmp_path / "ocp_free.csv").read_text().splitlines()[0].split(",")
    assert {"t_s", "V", "h", "flap", "elevator", "thrust", "drag"} <= set(head)
    assert (tmp_path / "ocp_histories.png").stat().st_size > 0
    rc = main(["ocp", "no_such_problem"])
    assert rc == 2 and "no_such_problem" in capsys.readouterr().err


def test_the_analysis_takes_a_model_not_a_name():
    # names are resolved in trimopt.io (problem_with_model), never by the OCP itself
    with pytest.raises(InputError, match="is a name"):
        solve_ocp(SpeedChange())
    prob = problem_with_model(SpeedChange(propulsion="thrust", objective="drag"))
    assert prob.model.name == "aerosonde-adaptive" and "thrust" in prob.model.inputs
    assert problem_with_model(prob) is prob  # a Model is kept as it is


def test_physical_polar_ocp_saving_by_part():
    """The default (physical) polar: the free flap saves integrated drag against zero flap,
    the time-mean saving split by part adds up to the objective's saving (the same
    integral, trapezoid against the transcription's quadrature: 2 %), the induced part's
    share is small (a full-span flap leaves the span loading alone) and no part is NaN."""
    from trimopt.optimal.ocp_solver import compare_flap_modes

    runs = compare_flap_modes(replace(BASE, intervals=20), load_model("aerosonde-adaptive"),
                              modes=("free", "zero"))
    assert all(r.ok for r in runs.values())
    sb = runs.saving_breakdown()["zero"]
    dJ = runs["zero"].objective_value - runs["free"].objective_value
    assert dJ > 0
    assert sb["N"]["total"] * BASE.horizon == pytest.approx(dJ, rel=0.02)
    assert abs(sb["N"]["induced"]) < 0.05 * sb["N"]["total"]
    assert all(np.isfinite(v) for v in sb["N"].values())
    d = runs.to_dict()
    assert set(d["saving_breakdown"]["zero"]["N"]) == {"profile", "induced", "trim", "other",
                                                        "total"}


def test_time_per_iteration_of_a_run_without_iterations():
    """A run stopped before its first Ipopt iteration reports its time per (at least one)
    iteration instead of dividing by zero."""
    from trimopt.optimal.ocp_result import OCPResult

    fields = {f.name: None for f in dataclasses.fields(OCPResult) if f.default is
              dataclasses.MISSING and f.default_factory is dataclasses.MISSING}
    r = OCPResult(**{**fields, "iterations": 0, "solve_seconds": 0.25})
    assert r.time_per_iteration == 0.25
    r = OCPResult(**{**fields, "iterations": 5, "solve_seconds": 0.25})
    assert r.time_per_iteration == 0.05


def _derivatives_agree_with_casadi(tr, seed=0):
    """The structured ``jac_g`` and ``hess_lag`` against CasADi's own AD of the same NLP
    graph (``nlp_jac_g``, ``nlp_hess_l`` built by ``nlpsol`` without them), at a perturbed
    guess with random multipliers: equal to rounding (the same Functions' derivatives
    summed in another order)."""
    import casadi as ca

    ref = ca.nlpsol("reference", "ipopt", tr.nlp, {"print_time": False,
                                                    "ipopt.print_level": 0,
                                                    "ipopt.sb": "yes"})
    rng = np.random.default_rng(seed)
    lbx, ubx = tr._var_bounds()
    w = np.clip(tr._guess(), lbx, ubx) * (1 + 0.01 * rng.standard_normal(lbx.size))
    lam_g = rng.standard_normal(tr.lbg.size)
    mine_j, ref_j = (s.get_function("nlp_jac_g") for s in (tr.solver, ref))
    assert mine_j.name() != ref_j.name()  # the structured one is in use
    J1 = np.array(ca.densify(mine_j(w, [])[1]))
    J0 = np.array(ca.densify(ref_j(w, [])[1]))
    assert np.max(np.abs(J1 - J0)) <= 1e-12 * np.max(np.abs(J0))
    np.testing.assert_array_equal(np.array(mine_j(w, [])[0]), np.array(ref_j(w, [])[0]))
    mine_h, ref_h = (s.get_function("nlp_hess_l") for s in (tr.solver, ref))
    assert mine_h.sparsity_out(0).is_triu()
    H1 = np.array(ca.densify(mine_h(w, [], 0.7, lam_g)))
    H0 = np.array(ca.densify(ref_h(w, [], 0.7, lam_g)))
    assert np.max(np.abs(H1 - H0)) <= 1e-12 * np.max(np.abs(H0))
    return J0, H0


@pytest.mark.parametrize("kw", [
    {},
    {"flap": "zero"},
    {"flap": "law"},
    {"transcription": "multiple_shooting", "horizon": 6.0},  # 8 RK4 sub-steps
    {"propulsion": "engine", "objective": "fuel"},
], ids=["free", "zero", "law", "shooting", "engine-fuel"])
def test_structured_derivatives_equal_casadis(model, kw):
    from trimopt.optimal.ocp_problem import OCP
    from trimopt.optimal.transcription import TRANSCRIPTIONS

    prob = replace(BASE, intervals=6, compiled=False, **kw)
    m = model if "propulsion" not in kw else load_model("aerosonde-adaptive",
                                                        propulsion="engine")
    tr = TRANSCRIPTIONS[prob.transcription](OCP(prob, m))
    J0, H0 = _derivatives_agree_with_casadi(tr)
    # a check with teeth: the Hessian has curvature off the diagonal blocks' diagonals
    assert np.count_nonzero(H0 - np.diag(np.diag(H0))) > 0

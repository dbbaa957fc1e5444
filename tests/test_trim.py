"""Trim against the thesis, closed forms and an independent implementation."""

import math

import numpy as np
import pytest

from trimopt import InputError, TrimError
from trimopt.results import DEG_TO_RAD, RAD_TO_DEG
from trimopt.steady.problem import TrimProblem
from trimopt.steady.trimming import trim


@pytest.mark.parametrize("fixture", ["aerosonde", "aerosonde_engine", "adaptive"])
def test_thesis_trim_is_reproduced(request, fixture):
    """Vosburg 2004 App. B: 30 m/s, rho = 1.2017 (ISA 200 m), 11 kg, zero flap, level:
    alpha = 1.31 deg, elevator = 0.0404 rad (acceptance: 0.05 deg and 0.002 rad)."""
    model = request.getfixturevalue(fixture)
    r = trim(model, 30.0, 200.0, mass=11.0)
    assert r.outputs["rho"] == pytest.approx(1.2017, abs=5e-5)
    assert r.states["alpha"] * RAD_TO_DEG == pytest.approx(1.31, abs=0.05)
    assert r.inputs["elevator"] == pytest.approx(0.0404, abs=0.002)
    assert r.residual < 1e-9
    assert r.ok and r.status == "converged"


def test_equations_match_an_independent_numpy_implementation(aerosonde, numpy_reference):
    """model.f against benchmarks/aerosonde_numpy.py, written separately from the same
    equations, at random states (including q and alpha_dot != 0): agreement to round-off."""
    P = numpy_reference.params_from_data(aerosonde.data)
    rng = np.random.default_rng(1)
    for _ in range(50):
        V, a, q, th = rng.uniform(15, 45), rng.uniform(-0.1, 0.25), rng.uniform(-0.5, 0.5), \
            rng.uniform(-0.3, 0.3)
        h, de, df, T, m = rng.uniform(0, 3000), rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3), \
            rng.uniform(0, 40), rng.uniform(8.5, 13.5)
        ours = aerosonde.xdot([V, a, q, th, h, 0.0], [de, df, T], [m])
        ref = numpy_reference.rates(P, V, a, q, th, h, de, df, T, m)
        np.testing.assert_allclose(ours[:3], ref, rtol=1e-11, atol=1e-12)
        assert ours[3] == q
        assert ours[4] == pytest.approx(V * np.sin(th - a), rel=1e-13, abs=1e-13)


@pytest.mark.parametrize("V,h,m", [(18, 0, 8.5), (25, 500, 11), (35, 2500, 13.5)])
def test_glider_trims_at_the_closed_form_CL_and_glide_angle(aerosonde, V, h, m):
    """No thrust: L = W cos(gamma), D = -W sin(gamma), so CL = W cos(gamma)/(qbar S) and
    tan(gamma) = -CD/CL, with CD from Eq. 2.7 at that CL and elevator."""
    r = trim(aerosonde, V, h, gamma=None, mass=m, fix={"thrust": 0.0})
    a = aerosonde.data.sections["aero"]
    S = aerosonde.data.sections["geometry"]["S"]
    g = aerosonde.data.sections["environment"]["g"]
    gam = r.conditions["gamma"]
    qbar = r.outputs["qbar"]
    CL = m * g * math.cos(gam) / (qbar * S)
    CD = a["CDmin"] + (CL - a["CLmind"]) ** 2 / (math.pi * a["osw"] * aerosonde.data.AR) \
        + a["CDde"] * abs(r.inputs["elevator"])
    assert r.outputs["CL"] == pytest.approx(CL, rel=1e-12)
    assert math.tan(gam) == pytest.approx(-CD / CL, rel=1e-10)
    assert gam < 0


def test_best_glide_is_at_the_closed_form_max_L_over_D(tmp_path):
    """Without elevator drag (CDde = 0 in a copy of the model file, elevator bounds widened)
    the polar is CD = CDmin + k (CL - CLmind)^2, whose best L/D is at
    CL* = sqrt(CLmind^2 + CDmin/k). The flattest glide over a speed grid, refined by a
    parabola through the three best points, must trim there: the parabola's error is
    O(dV^2) of the curvature, well below 1e-3 in CL for dV = 0.1 m/s."""
    from trimopt import load_model
    from trimopt.io.schema import embedded_path

    text = embedded_path("models", "aerosonde").read_text()
    text = text.replace('CDde = { value = 0.0135', 'CDde = { value = 0.0')
    text = text.replace("elevator_deg = { value = [-25.0, 25.0]",
                        "elevator_deg = { value = [-80.0, 80.0]")
    # the scan starts below the Aerosonde's 15 m/s: a speed outside the declared bounds is
    # refused, so widen them with the others
    text = text.replace("speed_m_s = { value = [15.0, 50.0]", "speed_m_s = { value = [10.0, 50.0]")
    (tmp_path / "glider.toml").write_text(text)
    m = load_model(tmp_path / "glider.toml")
    a = m.data.sections["aero"]
    k = 1 / (math.pi * a["osw"] * m.data.AR)
    CLstar = math.sqrt(a["CLmind"] ** 2 + a["CDmin"] / k)
    speeds = np.arange(14.0, 18.0, 0.1)
    gam = np.array([trim(m, V, 0.0, gamma=None, fix={"thrust": 0.0},
                         raise_on_failure=False).conditions["gamma"] for V in speeds])
    i = int(np.argmax(gam))
    c2, c1, _ = np.polyfit(speeds[i - 1:i + 2], gam[i - 1:i + 2], 2)
    best = trim(m, -c1 / (2 * c2), 0.0, gamma=None, fix={"thrust": 0.0},
                raise_on_failure=False)
    assert best.residual < 1e-9
    assert best.outputs["CL"] == pytest.approx(CLstar, rel=1e-3)
    LD_star = CLstar / (a["CDmin"] + k * (CLstar - a["CLmind"]) ** 2)
    assert best.outputs["L_D"] == pytest.approx(LD_star, rel=1e-6)


def test_climb_and_pullup_satisfy_their_kinematics(aerosonde):
    r = trim(aerosonde, 28.0, 300.0, gamma=3 * DEG_TO_RAD, mass=11.0)
    g = aerosonde.data.sections["environment"]["g"]
    assert r.states["theta"] - r.states["alpha"] == pytest.approx(3 * DEG_TO_RAD, abs=1e-14)
    T, D = r.outputs["thrust"], r.outputs["drag"]
    # T cos(alpha) - D - W sin(gamma) = 0 (steady climb)
    assert T * math.cos(r.states["alpha"]) - D == pytest.approx(11 * g * math.sin(3 * DEG_TO_RAD),
                                                                abs=1e-9)
    p = trim(aerosonde, 30.0, 200.0, load_factor=2.5, mass=11.0)
    assert p.outputs["load_factor"] == pytest.approx(2.5, abs=1e-12)
    assert p.states["q"] == pytest.approx(g * 1.5 / 30.0, rel=1e-12)
    assert p.inputs["elevator"] < r.inputs["elevator"]  # more nose-up elevator to pull


def test_engine_and_thrust_models_agree_when_thrust_agrees(aerosonde, aerosonde_engine):
    a = trim(aerosonde, 27.0, 800.0, mass=12.0)
    b = trim(aerosonde_engine, 27.0, 800.0, mass=12.0)
    assert b.outputs["thrust"] == pytest.approx(a.inputs["thrust"], rel=1e-9)
    assert b.states["alpha"] == pytest.approx(a.states["alpha"], abs=1e-10)
    assert 0 < b.inputs["throttle"] < 1
    assert b.outputs["fuel_flow"] > 0


def test_untrimmable_condition_names_the_bound(aerosonde):
    with pytest.raises(TrimError) as exc:
        trim(aerosonde, 16.0, 3000.0, mass=13.5, flap=-20 * DEG_TO_RAD)
    assert "elevator" in str(exc.value) and "outside its bound" in str(exc.value)
    assert exc.value.result.status == "bound"
    r = trim(aerosonde, 16.0, 3000.0, mass=13.5, flap=-20 * DEG_TO_RAD, raise_on_failure=False)
    assert not r.ok and r.residual < 1e-9  # solved, but not admissible


def test_thrust_bound_is_reported(aerosonde):
    with pytest.raises(TrimError, match="thrust = .* outside its bound"):
        trim(aerosonde, 30.0, 0.0, gamma=25 * DEG_TO_RAD)


@pytest.mark.parametrize("kw,pattern", [
    (dict(speed=-5.0), "airspeed must be a positive"),
    (dict(speed=30.0, mass=40.0), r"mass = 40.0 kg is outside .*\[8.5, 13.5\]"),
    (dict(speed=30.0, altitude=50000.0), "altitude = 50000"),
    (dict(speed=30.0, gamma=2.0), "flight-path angle"),
    (dict(speed=30.0, fix={"spoiler": 1.0}), "cannot fix 'spoiler'"),
    (dict(speed=30.0, flap=None), "give an objective"),
], ids=["negative speed", "mass above gross", "altitude", "gamma", "unknown variable",
        "underdetermined"])
def test_bad_trim_input(aerosonde, kw, pattern):
    speed = kw.pop("speed")
    with pytest.raises(InputError, match=pattern):
        trim(aerosonde, speed, kw.pop("altitude", 0.0), **kw)


def test_free_flap_minimum_drag_is_no_worse_than_a_dense_scan(adaptive):
    """Ipopt with the flap free against trims on a 0.1 deg flap grid (adaptive model)."""
    opt = trim(adaptive, 22.0, 200.0, mass=11.0, flap=None, objective="drag")
    assert opt.ok and opt.solver == "ipopt"
    flaps = np.arange(-20, 20.01, 0.1) * DEG_TO_RAD
    drags = []
    for f in flaps:
        r = trim(adaptive, 22.0, 200.0, mass=11.0, flap=f, raise_on_failure=False)
        if r.ok:
            drags.append(r.outputs["drag"])
    assert opt.outputs["drag"] <= min(drags) + 1e-9
    # the scan's best is within the drag change of one grid step of the optimum (the
    # optimum sits on the elevator's |delta| kink, where the drag is V-shaped in the flap)
    i = int(np.argmin(drags))
    step = max(abs(drags[i + 1] - drags[i]), abs(drags[i] - drags[i - 1]))
    assert min(drags) - opt.outputs["drag"] < step


def test_newton_batch_matches_single_trims(aerosonde):
    from trimopt.steady.newton import solve_newton_batch

    prob = TrimProblem(aerosonde)
    V = np.array([20.0, 30.0, 38.0])
    c = prob.conditions(np.array([0.0, 1500.0, 3000.0]), 0.0, 1.0, 11.0,
                        {"V": V, "flap": np.zeros(3)})
    z, F, it = solve_newton_batch(prob, c, prob.guess(c))
    for k in range(3):
        r = trim(aerosonde, V[k], c[0, k], mass=11.0)
        assert z[prob.unknowns.index("alpha"), k] == pytest.approx(r.states["alpha"], abs=1e-13)
    assert np.all(it <= 6)  # quadratic convergence from the lift-balance start


@pytest.mark.parametrize("fixture", ["aerosonde", "adaptive"])
@pytest.mark.parametrize("V", [20.0, 30.0, 35.0])
def test_free_flap_trim_converges_across_the_kinks(request, fixture, V):
    """|elevator| and |flap| in the drag make the minimum non-smooth where the optimum
    puts them at zero (AeroSim flap: flap = 0; thesis flap at high speed: elevator = 0).
    The branch-wise solve must converge and beat a 0.5 deg scan of fixed-flap trims."""
    model = request.getfixturevalue(fixture)
    opt = trim(model, V, 200.0, mass=11.0, flap=None, objective="drag")
    assert opt.ok and opt.residual < 1e-9
    scan = [trim(model, V, 200.0, mass=11.0, flap=f * DEG_TO_RAD, raise_on_failure=False)
            for f in np.arange(-20, 20.01, 0.5)]
    assert opt.outputs["drag"] <= min(r.outputs["drag"] for r in scan if r.ok) + 1e-9
    if fixture == "aerosonde":  # CDdf |flap| costs drag and the flap buys none
        assert abs(opt.inputs["flap"]) < 1e-6


def test_the_one_newton_on_closed_forms():
    """steady.newton on z^2 = c (root sqrt(c)) for several c at once, one point, damping
    and a non-finite step: the answers against the closed form, the iteration counts
    against Newton's quadratic convergence."""
    import casadi as ca

    from trimopt.steady.newton import newton_functions, solve_newton

    z, c = ca.SX.sym("z"), ca.SX.sym("c")
    step, res = newton_functions(z**2 - c, z, c)
    cs = np.array([[0.25, 2.0, 9.0, 1e4]])
    sol = solve_newton(step, res, np.ones((1, 4)), cs, tol=1e-12)
    np.testing.assert_allclose(sol.z[0], np.sqrt(cs[0]), rtol=1e-13)
    assert np.all(np.abs(sol.F) < 1e-12) and np.all(sol.iterations <= 12)
    one = solve_newton(step, res, np.array([3.0]), np.array([2.0]), tol=1e-12)
    assert one.z[0] == pytest.approx(math.sqrt(2.0), rel=1e-14) and isinstance(one.iterations, int)
    # damped: no step longer than 0.5, so from 1 to 100 (root of z^2 = 1e4) needs >= 198
    # steps, and the first iterate is exactly 1.5
    damped = solve_newton(step, res, np.array([1.0]), np.array([1e4]), tol=1e-9,
                          max_step={0: 0.5}, max_iter=400)
    assert damped.z[0] == pytest.approx(100.0, rel=1e-12) and damped.iterations >= 198
    first = solve_newton(step, res, np.array([1.0]), np.array([1e4]), max_step={0: 0.5},
                         max_iter=0)
    assert first.z[0] == 1.5
    # z = 0 gives a singular Jacobian: without stop_nonfinite the point carries NaN on,
    # with it the point stops at its last finite iterate
    bad = solve_newton(step, res, np.array([0.0]), np.array([2.0]))
    assert not np.isfinite(bad.z[0]) and bad.iterations == 31
    kept = solve_newton(step, res, np.array([0.0]), np.array([2.0]), stop_nonfinite=True)
    assert kept.z[0] == 0.0 and kept.F[0] == -2.0
    with pytest.raises(InputError, match="square"):
        newton_functions(ca.vertcat(z, z), z)


def test_ipopt_acceptable_level_is_acceptable_not_converged(adaptive, monkeypatch):
    """A point Ipopt solved only to its acceptable level keeps that status (the shared
    vocabulary's 'acceptable'), is not .ok, and does not raise; the same solution with
    Solve_Succeeded is 'converged'."""
    from trimopt.steady import optimum

    real = optimum._nlp_solver

    class Acceptable:
        def __init__(self, solver):
            self.solver = solver

        def __call__(self, **kw):
            return self.solver(**kw)

        def stats(self):
            st = dict(self.solver.stats())
            if st.get("success"):
                st["return_status"] = "Solved_To_Acceptable_Level"
            return st

    ref = trim(adaptive, 25.0, 200.0, mass=11.0, flap=None, objective="drag")
    monkeypatch.setattr(optimum, "_nlp_solver",
                        lambda *a: (lambda s, sc: (Acceptable(s), sc))(*real(*a)))
    r = trim(adaptive, 25.0, 200.0, mass=11.0, flap=None, objective="drag")
    assert ref.status == "converged" and ref.ok
    assert r.status == "acceptable" and not r.ok and "Solved_To_Acceptable_Level" in r.message
    assert r.inputs["flap"] == pytest.approx(ref.inputs["flap"], abs=1e-12)


def test_trim_result_to_dict_keys_and_objective_names(adaptive):
    """to_dict: units in the keys (alpha_rad and alpha_deg agree), JSON-ready; the
    objectives are named as in flap_schedule ('fuel' maps to fuel_flow)."""
    import json

    r = trim(adaptive, 30.0, 200.0, mass=11.0)
    d = json.loads(r.to_json())
    for k in ("alpha_deg", "elevator_rad", "elevator_deg", "thrust_N", "theta_deg", "CL", "CD",
              "residual", "status", "ok", "message"):
        assert k in d
    assert d["alpha_deg"] == pytest.approx(d["alpha_rad"] * RAD_TO_DEG, rel=1e-14)
    assert d["ok"] is True and d["status"] == "converged"
    t = trim(adaptive, 30.0, 200.0, mass=11.0, flap=None, objective="thrust")
    dr = trim(adaptive, 30.0, 200.0, mass=11.0, flap=None, objective="drag")
    # level flight: T cos(alpha) = D, so minimum thrust and minimum drag differ only through
    # cos(alpha) = 1 - 3e-4 here: the optimal flaps agree to well within 1e-4 rad
    assert t.inputs["flap"] == pytest.approx(dr.inputs["flap"], abs=1e-4)
    with pytest.raises(InputError, match="fuel_flow|objective"):
        trim(adaptive, 30.0, 200.0, mass=11.0, flap=None, objective="no_such_output")


def test_a_model_that_is_not_an_aircraft_is_refused():
    """The NACA 0012 wind-tunnel airfoil is a model of the catalog, but not an aircraft:
    trim, trim_table and static_stability say so (found by tests/test_fuzz.py)."""
    from trimopt import load_model, static_stability, trim_table

    foil = load_model("naca0012_flap")
    for call in (lambda: trim(foil, 30.0), lambda: trim_table(foil, speed=[30.0]),
                 lambda: static_stability(foil, 30.0)):
        with pytest.raises(InputError, match="not a longitudinal aircraft model"):
            call()


def test_newton_functions_without_constants_solve_a_scalar_root():
    """newton_functions(F, z) with no constant vector: the step Function takes an empty c;
    three steps from 1 on z^2 - 2 give Newton's 1.5, 17/12, 577/408 exactly."""
    import casadi as ca

    from trimopt.steady.newton import newton_functions

    z = ca.SX.sym("z")
    step, residual = newton_functions(z**2 - 2, z)
    assert step.size1_in(1) == 0
    x, seen = 1.0, []
    for _ in range(3):
        x = float(step(x, ca.DM(0, 1))[0])
        seen.append(x)
    assert seen == pytest.approx([1.5, 17 / 12, 577 / 408], rel=1e-15)
    assert float(residual(x, ca.DM(0, 1))) == pytest.approx(577**2 / 408**2 - 2, abs=1e-15)


def test_static_stability_default_alpha_grid_is_minus_5_to_15_deg(aerosonde):
    """The documented default: alpha -5..15 deg (81 points, 0.25 deg apart)."""
    from trimopt.steady.statics import static_stability

    st = static_stability(aerosonde, 30.0, 200.0, flaps=[0.0])
    assert np.asarray(st.alpha) * RAD_TO_DEG == pytest.approx(np.linspace(-5, 15, 81),
                                                              abs=1e-12)


def test_table_summary_quotes_the_trimmed_ranges(aerosonde):
    """The summary's '(trimmed)' spans are the columns' own min .. max, in the columns'
    units (N, and the dimensionless CL and L/D unscaled; angles in deg)."""
    from trimopt import trim_table

    r = trim_table(aerosonde, speed=[25.0, 30.0], altitude=200.0)
    text = str(r)
    for name, label, scale in (("thrust", "thrust", 1.0), ("CL", "CL", 1.0),
                               ("L_D", "L/D", 1.0), ("alpha", "alpha", RAD_TO_DEG)):
        col = np.asarray(r.columns[name], float) * scale
        line = next(ln for ln in text.splitlines() if ln.strip().startswith(f"{label} (trim"))
        assert f"{col.min():.4g} .. {col.max():.4g}" in line, (line, col)


def test_table_size_limit_is_20_million_points(aerosonde):
    """The in-memory limit (MAX_TABLE_POINTS, 20,000,000): a grid of exactly that many
    points passes the size check (and is stopped by the next check, parallel = 0, before
    any work); 5,000 more points are refused by size."""
    from trimopt import trim_table

    V = np.linspace(15.0, 50.0, 5000)
    with pytest.raises(InputError, match="parallel"):
        trim_table(aerosonde, speed=V, altitude=np.linspace(0.0, 3000.0, 4000), parallel=0)
    with pytest.raises(InputError, match="20,000,000 held in memory"):
        trim_table(aerosonde, speed=V, altitude=np.linspace(0.0, 3000.0, 4001), parallel=0)


def test_jit_options_compile_into_a_private_temporary_folder(tmp_path, monkeypatch):
    """``jit_options`` (the compiled baseline of benchmarks/closed_loop.py): a Function
    built with them is C code compiled on its first call, written under its ``jit_name``
    into a private (0700) temporary folder, never the working folder, with the numbers of
    the interpreted Function."""
    import os
    import shutil
    import stat

    import casadi as ca

    from trimopt.steady.problem import jit_options

    if not (shutil.which("gcc") or shutil.which("cc")):
        pytest.skip("no C compiler")
    monkeypatch.chdir(tmp_path)
    x = ca.SX.sym("x")
    opts = jit_options("trimopt_test_jit_options")
    folder = opts["jit_options"]["directory"]
    f = ca.Function("f", [x], [ca.sin(x) * x], opts)
    assert float(f(0.5)) == pytest.approx(math.sin(0.5) * 0.5, rel=1e-15)
    assert any(n.startswith("trimopt_test_jit_options") and n.endswith(".c")
               for n in os.listdir(folder))
    assert stat.S_IMODE(os.stat(folder).st_mode) == 0o700
    assert os.path.realpath(folder) != os.path.realpath(tmp_path)
    assert list(tmp_path.iterdir()) == []

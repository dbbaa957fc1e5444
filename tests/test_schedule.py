"""Static flap schedule: optimality against independent trims, the Eq. 4.1 law, bad input."""

import dataclasses
import math

import numpy as np
import pytest

from trimopt import load_model, load_model_data
from trimopt.physics.thin_airfoil import cruise_flap_law
from trimopt.physics.longitudinal import longitudinal_model
from trimopt.errors import InputError
from trimopt.optimal.schedule import ScheduleNLP, flap_schedule, law_constants, optimal_flap
from trimopt.steady.newton import solve_newton_batch
from trimopt.steady.problem import TrimProblem

H, MASS = 200.0, 11.0  # the thesis condition (rho = 1.2017 kg/m^3), W = 107.9 N
SPEEDS = np.arange(20.0, 41.0, 2.0)


@pytest.fixture(scope="module")
def model():
    return load_model("aerosonde-adaptive")


@pytest.fixture(scope="module")
def sched(model):
    return flap_schedule(model, SPEEDS, H, mass=MASS, scan=161)


def _trims_at_flap(model, V, flaps, output="drag"):
    """Independent Newton trims at fixed speed and flap: (output values, elevator)."""
    tp = TrimProblem(model, fixed=("V", "flap"))
    C = tp.conditions(H, 0.0, 1.0, MASS, {"V": np.full(len(flaps), V), "flap": flaps})
    z, F, _ = solve_newton_batch(tp, C, tp.guess(C))
    assert np.all(np.abs(F) < 1e-9)
    x, u, p = tp.xup_fn.map(len(flaps))(z, C)
    y = np.array(model.g.map(len(flaps))(x, u, p))
    return y[model.outputs.index(output)], np.array(u)[0], y


def test_every_optimum_converged_and_trimmed(sched):
    assert all(s == "converged" for s in sched.status)
    # Ipopt's scaled KKT error is below its tol (1e-10) at the kept branch
    assert np.all(sched.inf_du <= 1e-9) and np.all(sched.inf_pr <= 1e-9)
    # trim equations re-evaluated from f at the optimum
    assert np.all(sched.residual < 1e-9)


def test_no_worse_than_dense_scan_and_references(sched):
    # The scan (161 flap angles, 0.25 deg apart) and the zero-flap / Eq. 4.1 trims are
    # feasible points of the same NLP, so the optimum can only be lower; 1e-9 N allows for
    # the Newton residuals (1e-10) of the references.
    assert np.all(sched.value <= sched.scan_value + 1e-9)
    assert np.all(sched.value <= sched.value_zero + 1e-9)
    ok = np.isfinite(sched.value_law)
    assert ok.sum() >= len(sched) - 1
    assert np.all(sched.value[ok] <= sched.value_law[ok] + 1e-9)
    # and the scan's best flap is within one grid step of the optimum
    assert np.all(np.abs(sched.scan_flap - sched.flap) <= math.radians(0.25) + 1e-12)


def test_local_optimality_by_independent_trims(model, sched):
    # Trims 0.01 deg either side of the optimal flap are no better (to round-off, 1e-10 N).
    for V, f, J in zip(sched.speed[::3], sched.flap[::3], sched.value[::3]):
        h = math.radians(0.01)
        vals, _, _ = _trims_at_flap(model, V, np.array([f - h, f, f + h]))
        assert abs(vals[1] - J) < 1e-8
        assert vals[0] >= J - 1e-10 and vals[2] >= J - 1e-10


@pytest.fixture(scope="module")
def eq28():
    return load_model("aerosonde-adaptive-eq28")


@pytest.fixture(scope="module")
def sched28(eq28):
    return flap_schedule(eq28, SPEEDS, H, mass=MASS, scan=161)


def _model_without_elevator_drag():
    data = load_model_data("aerosonde-adaptive-eq28")
    sections = {k: dict(v) for k, v in data.sections.items()}
    sections["aero"]["CDde"] = 0.0
    return longitudinal_model(dataclasses.replace(data, sections=sections))


def test_optimum_is_the_eq41_law_without_trim_drag():
    # The thesis-faithful Eq. 2.8 variant. Without the elevator's drag CDde|elevator| the
    # flap only moves the drag bucket of
    # Eq. 2.8: dCD/dflap = 2 K2D (CL - CL_ideal0 - 2 sin(theta_f) flap)(dCL/dflap - 2 sin
    # theta_f) vanishes exactly on the law of Eq. 4.1 (dCL/dflap != 2 sin theta_f).
    m = _model_without_elevator_drag()
    s = flap_schedule(m, [22.0, 26.0, 30.0, 34.0, 38.0], H, mass=MASS, scan=0)
    assert all(st == "converged" for st in s.status)
    CLi0, thf = law_constants(m)
    law = cruise_flap_law(s.CL, CLi0, thf)
    # both sides converge to 1e-10; 1e-7 rad (6e-6 deg) bounds the KKT-tolerance error
    np.testing.assert_allclose(s.flap, law, atol=1e-7)
    np.testing.assert_allclose(s.flap, s.flap_law, atol=1e-7)
    np.testing.assert_allclose(s.value, s.value_law, rtol=1e-10)


def test_difference_from_law_is_the_elevator_trim_drag(eq28, sched28):
    # The thesis-faithful Eq. 2.8 variant. Split the drag along the trim manifold into the
    # Eq. 2.8 profile part P (minimal on the
    # law) and the elevator's trim drag E = qbar S CDde |elevator|. At an interior optimum
    # dP/dflap = -dE/dflap (central differences, h = 1e-4 rad: O(h^2) = 1e-8 relative);
    # at an optimum on the elevator kink the one-sided total slopes bracket zero.
    fp = eq28.data.sections["flap_polar"]
    a = eq28.data.sections["aero"]
    S = eq28.data.sections["geometry"]["S"]
    CLi0, thf = law_constants(eq28)
    h = 1e-4
    n_interior = n_kink = 0
    for V, f, act in zip(sched28.speed, sched28.flap, sched28.active):
        D, de, y = _trims_at_flap(eq28, V, np.array([f - h, f, f + h]))
        qS = y[eq28.outputs.index("qbar")] * S
        CL = y[eq28.outputs.index("CL")]
        P = qS * fp["K2D"] * (CL - CLi0 - 2 * math.sin(thf) * np.array([f - h, f, f + h]))**2
        E = qS * a["CDde"] * np.abs(de)
        np.testing.assert_allclose(D - P - E, (D - P - E)[1], rtol=1e-10)  # rest is flat
        if "elevator=0" in act:
            n_kink += 1
            assert (D[2] - D[1]) >= -1e-10 and (D[1] - D[0]) <= 1e-10
        else:
            n_interior += 1
            dP = (P[2] - P[0]) / (2 * h)
            dE = (E[2] - E[0]) / (2 * h)
            assert abs(dP) > 0.1  # the profile drag alone would still move the flap
            assert abs(dP + dE) < 1e-4 * abs(dP)
    assert n_interior >= 2 and n_kink >= 2


def test_split_polar_optimum_balances_its_drag_parts(model, sched):
    # The physical polar: along the trim manifold at fixed speed the drag's four parts
    # (model outputs) sum to the drag, CD_other does not change with the flap, and at an
    # interior optimum the profile, trim and induced slopes cancel (central differences,
    # h = 1e-4 rad); at an optimum on the elevator kink the one-sided slopes bracket zero.
    S = model.data.sections["geometry"]["S"]
    h = 1e-4
    idx = {k: model.outputs.index(k) for k in ("qbar", "CD_induced", "CD_profile",
                                                 "CD_trim", "CD_other")}
    for V, f, act in zip(sched.speed, sched.flap, sched.active):
        D, de, y = _trims_at_flap(model, V, np.array([f - h, f, f + h]))
        qS = y[idx["qbar"]] * S
        parts = {k: qS * y[idx[k]] for k in idx if k != "qbar"}
        np.testing.assert_allclose(sum(parts.values()), D, rtol=1e-13)
        np.testing.assert_allclose(parts["CD_other"], parts["CD_other"][1], rtol=1e-13)
        if "elevator=0" in act:
            assert (D[2] - D[1]) >= -1e-10 and (D[1] - D[0]) <= 1e-10
        elif "flap=" not in act:
            slopes = {k: (v[2] - v[0]) / (2 * h) for k, v in parts.items()}
            assert abs(sum(slopes.values())) < 1e-4 * max(abs(v) for v in slopes.values())


def test_savings_reported(model, sched):
    # The flap never loses against zero flap, and with the physical polar it saves at most
    # the zero-flap trim drag plus the zero-flap profile excess over the bucket minimum
    # (the induced part is flap-independent; 2 % margin for the thrust's share of lift).
    from trimopt.physics.drag import profile_split
    from trimopt.steady.trimming import trim

    assert np.all(sched.saving_zero >= -1e-9)
    a, d = model.data.sections["aero"], model.data
    sp = profile_split(CLmind=a["CLmind"], osw=a["osw"], AR=d.AR,
                       e_span=d.sections["span_loading"]["e_span"])
    for V, saving in zip(sched.speed[:3], sched.saving_zero[:3]):
        z = trim(model, float(V), H, mass=MASS, flap=0.0).outputs
        qS = z["qbar"] * d.sections["geometry"]["S"]
        bound = qS * (z["CD_trim"] + sp["K2D"] * (z["CL"] - sp["CL_bucket0"]) ** 2)
        assert 0 < saving <= 1.02 * bound
    d = sched.to_dict()
    p = d["points"][0]
    for k in ("speed_m_s", "flap_deg", "CD", "drag_N", "status", "saving_vs_zero_flap_pct",
              "saving_vs_law_pct", "iterations", "active_bounds"):
        assert k in p
    assert isinstance(p["iterations"], int)
    assert sched.to_csv().splitlines()[0].startswith("speed_m_s")


def test_one_nlp_reused_and_order_independent(model, sched):
    nlp = ScheduleNLP(model, "drag")
    rev = flap_schedule(model, SPEEDS[::-1], H, mass=MASS, scan=0, nlp=nlp)
    again = flap_schedule(model, SPEEDS[::-1], H, mass=MASS, scan=0, nlp=nlp)
    # warm starts from the other direction converge to the same optima (KKT tol 1e-10)
    np.testing.assert_allclose(rev.flap[::-1], sched.flap, atol=1e-7)
    np.testing.assert_allclose(again.flap, rev.flap, atol=1e-7)
    assert again.build_seconds == rev.build_seconds  # the same compiled NLP


def test_optimal_flap_is_the_schedules_sweep(model, sched):
    # the OCP's trims: the same sweep without the references, so the same numbers bit for
    # bit (the module's schedule also ran the scan and the Eq. 4.1 references)
    flap, status = optimal_flap(model, SPEEDS, H, mass=MASS)
    np.testing.assert_array_equal(flap, sched.flap)
    assert status == sched.status
    nlp = ScheduleNLP(model, "drag")
    one = [optimal_flap(model, [v], H, mass=MASS, nlp=nlp)[0][0] for v in SPEEDS[:2]]
    alone = [flap_schedule(model, [v], H, mass=MASS, scan=0).flap[0] for v in SPEEDS[:2]]
    assert one == alone


def test_interpolant_passes_through_optima(sched):
    f = sched.interpolant()
    np.testing.assert_allclose([float(f(v)) for v in sched.speed], sched.flap, atol=1e-9)


def test_fuel_schedule_with_engine():
    m = load_model("aerosonde-adaptive", propulsion="engine")
    s = flap_schedule(m, [22.0, 28.0], H, mass=MASS, objective="fuel", scan=41)
    assert all(st == "converged" for st in s.status)
    assert np.all(s.value <= s.scan_value + 1e-12)  # kg/s; fuel flow ~ 3e-5 kg/s
    assert np.all(s.value <= s.value_zero + 1e-12)


@pytest.mark.parametrize("kw, words", [
    ({"objective": "lift"}, ["objective", "'lift'", "drag"]),
    ({"objective": "fuel"}, ["fuel", "engine"]),
    ({"speed": [30.0, 80.0]}, ["speed", "80", "50"]),
    ({"mass": 20.0}, ["mass", "20", "13.5"]),
    ({"stability": "D"}, ["category", "'D'", "A, B, C"]),
    ({"flap_bounds": (0.2, 0.1)}, ["flap_bounds"]),
], ids=["objective", "fuel-needs-engine", "speed", "mass", "category", "flap-bounds"])
def test_bad_input_names_field(model, kw, words):
    args = {"speed": [30.0], **kw}
    with pytest.raises(InputError) as e:
        flap_schedule(model, args.pop("speed"), H, **args)
    for w in words:
        assert w in str(e.value)


def test_thrust_objective(model):
    # minimum thrust required: in level flight T cos(alpha) = D, so with |alpha| < 0.1 rad
    # the thrust optimum is within 1 % of the drag optimum's drag, and never above the scan
    s = flap_schedule(model, [22.0, 30.0], H, mass=MASS, objective="thrust", scan=41)
    d = flap_schedule(model, [22.0, 30.0], H, mass=MASS, objective="drag", scan=0)
    assert all(st == "converged" for st in s.status)
    assert np.all(s.value <= s.scan_value + 1e-9)
    np.testing.assert_allclose(s.value, s.thrust, rtol=1e-12)
    np.testing.assert_allclose(s.value, d.drag, rtol=0.01)
    assert np.all(s.value <= d.thrust + 1e-9)  # it is the thrust minimum


def test_aerosim_drag_optimum_is_zero_flap():
    # AeroSim's build-up (Eq. 2.7) charges CDdf |flap| = 0.1467/rad and its flap lift does not
    # move the drag bucket; at fixed speed the only other flap effect is on the elevator's
    # drag, CDde |d elevator/d flap| ~ 0.0135 x 0.05 << CDdf. So the optimum is exactly zero
    # flap, at the |flap| kink: the schedule must find it (flap branches) and report it.
    m = load_model("aerosonde")
    s = flap_schedule(m, [22.0, 30.0, 38.0], H, mass=MASS, scan=21)
    assert all(st == "converged" for st in s.status)
    np.testing.assert_allclose(s.flap, 0.0, atol=1e-8)
    np.testing.assert_allclose(s.value, s.value_zero, rtol=1e-9)
    assert all("flap=0" in a for a in s.active)


def test_dense_scan_reaches_both_ends_of_the_flap_range():
    """The scan continues outward from the grid point nearest zero in both directions: on
    5 flaps over [-3, 10] deg (start 0.25 deg) its best point is the lowest of the five
    single-point trims at those flaps, here the lower end -3 deg (the optimum is -1.74)."""
    from trimopt import load_model
    from trimopt.optimal.schedule import flap_schedule
    from trimopt.steady.trimming import trim

    m = load_model("aerosonde-adaptive")
    lo, hi = math.radians(-3.0), math.radians(10.0)
    s = flap_schedule(m, [30.0], 200.0, mass=11.0, flap_bounds=(lo, hi), scan=5)
    grid = np.linspace(lo, hi, 5)
    drags = [trim(m, 30.0, 200.0, mass=11.0, flap=f).outputs["drag"] for f in grid]
    k = int(np.argmin(drags))
    assert k == 0
    assert s.scan_flap[0] == pytest.approx(grid[k], abs=1e-12)
    assert s.scan_value[0] == pytest.approx(drags[k], rel=1e-9)
    assert s.value[0] <= s.scan_value[0]


def test_references_compiled_equal_the_virtual_machine(model):
    """The references (zero flap, Eq. 4.1 law with its saturated points, dense scan) run
    on the batch engine's compiled Function by default; the virtual machine (compile=False,
    as with TRIMOPT_NO_COMPILE=1) does the same operations in the same order, so every
    column of the schedule agrees to 1e-12 (the Ipopt NLP is not compiled on either path
    and starts from these trims, so it sees the same starts)."""
    from trimopt.sweeps.cache import compiler

    if compiler() is None:
        pytest.skip("no C compiler: the default path is the virtual machine")
    # at 16 m/s the law asks for more flap than its travel (saturated at 20 deg)
    V = [16.0, 24.0, 36.0]
    native = flap_schedule(model, V, H, mass=MASS, scan=21)
    vm = flap_schedule(model, V, H, mass=MASS, scan=21, compile=False)
    a, b = native.table_columns(), vm.table_columns()
    assert a.keys() == b.keys()
    for k in a:
        x, y = np.asarray(a[k]), np.asarray(b[k])
        if x.dtype.kind in "fc":
            np.testing.assert_allclose(x, y, rtol=1e-12, atol=1e-12, equal_nan=True,
                                       err_msg=k)
        else:
            assert list(x) == list(y), k
    assert native.status == vm.status and native.active_zero == vm.active_zero
    assert native.flap_law[0] == pytest.approx(model.bounds["flap"][1])
    # and the zero-flap reference is the independent Newton trim (stopped at a residual
    # of 1e-10, where the engine takes its four steps: 1e-9 relative covers the difference)
    # (at 16 m/s it needs alpha beyond its bound: no reference there)
    ref = [_trims_at_flap(model, v, np.array([0.0]))[0][0] for v in V[1:]]
    np.testing.assert_allclose(native.value_zero[1:], ref, rtol=1e-9)
    assert np.isnan(native.value_zero[0]) and native.active_zero[0] != []


def test_summary_table_spreads_its_rows_and_keeps_a_normalised_elevator(sched):
    """``max_rows`` rows evenly spread over the speeds, both ends included, with a note
    of how many are shown; ``None`` shows every point. The elevator column is in degrees
    for an elevator in radians, and as it is for a normalised one (JSBSim's T38)."""
    n = len(SPEEDS)
    s = sched.summary_table(max_rows=3)
    header, rows = s.table
    assert [r[0] for r in rows] == [SPEEDS[0], SPEEDS[n // 2], SPEEDS[-1]]
    assert f"3 of {n} points shown (to_dataframe() has all)" in s.notes
    full = sched.summary_table(max_rows=None)
    assert [r[0] for r in full.table[1]] == list(SPEEDS)
    assert not any("points shown" in t for t in full.notes)
    j = header.index("elevator [deg]")
    assert [r[j] for r in full.table[1]] == pytest.approx(np.degrees(sched.elevator),
                                                          rel=1e-15)
    norm = dataclasses.replace(sched, units={**sched.units, "elevator": "-"})
    header, rows = norm.summary_table(max_rows=None).table
    assert "elevator [-]" in header
    j = header.index("elevator [-]")
    assert [r[j] for r in rows] == list(sched.elevator)

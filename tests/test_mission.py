"""Mission optimal control (issue 13): Breguet cross-checks, mesh refinement, schedules, CLI.

The closed-form references (see docs/ocp.md, "Mission problems"): with a constant specific
fuel consumption, the flap fixed and a model whose forces all scale with the dynamic
pressure at a fixed angle of attack (no Mach terms, CG and inertia independent of the
fuel), the quasi-steady optimum flies at a constant angle of attack, and

- propeller (fuel flow c_P T V) range:      R = E* / (c_P g) ln(m0 / m1),
- propeller endurance:                      t = 2 m0^(3/2) / (c_P P0) (m1^(-1/2) - m0^(-1/2)),
- jet (fuel flow c_T T) endurance:          t = E* / (c_T g) ln(m0 / m1),

with E* = max over V of W / T (the "L/D" of this model, thrust tilt included) and P0 = min
over V of T V at m0, both from steady trims (:func:`trimopt.trim`, Newton on the full
model, another code path than the OCP) maximised by a scalar search.
"""

from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pytest
from scipy.integrate import simpson
from scipy.optimize import minimize_scalar

from trimopt import flap_schedule, trim
from trimopt.errors import InputError, ProblemFileError
from trimopt.io.catalog import load_model, load_model_data
from trimopt.io.problems.mission import read_mission_problem
from trimopt.io.problems.ocp import problem_with_model
from trimopt.optimal.mission import Mission, solve_mission
from trimopt.physics.fuel import fuel_flow_sfc
from trimopt.physics.longitudinal import longitudinal_model

H = 200.0
G = 9.80665
C_P = 2.5e-7  # kg/J
C_T = 2.0e-5  # kg/(N s)
M0, M1 = 13.5, 11.0


@pytest.fixture(scope="module")
def breguet_model():
    # CG and Jy fixed (so the trim at a given alpha does not depend on the fuel), the CG
    # 6 cm aft (AeroSim's stiff Cma needs more than the 25 deg elevator bound at the
    # max-L/D and min-power angles of attack), wider elevator, alpha and speed bounds: the
    # optima are interior (the real Aerosonde's sit on the elevator and speed bounds)
    data = load_model_data("aerosonde-adaptive", propulsion="thrust")
    sec = {k: dict(v) for k, v in data.sections.items()}
    cg = list(sec["mass"]["cg_empty"])
    cg[0] -= 0.06
    sec["mass"]["cg_gross"] = sec["mass"]["cg_empty"] = cg
    sec["mass"]["Jy_gross"] = sec["mass"]["Jy_empty"]
    sec["bounds"]["elevator_deg"] = [-40.0, 40.0]
    sec["bounds"]["alpha_deg"] = [-10.0, 30.0]
    sec["bounds"]["speed_m_s"] = [8.0, 50.0]
    assert data.sections["aero"]["CDM"] == 0 and data.sections["aero"]["CLM"] == 0
    return longitudinal_model(dataclasses.replace(data, sections=sec))


def _best_steady(model, mass, what):
    """(speed, value) of max W/T ("E") or min T V ("P") over steady level trims."""
    def thrust(V):
        return trim(model, V, H, mass=mass, flap=0.0).inputs["thrust"]

    f = (lambda V: thrust(V) / (mass * G)) if what == "E" else (lambda V: thrust(V) * V)
    r = minimize_scalar(f, bounds=(9.0, 30.0), method="bounded", options={"xatol": 1e-9})
    assert 9.5 < r.x < 29.5  # interior
    return r.x, (1 / r.fun if what == "E" else r.fun)


@pytest.fixture(scope="module")
def steady_refs(breguet_model):
    VE0, E0 = _best_steady(breguet_model, M0, "E")
    VE1, E1 = _best_steady(breguet_model, M1, "E")
    VP0, P0 = _best_steady(breguet_model, M0, "P")
    return {"VE0": VE0, "E0": E0, "E1": E1, "VE1": VE1, "VP0": VP0, "P0": P0}


def _mission(model, **kw):
    base = {"fuel_model": "sfc_power", "sfc": C_P, "flap": "zero", "altitude": H, "mass": M0,
                "fuel": M0 - M1, "elevator_sign": "negative", "intervals": 6, "degree": 3,
                "mesh_tol": 1e-7, "tol": 1e-10}
    base.update(kw)
    r = solve_mission(Mission(**base), model)
    assert r.status == "converged", r.message
    return r


def test_fuel_flow_forms():
    assert fuel_flow_sfc("sfc_power", 2.0e-7, 10.0, 25.0) == pytest.approx(5.0e-5, rel=1e-15)
    assert fuel_flow_sfc("sfc_thrust", 2.0e-5, 10.0, 25.0) == pytest.approx(2.0e-4, rel=1e-15)
    with pytest.raises(InputError, match="sfc_power"):
        fuel_flow_sfc("engine", 1.0, 1.0, 1.0)


def test_model_is_homogeneous(steady_refs):
    # the premise of the closed forms: E* and its angle of attack do not depend on mass,
    # the speed scales with sqrt(m) (scalar-search tolerance 1e-9 m/s; E is flat at its
    # maximum, so it agrees far better than the speed)
    assert steady_refs["E1"] == pytest.approx(steady_refs["E0"], rel=1e-10)
    assert steady_refs["VE1"] == pytest.approx(steady_refs["VE0"] * math.sqrt(M1 / M0),
                                               rel=1e-5)


@pytest.mark.parametrize("m1", [M1, M0 - 0.2])  # 2.5 kg and a 0.2 kg (sub-unit) fuel load
def test_breguet_propeller_range(breguet_model, steady_refs, m1):
    r = _mission(breguet_model, objective="max_range", fuel=M0 - m1)
    R = steady_refs["E0"] / (C_P * G) * math.log(M0 / m1)
    # docs/ocp.md: measured 2.5e-12 relative (the error estimate only bounds it by
    # N mesh_tol ~ 1e-6); asserted at 10x the measured error (docs/testing.md)
    assert r.range_m == pytest.approx(R, rel=3e-11)
    # speed for maximum W/T at every breakpoint: V*(m) = V*(m0) sqrt(m/m0). The range is
    # flat in V at the optimum (second order), so the speed is fixed only to about
    # sqrt(1e-10) = 1e-5 relative by the optimality tolerance (measured <= 7e-8)
    H_ = r.histories
    np.testing.assert_allclose(H_["V"], steady_refs["VE0"] * np.sqrt(H_["mass"] / M0),
                               rtol=7e-7)
    assert r.fuel_kg == pytest.approx(M0 - m1, rel=1e-12)


def test_breguet_propeller_endurance(breguet_model, steady_refs):
    r = _mission(breguet_model, objective="max_endurance")
    t = 2 * M0**1.5 / (C_P * steady_refs["P0"]) * (M1**-0.5 - M0**-0.5)
    assert r.endurance_s == pytest.approx(t, rel=6e-11)  # measured 6.2e-12
    # minimum-power speed, scaling with sqrt(m)
    H_ = r.histories
    np.testing.assert_allclose(H_["V"], steady_refs["VP0"] * np.sqrt(H_["mass"] / M0),
                               rtol=7e-7)
    # and it is 3^(-1/4) of the max-L/D speed only for a parabolic polar with T = D: here
    # it is merely slower
    assert steady_refs["VP0"] < steady_refs["VE0"]


def test_breguet_jet_endurance(breguet_model, steady_refs):
    r = _mission(breguet_model, objective="max_endurance", fuel_model="sfc_thrust", sfc=C_T)
    t = steady_refs["E0"] / (C_T * G) * math.log(M0 / M1)
    assert r.endurance_s == pytest.approx(t, rel=3e-11)  # measured 2.5e-12


def test_min_fuel_inverts_breguet(breguet_model, steady_refs):
    # fuel for a given distance: m1 = m0 exp(-R c g / E*)
    R = 1.5e6
    r = _mission(breguet_model, objective="min_fuel", distance=R, fuel=M0 - 8.5)
    fuel = M0 * (1 - math.exp(-R * C_P * G / steady_refs["E0"]))
    assert r.fuel_kg == pytest.approx(fuel, rel=1e-10)  # measured 1.0e-11
    assert r.range_m == pytest.approx(R, rel=1e-12)


def test_time_clock_agrees_with_fuel_clock(breguet_model):
    # a second transcription of the same problem: free final time instead of the fuel as
    # the independent variable
    a = _mission(breguet_model, objective="max_range")
    b = _mission(breguet_model, objective="max_range", independent="time")
    assert b.clock == "time"
    assert b.range_m == pytest.approx(a.range_m, rel=3e-11)  # measured 2.6e-12
    assert b.endurance_s == pytest.approx(a.endurance_s, rel=1e-5)


@pytest.fixture(scope="module")
def engine_model():
    return load_model("aerosonde-adaptive", propulsion="engine")


def test_mesh_refinement_converges(engine_model):
    # the real engine tables, zero flap, 2 kg of fuel, from a deliberately coarse mesh
    prob = Mission(fuel_model="engine", flap="zero", fuel=5.0, reserve=3.0,
                   elevator_sign="negative", intervals=2, degree=2, mesh_tol=1e-6)
    r = solve_mission(prob, engine_model)
    assert r.status == "converged", r.message
    ref = r.refinements
    assert len(ref) >= 3  # refined at least twice
    assert ref[-1]["max_error"] <= 1e-6 < ref[0]["max_error"]
    assert ref[-1]["intervals"] > ref[0]["intervals"]
    # the objective changes by less than the tolerance on the last refinement
    change = abs(ref[-1]["objective"] - ref[-2]["objective"]) / abs(ref[-1]["objective"])
    assert change < 1e-6
    d = r.to_dict()
    assert d["last_refinement_relative_change"] == pytest.approx(change)
    # the answer against an independent integral: at constant altitude the quasi-steady
    # optimum flies at every mass the steady trim that maximises V / fuel flow, so
    # R = int max_V V / mdot_f(V, m) dm (trims by Newton, a scalar search per mass,
    # Simpson's rule over 17 masses). Tolerance from the two error estimates: the mesh's
    # (the last refinement's change bounds the error of the coarser mesh, so of the finer
    # one) plus the quadrature's (17 against 9 masses). Measured: 4.0e-8 relative, within
    # 4.6e-7 (the mesh 4.6e-8, the quadrature 4.2e-7); 33 masses: 2.5e-8.
    m0, m1 = r.histories["mass"][0], r.histories["mass"][-1]

    def cost(V, mass):
        t = trim(engine_model, V, 200.0, mass=mass, flap=0.0, raise_on_failure=False)
        return -V / t.outputs["fuel_flow"] if t.ok else 1e3

    masses = np.linspace(m1, m0, 17)
    best = -np.array([minimize_scalar(cost, bounds=(15.0, 40.0), args=(mm,),
                                      method="bounded", options={"xatol": 1e-7}).fun
                      for mm in masses])
    R17, R9 = simpson(best, x=masses), simpson(best[::2], x=masses[::2])
    tol = change + abs(R17 - R9) / R17
    assert tol < 1e-6
    assert r.range_m == pytest.approx(R17, rel=tol)
    assert d["status"] == "converged" and d["ok"]


@pytest.mark.parametrize("mass, fuel, name", [
    (M0, M0 - M1, "aerosonde-adaptive"), (9.5, 1.0, "aerosonde-adaptive-eq28")])
def test_steady_parts_match_flap_schedule(mass, fuel, name):
    # constant-SFC power model: at each point the optimum minimises the thrust at its
    # speed and mass, which is what flap_schedule(objective="thrust") computes (issue 5's
    # NLP, both elevator branches). With the thesis-faithful Eq. 2.8 variant, light
    # (9.5 -> 8.5 kg), the trim elevator changes sign during the mission, which exercises
    # the point-by-point combination of the elevator branches
    m = load_model(name, propulsion="thrust")
    r = solve_mission(Mission(fuel_model="sfc_power", sfc=C_P, flap="free", mass=mass,
                              fuel=fuel, elevator_sign="best", intervals=8), m)
    assert r.status == "converged", r.message
    Hh = r.histories
    idx = np.linspace(0, len(r.sigma) - 1, 6).astype(int)
    s = flap_schedule(m, Hh["V"][idx], H, mass=Hh["mass"][idx], objective="thrust", scan=0)
    assert s.ok  # every point converged
    # both are KKT points to 1e-8..1e-10; the thrust is first-order insensitive to the flap
    # at an interior optimum, so the flap agrees to ~1e-4 rad, the thrust to 1e-6
    np.testing.assert_allclose(Hh["thrust"][idx], s.value, rtol=1e-6)
    np.testing.assert_allclose(Hh["flap"][idx], s.flap, atol=2e-4)
    np.testing.assert_allclose(Hh["elevator"][idx], s.elevator, atol=1e-5)
    if mass < 10:  # the optimal elevator changes sign along this mission: the branches
        # were combined point by point (neither one-sign branch matches the schedule)
        assert np.any(s.elevator > 1e-4) and np.any(s.elevator < -1e-4)
        assert "combined converged" in r.message


def test_free_altitude_band(engine_model):
    # a band containing the constant altitude: the optimum cannot be worse than holding it
    base = {"fuel_model": "engine", "flap": "zero", "fuel": 5.0, "reserve": 4.0,
                "elevator_sign": "negative", "intervals": 8}
    const = solve_mission(Mission(**base), engine_model)
    band = solve_mission(Mission(**base, altitude_min=100.0, altitude_max=400.0,
                                 independent="fuel"), engine_model)
    assert const.status == band.status == "converged", band.message
    h = band.histories["h"]
    assert np.all(h >= 100.0 - 1e-6) and np.all(h <= 400.0 + 1e-6)
    assert band.range_m >= const.range_m * (1 - 1e-7)


def test_invalid_inputs():
    with pytest.raises(InputError, match="objective"):
        Mission(objective="max_speed").validate()
    with pytest.raises(InputError, match="distance"):
        Mission(objective="min_fuel").validate()
    with pytest.raises(InputError, match="independent"):
        Mission(objective="max_range", independent="distance").validate()
    with pytest.raises(InputError, match="altitude_min"):
        Mission(altitude_min=100.0).validate()
    with pytest.raises(InputError, match="tanks hold"):
        solve_mission(problem_with_model(Mission(fuel=9.0)))
    # the analysis takes a Model: a name is resolved by trimopt.io, never by solve_mission
    with pytest.raises(InputError, match="is a name"):
        solve_mission(Mission(fuel=1.0))


@pytest.mark.parametrize("name, ok, bad", [("intervals", (1, 5000), (0, 5001, 8.0)),
                                            ("degree", (1, 9), (0, 10, 3.0)),
                                            ("max_refinements", (0, 20), (-1, 21, 2.0))])
def test_integer_options_are_refused_outside_their_ranges(name, ok, bad):
    """intervals in [1, 5000], degree in [1, 9], max_refinements in [0, 20], integers:
    both ends are accepted; one past either end, or a float, is refused naming the
    option, its value and the range."""
    for v in ok:
        Mission(**{name: v}).validate()
    for v in bad:
        with pytest.raises(InputError, match=rf"{name} = {v!r} is not allowed: must be an "
                                             r"integer in \["):
            Mission(**{name: v}).validate()


def test_describe_names_the_fuel_or_the_distance():
    assert "(fuel full tanks)" in Mission().describe()
    assert "(fuel 2.5 kg, reserve 0.5 kg)" in Mission(fuel=2.5, reserve=0.5).describe()
    assert Mission(objective="min_fuel", distance=50e3).describe().startswith(
        "min_fuel (50 km) at ")


def _write(tmp_path, body, name="m.toml", condition=""):
    p = tmp_path / name
    p.write_text('[problem]\nkind = "mission"\nname = "t"\ndescription = "t"\n\n'
                 '[model]\nname = "aerosonde-adaptive"\n\n'
                 + (f"[condition]\n{condition}\n" if condition else "")
                 + "[mission]\n" + body)
    return p


def test_problem_file_errors(tmp_path):
    with pytest.raises(ProblemFileError, match="speed"):
        read_mission_problem(_write(tmp_path, "speed = 3\n"))
    with pytest.raises(ProblemFileError, match="objective"):
        read_mission_problem(_write(tmp_path, 'objective = "max_speed"\n'))
    with pytest.raises(ProblemFileError, match="fuel_kg"):
        read_mission_problem(_write(tmp_path, 'fuel_kg = "a lot"\n'))
    with pytest.raises(ProblemFileError, match="sfc_kg_J"):
        read_mission_problem(_write(tmp_path, 'fuel_model = "sfc_power"\nsfc_kg_N_s = 1e-5\n'))
    with pytest.raises(ProblemFileError, match="propulsion"):
        read_mission_problem(_propulsion_file(tmp_path))
    pf = read_mission_problem(_write(tmp_path, 'fuel_model = "sfc_power"\nsfc_kg_J = 3e-7\n'
                                     'objective = "min_fuel"\ndistance_km = 250.0\n'
                                     'flap = "compare"\n', condition="altitude_m = 500.0"))
    p = pf.problem
    assert p.sfc == 3e-7 and p.distance == 250e3 and p.clock == "distance"
    assert p.altitude == 500.0 and pf.flap_modes == ("free", "zero", "law")


def _propulsion_file(tmp_path):
    p = tmp_path / "prop.toml"
    p.write_text('[problem]\nkind = "mission"\nname = "t"\ndescription = "t"\n\n'
                 '[model]\nname = "aerosonde-adaptive"\npropulsion = "engine"\n\n'
                 '[mission]\nfuel_model = "sfc_power"\n')
    return p


def test_cli_mission_json(tmp_path, capsys):
    from trimopt.cli import main

    p = _write(tmp_path, 'fuel_model = "sfc_power"\nsfc_kg_J = 2.5e-7\n'
               'flap = "compare"\nelevator_sign = "best"\nfuel_kg = 1.0\n')
    rc = main(["ocp", str(p), "--json", "--out", str(tmp_path / "out")])
    out = json.loads(capsys.readouterr().out)
    assert rc == 0
    assert out["status"] == "converged"
    for k in ("range_km", "endurance_h", "fuel_kg"):
        assert out[k] > 0
    assert set(out["runs"]) == {"free", "zero", "law"}
    assert out["runs"]["zero"]["range_km"] > 0
    b = out["benefit_of_free_flap"]["zero"]
    assert b["range_km"] == pytest.approx(out["range_km"] - out["runs"]["zero"]["range_km"])
    assert (tmp_path / "out" / "mission_free.csv").exists()
    assert (tmp_path / "out" / "mission.png").exists()


def test_cli_bad_file_one_line(tmp_path, capsys):
    from trimopt.cli import main

    rc = main(["ocp", str(_write(tmp_path, "nonsense = 1\n"))])
    err = capsys.readouterr().err
    assert rc == 2
    assert "nonsense" in err and len(err.strip().splitlines()) == 1


def test_fixed_schedule_mode(breguet_model):
    # a fixed schedule that is zero at every speed is the zero-flap mission (another code
    # path: the flap is a spline of the speed instead of a constant)
    a = _mission(breguet_model, objective="max_range")
    V = (8.0, 15.0, 20.0, 30.0, 50.0)
    b = _mission(breguet_model, objective="max_range", flap="schedule", schedule_speeds=V,
                 schedule_flap=(0.0,) * len(V))
    assert b.range_m == pytest.approx(a.range_m, rel=1e-9)
    # a schedule of +2 deg is a fixed-flap configuration: no better than the free flap
    c = _mission(breguet_model, objective="max_range", flap="schedule", schedule_speeds=V,
                 schedule_flap=(math.radians(2.0),) * len(V))
    free = _mission(breguet_model, objective="max_range", flap="free")
    assert c.range_m != pytest.approx(a.range_m, rel=1e-6)
    np.testing.assert_allclose(c.histories["flap"], math.radians(2.0), atol=1e-12)
    assert free.range_m >= max(a.range_m, c.range_m) * (1 - 1e-9)


def test_steady_parts_match_fuel_schedule_engine(engine_model):
    # the same with the AeroSim engine: at its speed and mass each point minimises the fuel
    # flow, i.e. flap_schedule(objective="fuel") of issue 5
    r = solve_mission(Mission(fuel_model="engine", flap="free", fuel=5.0, reserve=4.5,
                              elevator_sign="best", intervals=6), engine_model)
    assert r.status == "converged", r.message
    Hh = r.histories
    idx = np.linspace(0, len(r.sigma) - 1, 5).astype(int)
    s = flap_schedule(engine_model, Hh["V"][idx], H, mass=Hh["mass"][idx], objective="fuel",
                      scan=0)
    assert s.ok
    # here each optimum is a vertex (with the physical polar the elevator's |delta| kink,
    # "elevator=0", or the flap's bound), so the flap is pinned and the fuel flow
    # (measured 3e-9) and the trim elevator carry the check
    assert all(("elevator=0" in a) or ("flap:upper" in a) for a in s.active), s.active
    np.testing.assert_allclose(Hh["fuel_flow"][idx], s.value, rtol=1e-6)
    np.testing.assert_allclose(Hh["flap"][idx], s.flap, atol=2e-4)
    np.testing.assert_allclose(Hh["elevator"][idx], s.elevator, atol=1e-6)


@pytest.mark.parametrize("objective", ["max_range", "max_endurance"])
def test_engine_zero_flap_is_the_integral_of_the_best_steady_point(engine_model, objective):
    # the real engine tables, zero flap, full tanks at constant altitude: the quasi-steady
    # optimum flies, at every mass, the steady trim that maximises V / fuel flow (range) or
    # minimises the fuel flow (endurance), so R = int max_V V/ff dm and t = int 1/min_V ff
    # dm. Reference: steady trims (Newton on the full model, infeasible where the
    # elevator bound is exceeded) maximised by a scalar search at 11 masses, integrated by
    # Simpson's rule (its error here: 1.5e-6 for the range, 2.6e-6 for the endurance,
    # measured against 21 masses, which agree with the OCP to 1.3e-7 and 9e-8)
    from scipy.integrate import simpson

    def cost(V, mass):
        t = trim(engine_model, V, H, mass=mass, flap=0.0, raise_on_failure=False)
        if not t.ok:
            return 1e3 + (30.0 - V)  # beyond the elevator bound: push towards higher speed
        ff = t.outputs["fuel_flow"]
        return -V / ff if objective == "max_range" else ff

    masses = np.linspace(8.5, 13.5, 11)
    best = np.array([minimize_scalar(cost, bounds=(15.0, 25.0), args=(mm,), method="bounded",
                                     options={"xatol": 1e-7}).fun for mm in masses])
    ref = simpson(-best if objective == "max_range" else 1.0 / best, x=masses)
    r = solve_mission(Mission(fuel_model="engine", flap="zero", objective=objective,
                              elevator_sign="negative"), engine_model)
    assert r.status == "converged", r.message
    value = r.range_m if objective == "max_range" else r.endurance_s
    assert value == pytest.approx(ref, rel=2e-5)


def test_benefit_percentages_are_relative_to_the_reference():
    """The mission benefit of a candidate over a reference: differences in km, h and kg,
    and percentages of the reference's own range, endurance and fuel (fuel saved is
    positive)."""
    from types import SimpleNamespace

    from trimopt.optimal.flap_benefit import _benefit

    ref = SimpleNamespace(range_m=200e3, endurance_s=7200.0, fuel_kg=2.0)
    cand = SimpleNamespace(range_m=205e3, endurance_s=7560.0, fuel_kg=1.9)
    b = _benefit(cand, ref)
    assert b["range_km"] == pytest.approx(5.0, rel=1e-12)
    assert b["range_pct"] == pytest.approx(2.5, rel=1e-12)
    assert b["endurance_h"] == pytest.approx(0.1, rel=1e-12)
    assert b["endurance_pct"] == pytest.approx(5.0, rel=1e-12)
    assert b["fuel_kg"] == pytest.approx(0.1, rel=1e-12)
    assert b["fuel_pct"] == pytest.approx(5.0, rel=1e-12)


def test_history_saving_breakdown_of_constant_polars_and_without_parts():
    """Two trajectories flown at constant drag parts: the mean part D_k = drag CD_k / CD
    whatever the weighting; reference 20 N at CD 0.040 = 0.020 induced + 0.012 profile +
    0.005 trim + 0.003 other, candidate 18 N at CD 0.036 = 0.016 + 0.013 + 0.004 + 0.003:
    savings 2.0, -0.5, 0.5, 0.0 N (2.0 N = 10 % in total). Without drag parts (or on a
    trajectory of zero length) on either side there is no breakdown."""
    from trimopt.optimal.flap_benefit import history_saving_breakdown

    x = np.linspace(0.0, 5e4, 7)

    def hist(drag, parts):
        h = {"x": x, "drag": np.full(7, drag), "CD": np.full(7, sum(parts))}
        h.update({k: np.full(7, v) for k, v in zip(
            ("CD_induced", "CD_profile", "CD_trim", "CD_other"), parts)})
        return h

    ref, cand = hist(20.0, (0.020, 0.012, 0.005, 0.003)), hist(18.0, (0.016, 0.013, 0.004,
                                                                       0.003))
    s = history_saving_breakdown(ref, cand)
    expect = {"induced": 2.0, "profile": -0.5, "trim": 0.5, "other": 0.0, "total": 2.0}
    for k, v in expect.items():
        assert s["N"][k] == pytest.approx(v, abs=1e-12), k
        assert s["pct"][k] == pytest.approx(5 * v, abs=1e-10), k
    assert s["mean_drag_N"] == pytest.approx({"reference": 20.0, "candidate": 18.0})
    assert s["averaged_over"] == "distance"
    bare = {k: v for k, v in cand.items() if k != "CD_trim"}
    still = dict(cand, x=np.zeros(7))
    for a, b in ((ref, bare), (bare, ref), (ref, still), (still, ref)):
        assert history_saving_breakdown(a, b) is None

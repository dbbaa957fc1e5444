"""The closed loop on the 6-DOF plant: the longitudinal scenarios unchanged, the thesis's
third controller (heading/bank hold on the aileron, yaw damper or sideslip hold on the
rudder), and the lateral Dryden gusts (MIL-F-8785C v- and p-gust)."""

import math

import numpy as np
import pytest
from scipy.integrate import quad

from trimopt import InputError, load_model, trim
from trimopt.closed_loop.batch import simulate_batch
from trimopt.closed_loop.simulation import simulate
from trimopt.closed_loop.turbulence import (
    discrete_lateral_gust,
    dryden_parameters,
    lateral_noise,
    p_gust_sigma,
    white_noise,
)

G0 = 9.80665


@pytest.fixture(scope="module")
def lon():
    return load_model("aerosonde-adaptive", propulsion="engine")


@pytest.fixture(scope="module")
def six():
    return load_model("aerosonde-adaptive", propulsion="engine", dynamics="six_dof")


@pytest.mark.parametrize("turbulence", [None, "moderate"])
def test_longitudinal_scenario_on_the_six_dof_plant_is_unchanged(lon, six, turbulence):
    """Speed and altitude steps with the Eq. 4.1 flap law (and longitudinal turbulence):
    the 6-DOF plant flies the longitudinal histories. Its f equals the longitudinal f
    to ~1e-15 in the symmetric subspace; 6000 RK4 ticks keep the histories within 1e-11
    relative, and the lateral states stay exactly zero."""
    kw = dict(duration=60.0, speed_commands=[(10.0, 27.0)],
              altitude_commands=[(20.0, 220.0)], turbulence=turbulence, seed=4)
    a = simulate(lon, 25.0, 200.0, **kw)
    b = simulate(six, 25.0, 200.0, **kw)
    assert a.status == b.status == "converged"
    for k in ("V", "alpha", "q", "theta", "h", "elevator", "flap", "throttle", "CL",
              "CL_avg", "mass", "thrust", "u_gust", "w_gust"):
        np.testing.assert_allclose(b.columns[k], a.columns[k], rtol=1e-11, atol=1e-12,
                                   err_msg=k)
    for k in ("beta", "p", "r", "phi", "psi", "y", "aileron", "rudder"):
        assert np.all(b.columns[k] == 0.0), k
    assert b.table_columns()["phi_deg"].shape == b.columns["t"].shape


def test_heading_hold_turns_the_short_way_within_the_bank_limit(six):
    """A heading change to 350 deg from 0 turns left by 10 deg; a 90 deg change banks at
    the limit and settles on the command, the sideslip washed out (yaw damper)."""
    left = simulate(six, 25.0, 200.0, duration=40.0, flap_law="off",
                    heading_commands=[(2.0, math.radians(350.0))])
    c = left.columns
    assert c["phi"].min() < -math.radians(3.0) and c["phi"].max() < 1e-3
    assert math.degrees(c["psi"][-1]) == pytest.approx(-10.0, abs=0.1)
    big = simulate(six, 25.0, 200.0, duration=60.0, flap_law="off",
                   heading_commands=[(2.0, math.radians(90.0))])
    c = big.columns
    lim = big.settings.bank_limit
    assert c["phi_cmd"].max() == pytest.approx(lim, abs=1e-12)  # the command is limited
    assert c["phi"].max() < lim + math.radians(2.0)
    assert math.degrees(c["psi"][-1]) == pytest.approx(90.0, abs=0.1)
    # the roll-in with the aileron at -15 deg yaws adversely (about 5 deg of sideslip),
    # which the yaw damper removes once the bank is reached
    assert np.max(np.abs(c["beta"])) < math.radians(6.0)
    assert np.max(np.abs(c["beta"][c["t"] > 30.0])) < math.radians(0.1)
    assert big.gains["heading"] == pytest.approx(0.3 * 25.0 / G0, rel=1e-12)


def test_bank_hold_settles_in_the_steady_turn_the_trim_gives(six):
    """Bank hold at 20 deg with the yaw damper: after 120 s the loop flies a steady turn;
    the 6-DOF trim at its final speed, altitude, bank and sideslip has the same yaw rate
    (to 5e-4), aileron (1e-4 rad) and rudder (the washout returns it to trim, 1e-4 rad)."""
    b = simulate(six, 25.0, 200.0, duration=120.0, flap_law="off", lateral="bank",
                 bank_commands=[(5.0, math.radians(20.0))])
    c = {k: v[-1] for k, v in b.columns.items()}
    assert math.degrees(c["phi"]) == pytest.approx(20.0, abs=0.01)
    r = trim(six, c["V"], c["h"], bank=c["phi"], sideslip=c["beta"], flap=0.0,
             mass=c["mass"])
    assert c["r"] == pytest.approx(r.states["r"], rel=5e-4)
    assert c["aileron"] == pytest.approx(r.inputs["aileron"], abs=1e-4)
    assert c["rudder"] == pytest.approx(r.inputs["rudder"], abs=1e-4)


def test_lateral_dryden_filters():
    """The p-gust variance is the MIL-F-8785C spectrum integrated over the spatial
    frequency (numerically, independent of the closed form); the discrete filters hold
    sigma_v = sigma_u and sigma_p; a long sample has those deviations."""
    p = dryden_parameters("moderate", 200.0)
    b = 2.8956
    spec = quad(lambda W: p.sigma_w**2 / p.L_w * 0.8 * (math.pi * p.L_w / (4 * b)) ** (1 / 3)
                / (1 + (4 * b * W / math.pi) ** 2), 0, np.inf)[0]
    assert p_gust_sigma(p.sigma_w, p.L_w, b) ** 2 == pytest.approx(spec, rel=1e-8)
    g = discrete_lateral_gust("moderate", 200.0, 25.0, 0.01, b)
    np.testing.assert_allclose(g.stationary_std(), [p.sigma_u, g.sigma_p], rtol=1e-10)
    n = 400_000
    w = lateral_noise(7, n)
    x = np.zeros(3)
    out = np.empty((2, n))
    for k in range(n):
        out[:, k] = g.C @ x
        x = g.A @ x + g.B @ w[:, k]
    # sample deviations: the v filter's time constant L_v/V ~ 12 s leaves ~160
    # independent samples in 3800 s (5.6 % standard error of sigma: 15 % is 2.7 of
    # them); the p filter's 4 b/(pi V) = 0.15 s leaves ~13,000 (0.6 %: 3 %)
    sd = out[:, 20_000:].std(axis=1)
    assert sd[0] == pytest.approx(p.sigma_u, rel=0.15)
    assert sd[1] == pytest.approx(g.sigma_p, rel=0.03)
    # its own stream: the longitudinal noise of a seed does not change
    assert not np.allclose(lateral_noise(7, 10), white_noise(7, 10))


def test_lateral_gust_case_on_the_batch_machinery(six):
    """Seeds of the lateral gust case mapped in one call give the single runs' numbers;
    the yaw damper and the sideslip hold both reduce the sideslip against the rudder held
    (same seeds)."""
    kw = dict(duration=60.0, lateral_turbulence="moderate", flap_law="off")
    batch = simulate_batch(six, 25.0, 200.0, [1, 2, 3], **kw)
    assert list(batch.status) == ["converged"] * 3
    one = simulate(six, 25.0, 200.0, seed=2, **kw)
    assert batch.sideslip_std[1] == pytest.approx(np.std(one.columns["beta"]), rel=1e-12)
    assert batch.bank_std[1] == pytest.approx(np.std(one.columns["phi"]), rel=1e-12)
    assert np.std(one.columns["p_gust"]) > 0.05  # the p-gust acts
    held = simulate_batch(six, 25.0, 200.0, [1, 2, 3], rudder="off", **kw)
    slip = simulate_batch(six, 25.0, 200.0, [1, 2, 3], rudder="sideslip", **kw)
    assert np.all(batch.sideslip_std < held.sideslip_std)
    assert np.all(slip.sideslip_std < held.sideslip_std)
    assert "sideslip_std_rad" in batch.to_dataframe().columns


def test_lateral_inputs_refused(lon, six):
    with pytest.raises(InputError, match="6-DOF"):
        simulate(lon, 25.0, 200.0, duration=5.0, heading_commands=[(1.0, 0.5)])
    with pytest.raises(InputError, match="6-DOF"):
        simulate(lon, 25.0, 200.0, duration=5.0, lateral_turbulence="light")
    with pytest.raises(InputError, match="lateral loop 'roll'"):
        simulate(six, 25.0, 200.0, duration=5.0, lateral="roll")
    with pytest.raises(InputError, match="lateral = 'bank'"):
        simulate(six, 25.0, 200.0, duration=5.0, bank_commands=[(1.0, 0.2)])
    with pytest.raises(InputError, match="bank_limit"):
        simulate(six, 25.0, 200.0, duration=5.0, bank_limit=2.0)


def test_thesis_scenario_file_on_the_six_dof_plant():
    """A thesis scenario file (Fig. 4.9, flap on at 120 s, speed step at 200 s) run on the
    6-DOF plant gives the longitudinal plant's histories (1e-11)."""
    from trimopt.closed_loop.scenarios import run_scenario
    from trimopt.io.problems.closed_loop import read_scenario

    runs = []
    for dyn in (None, "six_dof"):
        sc = read_scenario("closed_loop_speed_command", case="1 Hz flap actuation",
                           dynamics=dyn)
        runs.append(run_scenario(sc, overrides={"duration_s": 250.0})[0][1])
    a, b = runs
    assert "phi" not in a.columns and "phi" in b.columns
    for k in ("V", "h", "alpha", "elevator", "flap", "throttle", "CL_avg", "mass"):
        np.testing.assert_allclose(b.columns[k], a.columns[k], rtol=1e-11, atol=1e-12,
                                   err_msg=k)


def test_lateral_problem_file_and_cli(capsys):
    from trimopt.cli import main
    from trimopt.closed_loop.scenarios import run_scenario
    from trimopt.io.problems.closed_loop import read_scenario

    sc = read_scenario("closed_loop_lateral")
    assert "phi" in sc.model.states and len(sc.cases) == 4
    res = run_scenario(sc, overrides={"duration_s": 30.0})
    assert all(r.status == "converged" for _, r in res)
    gusty, calm = res[0][1], res[3][1]
    assert np.std(gusty.columns["v_gust"]) > 0.3 and np.all(calm.columns["v_gust"] == 0)
    assert calm.columns["lateral_cmd"][-1] == pytest.approx(math.radians(90.0))
    rc = main(["simulate", "--model", "aerosonde-adaptive", "--dynamics", "six_dof",
               "--heading-command", "30@2", "--duration", "25", "--json"])
    assert rc == 0
    import json

    d = json.loads(capsys.readouterr().out)
    assert d["final"]["heading_deg"] == pytest.approx(30.0, abs=0.5)
    assert set(d["lateral_gains"]) == {"bank", "heading", "yaw_damper", "sideslip"}
    rc = main(["simulate", "--model", "aerosonde-adaptive", "--heading-command", "30@2",
               "--duration", "5"])
    assert rc == 2 and "6-DOF" in capsys.readouterr().err


def test_heading_hold_on_an_imported_jsbsim_aircraft():
    """The c172x in 6-DOF (JSBSim's own aileron and rudder signs): the gains designed on
    its lateral linear model turn it onto a 20 deg heading; the p-gust, which needs the
    AeroSim derivatives, is refused by name."""
    pytest.importorskip("jsbsim")
    m = load_model("jsbsim:c172x", dynamics="six_dof")
    r = simulate(m, 50.0, 1500.0, duration=40.0, flap_law="off",
                 heading_commands=[(2.0, math.radians(20.0))])
    assert r.status == "converged"
    assert math.degrees(r.columns["psi"][-1]) == pytest.approx(20.0, abs=0.2)
    assert r.columns["phi"].max() < r.settings.bank_limit + math.radians(2.0)
    with pytest.raises(InputError, match="AeroSim lateral derivatives"):
        simulate(m, 50.0, 1500.0, duration=5.0, flap_law="off", lateral_turbulence="light")


def test_given_lateral_gains_are_kept_and_a_missing_one_is_designed(six):
    """Bank, yaw-damper and sideslip gains given, the heading gain left out: the three
    are flown as given and the heading gain is designed, k_psi = 0.3 V/g0 (a coordinated
    turn's heading error decays at 0.3 1/s; trimopt.closed_loop.gains.lateral_gains)."""
    given = {"bank": (0.8, 0.08, 0.0), "yaw_damper": 0.15, "sideslip": (1.2, 0.6, 0.0)}
    r = simulate(six, 25.0, 200.0, duration=0.5, flap_law="off",
                 bank_gains=given["bank"], yaw_damper_gain=given["yaw_damper"],
                 sideslip_gains=given["sideslip"])
    assert r.status == "converged", r.message
    assert r.gains["heading"] == pytest.approx(0.3 * 25.0 / G0, rel=1e-12)
    for k, v in given.items():
        assert r.gains[k] == v, k

"""Closed loop: blocks against closed forms, the loop against trim, CVODES and the thesis's
qualitative results, Dryden filters against their variances, gains, CLI."""

from __future__ import annotations

import json
import math
import subprocess
import sys

import numpy as np
import pytest
from scipy.optimize import brentq

from trimopt import load_model
from trimopt.closed_loop import blocks as bk
from trimopt.closed_loop.flap_law_trim import trim_law
from trimopt.closed_loop.simulation import optimal_schedule, simulate, simulate_batch
from trimopt.closed_loop.turbulence import discrete_gust, dryden_parameters
from trimopt.errors import InputError
from trimopt.optimal.schedule import law_constants
from trimopt.steady.trimming import trim

DEG = math.pi / 180
T = np.arange(0.0, 2.0, 0.01)


@pytest.fixture(scope="module")
def eng():
    return load_model("aerosonde-adaptive", propulsion="engine")


# ----------------------------------------------------------------------------- blocks
def test_pid_step_closed_form():
    """Unit error step, no saturation: u_k = kp + ki ts k (forward-Euler integral)."""
    kp, ki, ts = 2.0, 0.7, 0.01
    y = bk.pid(kp, ki, 0.0, ts).run(np.vstack([np.ones_like(T), 0 * T, 0 * T]), T)[0]
    k = np.arange(T.size)
    np.testing.assert_allclose(y, kp + ki * ts * k, rtol=0, atol=1e-12)


def test_pid_derivative_on_measurement_closed_form():
    """Measurement ramp y = c t: D_k = -kd c (1 - a^k), a = tf/(tf+ts) (backward Euler of
    kd s/(tf s + 1) on -y); a reference step gives no derivative kick."""
    kd, tf, ts, c = 0.3, 0.05, 0.01, 2.0
    blk = bk.pid(1e-12, 0.0, kd, ts, tf=tf)
    y = blk.run(np.vstack([0 * T, c * T, 0 * T]), T)[0]
    a = tf / (tf + ts)
    k = np.arange(T.size)
    np.testing.assert_allclose(y, -kd * c * (1 - a**k), atol=1e-10)
    step = blk.run(np.vstack([np.ones_like(T), 0 * T, 0 * T]), T)[0]
    assert np.max(np.abs(step)) < 1e-10  # only the (tiny) kp acts on the reference


def test_pid_back_calculation_anti_windup_closed_form():
    """Saturated at u_max: I_{k+1} = I_k + ts (ki e + kb (u_max - kp e - I_k)), so
    I_k = I* + (1 - ts kb)^k (I_0 - I*), I* = u_max - kp e + ki e/kb; without
    anti-windup (kb = 0) the integral keeps growing as ki e ts k."""
    kp, ki, kb, ts, e, umax = 1.0, 2.0, 5.0, 0.01, 1.0, 0.5
    blk = bk.pid(kp, ki, 0.0, ts, u_max=umax, kb=kb)
    u = np.vstack([np.full(T.size, e), 0 * T, 0 * T])
    xs = blk.fn.mapaccum(T.size)(blk.x0, u, np.tile(blk.p0[:, None], T.size),
                                 np.ones((1, T.size)))[0]
    integ = np.r_[0.0, np.array(xs)[0, :-1]]  # integrator before each tick
    Istar = umax - kp * e + ki * e / kb
    k = np.arange(T.size)
    np.testing.assert_allclose(integ, Istar + (1 - ts * kb) ** k * (0 - Istar), atol=1e-12)
    assert np.all(blk.run(u, T)[0] == umax)
    wind = bk.pid(kp, ki, 0.0, ts, u_max=umax, kb=0.0)
    xw = wind.fn.mapaccum(T.size)(wind.x0, u, np.tile(wind.p0[:, None], T.size),
                                  np.ones((1, T.size)))[0]
    np.testing.assert_allclose(np.array(xw)[0], ki * e * ts * (k + 1), atol=1e-12)


@pytest.mark.parametrize("kp, ki, kd, kb", [
    (1.0, 2.0, 0.0, 2.0),                          # PI: Tt = Ti = kp/ki = 0.5 s
    (1.0, 2.0, 0.08, 1.0 / math.sqrt(0.5 * 0.08)),  # PID: Tt = sqrt(Ti Td) = 0.2 s
    (0.0, 2.0, 0.0, 0.0)])                         # integral only: no anti-windup
def test_pid_default_back_calculation_gain_closed_form(kp, ki, kd, kb):
    """The default tracking time (Astrom & Hagglund): saturated at u_max under a constant
    error, I_k = I* + (1 - ts kb)^k (I_0 - I*) with kb = 1/Tt (the closed form of the
    test above; the derivative term stays 0 at a constant measurement), and for kb = 0
    the integral grows as ki e ts k."""
    ts, e, umax = 0.01, 1.0, 0.5
    blk = bk.pid(kp, ki, kd, ts, u_max=umax)
    u = np.vstack([np.full(T.size, e), 0 * T, 0 * T])
    xs = blk.fn.mapaccum(T.size)(blk.x0, u, np.tile(blk.p0[:, None], T.size),
                                 np.ones((1, T.size)))[0]
    integ = np.r_[0.0, np.array(xs)[0, :-1]]
    k = np.arange(T.size)
    if kb:
        Istar = umax - kp * e + ki * e / kb
        np.testing.assert_allclose(integ, Istar * (1 - (1 - ts * kb) ** k), atol=1e-12)
    else:
        np.testing.assert_allclose(integ, ki * e * ts * k, atol=1e-12)


def test_proportional_hold_closed_form():
    """u = clip(ff + kp (r - y), lo, hi), stateless."""
    h = np.linspace(190.0, 210.0, T.size)
    y = bk.proportional(0.02, 0.01, u_min=0.0, u_max=1.0).run(
        np.vstack([np.full(T.size, 200.0), h, np.full(T.size, 0.88)]), T)[0]
    np.testing.assert_allclose(y, np.clip(0.88 + 0.02 * (200.0 - h), 0.0, 1.0), atol=1e-14)


def test_rate_limiter_saturation_and_hold():
    r, ts = 0.5, 0.01
    y = bk.rate_limiter(r, ts).run(np.ones((1, T.size)), T)[0]
    np.testing.assert_allclose(y, np.minimum(r * ts * (np.arange(T.size) + 1), 1.0),
                               atol=1e-12)
    s = bk.saturation(-0.2, 0.3).run(np.linspace(-1, 1, T.size)[None, :], T)[0]
    np.testing.assert_allclose(s, np.clip(np.linspace(-1, 1, T.size), -0.2, 0.3))
    sh = bk.sample_hold(0.5, offset=0.25).run(T[None, :], T)[0]
    expect = np.where(T < 0.25 - 1e-9, 0.0, 0.25 + 0.5 * np.floor((T - 0.25 + 1e-9) / 0.5))
    np.testing.assert_allclose(sh, expect, atol=1e-12)


def test_moving_average_closed_form():
    """Ramp u = t sampled every 0.1 s into a 1 s window (10 samples, prefilled 0): once
    full, the mean is the newest sample minus 4.5 samples; held between samples."""
    blk = bk.moving_average(1.0, 0.1)
    y = blk.run(T[None, :], T)[0]
    ti = np.floor(T / 0.1 + 1e-9) * 0.1  # last sample instant
    full = ti >= 0.9 - 1e-9
    np.testing.assert_allclose(y[full], ti[full] - 0.45, atol=1e-12)
    n = np.round(ti / 0.1).astype(int)
    np.testing.assert_allclose(y[~full], 0.1 * n[~full] * (n[~full] + 1) / 2 / 10,
                               atol=1e-12)


def test_enable_law_schedule_and_coupling_gain(eng):
    en = bk.enable_switch(1.0).run(np.vstack([0 * T, np.ones_like(T), T]), T)[0]
    assert np.all(en[T < 1 - 1e-9] == 0) and np.all(en[T >= 1 - 1e-9] == 1)
    law = bk.flap_law(0.23, 2.2).run(np.array([[0.5]]), np.array([0.0]))[0, 0]
    assert law == pytest.approx((0.5 - 0.23) / (2 * math.sin(2.2)), rel=1e-14)
    xs, ys = [0.2, 0.3, 0.5], [-0.1, 0.0, 0.2]
    s = np.linspace(0.1, 0.6, 11)
    np.testing.assert_allclose(bk.schedule_law(xs, ys).run(s[None, :], s)[0],
                               np.interp(s, xs, ys), atol=1e-14)
    # the coupling gain from the implicit-function theorem vs two trims (central
    # difference, O(h^2) ~ 1e-8 at h = 0.5 deg)
    k = bk.coupling_gain(eng, 30.0, 200.0, 11.0)
    h = 0.5 * DEG
    fd = (trim(eng, 30.0, 200.0, mass=11.0, flap=h).inputs["elevator"]
          - trim(eng, 30.0, 200.0, mass=11.0, flap=-h).inputs["elevator"]) / (2 * h)
    assert k == pytest.approx(fd, rel=1e-4)
    with pytest.raises(InputError):
        bk.rate_limiter(0.0, 0.01)


# ------------------------------------------------------------------ closed loop vs trim
@pytest.mark.parametrize("period", [1.0, 30.0])
def test_settles_to_the_law_trim_after_switch_on_and_speed_command(eng, period):
    """After switch-on (30 m/s) and after a speed command to 33 m/s the loop settles on
    the Eq. 4.1 trim (``trim --flap-deg law``) at the commanded speed and altitude and
    the mass at that time. Tolerances: the loop chases a trim that moves as fuel burns
    (-0.06 g/s), the integrators lag it; measured residuals are below a third of these."""
    r = simulate(eng, 30.0, 200.0, mass=11.0, duration=420.0, flap_on_at=10.0,
                 flap_period=period, speed_commands=[(180.0, 33.0)])
    assert r.status == "converged"
    for t_end, V in ((179.9, 30.0), (419.9, 33.0)):
        row = r.at(t_end)
        ref = trim_law(eng, V, 200.0, mass=row["mass"])
        assert row["flap"] == pytest.approx(ref.inputs["flap"], abs=0.05 * DEG)
        assert row["elevator"] == pytest.approx(ref.inputs["elevator"], abs=0.05 * DEG)
        assert row["throttle"] == pytest.approx(ref.inputs["throttle"], abs=1e-3)
        assert row["V"] == pytest.approx(V, abs=0.01)
        assert row["h"] == pytest.approx(200.0, abs=0.1)


def test_flap_law_alone_diverges_full_loop_does_not(eng):
    """Ch. 3.2: with elevator and throttle held the law feeds on its own CL and runs to
    the flap limit; with the airspeed and altitude loops it settles inside the limits."""
    alone = simulate(eng, 30.0, 200.0, mass=11.0, duration=200.0, flap_on_at=10.0,
                     coupling=False, speed_loop=False, altitude_loop=False)
    full = simulate(eng, 30.0, 200.0, mass=11.0, duration=200.0, flap_on_at=10.0,
                    coupling=False)
    hi = eng.bounds["flap"][1]
    assert alone.flap_limit_time is not None
    t_hi = alone.columns["t"][np.flatnonzero(alone.columns["flap"] >= hi - 1e-9)[0]]
    assert alone.status == "converged" and alone.message == (
        f"the flap reached its limit at t = {t_hi:.1f} s (the run stayed inside the "
        "model's range)")
    assert "limit" not in full.message
    assert alone.final["flap"] == pytest.approx(hi, abs=1e-12)
    assert abs(alone.final["V"] - 30.0) > 5.0  # speed lost to the flap's lift and drag
    assert full.flap_limit_time is None
    assert abs(full.final["flap"]) < 0.5 * hi


def test_coupling_lowers_peak_speed_deviation(eng):
    kw = dict(mass=11.0, duration=200.0, flap_on_at=120.0)
    dec = simulate(eng, 30.0, 200.0, coupling=False, **kw)
    cpl = simulate(eng, 30.0, 200.0, coupling=True, **kw)
    assert cpl.coupling_gain > 0 and dec.coupling_gain == 0
    assert cpl.peak_speed_deviation < 0.5 * dec.peak_speed_deviation


def test_optimal_schedule_burns_least_fuel(eng):
    """Same scenario (flap on at 120 s, 300 s): minimum-fuel schedule < zero flap < Eq. 4.1
    in this model. With the physical polar (docs/model.md) the law's +4.8 deg at 30 m/s
    moves the profile bucket away from the cruise CL (its centre is at CL 1.5 at zero
    flap, the cruise optimum is a slight reflex) and loads the elevator: 14.08 N against
    13.22 N; the schedule's -1.75 deg unloads the elevator: 12.91 N."""
    sched = optimal_schedule(eng, 200.0, 11.0)
    kw = dict(mass=11.0, duration=300.0, flap_on_at=120.0)
    fuel = {law: simulate(eng, 30.0, 200.0, flap_law=law, schedule=sched, **kw)
            for law in ("off", "eq41", "schedule")}
    assert fuel["schedule"].fuel_burned < fuel["off"].fuel_burned < fuel["eq41"].fuel_burned
    # the final drags from an independent computation: after 180 s with the flap on the
    # loop has settled into steady level flight, so its drag is the steady trim's (Newton
    # on the model, not the simulation) at the run's final speed, altitude, mass and flap:
    # measured 1.4e-7 N (zero flap), 5e-8 to 5.3e-7 N (Eq. 4.1) and 1.3e-7 N (the
    # schedule); asserted at about 10x
    for law, tol in (("off", 1.5e-6), ("eq41", 5e-6), ("schedule", 1.5e-6)):
        f = fuel[law].final
        ref = trim(eng, f["V"], f["h"], mass=f["mass"], flap=f["flap"])
        assert f["drag"] == pytest.approx(ref.outputs["drag"], abs=tol), law
    assert fuel["off"].final["flap"] == 0.0
    # and the Eq. 4.1 flap is the law's fixed point at that trim, flap = (CL(flap) -
    # CL_ideal0) / (2 sin theta_f), solved by a scalar root search: measured 2.0e-5 rad
    # (the law sees a 30 s average of CL, sampled and held)
    f = fuel["eq41"].final
    CL0, th = law_constants(eng)

    def g(d):
        CL = trim(eng, f["V"], f["h"], mass=f["mass"], flap=d).outputs["CL"]
        return d - (CL - CL0) / (2 * math.sin(th))

    d_star = brentq(g, -0.05, 0.15, xtol=1e-12)
    assert f["flap"] == pytest.approx(d_star, abs=2e-4)
    # REGRESSION LABEL: the numbers the docstring and docs/closed_loop.md quote are
    # trimopt's own output (split polar of the drag issue), frozen; their independent
    # check is the trim above
    assert fuel["eq41"].final["drag"] == pytest.approx(14.08, abs=0.01)
    assert fuel["off"].final["drag"] == pytest.approx(13.22, abs=0.01)
    assert fuel["schedule"].final["drag"] == pytest.approx(12.91, abs=0.01)


def test_fixed_step_matches_cvodes_reference(eng):
    """RK4 at the 100 Hz controller step vs CVODES (BDF, 1e-10) over each tick with the
    same discrete controllers: agreement to 1e-6 m/s (measured 2e-7, the reference's own
    tolerance level); Euler is first order (4 substeps: error / 4, within 10 %)."""
    kw = dict(mass=11.0, duration=30.0, flap_on_at=2.0, speed_commands=[(10.0, 31.0)])
    ref = simulate(eng, 30.0, 200.0, method="cvodes", **kw)
    rk4 = simulate(eng, 30.0, 200.0, method="rk4", **kw)
    err = {n: np.max(np.abs(rk4.columns[n] - ref.columns[n])) for n in ("V", "h", "alpha")}
    assert err["V"] < 1e-6 and err["h"] < 3e-6 and err["alpha"] < 1e-7
    e1, e4 = (np.max(np.abs(simulate(eng, 30.0, 200.0, method="euler", substeps=n,
                                     **kw).columns["V"] - ref.columns["V"])) for n in (1, 4))
    assert e1 / e4 == pytest.approx(4.0, rel=0.1)


def test_validity_stop_reports_diverged(eng):
    r = simulate(eng, 30.0, 200.0, mass=11.0, duration=60.0, flap_on_at=0.0,
                 speed_commands=[(5.0, 49.9)])
    assert r.status == "diverged" and "t = " in r.message
    assert all(np.isfinite(v).all() for v in r.columns.values())
    assert json.dumps(r.to_dict(), allow_nan=False)


# ------------------------------------------------------------------------- turbulence
def test_dryden_parameters_and_discrete_variance():
    """MIL-F-8785C at 200 m (656 ft), moderate: sigma_w = 0.1 * 30 kt; the exact
    discrete filters have stationary std sigma (Lyapunov) and the u filter's pole is
    exp(-V dt/L_u); a long seeded sample reproduces sigma within 6 % (about 4 standard
    errors of a std estimated from ~1000 correlation times)."""
    p = dryden_parameters("moderate", 200.0)
    h = 200.0 / 0.3048
    assert p.sigma_w == pytest.approx(0.1 * 30 * 0.514444, rel=1e-12)
    assert p.L_w == pytest.approx(200.0, rel=1e-12)
    assert p.sigma_u == pytest.approx(p.sigma_w / (0.177 + 0.000823 * h) ** 0.4, rel=1e-12)
    g = discrete_gust("moderate", 200.0, 30.0, 0.1)
    np.testing.assert_allclose(g.stationary_std(), [p.sigma_u, p.sigma_w], rtol=1e-10)
    assert g.A[0, 0] == pytest.approx(math.exp(-30.0 * 0.1 / p.L_u), rel=1e-12)
    rng = np.random.default_rng(3)
    n = 200_000
    x = np.zeros(3)
    out = np.empty((2, n))
    noise = rng.standard_normal((3, n))
    for k in range(n):
        out[:, k] = g.C @ x
        x = g.A @ x + g.B @ noise[:, k]
    np.testing.assert_allclose(out[:, 1000:].std(axis=1), [p.sigma_u, p.sigma_w], rtol=0.06)
    with pytest.raises(InputError):
        dryden_parameters("extreme", 200.0)


def test_turbulence_batch_is_seeded_and_matches_single_runs(eng):
    kw = dict(mass=11.0, duration=20.0, turbulence="light")
    b = simulate_batch(eng, 30.0, 200.0, [1, 2, 1], record_every=10, **kw)
    assert b.peak_speed_deviation[0] == b.peak_speed_deviation[2]
    assert b.peak_speed_deviation[0] != b.peak_speed_deviation[1]
    one = simulate(eng, 30.0, 200.0, seed=2, **kw)
    assert one.peak_speed_deviation == pytest.approx(b.peak_speed_deviation[1], rel=1e-12)
    assert one.fuel_burned == pytest.approx(b.fuel_burned[1], rel=1e-9)
    assert np.std(one.columns["w_gust"]) > 0.1


def test_gain_batch_matches_single_runs_with_those_gains(eng):
    # a Monte Carlo over gains maps the one run Function over parameter columns; each
    # run must be the run simulate() makes with a loop built with those gains (the PID's
    # anti-windup and filter constants worked out from them as by the block itself)
    # (the third set is too aggressive: the engine leaves its tables, in both)
    sets = [((0.01, 0.002, 0.05), (0.005, 0.0002, 0.0)),
            ((0.015, 0.0015, 0.02), (0.004, 0.0001, 0.0)),
            ((0.02, 0.001, 0.0), (0.01, 0.0005, 0.0))]
    kw = dict(mass=11.0, duration=20.0, flap_on_at=2.0, record_every=10,
              speed_commands=[(5.0, 31.0)])
    b = simulate_batch(eng, 30.0, 200.0, [0], gains=sets, **kw)
    assert list(b.status) == ["converged", "converged", "diverged"]
    np.testing.assert_array_equal(b.speed_gains, [g[0] for g in sets])
    np.testing.assert_array_equal(b.altitude_gains, [g[1] for g in sets])
    for j, (gV, gh) in enumerate(sets):
        one = simulate(eng, 30.0, 200.0, speed_gains=gV, altitude_gains=gh, **kw)
        assert one.status == b.status[j]
        assert one.final["V"] == pytest.approx(b.final_speed[j], rel=1e-13, abs=1e-12)
        assert one.final["h"] == pytest.approx(b.final_altitude[j], rel=1e-13)
        assert one.peak_speed_deviation == pytest.approx(b.peak_speed_deviation[j],
                                                         rel=1e-12)
    # the two gain sets fly differently (the batch did vary the gains)
    assert abs(b.final_speed[0] - b.final_speed[1]) > 1e-4
    with pytest.raises(InputError, match="gains"):
        simulate_batch(eng, 30.0, 200.0, [0, 1], gains=sets, **kw)


# ----------------------------------------------------------------------------- gains
def test_gains_meet_margins_at_design_point(eng):
    """The default gains (from design_gains' grid search) meet GM >= 6 dB, PM >= 45 deg
    and closed-loop damping >= 0.3 at 30 m/s; the continuous design's poles are those of
    the sampled loop to within the 100 Hz sampling (checked by the settling tests)."""
    from trimopt.closed_loop.gains import check_gains, design_gains, loop_analysis, loop_plant
    from trimopt.closed_loop.simulation import DEFAULT_GAINS

    rep = loop_analysis(loop_plant(eng, 30.0, 200.0, 11.0), DEFAULT_GAINS["speed"],
                        DEFAULT_GAINS["altitude"], 30.0)
    assert rep.ok, rep.message
    assert rep.pm_speed_deg >= 45 and rep.gm_speed_dB >= 6 and rep.min_damping >= 0.3
    small = {"kp_V": [0.01], "ki_V": [0.002], "kd_V": [0.02, 0.05], "kp_h": [0.005],
             "ki_h": [0.0002]}
    best = design_gains(eng, grid=small)
    assert best.speed_gains == tuple(DEFAULT_GAINS["speed"])
    chk = check_gains(eng, DEFAULT_GAINS["speed"], DEFAULT_GAINS["altitude"],
                      speeds=(22.0, 30.0, 34.0, 38.0))
    st = dict(zip(chk.table_columns()["speed_m_s"], chk.status))
    assert st[38.0] == "bound"  # no level trim at 38 m/s: the engine is at full power
    for r in chk.reports[:3]:  # closed loop stable where the aircraft trims
        assert r.slowest < 0


# ------------------------------------------------------------------------------- CLI
def _cli(*args):
    from pathlib import Path

    exe = Path(sys.executable).parent / "trimopt"
    return subprocess.run([str(exe), *args], capture_output=True, text=True, timeout=300)


def test_cli_simulate_json_and_bad_input(tmp_path):
    p = _cli("simulate", "--duration", "20", "--flap-on-at", "5", "--speed-command", "31@10",
             "--json", "--csv", str(tmp_path / "h.csv"))
    assert p.returncode == 0, p.stderr
    d = json.loads(p.stdout)
    for k in ("status", "final", "peak_speed_deviation_m_s", "fuel_burned_kg",
              "realtime_factor"):
        assert k in d
    for k in ("speed_m_s", "altitude_m", "alpha_deg", "elevator_rad", "flap_deg", "throttle",
              "mass_kg", "CL", "CD"):
        assert math.isfinite(d["final"][k])
    assert (tmp_path / "h.csv").read_text().startswith("t_s,V_m_s")
    assert _cli("simulate", "--speed-command", "31").returncode == 2  # one real process


def test_cli_simulate_exit_statuses_in_process(capsys):
    """Diverged run: exit 1 with the count on stderr; bad input: exit 2, one line."""
    from trimopt.cli import main

    assert main(["simulate", "--duration", "30", "--speed-command", "49.9@5", "--json"]) == 1
    out, err = capsys.readouterr()
    assert "diverged" in err and json.loads(out)["status"] == "diverged"
    for bad in (["--speed-command", "31"], ["--flap-period", "0"], ["--duration", "-1"],
                ["--turbulence", "light", "--altitude", "900"], ["no_such_problem"]):
        assert main(["simulate", *bad]) == 2
        out, err = capsys.readouterr()
        assert "Traceback" not in err and len(err.strip().splitlines()) == 1, err


def test_cli_trim_flap_law_matches_library(eng):
    p = _cli("trim", "--model", "aerosonde-adaptive", "--speed", "30", "--altitude", "200",
             "--mass", "11", "--flap-deg", "law", "--propulsion", "engine", "--json")
    assert p.returncode == 0, p.stderr
    d = json.loads(p.stdout)
    ref = trim_law(eng, 30.0, 200.0, mass=11.0)
    assert d["flap_rad"] == pytest.approx(ref.inputs["flap"], abs=1e-12)
    # the law holds at the answer: flap = (CL - CL_ideal0)/(2 sin theta_f)
    from trimopt.optimal.schedule import law_constants

    c0, th = law_constants(eng)
    assert d["flap_rad"] == pytest.approx((d["CL"] - c0) / (2 * math.sin(th)), abs=1e-10)


@pytest.mark.parametrize("name", ["closed_loop_flap_only", "closed_loop_coupling",
                                  "closed_loop_speed_command", "closed_loop_drag_benefit"])
def test_embedded_scenarios_parse_and_run(name):
    from trimopt.closed_loop.scenarios import run_scenario
    from trimopt.io.problems.closed_loop import read_scenario

    runs = run_scenario(read_scenario(name), overrides={"duration_s": 2.0})
    assert len(runs) >= 2 and all(r.status == "converged" for _, r in runs)
    assert len({lab for lab, _ in runs}) == len(runs)


def test_problem_file_errors_name_the_key(tmp_path):
    from trimopt.errors import ProblemFileError
    from trimopt.io.problems.closed_loop import read_closed_loop_problem

    f = tmp_path / "bad.toml"
    f.write_text('[problem]\nkind = "closed_loop"\nname = "bad"\ndescription = ""\n'
                 '[simulate]\nflap_period_s = "fast"\n')
    with pytest.raises(ProblemFileError, match="flap_period_s"):
        read_closed_loop_problem(f)
    f.write_text('[problem]\nkind = "closed_loop"\nname = "bad"\ndescription = ""\n'
                 '[simulate]\nspeed_commands = [[1.0]]\n')
    with pytest.raises(ProblemFileError, match="speed_commands"):
        read_closed_loop_problem(f)


def test_call_numpy_equals_the_function_call():
    # the zero-copy FunctionBuffer path gives exactly what the ordinary call gives, for
    # matrices (column-major layout), vectors and an empty input
    import casadi as ca

    from trimopt.closed_loop.simulation import call_numpy

    X, v, e = ca.SX.sym("X", 3, 5), ca.SX.sym("v", 4), ca.SX.sym("e", 0, 1)
    f = ca.Function("f", [X, v, e], [ca.sin(X) @ ca.DM.ones(5, 1) * v[:3],
                                     ca.mtimes(v.T, ca.DM(np.arange(8.0).reshape(4, 2)))])
    rng = np.random.default_rng(1)
    A, b = rng.normal(size=(3, 5)), rng.normal(size=4)
    got = call_numpy(f, A, b, np.zeros(0))
    ref = f(A, b, ca.DM(0, 1))
    for g, r in zip(got, ref):
        assert g.shape == r.shape and np.array_equal(g, np.array(r))
    with pytest.raises(InputError, match="does not match"):
        call_numpy(f, A.T, b, np.zeros(0))

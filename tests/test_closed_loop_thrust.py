"""Closed loop on thrust-input models (the Aerosonde with ``propulsion="thrust"``, imported
JSBSim aircraft): settling on the trim at the commanded speed, the tick's eigenvalues
against a second discretisation of the linear loop, model-derived limits and gains,
the schedule flap law, the CLI contract.

Independent references: :func:`trimopt.trim` at the commanded condition (Newton on the
steady equations, not the simulation), and the closed-loop eigenvalues of the
python-control ZOH discretisation of :func:`loop_plant` with the discrete PID written
out by hand (not the CasADi tick).
"""

from __future__ import annotations

import dataclasses
import io
import json
import math
from contextlib import redirect_stderr, redirect_stdout

import casadi as ca
import control as ct
import numpy as np
import pytest

from trimopt import load_model
from trimopt.closed_loop.gains import check_gains, loop_analysis, loop_plant
from trimopt.closed_loop.simulation import THRUST_LIMIT_FACTOR, ClosedLoop, LoopSettings
from trimopt.closed_loop.simulation import simulate
from trimopt.errors import InputError
from trimopt.steady.trimming import trim


@pytest.fixture(scope="module")
def aero():
    return load_model("aerosonde-adaptive", propulsion="thrust")


@pytest.fixture(scope="module")
def c172():
    pytest.importorskip("jsbsim")
    return load_model("jsbsim:c172x")


def _discrete_loop_eigs(plant, gV, gh, dt):
    """Eigenvalues of the sampled loop: the linear plant discretised exactly with a
    zero-order hold (python-control ``c2d``), closed through the discrete PID of
    :func:`trimopt.closed_loop.blocks.pid` written out (states I, y_prev, D per loop;
    forward-Euler integral, backward-Euler filtered derivative on the measurement)."""
    Pd = ct.c2d(ct.ss(plant.A, plant.B, plant.C, plant.D), dt, method="zoh")
    A, B, C = np.asarray(Pd.A), np.asarray(Pd.B), np.asarray(Pd.C)
    n = A.shape[0]
    M = np.zeros((n + 6, n + 6))
    M[:n, :n] = A
    for j, (kp, ki, kd) in enumerate((gV, gh)):
        tf = max((kd / kp) / 10 if kp else 0.0, 2 * dt)
        o, c = n + 3 * j, C[j]
        Dn = np.zeros(n + 6)  # D_new = (tf D - kd (y - y_prev)) / (tf + dt)
        Dn[:n] = -kd * c / (tf + dt)
        Dn[o + 1], Dn[o + 2] = kd / (tf + dt), tf / (tf + dt)
        u = Dn.copy()  # u - ff = kp (0 - y) + I + D_new
        u[:n] -= kp * c
        u[o] += 1.0
        M[:n] += np.outer(B[:, j], u)
        M[o, o] = 1.0  # I_new = I + dt ki (0 - y)
        M[o, :n] = -dt * ki * c
        M[o + 1, :n] = c  # y_prev_new = y
        M[o + 2] = Dn
    return np.linalg.eigvals(M)


def test_tick_jacobian_eigenvalues_match_sampled_linear_loop(aero):
    """The eigenvalues of the Jacobian of the simulation's discrete tick at the trim
    (CasADi AD of the whole tick: RK4 plant, blocks, bookkeeping) contain those of the
    ZOH-sampled linear loop (python-control c2d + the PID equations) to 1e-6: RK4 over
    one 10 ms tick differs from the exact exponential by ~(|lambda| dt)^5/120 ~ 5e-7 for
    the short period (|lambda| ~ 14/s). Every other tick eigenvalue (the distance state,
    held flap states, delay lines) lies inside or on the unit circle. The continuous
    design's dominant poles (python-control ``feedback``, :func:`loop_analysis`) agree
    with the sampled ones to 1 %."""
    V, h = 30.0, 200.0
    loop = ClosedLoop(aero, LoopSettings(flap_law="off", record_every=1), V, h)
    tp = trim(aero, V, h)
    S0 = loop.initial_state(tp)
    P = loop.parameters(tp, coupling_gain=0.0, law_constants=(0.0, 1.0))
    E = loop.exogenous(loop.s.dt, V, h)[:, 0]
    S = ca.MX.sym("S", loop.nS)
    J = np.array(ca.Function("J", [S], [ca.jacobian(loop.tick(S, E, P)[0], S)])(S0))
    z_tick = np.linalg.eigvals(J)
    assert np.max(np.abs(z_tick)) <= 1 + 1e-9
    plant = loop_plant(aero, V, h, tp.conditions["mass"])
    z_ref = _discrete_loop_eigs(plant, loop.s.speed_gains, loop.s.altitude_gains, loop.s.dt)
    z_ref = z_ref[np.abs(z_ref) > 1e-9]
    for z in z_ref:
        assert np.min(np.abs(z_tick - z)) < 1e-6, z
    # the continuous design: its slowest poles are the sampled loop's
    rep = loop_analysis(plant, loop.s.speed_gains, loop.s.altitude_gains, V)
    lam = np.log(z_ref.astype(complex)) / loop.s.dt
    for p in sorted(rep.poles, key=lambda p: p.real, reverse=True)[:3]:
        assert np.min(np.abs(lam - p)) < 0.01 * abs(p), p
    assert rep.ok, rep.message


def test_speed_command_settles_on_trim_with_schedule(c172):
    """c172x (imported JSBSim, no fuel model), 50 -> 55 m/s at 1500 m with a flap
    schedule in airspeed: the run ends on ``trim(model, 55, 1500, flap=schedule(55))``.
    Tolerance from the loop's slowest pole sigma (designed, here ~ -0.027 /s): an error
    that starts at the size of the trim change decays at least like exp(sigma t), so
    after t = 250 s each quantity is within 10 x |trim change| x exp(sigma t) (10: the
    transient's peak over its start, margin for the flap's own transient)."""
    V0, V1, h, t_cmd, dur = 50.0, 55.0, 1500.0, 10.0, 260.0
    xs, ys = (45.0, 60.0), (0.05, 0.15)  # flap (rad) against airspeed
    st = LoopSettings(flap_law="schedule", schedule=(xs, ys), schedule_variable="V",
                      record_every=200)
    f0 = float(np.interp(V0, xs, ys))
    r = simulate(c172, V0, h, duration=dur, flap0=f0, settings=st,
                 speed_commands=[(t_cmd, V1)])
    assert r.ok, r.message
    assert r.propulsion == "thrust" and r.fuel_burned == 0.0
    assert "no fuel model" in r.message
    np.testing.assert_array_equal(r.columns["mass"], c172.nominal["mass"])
    f1 = float(np.interp(V1, xs, ys))
    ref0 = trim(c172, V0, h, flap=f0)
    ref = trim(c172, V1, h, flap=f1)
    sigma = loop_analysis(loop_plant(c172, V0, h, ref.conditions["mass"], f0),
                          r.gains["speed"], r.gains["altitude"]).slowest
    assert sigma < -0.01
    decay = 10 * math.exp(sigma * (dur - t_cmd))
    assert decay < 0.05  # the bound below is a real test of settling
    f = r.final
    assert abs(f["V"] - V1) <= decay * (V1 - V0)
    slope = (ys[1] - ys[0]) / (xs[1] - xs[0])  # the schedule at the (sampled) speed
    assert abs(f["flap"] - f1) <= slope * decay * (V1 - V0) + 1e-12
    for key, got, base in (("elevator", f["elevator"], "inputs"),
                           ("thrust", f["thrust"], "inputs"), ("alpha", f["alpha"], "states")):
        want, start = getattr(ref, base)[key], getattr(ref0, base)[key]
        assert abs(got - want) <= decay * abs(want - start) + 1e-9, (key, got, want)
    assert abs(f["h"] - h) < 1.0
    # throttle = thrust / thrust scale, the scale 2 x the initial trim thrust (no bound)
    lo, hi = r.thrust_limits
    assert lo == 0.0 and hi == pytest.approx(THRUST_LIMIT_FACTOR * ref0.inputs["thrust"],
                                             rel=1e-12)
    assert f["throttle"] == pytest.approx(f["thrust"] / hi, rel=1e-12)


def test_gains_designed_for_the_aircraft_stable_across_its_speeds(c172):
    """The default gains of the c172x (designed at 50 m/s, 1500 m on its own linear
    model, per newton of thrust) keep the linear loop stable and damped from 40 to
    60 m/s; the Aerosonde's per-throttle gains would not be the answer (its altitude
    kp 0.005 per m is ~1e-3 N/m of thrust here)."""
    loop = ClosedLoop(c172, LoopSettings(flap_law="off"), 50.0, 1500.0)
    rep = loop.gains_report
    assert rep is not None and rep.ok, rep.message
    assert rep.altitude_gains[0] > 1.0  # N per m: sized by the aircraft's weight
    chk = check_gains(c172, rep.speed_gains, rep.altitude_gains, speeds=(40.0, 50.0, 60.0),
                      altitude=1500.0)
    for x in chk.reports:
        assert x.slowest < 0 and x.min_damping >= 0.3, (x.speed, x.message)


def test_thrust_limits_from_model_bounds(aero):
    """The Aerosonde thrust model has a finite thrust bound (0..40 N): the loop uses it
    (no factor of the trim thrust), and throttle is thrust / 40 N."""
    r = simulate(aero, 30.0, 200.0, duration=2.0, flap_law="off", record_every=100)
    assert r.thrust_limits == tuple(aero.bounds["thrust"])
    assert r.final["throttle"] == pytest.approx(r.final["thrust"] / 40.0, rel=1e-12)
    # both notes (no fuel model; the thrust range) are shown once: the first in the
    # message, the rest below it
    text = r.summary()
    assert len(r.notes) == 2 and r.message == r.notes[0]
    assert all(text.count(n) == 1 for n in r.notes), text
    # a run timed at 0 s (a coarse clock) still has a finite real-time factor
    fast = dataclasses.replace(r, wall_seconds=0.0)
    assert math.isfinite(fast.realtime_factor) and fast.realtime_factor >= 1e12


def test_jsbsim_input_errors(c172):
    """Eq. 4.1 needs [flap_polar] data (JSBSim files have none); a speed command whose
    level trim needs more thrust than the loop's limit (300 m/s: ~32 kN against
    2 x 1046 N) or has no trim (20 m/s: beyond the elevator and alpha bounds) is an
    InputError before the run (the imported speed bounds, 1-1500 m/s, do not catch them)."""
    with pytest.raises(InputError, match=r"flap_polar"):
        simulate(c172, 50.0, 1500.0, duration=1.0, flap_law="eq41")
    with pytest.raises(InputError, match="outside the altitude loop's limits"):
        simulate(c172, 50.0, 1500.0, duration=1.0, flap_law="off",
                 speed_commands=[(0.5, 300.0)])
    with pytest.raises(InputError, match="no level trim"):
        simulate(c172, 50.0, 1500.0, duration=1.0, flap_law="off",
                 speed_commands=[(0.5, 20.0)])


def _main(*argv):
    from trimopt.cli import main

    out, err = io.StringIO(), io.StringIO()
    with redirect_stdout(out), redirect_stderr(err):
        rc = main(list(argv))
    return rc, out.getvalue(), err.getvalue()


def test_cli_json_contract_jsbsim(c172):
    rc, out, err = _main("simulate", "--model", "jsbsim:c172x", "--speed", "50", "--altitude",
                         "1500", "--duration", "30", "--flap-law", "off", "--speed-command",
                         "55@10", "--json")
    assert rc == 0, err
    d = json.loads(out)
    for k in ("status", "final", "peak_speed_deviation_m_s", "fuel_burned_kg",
              "realtime_factor"):
        assert k in d
    for k in ("speed_m_s", "altitude_m", "alpha_deg", "elevator_rad", "flap_deg", "throttle",
              "mass_kg", "CL", "CD", "thrust_N"):
        assert math.isfinite(d["final"][k]), k
    assert d["status"] == "converged" and d["fuel_burned_kg"] == 0.0
    assert d["propulsion"] == "thrust"
    assert d["final"]["throttle"] == pytest.approx(d["final"]["thrust_N"]
                                                   / d["thrust_scale_N"], rel=1e-12)


def test_cli_aerosonde_thrust_and_bad_input():
    rc, out, err = _main("simulate", "--propulsion", "thrust", "--duration", "5",
                         "--flap-law", "off", "--json")
    assert rc == 0, err
    d = json.loads(out)
    assert d["propulsion"] == "thrust" and d["thrust_limits_N"] == [0.0, 40.0]
    rc, out, err = _main("simulate", "--propulsion", "thrust", "--duration", "5",
                         "--speed-command", "60@1")
    assert rc == 2 and len(err.strip().splitlines()) == 1, err


def test_normalised_elevator_is_labelled_as_such(capsys):
    # T38's input is fcs/elevator-pos-norm (unit "-"): the JSON says "elevator", never
    # "elevator_rad", and the text output prints it as normalised
    pytest.importorskip("jsbsim")
    from trimopt.cli import main

    args = ["simulate", "--model", "jsbsim:T38", "--speed", "120", "--altitude", "1000",
            "--flap-law", "off", "--duration", "20"]
    assert main(args + ["--json"]) == 0
    final = json.loads(capsys.readouterr().out)["final"]
    assert "elevator" in final and "elevator_rad" not in final
    assert -1.0 <= final["elevator"] <= 0.583
    assert main(args) == 0
    assert "(normalised)" in capsys.readouterr().out

"""The compiled closed-loop tick against the same loop built block by block in
python-control (``control.interconnect`` resolves the algebraic chain of the controllers
itself, so the tick's hand-written wiring and ordering is checked by a second method)."""

from __future__ import annotations

import control as ct
import numpy as np
import pytest

from trimopt import load_model
from trimopt.closed_loop import blocks as bk
from trimopt.closed_loop.interconnect import (EXTERNAL, interconnect_loop, plant_step,
                                              state_from_loop)
from trimopt.closed_loop.simulation import ClosedLoop, LoopSettings, simulate
from trimopt.errors import InputError
from trimopt.optimal.schedule import law_constants
from trimopt.steady.trimming import trim

OUT = ("V", "h", "elevator", "flap", "throttle", "CL_avg")


@pytest.fixture(scope="module")
def eng():
    return load_model("aerosonde-adaptive", propulsion="engine")


def _compare(m, st, duration, **cmds):
    loop = ClosedLoop(m, st, 30.0, 200.0)
    tp = trim(m, 30.0, 200.0, mass=11.0)
    P = loop.parameters(tp, coupling_gain=bk.coupling_gain(m, 30.0, 200.0, 11.0)
                        if st.coupling else 0.0, law_constants=law_constants(m))
    ic = interconnect_loop(loop, P)
    E = loop.exogenous(duration, 30.0, 200.0, cmds.get("speed_commands", ()),
                       cmds.get("altitude_commands", ()))
    resp = ct.input_output_response(ic, E[0], E[: len(EXTERNAL)],
                                    X0=state_from_loop(loop, ic, loop.initial_state(tp)))
    ref = simulate(m, 30.0, 200.0, mass=11.0, duration=duration, settings=st, loop=loop,
                   **cmds)
    assert ref.status == "converged"
    for i, k in enumerate(OUT):
        scale = max(1.0, float(np.max(np.abs(ref.columns[k]))))
        # the same IEEE operations in the same order: agreement to rounding
        np.testing.assert_allclose(resp.outputs[i], ref.columns[k], rtol=0,
                                   atol=1e-12 * scale, err_msg=k)
    return ref


def test_eq41_coupled_speed_command_matches_python_control(eng):
    st = LoopSettings(flap_on_at=0.3, flap_period=0.2, cl_window=0.5, cl_ts=0.1,
                      record_every=1)
    ref = _compare(eng, st, 1.5, speed_commands=[(0.8, 31.0)])
    # the case exercises the loop: the flap moved and the elevator answered the command
    assert np.ptp(ref.columns["flap"]) > 1e-4 and np.ptp(ref.columns["elevator"]) > 1e-4


def test_schedule_in_speed_and_altitude_command_match_python_control(eng):
    st = LoopSettings(flap_law="schedule", schedule=((28.0, 30.0, 32.0), (0.02, 0.0, -0.02)),
                      schedule_variable="V", flap_on_at=0.2, coupling=False, record_every=1)
    ref = _compare(eng, st, 1.5, altitude_commands=[(0.5, 205.0)])
    assert np.ptp(ref.columns["throttle"]) > 1e-3


def test_plant_step_is_rk4_of_the_model(eng):
    # one step of the plant against a tight CVODES solution of the same ODE: RK4's local
    # error is O(h^5), so two half steps (substeps=2) are 2/32 = 1/16 as far off
    import casadi as ca

    tp = trim(eng, 30.0, 200.0, mass=11.0)
    u = tp.u + np.r_[0.02, 0.0, 0.05]  # off trim, so the state moves
    X, U = ca.MX.sym("X", eng.nx), ca.MX.sym("U", eng.nu)
    p = ca.DM(eng.nominal.get("mass", 0.0)) if eng.np else ca.DM(0, 1)
    F = ca.integrator("F", "cvodes", {"x": X, "p": U, "ode": eng.f(X, U, p)}, 0.0, 0.01,
                      {"abstol": 1e-14, "reltol": 1e-14})
    ref = np.array(F(x0=tp.x, p=u)["xf"]).ravel()
    err = []
    for n in (1, 2):
        step = plant_step(ClosedLoop(eng, LoopSettings(substeps=n), 30.0, 200.0))
        err.append(np.max(np.abs(np.array(step(tp.x, u)[0]).ravel() - ref)))
    assert err[0] < 1e-7 and 12 < err[0] / err[1] < 20, err
    assert np.max(np.abs(ref - tp.x)) > 1e-4


def test_refuses_turbulence(eng):
    loop = ClosedLoop(eng, LoopSettings(turbulence="light"), 30.0, 200.0)
    tp = trim(eng, 30.0, 200.0, mass=11.0)
    P = loop.parameters(tp, coupling_gain=0.0, law_constants=law_constants(eng))
    with pytest.raises(InputError, match="turbulence"):
        interconnect_loop(loop, P)

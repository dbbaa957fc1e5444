"""Flap-step responses: linear vs nonlinear to first order, static prediction, errors."""

from __future__ import annotations

import json

import numpy as np
import pytest

from trimopt import load_model
from trimopt.physics.atmosphere import isa
from trimopt.errors import InputError
from trimopt.linear.linearization import linearize
from trimopt.linear.responses import step_response
from trimopt.results import DEG_TO_RAD
from trimopt.steady.trimming import trim



@pytest.mark.parametrize("name", ["aerosonde", "aerosonde-adaptive"])
def test_linear_and_nonlinear_agree_to_first_order(name):
    """The nonlinear response is x_lin + O(a^2): halving the step must divide the largest
    linear/nonlinear difference by ~4 (3..5 allows the O(a^3) terms; measured 3.7-4.2),
    and a first-order error (a wrong B, or the |flap| kink taken as symmetric) would
    give 2. At 0.5 deg the difference is below 10 % of the speed response itself."""
    m = load_model(name)
    r = trim(m, 30.0, 200.0, mass=11.0)
    diffs = []
    for a in (2.0, 1.0, 0.5):
        s = step_response(m, r, amplitude=a * DEG_TO_RAD, duration=200.0, samples=201)
        diffs.append({n: s.difference(n) for n in ("V", "alpha", "h")})
    for big, small in zip(diffs, diffs[1:]):
        for n in ("V", "alpha", "h"):
            assert 3.0 < big[n] / small[n] < 5.0, (n, big[n] / small[n])
    dV = np.max(np.abs(s.linear["V"] - s.initial["V"]))
    assert diffs[-1]["V"] < 0.1 * dV


def test_static_prediction(aerosonde, thesis_point):
    """The static state solves f = 0 with elevator and thrust held. For a small step it is
    the DC gain of the 4-state linear model (-A^-1 B a, h held) to O(a^2); the nonlinear
    run ends near it, off only by the density change of the altitude it has lost
    (V ~ rho^-1/2 at fixed CL, so dV = -V drho/(2 rho))."""
    a = 0.5 * DEG_TO_RAD
    s = step_response(aerosonde, thesis_point, amplitude=a, duration=300.0, samples=301)
    assert s.static_status == "converged"
    u = thesis_point.u.copy()
    u[1] += 1e-9  # one-sided derivative: the AeroSim drag has CDdf |flap| (kink at 0)
    lin = linearize(aerosonde, x=thesis_point.x, u=u, p=thesis_point.p, inputs="flap")
    dc = -np.linalg.solve(lin.A, lin.B[:, 0]) * a
    assert s.static["V"] - 30.0 == pytest.approx(dc[0], rel=0.05)
    assert s.static["gamma"] < 0  # more drag, thrust held: the aircraft descends
    h_end = s.nonlinear["h"][-1]
    rho0, rho1 = float(isa(200.0)[2]), float(isa(h_end)[2])
    dV_density = abs(30.0 * (rho1 - rho0) / (2 * rho0))
    assert abs(s.nonlinear["V"][-1] - s.static["V"]) <= dV_density + 0.01


def test_engine_model_step_holds_fuel():
    m = load_model("aerosonde", propulsion="engine")
    r = trim(m, 30.0, 200.0, mass=11.0)
    s1 = step_response(m, r, amplitude=1.0 * DEG_TO_RAD, duration=100.0, samples=101)
    s2 = step_response(m, r, amplitude=0.5 * DEG_TO_RAD, duration=100.0, samples=101)
    assert s1.linear_states == ("V", "alpha", "q", "theta", "h", "omega")
    assert 3.0 < s1.difference("V") / s2.difference("V") < 5.0


def test_outputs_serialise(aerosonde, thesis_point):
    s = step_response(aerosonde, thesis_point, amplitude=1.0 * DEG_TO_RAD, duration=20.0,
                      samples=21)
    d = json.loads(s.to_json())
    assert d["amplitude_deg"] == pytest.approx(1.0)
    header = s.to_csv().splitlines()[0].split(",")
    assert header[0] == "t_s" and "V_m_s_nonlinear" in header and "alpha_deg_static" in header
    assert len(s.to_csv().splitlines()) == 22


@pytest.mark.parametrize("kw, words", [
    (dict(input="aileron", amplitude=0.01), ["'aileron'", "elevator, flap, thrust"]),
    (dict(amplitude=30 * DEG_TO_RAD), ["flap after the step would be 30 deg", "[-20, 20] deg"]),
    (dict(amplitude=float("nan")), ["finite"]),
    (dict(amplitude=0.01, duration=-1.0), ["duration"]),
])
def test_bad_input(aerosonde, thesis_point, kw, words):
    with pytest.raises(InputError) as exc:
        step_response(aerosonde, thesis_point, **kw)
    for w in words:
        assert w in str(exc.value)

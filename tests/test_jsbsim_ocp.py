"""Speed-change OCP on an imported JSBSim aircraft (c172x): refusals, table smoothing.

The c172x OCP does not converge yet (docs/jsbsim.md, "OCP"): the test of its convergence
is marked xfail(strict=True), so it reports as soon as it passes.
"""

import math

import casadi as ca
import numpy as np
import pytest

pytest.importorskip("jsbsim")

from trimopt import load_model, trim  # noqa: E402
from trimopt.errors import InputError  # noqa: E402
from trimopt.io.jsbsim.functions import interp1_clamped  # noqa: E402
from trimopt.optimal.ocp_problem import OCP, SpeedChange  # noqa: E402
from trimopt.optimal.ocp_solver import solve_ocp  # noqa: E402

XS = [-0.09, 0.0, 0.09, 0.1, 0.12, 0.14]
YS = [-0.22, 0.25, 0.73, 0.83, 0.92, 1.02]  # c172x CLwbh, attached-flow column


def _table(smoothing):
    x = ca.SX.sym("x")
    y = interp1_clamped(x, XS, YS, smoothing)
    return ca.Function("t", [x], [y, ca.jacobian(y, x)])


def test_interp_exact_by_default():
    f = _table(0.0)
    x = np.linspace(-0.2, 0.25, 901)
    np.testing.assert_allclose([float(f(v)[0]) for v in x], np.interp(x, XS, YS),
                               atol=1e-15)


def test_interp_smoothing_exact_away_from_kinks_and_c1():
    s = 0.2
    f = _table(s)
    slopes = np.diff(YS) / np.diff(XS)
    w = [s * min(XS[i] - XS[i - 1], XS[i + 1] - XS[i]) for i in range(1, len(XS) - 1)]
    x = np.linspace(-0.2, 0.25, 4501)
    far = np.all([np.abs(x - XS[i]) >= w[i - 1] for i in range(1, len(XS) - 1)], axis=0)
    y = np.array([float(f(v)[0]) for v in x])
    # equal to the exact table (numpy.interp clamps at the ends as JSBSim does) outside
    # the rounding bands, including beyond both ends
    np.testing.assert_allclose(y[far], np.interp(x[far], XS, YS), atol=1e-14)
    for i in range(1, len(XS) - 1):
        jump = slopes[i] - slopes[i - 1]
        # at the breakpoint: the quadratic (d + w)^2/(4w) at d = 0, i.e. w/4 times the jump
        assert math.isclose(float(f(XS[i])[0]), YS[i] + jump * w[i - 1] / 4, rel_tol=1e-12)
        # C1: the slope is continuous at both edges of the band
        for edge in (-1, 1):
            xe = XS[i] + edge * w[i - 1]
            d_in = float(f(xe - edge * 1e-9)[1])
            d_out = float(f(xe + edge * 1e-9)[1])
            assert abs(d_in - d_out) < 1e-6 * max(1.0, abs(jump))


@pytest.fixture(scope="module")
def c172x():
    return load_model("jsbsim:c172x")


def test_smoothed_model_trims_equal_exact(c172x):
    # the trims at 50 and 55 m/s lie farther than the bands from every breakpoint, so the
    # smoothed model trims exactly as the JSBSim tables do
    sm = load_model("jsbsim:c172x", table_smoothing=0.1)
    assert any("table_smoothing" in n for n in sm.data.notes)
    for V in (50.0, 55.0):
        a, b = trim(c172x, V, 1500.0, flap=0.0), trim(sm, V, 1500.0, flap=0.0)
        assert abs(a.states["alpha"] - b.states["alpha"]) < 1e-12
        assert abs(a.inputs["elevator"] - b.inputs["elevator"]) < 1e-12
        assert abs(a.inputs["thrust"] - b.inputs["thrust"]) < 1e-9 * a.inputs["thrust"]


def test_bad_smoothing_refused():
    with pytest.raises(InputError, match="table_smoothing"):
        load_model("jsbsim:c172x", table_smoothing=0.9)


PROB = SpeedChange(model="jsbsim:c172x", propulsion="thrust", objective="drag",
                   speed_start=50.0, speed_end=55.0, altitude=1500.0, mass=1124.9090776,
                   horizon=60.0, intervals=40, flap="zero", thrust_max=1700.0)


def test_unbounded_thrust_refused(c172x):
    # JSBSim models have no finite thrust bound: a minimum-drag OCP would be an impulse
    from dataclasses import replace

    with pytest.raises(InputError, match="thrust_max"):
        OCP(replace(PROB, thrust_max=None), c172x)
    with pytest.raises(InputError, match="mass"):
        OCP(replace(PROB, mass=11.0), c172x)


@pytest.mark.xfail(strict=True, reason="c172x OCP: Ipopt stops (Error_In_Step_Computation or "
                   "the iteration limit) with a primal-feasible point; docs/jsbsim.md")
def test_c172x_ocp_converges_to_the_trim(c172x):
    sm = load_model("jsbsim:c172x", table_smoothing=0.1)
    r = solve_ocp(PROB, sm)
    ref = trim(c172x, PROB.speed_end, PROB.altitude, flap=0.0)  # exact tables
    assert abs(r.states["alpha"][-1] - ref.states["alpha"]) < 1e-7
    assert abs(r.controls["thrust"][-1] - ref.inputs["thrust"]) < 1e-6 * ref.inputs["thrust"]
    assert r.ok, r.message

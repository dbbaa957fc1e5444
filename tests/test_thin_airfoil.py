"""Steady thin-airfoil flap theory against an independent numerical Glauert solution.

The reference integrates the camber-line slope (flat plate with a hinged flap) numerically
for the Fourier coefficients and the chordwise load for the moments, so it shares no
closed form with ``trimopt.physics.thin_airfoil``.
"""

import math

import casadi as ca
import numpy as np
import pytest
from numpy.polynomial.legendre import leggauss

from trimopt.physics import thin_airfoil as ta

HINGES = [0.6, 0.7, 0.8, 0.9]
N_TERMS = 50000  # Glauert terms of the numerical reference


def _gauss(lo, hi, n):
    x, w = leggauss(n)
    return 0.5 * (hi - lo) * x + 0.5 * (hi + lo), 0.5 * (hi - lo) * w


def glauert(alpha, delta, xh, n_terms=N_TERMS):
    """A0, A_n (n = 1..n_terms) of dz/dx = -delta behind the hinge, by quadrature."""
    tf = math.acos(1 - 2 * xh)
    th, w = _gauss(tf, math.pi, 400)  # dz/dx is constant (-delta) on [theta_f, pi]
    slope = -delta * np.ones_like(th)
    A0 = alpha - (slope * w).sum() / math.pi
    n = np.arange(1, n_terms + 1)
    # cos(n theta) oscillates: integrate each term exactly on the sub-interval by parts
    An = (2 / math.pi) * (-delta) * (np.sin(n * math.pi) - np.sin(n * tf)) / n
    return A0, An


def reference_loads(alpha, delta, xh):
    """Cl, Cm_c/4 (from A0..A2) and C_H (chordwise integral of the Glauert load)."""
    A0, An = glauert(alpha, delta, xh)
    Cl = math.pi * (2 * A0 + An[0])
    Cm = math.pi / 4 * (An[1] - An[0])
    # load dCp = 4 [A0 (1+cos)/sin + sum A_n sin n theta]; C_H = -int_xh^1 dCp (xi - xh) dxi
    # with xi - xh = (cos tf - cos th)/2, dxi = sin th dth / 2; each term integrated exactly
    tf = math.acos(1 - 2 * xh)
    th, w = _gauss(tf, math.pi, 200)  # the A0 term is smooth on the flap
    ch0 = -(4 * A0 * (1 + np.cos(th)) / 2 * (np.cos(tf) - np.cos(th)) / 2 * w).sum()

    def icos(m):  # int_tf^pi cos(m th) dth
        m = np.asarray(m, float)
        safe = np.where(m == 0, 1.0, m)
        return np.where(m == 0, math.pi - tf, -np.sin(m * tf) / safe)

    n = np.arange(1, len(An) + 1)
    # sin n th sin th = [cos(n-1)th - cos(n+1)th]/2,
    # sin n th sin th cos th = [cos(n-2) - cos(n+2)]/4
    i1 = (icos(n - 1) - icos(n + 1)) / 2
    i2 = (icos(np.abs(n - 2)) - icos(n + 2)) / 4
    CH = ch0 - (4 * An * (np.cos(tf) * i1 - i2) / 4).sum()
    return Cl, Cm, CH


@pytest.mark.parametrize("xh", HINGES, ids=lambda x: f"hinge{x:.0%}")
def test_lift_moment_and_hinge_derivatives_match_numerical_glauert(xh):
    tf = ta.hinge_angle(xh)
    d = math.radians(1.0)
    cl_a, cm_a, ch_a = reference_loads(d, 0.0, xh)
    cl_d, cm_d, ch_d = reference_loads(0.0, d, xh)
    assert cl_a / d == pytest.approx(2 * math.pi, rel=1e-12)
    assert ta.cl_alpha() == pytest.approx(2 * math.pi, rel=1e-15)
    assert ta.cl_delta(tf) == pytest.approx(cl_d / d, rel=1e-12)
    assert cm_a == pytest.approx(0.0, abs=1e-14)
    assert ta.cm_c4_delta(tf) == pytest.approx(cm_d / d, rel=1e-12)
    # the series reference converges like 1/N^2 in the integrated hinge moment: 1e-5
    assert ta.ch_alpha(tf) == pytest.approx(ch_a / d, rel=1e-6)
    assert ta.ch_delta(tf) == pytest.approx(ch_d / d, rel=1e-5)


def test_hinge_at_80_percent_closed_forms():
    tf = ta.hinge_angle(0.8)
    assert tf == pytest.approx(math.acos(-0.6))
    assert ta.cl_delta(tf) == pytest.approx(2 * (math.pi - tf) + 2 * math.sin(tf), rel=1e-15)
    assert ta.cl_delta(tf) == pytest.approx(3.4546, abs=1e-4)  # 2(pi - 2.2143) + 1.6
    # signs: a trailing-edge-down flap pitches nose down and is pushed back up
    assert ta.cm_c4_delta(tf) < 0 and ta.ch_delta(tf) < 0 and ta.ch_alpha(tf) < 0


def test_fourier_coefficients_against_quadrature():
    xh, a, d = 0.75, 0.05, 0.1
    A0, An = ta.fourier_coefficients(a, d, ta.hinge_angle(xh), n=5)
    A0r, Anr = glauert(a, d, xh, n_terms=5)
    assert A0 == pytest.approx(A0r, rel=1e-13)
    assert np.allclose(An, Anr, rtol=1e-12)


def test_ideal_lift_alpha_and_cruise_flap_law_are_consistent():
    tf = ta.hinge_angle(0.8)
    delta = math.radians(4.0)
    a_id = ta.alpha_ideal(delta, tf)
    A0, _An = ta.fourier_coefficients(a_id, delta, tf)
    assert A0 == pytest.approx(0.0, abs=1e-15)  # leading-edge stagnation at alpha_ideal
    cl = ta.lift_coefficient(a_id, delta, tf)
    assert cl == pytest.approx(ta.cl_ideal_delta(tf) * delta, rel=1e-13)
    assert ta.cruise_flap_law(cl, 0.0, tf) == pytest.approx(delta, rel=1e-13)


def test_casadi_and_float_agree():
    x = ca.SX.sym("x")
    tf = ta.hinge_angle(0.8)
    for fn in (ta.ch_alpha, ta.ch_delta, ta.cl_delta, ta.cm_c4_delta):
        f = ca.Function("f", [x], [fn(x)])
        assert float(f(tf)) == pytest.approx(fn(tf), rel=1e-14)
    f = ca.Function("f", [x], [ta.hinge_moment_coefficient(0.1, x, tf)])
    assert float(f(0.2)) == pytest.approx(ta.hinge_moment_coefficient(0.1, 0.2, tf), rel=1e-14)

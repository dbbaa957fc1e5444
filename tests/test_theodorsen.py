"""Theodorsen's function: exact values from Bessel functions, approximations, realisations."""

import numpy as np
import pytest
from scipy.special import j0, j1, y0, y1

from trimopt.airfoil import theodorsen as th
from trimopt.errors import InputError


def c_from_bessel(k):
    """C = F + iG from J and Y (Theodorsen 1935, NACA 496: F and G in Bessel form)."""
    den = (j1(k) + y0(k)) ** 2 + (y1(k) - j0(k)) ** 2
    F = (j1(k) * (j1(k) + y0(k)) + y1(k) * (y1(k) - j0(k))) / den
    G = -(y1(k) * y0(k) + j1(k) * j0(k)) / den
    return F + 1j * G


def test_exact_matches_bessel_form_and_tabulated_values():
    k = np.logspace(-3, 1, 200)
    assert np.allclose(th.theodorsen_exact(k), c_from_bessel(k), rtol=1e-12, atol=0)
    # NACA 496 / Bisplinghoff tabulation: k = 0.1 -> F = 0.8319, G = -0.1723
    c = th.theodorsen_exact(0.1)
    assert c.real == pytest.approx(0.8319, abs=5e-5) and c.imag == pytest.approx(-0.1723, abs=5e-5)
    c = th.theodorsen_exact(1.0)
    assert c.real == pytest.approx(0.5394, abs=5e-5) and c.imag == pytest.approx(-0.1003, abs=5e-5)
    assert th.theodorsen_exact(0.0) == 1.0
    assert abs(th.theodorsen_exact(1e4) - 0.5) < 1e-4


def test_jones_is_the_printed_form():
    k = np.logspace(-3, 1, 50)
    printed = 1 - 0.165 * k / (k - 0.0455j) - 0.335 * k / (k - 0.3j)  # R. T. Jones 1940
    assert np.allclose(th.JONES(k), printed, rtol=1e-14)


@pytest.mark.parametrize("approx", [th.TABLE1, th.JONES], ids=lambda a: a.name)
def test_state_space_realises_the_transfer_function(approx):
    A, B, C, D = approx.state_space()
    for k in (0.0, 0.01, 0.2, 3.0):
        s = 1j * k
        H = (C @ np.linalg.solve(s * np.eye(approx.order) - A, B) + D)[0, 0]
        assert H == pytest.approx(approx(k), rel=1e-12)
    assert np.all(np.linalg.eigvals(A).real < 0)  # stable: transients die out
    assert approx(0.0) == pytest.approx(1.0, rel=1e-12)  # steady limit C(0) = 1
    sys = approx.to_control()
    assert sys.nstates == approx.order


@pytest.mark.parametrize("approx", [th.TABLE1, th.JONES], ids=lambda a: a.name)
def test_indicial_response_is_the_step_response(approx):
    import control

    tau = np.linspace(0, 60, 601)
    _, y = control.step_response(approx.to_control(), tau)
    assert np.allclose(approx.indicial(tau), np.squeeze(y), atol=1e-6)
    assert approx.indicial(0.0) == pytest.approx(approx.num[0])
    if approx is th.JONES:  # Wagner function, Jones's exponentials
        ref = 1 - 0.165 * np.exp(-0.0455 * tau) - 0.335 * np.exp(-0.3 * tau)
        assert np.allclose(approx.indicial(tau), ref, atol=1e-13)


def test_worst_errors_over_the_range_that_matters():
    t1 = th.approximation_error("table1")
    jo = th.approximation_error("jones")
    # the claim: Table 1 is within 1 % of C(k) over k in [0.01, 1]
    assert t1.worst < 0.01
    assert 0.005 < t1.worst  # and its error is real, not a copy of the exact function
    assert jo.worst < 0.03
    assert t1.k.min() == pytest.approx(0.01) and t1.k.max() == pytest.approx(1.0)
    csv = t1.to_csv().splitlines()
    assert csv[0] == "k,F,G,F_approx,G_approx,rel_error" and len(csv) == len(t1.k) + 1


def test_bad_input():
    with pytest.raises(InputError, match="reduced frequency"):
        th.theodorsen_exact(-1.0)
    with pytest.raises(InputError, match="table1"):
        th.get_approximation("pade")

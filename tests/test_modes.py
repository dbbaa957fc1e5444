"""Mode identification and tracking against closed forms and constructed systems."""

from __future__ import annotations

import math

import numpy as np
import pytest

from trimopt import load_model
from trimopt.errors import InputError
from trimopt.linear.linearization import linearize, linearize_table
from trimopt.linear.modal import modal_analysis, root_properties, track_modes
from trimopt.steady.tables import trim_table
from trimopt.steady.trimming import trim

STATES = ("V", "alpha", "q", "theta")


def _system(sp_roots, ph_roots, V0=30.0):
    """A = T J T^-1 with the short period living in (alpha, q) and the phugoid in
    (V, theta): real-block modal form, any root values (complex pairs or real pairs)."""
    def block(roots):
        r = np.asarray(roots, complex)
        if abs(r[0].imag) > 0:
            s, w = r[0].real, abs(r[0].imag)
            return np.array([[s, w], [-w, s]])
        return np.diag(r.real)
    J = np.zeros((4, 4))
    J[:2, :2] = block(sp_roots)
    J[2:, 2:] = block(ph_roots)
    # columns: short-period vectors mostly alpha/q, phugoid vectors mostly V/theta
    T = np.array([[0.01 * V0, 0.0, 0.5 * V0, 0.1 * V0],
                  [1.0, 0.2, 0.01, 0.0],
                  [0.3, 1.0, 0.0, 0.05],
                  [0.2, 0.3, 0.1, 1.0]])
    return T @ J @ np.linalg.inv(T)


def test_second_order_closed_form():
    """x'' + 2 zeta wn x' + wn^2 x = 0 with wn = 2, zeta = 0.1: roots -0.2 +- 1.98997i,
    period 2 pi / (wn sqrt(1 - zeta^2)), t_half = ln 2 / (zeta wn)."""
    ms = modal_analysis(np.array([[0.0, 1.0], [-4.0, -0.4]]), ["alpha", "q"])
    m = ms.modes[0]
    assert m.name == "short_period"
    assert m.wn == pytest.approx(2.0, rel=1e-12)
    assert m.zeta == pytest.approx(0.1, rel=1e-12)
    assert m.period == pytest.approx(2 * math.pi / (2 * math.sqrt(0.99)), rel=1e-12)
    assert m.t_half == pytest.approx(math.log(2) / 0.2, rel=1e-12)
    assert m.t_double is None


def test_real_pair_and_unstable_root_properties():
    p = root_properties([-1.0, -4.0])  # (s + 1)(s + 4) = s^2 + 5 s + 4
    assert p["wn"] == pytest.approx(2.0) and p["zeta"] == pytest.approx(1.25)
    assert p["period"] is None and p["t_half"] == pytest.approx(math.log(2))
    u = root_properties([0.1 + 0.5j, 0.1 - 0.5j])
    assert u["zeta"] < 0 and u["t_double"] == pytest.approx(math.log(2) / 0.1)


@pytest.mark.parametrize("sp, ph, label", [
    ([-2 + 5j, -2 - 5j], [-0.02 + 0.3j, -0.02 - 0.3j], "classical"),
    ([-0.5 + 1.0j, -0.5 - 1.0j], [-0.1 + 0.95j, -0.1 - 0.95j], "close frequencies"),
    ([-0.3 + 0.5j, -0.3 - 0.5j], [-0.05 + 0.8j, -0.05 - 0.8j], "phugoid faster"),
    ([-3.0, -8.0], [-0.02 + 0.3j, -0.02 - 0.3j], "overdamped short period"),
    ([-2 + 5j, -2 - 5j], [-0.05, -0.4], "overdamped phugoid"),
], ids=lambda v: v if isinstance(v, str) else "")
def test_identification_follows_eigenvectors_not_frequency(sp, ph, label):
    ms = modal_analysis(_system(sp, ph), STATES)
    got_sp = np.sort_complex(ms["short_period"].roots)
    got_ph = np.sort_complex(ms["phugoid"].roots)
    np.testing.assert_allclose(got_sp, np.sort_complex(np.array(sp, complex)), atol=1e-9)
    np.testing.assert_allclose(got_ph, np.sort_complex(np.array(ph, complex)), atol=1e-9)
    assert sorted(ms.names()) == ["phugoid", "short_period"]


def test_thesis_condition_modes_against_approximations(aerosonde):
    """Short period vs the 2x2 (alpha, q) approximation (Etkin & Reid Sec. 8.3: it
    neglects the speed coupling, a few % here since the phugoid is 30x slower); phugoid
    vs Lanchester wn = sqrt(2) g/V and zeta = CD/(sqrt(2) CL) (the approximation neglects
    Cm and alpha changes; within 10 % for wn, a factor of 2 for zeta, as usual)."""
    r = trim(aerosonde, 30.0, 200.0, mass=11.0)
    lin = linearize(aerosonde, r)
    ms = modal_analysis(lin)
    assert ms.stable
    sp, ph = ms["short_period"], ms["phugoid"]
    A2 = lin.A[1:3, 1:3]
    wn2 = math.sqrt(np.linalg.det(A2))
    z2 = -np.trace(A2) / (2 * wn2)
    assert sp.wn == pytest.approx(wn2, rel=0.02)
    assert sp.zeta == pytest.approx(z2, rel=0.02)
    assert ph.wn == pytest.approx(math.sqrt(2) * 9.81 / 30.0, rel=0.1)
    zl = r.outputs["CD"] / (math.sqrt(2) * r.outputs["CL"])
    assert 0.5 * zl < ph.zeta < 2 * zl
    assert ph.period == pytest.approx(2 * math.pi / (ph.wn * math.sqrt(1 - ph.zeta**2)))


def test_tracking_along_speed_keeps_branches(aerosonde):
    V = np.linspace(18, 48, 31)
    tab = trim_table(aerosonde, speed=V, altitude=200.0, mass=11.0)
    batch = linearize_table(aerosonde, tab)
    tr = track_modes(batch.A, batch.states, V, V0=V)
    ok = np.asarray(tab.status, dtype=object) == "converged"
    assert ok.sum() > 25
    # no swaps: consecutive roots of a branch move by far less than the gap between modes
    ev = tr.eigenvalues[ok]
    jumps = np.abs(np.diff(ev, axis=0))
    assert jumps.max() < 0.1 * np.abs(ev).max()
    # short-period frequency grows ~ linearly with V (Mw ~ qbar, wn ~ V); phugoid ~ 1/V
    wsp, wph = tr.wn["short_period"][ok], tr.wn["phugoid"][ok]
    np.testing.assert_allclose(wsp / V[ok], (wsp / V[ok]).mean(), rtol=0.06)
    np.testing.assert_allclose(wph, math.sqrt(2) * 9.81 / V[ok], rtol=0.12)
    # the identification at every point agrees with the tracked names
    for k in np.flatnonzero(ok)[::6]:
        ms = modal_analysis(batch.point(k))
        sp_root = ms["short_period"].roots[0]
        b = [i for i, n in enumerate(tr.branch_mode) if n == "short_period"]
        assert np.min(np.abs(tr.eigenvalues[k, b] - sp_root)) < 1e-9 * abs(sp_root)


def test_neutral_and_real_modes_named(aerosonde):
    r = trim(aerosonde, 30.0, 200.0, mass=11.0)
    ms = modal_analysis(linearize(aerosonde, r, states="V,alpha,q,theta,h"))
    assert set(ms.names()) == {"short_period", "phugoid", "height_neutral"}
    eng = load_model("aerosonde", propulsion="engine")
    ms = modal_analysis(linearize(eng, trim(eng, 30.0, 200.0, mass=11.0),
                                  states="V,alpha,q,theta,omega"))
    assert set(ms.names()) == {"short_period", "phugoid", "shaft_speed"}


def test_bad_matrix_is_refused():
    with pytest.raises(InputError, match="square"):
        modal_analysis(np.zeros((2, 3)), ["a", "b"])
    with pytest.raises(InputError, match="NaN"):
        modal_analysis(np.full((2, 2), np.nan), ["alpha", "q"])


def test_tracking_through_a_frequency_crossing():
    """The short-period frequency sweeps through the phugoid's (0.5 -> 1.5 rad/s against
    0.95): the tracked short-period branch must follow its own roots, not swap."""
    ws = np.linspace(0.5, 1.5, 21)
    As = np.array([_system([-0.3 + 1j * w, -0.3 - 1j * w], [-0.05 + 0.95j, -0.05 - 0.95j])
                   for w in ws])
    tr = track_modes(As, STATES, ws)
    np.testing.assert_allclose(tr.wn["short_period"], np.hypot(0.3, ws), rtol=1e-9)
    np.testing.assert_allclose(tr.wn["phugoid"], np.hypot(0.05, 0.95), rtol=1e-9)


def test_a_slow_alpha_oscillation_with_some_speed_is_not_a_phugoid():
    """The phugoid is the exchange of speed and attitude: a second oscillatory pair that
    is mostly angle of attack, with a little speed (30 % of alpha's scaled size) and no
    attitude, is named by its dominant state, not 'phugoid'. (A built from chosen
    eigenvectors: short period on alpha and q, the other pair on alpha and V.)"""
    from trimopt.linear.modal import modal_analysis

    l1, l2 = -2 + 3j, -0.5 + 1.0j
    v1 = np.array([0.0, 1.0, 0.5j, 0.0])
    v2 = np.array([0.3j * 30, 1.0, 0.0, 0.05])
    W = np.column_stack([v1, v1.conj(), v2, v2.conj()])
    A = (W @ np.diag([l1, l1.conjugate(), l2, l2.conjugate()]) @ np.linalg.inv(W)).real
    names = [m.name for m in modal_analysis(A, ["V", "alpha", "q", "theta"], 30.0).modes]
    assert names == ["short_period", "oscillatory_alpha"]


def test_a_mode_from_its_roots_and_vector_longitudinal_and_lateral_alike():
    """``Mode.from_roots`` (shared by the longitudinal and the lateral identification):
    the characteristics are the closed form of the root pair, the shape is the vector's
    magnitudes over its norm and the phases are relative to its largest component, for
    ``Mode`` and ``LateralMode`` alike."""
    from trimopt.linear.lateral_modes import LateralMode
    from trimopt.linear.modal import Mode

    lam = complex(-0.2, math.sqrt(4.0 - 0.04))  # wn = 2, zeta = 0.1
    v = np.array([3.0 * np.exp(0.7j), -4.0j])  # |v| = 5, largest: the second, phase -90
    m = Mode.from_roots("x", [lam, lam.conjugate()], ("alpha", "q"), v / 5.0)
    assert (m.wn, m.zeta) == pytest.approx((2.0, 0.1), abs=1e-12)
    assert m.period == pytest.approx(2 * math.pi / lam.imag, rel=1e-12)
    assert m.shape == pytest.approx({"alpha": 0.6, "q": 0.8}, abs=1e-15)
    assert m.phase_deg["q"] == 0.0
    assert m.phase_deg["alpha"] == pytest.approx(math.degrees(0.7) + 90.0, abs=1e-12)
    lat = LateralMode.from_roots("dutch_roll", [lam, lam.conjugate()], ("beta", "r"), v,
                                 norm=5.0, phi_beta=1.5)
    assert isinstance(lat, LateralMode) and lat.phi_beta == 1.5 and lat.eigenvalue is None
    assert list(lat.shape.values()) == pytest.approx(list(m.shape.values()), abs=1e-15)
    assert list(lat.phase_deg.values()) == pytest.approx(list(m.phase_deg.values()),
                                                         abs=1e-12)
    assert lat.summary_row() == m.summary_row().split(", period")[0]

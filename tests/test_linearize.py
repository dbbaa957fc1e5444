"""Exact linearisation against finite differences, closed forms and coordinate changes."""

from __future__ import annotations

import math

import numpy as np
import pytest

from trimopt import load_model
from trimopt.errors import InputError, TrimError
from trimopt.linear.linearization import linearize, linearize_batch, linearize_table
from trimopt.steady.tables import trim_table
from trimopt.steady.trimming import trim



def converged(table):
    """Points of a trim table that converged (boolean array)."""
    return np.asarray(table.status, dtype=object) == "converged"


@pytest.fixture(scope="module")
def engine(aerosonde_engine):
    return aerosonde_engine


@pytest.fixture(scope="module")
def table(aerosonde):
    return trim_table(aerosonde, speed=np.linspace(18, 45, 7), altitude=[0.0, 2000.0],
                      flap=np.radians([-10, 0, 10]), mass=11.0)


@pytest.mark.parametrize("axes", ["wind", "body", "stability"])
@pytest.mark.parametrize("which", ["aerosonde", "aerosonde-adaptive"])
def test_exact_jacobian_matches_central_differences_on_a_table(which, axes):
    """At every point of a trim table, |exact - central FD| is within the difference's own
    error: 2x the Richardson truncation estimate |D_2h - D_h|/3 plus round-off
    100 eps M_i/h (M_i the size of the terms of f_i); see FiniteDifferenceCheck. The
    tolerance is ~1e-7 relative, so an error of 1e-5 in any entry fails (next test)."""
    m = load_model(which)
    tab = trim_table(m, speed=np.linspace(18, 45, 5), altitude=[0.0, 2000.0],
                     flap=np.radians([-10, 0, 10]), mass=11.0)
    assert converged(tab).sum() >= 20
    batch = linearize_table(m, tab, axes=axes,
                            states=None if axes == "wind" else "u,w,q,theta,h")
    for i in np.flatnonzero(converged(tab)):
        lin = batch.point(i)
        chk = lin.finite_difference_check()
        assert chk.ok, (i, chk.max_ratio)
        assert chk.max_rel_error < 1e-5


def test_finite_difference_check_can_fail(aerosonde, thesis_point):
    """A Jacobian wrong by 1e-5 relative exceeds the tolerance in every entry above 0.05
    (the tolerance is ~4e-7 absolute here; smaller entries have coarser relative bounds)."""
    lin = linearize(aerosonde, thesis_point)
    chk = lin.finite_difference_check()
    wrong = lin.A * (1 + 1e-5)
    err = np.abs(wrong - chk.A_fd)
    big = np.abs(lin.A) > 0.05
    assert np.all(err[big] > chk.A_tol[big])


def test_finite_difference_relative_error_is_the_documented_ratio(aerosonde, thesis_point):
    """``max_rel_error`` is max |exact - fd| / max(|exact|, |fd|) over the entries larger
    than ten times their tolerance, recomputed here from the report's own arrays and the
    exact A, B; at the thesis point it is ~2e-8 (central differences, step eps^(1/3))."""
    lin = linearize(aerosonde, thesis_point)
    chk = lin.finite_difference_check()
    J, fd = np.hstack([lin.A, lin.B]), np.hstack([chk.A_fd, chk.B_fd])
    tol = np.hstack([chk.A_tol, chk.B_tol])
    mag = np.maximum(np.abs(J), np.abs(fd))
    big = mag > 10 * tol
    assert big.sum() >= 10
    assert chk.max_rel_error == pytest.approx(np.max(np.abs(J - fd)[big] / mag[big]),
                                              rel=1e-12)
    assert 1e-12 < chk.max_rel_error < 2e-7


def test_closed_form_entries(aerosonde, thesis_point):
    """Entries that follow from the equations by hand (wind-axis force equations and the
    moment transfer of longitudinal.py): dVdot/dtheta = -g cos(gamma), dthetadot/dq = 1,
    dalphadot/dT = -sin(alpha)/(m V + qbar S c CLad/(2V)); thrust also changes alpha_dot,
    hence CL by CLad c/(2V) dalphadot, hence drag and the moment:
    dVdot/dT = (cos(alpha) - dD/dT)/m and
    Jy dqdot/dT = (z_hub - z_cg) + qbar S c Cmad c/(2V) dad/dT + r_z dFx/dT - r_x dFz/dT."""
    r = thesis_point
    lin = linearize(aerosonde, r)
    s = aerosonde.data.sections
    m, g = 11.0, s["environment"]["g"]
    frac = (m - 8.5) / 5.0
    z_cg = s["mass"]["cg_empty"][2] + frac * (s["mass"]["cg_gross"][2] - s["mass"]["cg_empty"][2])
    Jy = s["mass"]["Jy_empty"] + frac * (s["mass"]["Jy_gross"] - s["mass"]["Jy_empty"])
    V, a = r.states["V"], r.states["alpha"]
    qbar = r.outputs["qbar"]
    S, c = s["geometry"]["S"], s["geometry"]["c"]
    den = m * V + qbar * S * c * s["aero"]["CLalphadot"] / (2 * V)
    iV, ia, iq, it = (lin.states.index(n) for n in ("V", "alpha", "q", "theta"))
    iT = lin.inputs.index("thrust")
    assert lin.A[iV, it] == pytest.approx(-g * math.cos(r.states["theta"] - a), rel=1e-12)
    assert lin.A[it, iq] == 1.0
    ae = s["aero"]
    x_cg = s["mass"]["cg_empty"][0] + frac * (s["mass"]["cg_gross"][0] - s["mass"]["cg_empty"][0])
    dad = -math.sin(a) / den
    dL = qbar * S * ae["CLalphadot"] * c / (2 * V) * dad
    CL = r.outputs["CL"]
    dD = 2 * (CL - ae["CLmind"]) / (math.pi * ae["osw"] * aerosonde.data.AR) * dL
    dFx = -dD * math.cos(a) + dL * math.sin(a)
    dFz = -dD * math.sin(a) - dL * math.cos(a)
    rx, rz = s["geometry"]["r_ac"][0] - x_cg, s["geometry"]["r_ac"][2] - z_cg
    dM = (0.0 - z_cg) + qbar * S * c * ae["Cmalphadot"] * c / (2 * V) * dad + rz * dFx - rx * dFz
    assert lin.B[iV, iT] == pytest.approx((math.cos(a) - dD) / m, rel=1e-12)
    assert lin.B[ia, iT] == pytest.approx(dad, rel=1e-12)
    assert lin.B[iq, iT] == pytest.approx(dM / Jy, rel=1e-12)
    np.testing.assert_array_equal(lin.C, np.eye(4))
    np.testing.assert_array_equal(lin.D, np.zeros((4, 3)))


def test_body_axes_are_a_similarity_transform_at_trim(aerosonde, thesis_point):
    """At an equilibrium the exact body-axis A is T A_wind T^-1 with T = d(u, w)/d(V, alpha)
    (the term dT/dt x0 vanishes because Vdot = alphadot = 0), B_body = T B_wind."""
    lw = linearize(aerosonde, thesis_point)
    lb = linearize(aerosonde, thesis_point, axes="body")
    V, a = thesis_point.states["V"], thesis_point.states["alpha"]
    T = np.eye(4)
    T[:2, :2] = [[math.cos(a), -V * math.sin(a)], [math.sin(a), V * math.cos(a)]]
    np.testing.assert_allclose(lb.A, T @ lw.A @ np.linalg.inv(T), rtol=1e-10, atol=1e-10)
    np.testing.assert_allclose(lb.B, T @ lw.B, rtol=1e-10, atol=1e-10)
    # stability axes: w = 0 at the point, and the eigenvalues do not depend on the axes
    ls = linearize(aerosonde, thesis_point, axes="stability")
    assert ls.point["alpha"] == pytest.approx(a)
    for other in (lb, ls):
        np.testing.assert_allclose(np.sort_complex(other.eigenvalues()),
                                   np.sort_complex(lw.eigenvalues()), rtol=1e-10)


def test_batch_equals_pointwise(aerosonde, table):
    batch = linearize_table(aerosonde, table, outputs="V,CL,load_factor")
    assert batch.A.shape == (table.x.shape[0], 4, 4)
    for i in (0, 5, len(table.x) - 1):
        if not converged(table)[i]:
            assert np.isnan(batch.A[i]).all()
            continue
        one = linearize(aerosonde, x=table.x[i], u=table.u[i], p=table.p[i],
                        outputs="V,CL,load_factor")
        np.testing.assert_allclose(batch.A[i], one.A, rtol=1e-13, atol=1e-13)
        np.testing.assert_allclose(batch.C[i], one.C, rtol=1e-13, atol=1e-13)


def test_statespace_keeps_names(aerosonde, thesis_point):
    sys = linearize(aerosonde, thesis_point, outputs="V,gamma").to_statespace()
    assert sys.state_labels == ["V", "alpha", "q", "theta"]
    assert sys.input_labels == ["elevator", "flap", "thrust"]
    assert sys.output_labels == ["V", "gamma"]


def test_gamma_output_row_is_theta_minus_alpha(aerosonde, thesis_point):
    lin = linearize(aerosonde, thesis_point, outputs="gamma")
    np.testing.assert_allclose(lin.C, [[0, -1, 0, 1]], atol=1e-15)


def test_engine_omega_residualised_preserves_dc_gain(engine):
    """Quasi-steady elimination of the shaft speed keeps the steady-state gain exactly
    (-C A^-1 B is invariant under residualisation), and throttle still acts."""
    r = trim(engine, 30.0, 200.0, mass=11.0)
    red = linearize(engine, r)
    full = linearize(engine, r, states="V,alpha,q,theta,omega", outputs="V,alpha,q,theta")
    assert red.residualized == ("omega",)
    dc_red = -red.C @ np.linalg.solve(red.A, red.B)
    dc_full = -full.C @ np.linalg.solve(full.A, full.B)
    np.testing.assert_allclose(dc_red, dc_full, rtol=1e-9, atol=1e-12)
    assert abs(red.B[0, red.inputs.index("throttle")]) > 1.0
    # the slow (phugoid) roots move by less than 10 % when omega is residualised
    slow = lambda ev: ev[np.argmin(np.abs(ev))]  # noqa: E731
    assert abs(slow(red.eigenvalues()) - slow(full.eigenvalues())) < \
        0.1 * abs(slow(full.eigenvalues()))


def test_untrimmed_general_point(aerosonde, thesis_point):
    x = thesis_point.x.copy()
    x[1] += 0.05
    lin = linearize(aerosonde, x=x, u=thesis_point.u, p=thesis_point.p)
    assert lin.point_status == "not trimmed" and not lin.trimmed
    assert lin.status == "converged"  # the linearisation itself is exact at any point
    assert abs(lin.xdot0[0]) > 1e-3  # not an equilibrium, and it says so
    assert lin.finite_difference_check().ok


@pytest.mark.parametrize("kw, words", [
    (dict(states="V,alpha,beta"), ["'beta'", "V, alpha, q, theta, h, x"]),
    (dict(states="u,w,q,theta"), ["'u'", "body"]),
    (dict(inputs="elevator,aileron"), ["'aileron'", "elevator, flap, thrust"]),
    (dict(outputs="CL,lift_coefficient"), ["'lift_coefficient'", "CL"]),
    (dict(axes="earth"), ["'earth'", "wind, body, stability"]),
])
def test_bad_names_are_clear_errors(aerosonde, thesis_point, kw, words):
    with pytest.raises(InputError) as exc:
        linearize(aerosonde, thesis_point, **kw)
    for w in words:
        assert w in str(exc.value)


def test_not_converged_point_is_refused(aerosonde):
    # inside the declared speeds (15-50 m/s) but untrimmable: the elevator needs -44 deg
    r = trim(aerosonde, 15.0, 0.0, mass=11.0, raise_on_failure=False)
    assert not r.ok
    with pytest.raises(TrimError) as exc:
        linearize(aerosonde, r)
    assert "not a valid trim" in str(exc.value)


def test_batch_shape_errors(aerosonde):
    with pytest.raises(InputError):
        linearize_batch(aerosonde, np.zeros((3, 5)), np.zeros((3, 3)), np.zeros((3, 1)))


def test_engine_model_jacobian_matches_central_differences():
    """The propeller and engine tables are smooth interpolants, so the same FD bound holds
    with the shaft speed as a state (engine limits leave some points untrimmed)."""
    m = load_model("aerosonde", propulsion="engine")
    tab = trim_table(m, speed=np.linspace(20, 40, 5), altitude=[0.0, 1000.0], mass=11.0)
    assert converged(tab).sum() >= 4
    batch = linearize_table(m, tab, states="V,alpha,q,theta,omega")
    for i in np.flatnonzero(converged(tab)):
        chk = batch.point(i).finite_difference_check()
        assert chk.ok, (i, chk.max_ratio)


def test_select_is_a_sub_model(aerosonde, thesis_point):
    full = linearize(aerosonde, thesis_point, states="V,alpha,q,theta,h",
                     outputs="V,alpha,CL")
    sub = full.select(states="alpha,q", inputs="elevator", outputs="CL")
    direct = linearize(aerosonde, thesis_point, states="alpha,q", inputs="elevator",
                       outputs="CL")
    np.testing.assert_allclose(sub.A, direct.A, rtol=1e-14)
    np.testing.assert_allclose(sub.B, direct.B, rtol=1e-14)
    np.testing.assert_allclose(sub.C, direct.C, rtol=1e-14)
    with pytest.raises(InputError, match="'theta' is not in this linearisation"):
        sub.select(states="theta")


@pytest.mark.parametrize("chunk", [None, 7, 1])
def test_batch_chunking_does_not_change_results(aerosonde, table, chunk):
    ref = linearize_table(aerosonde, table)
    other = linearize_table(aerosonde, table, chunk=chunk)
    ok = converged(table)
    np.testing.assert_array_equal(ref.A[ok], other.A[ok])
    np.testing.assert_array_equal(ref.B[ok], other.B[ok])
    assert np.isnan(other.A[~ok]).all()

"""Lateral linearisation and modes of the 6-DOF Aerosonde: the exact Jacobian against the
classical body-axis lateral equations built from the model file's derivatives, the
classical mode approximations (with their differences explained), MIL-F-8785C 3.3.1
levels, roll-spiral coupling, controllability, and the CLI."""

import json
import math

import numpy as np
import pytest

from trimopt import load_model
from trimopt.cli import main
from trimopt.linear.lateral_analysis import analyse_lateral, linearize_lateral
from trimopt.linear.lateral_handling import (dutch_roll_level, lateral_handling_qualities,
                                             roll_mode_level, roll_spiral_level, spiral_level)
from trimopt.linear.lateral_modes import lateral_modes
from trimopt.physics.atmosphere import isa
from trimopt.steady.trimming import trim

G = 9.81


@pytest.fixture(scope="module")
def six_dof():
    return load_model("aerosonde", dynamics="six_dof")


def classical_lateral(model, r, mass=11.0):
    """The body-axis small-perturbation lateral equations (Etkin & Reid Sec. 4.9, Nelson
    Sec. 5.3) from the model file's coefficients, written out here by hand.

    beta_dot = Y_beta/V beta + sin(a0) p - cos(a0) r + g cos(theta0)/V phi, where the body
    side force per beta is qbar S (CYbeta - CD) (the wind-axis drag tilts with beta); the
    moments include the side force's transfer from r_ac to the CG (arm z for roll, x for
    yaw), and the primed derivatives carry Jxz."""
    d = model.data.sections
    la, geo, ms, lm = d["lateral_aero"], d["geometry"], d["mass"], d["lateral_mass"]
    frac = (mass - ms["mass_empty"]) / (ms["mass_gross"] - ms["mass_empty"])

    def lerp(sec, k):
        return sec[k + "_empty"] + frac * (sec[k + "_gross"] - sec[k + "_empty"])

    Ix, Iz, Ixz = lerp(lm, "Jx"), lerp(lm, "Jz"), lerp(lm, "Jxz")
    cg = np.array(ms["cg_empty"]) + frac * (np.array(ms["cg_gross"]) - ms["cg_empty"])
    rx, _, rz = np.array(geo["r_ac"]) - cg
    V = r.states["V"]
    Q, S, b = 0.5 * isa(r.conditions["altitude"])[2] * V * V, geo["S"], geo["b"]
    a0, th = r.states["alpha"], r.states["theta"]
    CYb = la["CYbeta"] - r.outputs["CD"]
    Lb = Q * S * b * la["Clbeta"] - rz * Q * S * CYb
    Nb = Q * S * b * la["Cnbeta"] + rx * Q * S * CYb
    k = Q * S * b * b / (2 * V)
    Lp, Lr, Np, Nr = k * la["Clp"], k * la["Clr"], k * la["Cnp"], k * la["Cnr"]
    Gm = Ix * Iz - Ixz**2

    def primed(L, N):
        return (Iz * L + Ixz * N) / Gm, (Ixz * L + Ix * N) / Gm

    (Lb_, Nb_), (Lp_, Np_), (Lr_, Nr_) = primed(Lb, Nb), primed(Lp, Np), primed(Lr, Nr)
    A = np.array([[Q * S * CYb / (mass * V), math.sin(a0), -math.cos(a0), G * math.cos(th) / V],
                  [Lb_, Lp_, Lr_, 0.0], [Nb_, Np_, Nr_, 0.0], [0.0, 1.0, math.tan(th), 0.0]])
    return A, dict(Yb=Q * S * CYb / mass, Lb=Lb_, Lp=Lp_, Lr=Lr_, Nb=Nb_, Np=Np_, Nr=Nr_, V=V)


@pytest.mark.parametrize("V", [18.0, 25.0, 35.0])
def test_exact_jacobian_equals_the_classical_lateral_equations(six_dof, V):
    """Wings-level trim: the CasADi Jacobian equals the hand-built classical matrix to
    round-off (measured 3e-16 relative) and the stability-axis model is the same system
    (eigenvalues equal)."""
    r = trim(six_dof, V, 200.0, mass=11.0)
    lin = linearize_lateral(six_dof, r, axes="body")
    A, _ = classical_lateral(six_dof, r)
    assert lin.states == ("beta", "p", "r", "phi") and lin.inputs == ("aileron", "rudder")
    np.testing.assert_allclose(lin.A, A, rtol=0, atol=1e-12 * np.max(np.abs(A)))
    stab = linearize_lateral(six_dof, r, axes="stability")
    e1, e2 = (np.sort_complex(np.linalg.eigvals(x.A)) for x in (lin, stab))
    np.testing.assert_allclose(e1, e2, rtol=1e-10)
    # stability axes: beta_dot has no p term (w0 = 0) and -1 on r (Etkin & Reid Eq. 4.9,20)
    assert abs(stab.A[0, 1]) < 1e-12 and stab.A[0, 2] == pytest.approx(-1.0, abs=1e-12)


@pytest.mark.parametrize("V", [18.0, 25.0, 35.0])
def test_classical_mode_approximations(six_dof, V):
    """The classical approximations (Etkin & Reid Sec. 6.8, Nelson Sec. 5.4) against the
    exact modes, with the measured differences as the tolerances' basis:

    - roll: lambda ~ L'p; exact is 3-7 % slower (measured 6.5 % at 18 m/s, 3.2 % at 35):
      the Dutch roll takes part of the roll through L'beta;
    - spiral: lambda ~ -E/D of the characteristic polynomial (the small root); measured
      2 % at 18 m/s, 0.2 % at 35 m/s;
    - Dutch roll, 2-DOF (beta, r) approximation wn^2 = N'beta + (Y_beta N'r)/V,
      2 zeta wn = -(Y_beta/V + N'r): its wn is 30 % low because the Aerosonde's dihedral
      effect (Clbeta = -0.13 against Cnbeta = 0.073) couples roll into the oscillation;
      without L'beta the same exact model's wn comes within 8 % of the approximation."""
    r = trim(six_dof, V, 200.0, mass=11.0)
    an = analyse_lateral(six_dof, r)
    A, k = classical_lateral(six_dof, r)
    roll, spiral, dr = (an.modes[n] for n in ("roll", "spiral", "dutch_roll"))
    assert roll.eigenvalue == pytest.approx(k["Lp"], rel=0.08)
    assert roll.eigenvalue > k["Lp"]  # slower than the one-DOF roll
    c = np.poly(A).real
    assert spiral.eigenvalue == pytest.approx(-c[4] / c[3], rel=0.04)
    wn2 = k["Nb"] + k["Yb"] * k["Nr"] / V
    wn_a = math.sqrt(wn2)
    z_a = -(k["Yb"] / V + k["Nr"]) / (2 * wn_a)
    assert 0.6 < wn_a / dr.wn < 0.75
    assert z_a == pytest.approx(dr.zeta, rel=0.25)
    A0 = A.copy()
    A0[1, 0] = 0.0
    ev0 = np.linalg.eigvals(A0)
    wn0 = abs(ev0[np.argmax(ev0.imag)])
    assert wn_a == pytest.approx(wn0, rel=0.08)


def test_mode_keys_and_time_to_double(six_dof):
    r = trim(six_dof, 25.0, 200.0, mass=11.0)
    d = analyse_lateral(six_dof, r).to_dict()
    names = [m["name"] for m in d["modes"]]
    assert names == ["dutch_roll", "roll", "spiral"]
    m = {x["name"]: x for x in d["modes"]}
    assert m["dutch_roll"]["wn_rad_s"] > 0 and 0 < m["dutch_roll"]["zeta"] < 1
    assert m["roll"]["tau_s"] == pytest.approx(-1 / m["roll"]["eigenvalue"], rel=1e-14)
    sp = m["spiral"]
    if sp["eigenvalue"] > 0:  # the Aerosonde's spiral is mildly divergent
        assert sp["time_to_double_s"] == pytest.approx(math.log(2) / sp["eigenvalue"])
    else:
        assert sp["time_to_half_s"] == pytest.approx(-math.log(2) / sp["eigenvalue"])
    assert d["controllability"]["controllable"] and d["observability"]["observable"]


def test_full_model_has_both_sets_of_modes_and_psi_adds_heading(six_dof):
    r = trim(six_dof, 25.0, 200.0, mass=11.0)
    full = analyse_lateral(six_dof, r, full=True)
    names = [m["name"] for m in full.to_dict()["modes"]]
    for n in ("dutch_roll", "roll", "spiral", "short_period", "phugoid"):
        assert n in names
    lat = analyse_lateral(six_dof, r)
    # the full model decouples at the wings-level trim: the same lateral roots
    for n in ("dutch_roll", "roll", "spiral"):
        assert full.modes[n].roots[0] == pytest.approx(lat.modes[n].roots[0], rel=1e-9)
    assert full.linearization.A.shape == (12, 12)
    assert analyse_lateral(six_dof, r, psi=True).modes.names()[-1] == "heading"


def test_roll_spiral_coupling_is_detected_and_judged():
    """A lateral matrix with two complex pairs (Dutch roll mostly beta/r; the other mostly
    p/phi, a 'lateral phugoid'), built by similarity from chosen roots and eigenvectors."""
    lam = [-0.3 + 2.0j, -0.3 - 2.0j, -0.4 + 0.6j, -0.4 - 0.6j]
    dr = np.array([1.0, 0.2j, 1.5 + 0.5j, 0.05])      # beta, p, r, phi
    rs = np.array([0.02, 0.6 + 0.2j, 0.05, 1.0])
    Vm = np.column_stack([dr, dr.conj(), rs, rs.conj()])
    A = (Vm @ np.diag(lam) @ np.linalg.inv(Vm)).real
    ms = lateral_modes(A, ("beta", "p", "r", "phi"), 25.0)
    assert ms.roll_spiral_coupled and ms.names() == ["dutch_roll", "roll_spiral"]
    assert ms["roll_spiral"].wn == pytest.approx(abs(lam[2]), rel=1e-10)
    zw = ms["roll_spiral"].zeta * ms["roll_spiral"].wn
    assert zw == pytest.approx(0.4, rel=1e-10)
    hq = lateral_handling_qualities(ms, "B")
    lv = {r.name: r.level for r in hq.requirements}
    assert lv["roll_spiral_coupling"] == 2  # 0.3 <= 0.4 < 0.5 (3.3.1.4)
    assert {r.name: r.level for r in lateral_handling_qualities(ms, "A").requirements}[
        "roll_spiral_coupling"] == 4  # not permitted in Category A


def test_separate_roll_and_spiral_are_judged_by_tables_vii_and_viii():
    """A lateral matrix built by similarity: Dutch roll -0.3 +- 2j, a roll root -0.8
    (tau = 1.25 s, mostly p/phi) and a divergent spiral +0.05 (time to double
    ln 2 / 0.05 = 13.86 s, mostly phi). MIL-F-8785C, Class I: tau <= 1.0 s (Category A,
    C) or 1.4 s (B) for Level 1, 1.4 s (A, C) for Level 2 (Table VII); the spiral needs
    12 s (A) or 20 s (B, C) for Level 1, 8 s for Level 2 (Table VIII)."""
    lam = [-0.3 + 2.0j, -0.3 - 2.0j, -0.8, 0.05]
    dr = np.array([1.0, 0.2j, 1.5 + 0.5j, 0.05])      # beta, p, r, phi
    roll = np.array([0.01, -0.8, 0.1, 1.0])
    spiral = np.array([0.02, 0.05, 0.3, 1.0])
    Vm = np.column_stack([dr, dr.conj(), roll, spiral])
    A = (Vm @ np.diag(lam) @ np.linalg.inv(Vm)).real
    ms = lateral_modes(A, ("beta", "p", "r", "phi"), 25.0)
    assert not ms.roll_spiral_coupled and ms.names() == ["dutch_roll", "roll", "spiral"]
    expect = {"A": (2, 1, "1, L2 1.4", "12, L2 8"), "B": (1, 2, "1.4, L2 3", "20, L2 8"),
              "C": (2, 2, "1, L2 1.4", "20, L2 8")}
    for cat, (roll_level, spiral_level_, roll_lim, spiral_lim) in expect.items():
        req = {r.name: r for r in lateral_handling_qualities(ms, cat, "I").requirements}
        tau, t2 = req["roll_time_constant"], req["spiral_time_to_double"]
        assert tau.value == pytest.approx(1.25, rel=1e-10) and tau.level == roll_level
        assert tau.limits.startswith(f"maximum tau (s): L1 {roll_lim}")
        assert t2.value == pytest.approx(math.log(2) / 0.05, rel=1e-10)
        assert t2.level == spiral_level_
        assert t2.limits == f"minimum time to double (s): L1 {spiral_lim}, L3 4"


@pytest.mark.parametrize("cat", ["A", "B", "C"])
@pytest.mark.parametrize("cls", ["I", "II", "III", "IV"])
def test_spiral_levels_2_and_3_need_8_and_4_s_in_every_category_and_class(cat, cls):
    """MIL-F-8785C Table VIII: the Level 2 and 3 minimum times to double are 8 s and 4 s
    for every class and flight-phase category."""
    assert [spiral_level(math.log(2) / t2, cat, cls) for t2 in (8.1, 7.9, 4.1, 3.9)] == [
        2, 3, 3, 4]


@pytest.mark.parametrize("wn,zeta,cat,cls,level", [
    (1.0, 0.35, "A", "I", 1), (0.99, 0.5, "A", "I", 2), (0.5, 0.7, "A", "II", 1),
    (1.0, 0.18, "A", "I", 2), (0.5, 0.3, "B", "I", 1), (1.0, 0.079, "B", "I", 2),
    (2.0, 0.021, "B", "I", 3), (2.0, -0.01, "B", "I", 4), (0.39, 0.5, "B", "I", 4),
    (0.9, 0.2, "C", "I", 2), (0.9, 0.2, "C", "II", 1), (1.1, 0.1, "C", "II", 1)])
def test_dutch_roll_levels_follow_table_vi(wn, zeta, cat, cls, level):
    assert dutch_roll_level(wn, zeta, None, cat, cls) == level


def test_dutch_roll_phi_beta_raises_the_damping_minimum():
    """wn^2 |phi/beta| = 4 * 10 = 40 > 20: Level 1 needs zeta wn >= 0.15 + 0.014 * 20
    = 0.43 (Category B)."""
    assert dutch_roll_level(2.0, 0.2, 10.0, "B") == 2     # zeta wn = 0.4
    assert dutch_roll_level(2.0, 0.22, 10.0, "B") == 1    # 0.44
    assert dutch_roll_level(2.0, 0.2, 1.0, "B") == 1      # 4 < 20: no increase


@pytest.mark.parametrize("tau,cat,cls,level", [(1.0, "A", "I", 1), (1.2, "A", "I", 2),
                                               (1.2, "A", "III", 1), (1.4, "B", "IV", 1),
                                               (2.9, "B", "I", 2), (9.0, "C", "I", 3),
                                               (11.0, "C", "II", 4), (-1.0, "B", "I", 4)])
def test_roll_levels_follow_table_vii(tau, cat, cls, level):
    assert roll_mode_level(tau, cat, cls) == level


@pytest.mark.parametrize("t2,cat,cls,level", [(12.5, "A", "I", 1), (12.5, "B", "I", 2),
                                              (12.5, "A", "II", 2), (20.0, "C", "IV", 1),
                                              (5.0, "B", "I", 3), (3.0, "A", "I", 4)])
def test_spiral_levels_follow_table_viii(t2, cat, cls, level):
    assert spiral_level(math.log(2) / t2, cat, cls) == level
    assert spiral_level(-0.1, cat, cls) == 1  # convergent


def test_roll_spiral_levels():
    assert [roll_spiral_level(z, "C") for z in (0.5, 0.31, 0.15, 0.1)] == [1, 2, 3, 4]


def test_longitudinal_model_is_refused_with_the_way_out(aerosonde):
    from trimopt import InputError

    r = trim(aerosonde, 25.0, 200.0, mass=11.0)
    with pytest.raises(InputError, match='dynamics="six_dof"'):
        analyse_lateral(aerosonde, r)


def test_cli_lateral_and_full(capsys):
    cond = ["linearize", "--speed", "25", "--altitude", "200", "--mass", "11"]
    assert main([*cond, "--lateral", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["states"] == ["beta", "p", "r", "phi"]
    assert isinstance(d["modes"], list) and {m["name"] for m in d["modes"]} == {
        "dutch_roll", "roll", "spiral"}
    hq = d["handling_qualities"]
    assert {r["clause"].split()[0] for r in hq["requirements"]} == {"3.3.1.1", "3.3.1.2",
                                                                    "3.3.1.3"}
    assert main([*cond, "--full", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert len(d["states"]) == 12 and "short_period" in [m["name"] for m in d["modes"]]
    assert main([*cond, "--lateral", "--psi", "--axes", "stability"]) == 0
    out = capsys.readouterr().out
    assert "heading" in out and "Dutch" not in out and "dutch_roll" in out
    assert main([*cond, "--psi"]) == 2

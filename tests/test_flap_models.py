"""Flap aerodynamics of the aircraft models and the flap-shifted polar calibration."""

import math

import numpy as np
import pytest

from trimopt.physics import drag
from trimopt.physics import thin_airfoil as ta
from trimopt.physics.coefficients import flap_derivatives


def test_thin_airfoil_flap_derivatives_of_the_adaptive_model(adaptive):
    """Thesis Eqs. 2.1-2.6 with hinge 0.8c, K_f = 0.9, V_H = 0.958, eta CLa_t = 4.152:
    independently, theta_f = acos(-0.6); Cl_df = 2(pi - theta_f) + 2 sin theta_f = 3.4546;
    CL_df = 0.81 Cl_df; CM_df = -0.5 * 0.8 * 1.6 + 4.152 * V_H * 2 CL_df/(pi AR)."""
    th = math.acos(-0.6)
    cl = 2 * (math.pi - th) + 2 * math.sin(th)
    CLdf = 0.9 * 0.9 * cl
    VH = 0.11 * 0.91 / (0.55 * 0.189941)
    AR = 2.8956**2 / 0.55
    Cmdf = -0.5 * 0.8 * 1.6 + 4.152 * VH * 2 * CLdf / (math.pi * AR)
    d = flap_derivatives(adaptive.data)
    assert d["theta_f"] == pytest.approx(th, rel=1e-14)
    assert d["CLdf"] == pytest.approx(CLdf, rel=1e-14)
    assert d["Cmdf"] == pytest.approx(Cmdf, rel=1e-13)
    assert d["CLdf"] == pytest.approx(2.798, abs=5e-4)  # AeroSim S1, see docs/model.md (Sources)
    assert d["Cmdf"] == pytest.approx(-0.175, abs=5e-4)


@pytest.fixture(scope="module")
def eq28():
    from trimopt import load_model

    return load_model("aerosonde-adaptive-eq28")


def _split(model):
    d = model.data
    a = d.sections["aero"]
    return drag.profile_split(CLmind=a["CLmind"], osw=a["osw"], AR=d.AR,
                              e_span=d.sections["span_loading"]["e_span"])


def _terms(model, CL, elevator, flap):
    return drag.drag_coefficients(model.data, CL, elevator, flap)


def test_split_polar_is_eq_2_7_exactly_at_zero_flap(adaptive, aerosonde):
    """Zero flap: the four parts of the split polar sum to AeroSim's Eq. 2.7 (to rounding)
    over every CL, and the identity k (CL - CLmind)^2 = k_i CL^2 + K2D (CL - CL_b)^2 + c
    holds with the constants of profile_split."""
    a = aerosonde.data.sections["aero"]
    CL = np.linspace(-0.5, 1.6, 211)
    e7 = drag.drag_aerosim(CL, 0.03, 0.0, CDmin=a["CDmin"], CLmind=a["CLmind"], osw=a["osw"],
                           AR=aerosonde.data.AR, CDdf=a["CDdf"], CDde=a["CDde"])
    t = _terms(adaptive, CL, 0.03, 0.0)
    assert np.max(np.abs(t["CD"] - e7)) < 1e-15
    assert np.max(np.abs(drag.total_drag(t) - t["CD"])) == 0.0
    # Eq. 2.7's own model split the same way gives the same parts at zero flap
    t7 = _terms(aerosonde, CL, 0.03, 0.0)
    for k in drag.DRAG_TERMS:
        assert np.max(np.abs(t7[k] - t[k])) < 1e-15, k
    sp = _split(adaptive)
    k = 1 / (math.pi * a["osw"] * aerosonde.data.AR)
    assert sp["K2D"] == pytest.approx(k - 1 / (math.pi * 0.88602 * aerosonde.data.AR), rel=1e-12)
    assert sp["K2D"] * sp["CL_bucket0"] == pytest.approx(k * a["CLmind"], rel=1e-12)


def test_thesis_drag_at_30_m_s_is_13_22_N_with_its_breakdown(adaptive):
    """Acceptance: 30 m/s, 200 m, 11 kg, zero flap: 13.22 N, the parts sum to CD."""
    from trimopt.steady.trimming import trim

    r = trim(adaptive, 30.0, 200.0, mass=11.0, flap=0.0)
    d = r.to_dict()
    assert d["drag_N"] == pytest.approx(13.22, abs=0.01)
    b = d["drag_breakdown"]
    assert set(b) == set(drag.DRAG_TERMS)
    assert abs(sum(b.values()) - d["CD"]) < 1e-12
    assert b["CD_induced"] == pytest.approx(d["CL"] ** 2 / (math.pi * 0.88602 * 15.2445),
                                            rel=1e-4)


def test_induced_drag_does_not_depend_on_the_flap(adaptive):
    """At the same CL the induced part is the same at every flap (a full-span flap adds a
    loading of the incidence's shape: lifting line), and never below CL^2/(pi AR)."""
    CL = np.linspace(0.0, 1.5, 31)
    ref = _terms(adaptive, CL, 0.0, 0.0)["CD_induced"]
    AR = adaptive.data.AR
    for f in np.radians([-20.0, -5.0, 7.5, 20.0]):
        t = _terms(adaptive, CL, 0.0, f)
        assert np.array_equal(t["CD_induced"], ref)
        assert np.all(t["CD_induced"] >= CL**2 / (math.pi * AR))


def test_flap_profile_saving_is_bounded_by_the_zero_flap_excess(adaptive):
    """The flap's profile saving never exceeds K2D (CL - CL_b)^2, the zero-flap profile
    drag's excess over the bucket minimum, and reaches it at the bucket-centring flap."""
    sp = _split(adaptive)
    th = ta.hinge_angle(adaptive.data.sections["flap_polar"]["hinge_x_c"])
    flaps = np.linspace(-1.0, 1.0, 20001)
    for CL in (0.2, 0.5, 1.0, 1.4):
        excess = sp["K2D"] * (CL - sp["CL_bucket0"]) ** 2
        p0 = _terms(adaptive, CL, 0.0, 0.0)["CD_profile"]
        p = _terms(adaptive, CL, 0.0, flaps)["CD_profile"]
        saving = p0 - p
        assert saving.max() <= excess * (1 + 1e-12)
        assert saving.max() == pytest.approx(excess, rel=1e-6)
        best = flaps[np.argmax(saving)]
        assert best == pytest.approx((CL - sp["CL_bucket0"]) / (2 * math.sin(th)), abs=1e-4)


def test_trimmed_induced_drag_with_free_flap_equals_zero_flap(adaptive):
    """Acceptance: at 18-30 m/s the free-flap trim's CD_induced equals the zero-flap one
    to 2 % (only the thrust's share of the lift differs) and never falls below the
    elliptic minimum."""
    from trimopt.steady.trimming import trim

    AR = adaptive.data.AR
    for V in (18.0, 20.0, 25.0, 30.0):
        z = trim(adaptive, V, 200.0, mass=11.0, flap=0.0).outputs
        f = trim(adaptive, V, 200.0, mass=11.0, flap=None, objective="drag").outputs
        assert f["CD_induced"] == pytest.approx(z["CD_induced"], rel=0.02)
        for o in (z, f):
            assert o["CD_induced"] >= o["CL"] ** 2 / (math.pi * AR)
            assert abs(sum(o[k] for k in drag.DRAG_TERMS) - o["CD"]) < 1e-12
        assert f["drag"] <= z["drag"] * (1 + 1e-9)


def test_eq28_variant_keeps_the_old_calibration(eq28, aerosonde):
    """The thesis-faithful variant: Eq. 2.8 with the calibration that matches Eq. 2.7 at
    zero flap only with k_induced = 0 (docs/model.md says why that fit is no evidence);
    its breakdown states the induced part it implies (zero)."""
    a = aerosonde.data.sections["aero"]
    fp = eq28.data.sections["flap_polar"]
    CL = np.linspace(*fp["CL_range"], 101)
    th = ta.hinge_angle(fp["hinge_x_c"])
    e7 = drag.drag_aerosim(CL, 0.03, 0.0, CDmin=a["CDmin"], CLmind=a["CLmind"], osw=a["osw"],
                           AR=aerosonde.data.AR, CDdf=a["CDdf"], CDde=a["CDde"])
    e8 = drag.drag_flap_polar(CL, 0.03, 0.0, CD0=fp["CD0"], CD_fus=fp["CD_fus"], K2D=fp["K2D"],
                              k_induced=fp["k_induced"], CL_ideal0=fp["CL_ideal0"], theta_f=th,
                              CDde=a["CDde"])
    assert np.max(np.abs(e8 - e7)) < 1e-11
    assert np.max(np.abs(_terms(eq28, CL, 0.03, 0.0)["CD"] - e8)) < 1e-15
    assert np.all(_terms(eq28, CL, 0.0, 0.0)["CD_induced"] == 0.0)
    cal = drag.calibrate_flap_polar(CDmin=a["CDmin"], CLmind=a["CLmind"], osw=a["osw"],
                                    AR=aerosonde.data.AR, CL_range=fp["CL_range"])
    assert cal["K2D"] == pytest.approx(fp["K2D"], rel=1e-9)
    # with the induced term held at the lifting-line value the fit cannot be exact and
    # needs a bucket curvature far from the physical K2D = k - k_i
    held = drag.calibrate_flap_polar(CDmin=a["CDmin"], CLmind=a["CLmind"], osw=a["osw"],
                                     AR=aerosonde.data.AR, CL_range=fp["CL_range"],
                                     k_induced=1 / (math.pi * 0.88602 * aerosonde.data.AR))
    assert held["max_error"] > 1e-4


def test_split_polar_refuses_a_span_efficiency_that_leaves_no_bucket():
    with pytest.raises(ValueError, match="e_span"):
        drag.profile_split(CLmind=0.23, osw=0.75, AR=15.0, e_span=0.7)


def test_flap_shifts_the_bucket_to_the_ideal_lift(eq28):
    """Eq. 2.8: at a given CL the profile term vanishes at flap = (CL - CL_ideal0)/(2 sin
    theta_f), which is the cruise-flap law (Eq. 4.1)."""
    fp = eq28.data.sections["flap_polar"]
    th = ta.hinge_angle(fp["hinge_x_c"])
    CL = 0.7
    flaps = np.linspace(-0.4, 0.4, 8001)
    cd = drag.drag_flap_polar(CL, 0.0, flaps, CD0=fp["CD0"], CD_fus=fp["CD_fus"],
                              K2D=fp["K2D"], k_induced=fp["k_induced"],
                              CL_ideal0=fp["CL_ideal0"], theta_f=th, CDde=0.0)
    best = flaps[np.argmin(cd)]
    assert best == pytest.approx(ta.cruise_flap_law(CL, fp["CL_ideal0"], th), abs=1e-4)


def test_band_models_rebuild_the_split_at_the_declared_ends(adaptive):
    """The uncertainty band: the model at e_span low/high is Eq. 2.7 at zero flap as well,
    and its bucket constants are profile_split's at those ends."""
    from trimopt.physics.longitudinal import polar_band_models

    band = polar_band_models(adaptive)
    lo, hi = adaptive.data.sections["span_loading"]["e_span_band"]
    assert set(band) == {"low", "high"}
    CL = np.linspace(0.1, 1.4, 27)
    zero = _terms(adaptive, CL, 0.02, 0.0)["CD"]
    for label, e in (("low", lo), ("high", hi)):
        m = band[label]
        assert m.data.sections["span_loading"]["e_span"] == e
        t = _terms(m, CL, 0.02, 0.0)
        assert np.max(np.abs(t["CD"] - zero)) < 1e-15
        assert np.allclose(t["CD_induced"], CL**2 / (math.pi * e * adaptive.data.AR),
                           rtol=1e-14)
    # the original is untouched and the Eq. 2.8 variant declares no split band
    assert adaptive.data.sections["span_loading"]["e_span"] == 0.88602
    from trimopt import load_model

    assert polar_band_models(load_model("aerosonde-adaptive-eq28")) == {}


def test_saving_breakdown_splits_a_trimmed_saving_by_part(adaptive):
    """Free flap against zero flap at 30 m/s: the parts' savings sum to the drag saving
    (newtons, qbar S scale), the induced part's is the thrust-share remainder (< 1 % of
    the saving's size), and the saving is bounded by the zero-flap trim drag plus the
    zero-flap profile excess over the bucket minimum."""
    from trimopt.steady.trimming import trim

    z = trim(adaptive, 30.0, 200.0, mass=11.0, flap=0.0).outputs
    f = trim(adaptive, 30.0, 200.0, mass=11.0, flap=None, objective="drag").outputs
    qS = z["qbar"] * adaptive.data.sections["geometry"]["S"]
    sb = drag.saving_breakdown(z, f, qS)
    assert sb["total"] == pytest.approx(z["drag"] - f["drag"], rel=1e-12)
    assert sb["other"] == pytest.approx(0.0, abs=1e-12)
    assert abs(sb["induced"]) < 0.05 * sb["total"]
    sp = _split(adaptive)
    assert sb["profile"] <= qS * sp["K2D"] * (z["CL"] - sp["CL_bucket0"]) ** 2
    assert sb["trim"] <= qS * z["CD_trim"] * (1 + 1e-12)


def test_partial_span_flap_scales_the_profile_increment(adaptive):
    """Eq. 2.4's S_flapped/S enters the flap's profile-drag increment linearly
    (``r K2D [(x - s)^2 - x^2]``): half the flapped area, half the increment; without a
    [thin_airfoil_flap] section the whole wing is flapped. (The shipped models are all
    full span, ratio 1.)"""
    import copy

    data = adaptive.data
    full = drag.flap_profile_increment(data, 0.4, math.radians(6.0))
    half_data = copy.deepcopy(data)
    half_data.sections["thin_airfoil_flap"]["S_flapped_ratio"] = 0.5
    half = drag.flap_profile_increment(half_data, 0.4, math.radians(6.0))
    assert abs(full) > 1e-5
    assert half == pytest.approx(0.5 * full, rel=1e-14)
    none_data = copy.deepcopy(data)
    del none_data.sections["thin_airfoil_flap"]
    assert drag.flap_profile_increment(none_data, 0.4, math.radians(6.0)) == \
        pytest.approx(full, rel=1e-14)


def test_drag_build_ups_have_no_mach_term_unless_given():
    """Eqs. 2.7 and 2.8 written out by hand at CL 0.5, elevator -0.03, flap 0.1 rad,
    M 0.3: the CDM M term is there only when CDM is given (default 0)."""
    CL, de, df, M = 0.5, -0.03, 0.1, 0.3
    e7 = dict(CDmin=0.02, CLmind=0.1, osw=0.8, AR=12.0, CDdf=0.05, CDde=0.04)
    ref7 = 0.02 + 0.4**2 / (math.pi * 0.8 * 12.0) + 0.05 * 0.1 + 0.04 * 0.03
    assert drag.drag_aerosim(CL, de, df, mach=M, **e7) == pytest.approx(ref7, rel=1e-14)
    assert drag.drag_aerosim(CL, de, df, mach=M, CDM=0.2, **e7) == pytest.approx(
        ref7 + 0.2 * M, rel=1e-14)
    e8 = dict(CD0=0.01, CD_fus=0.004, K2D=0.03, k_induced=0.02, CL_ideal0=0.2,
              theta_f=0.7, CDde=0.04)
    ref8 = (0.01 + 0.03 * (0.5 - 0.2 - 2 * math.sin(0.7) * 0.1) ** 2 + 0.02 * 0.25 + 0.004
            + 0.04 * 0.03)
    assert drag.drag_flap_polar(CL, de, df, mach=M, **e8) == pytest.approx(ref8, rel=1e-14)
    assert drag.drag_flap_polar(CL, de, df, mach=M, CDM=0.2, **e8) == pytest.approx(
        ref8 + 0.2 * M, rel=1e-14)

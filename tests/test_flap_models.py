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


def test_flap_polar_matches_eq_2_7_at_zero_flap(adaptive, aerosonde):
    """Calibration acceptance: at zero flap Eq. 2.8 (shipped constants) equals Eq. 2.7 over
    the usable CL range, and the shipped constants are what the calibration returns."""
    a = aerosonde.data.sections["aero"]
    fp = adaptive.data.sections["flap_polar"]
    CL = np.linspace(*fp["CL_range"], 101)
    th = ta.hinge_angle(fp["hinge_x_c"])
    e7 = drag.drag_aerosim(CL, 0.03, 0.0, CDmin=a["CDmin"], CLmind=a["CLmind"], osw=a["osw"],
                           AR=aerosonde.data.AR, CDdf=a["CDdf"], CDde=a["CDde"])
    e8 = drag.drag_flap_polar(CL, 0.03, 0.0, CD0=fp["CD0"], CD_fus=fp["CD_fus"], K2D=fp["K2D"],
                              k_induced=fp["k_induced"], CL_ideal0=fp["CL_ideal0"], theta_f=th,
                              CDde=a["CDde"])
    assert np.max(np.abs(e8 - e7)) < 1e-11  # the fit is exact up to the 10-digit constants
    cal = drag.calibrate_flap_polar(CDmin=a["CDmin"], CLmind=a["CLmind"], osw=a["osw"],
                                    AR=aerosonde.data.AR, CL_range=fp["CL_range"])
    assert cal["K2D"] == pytest.approx(fp["K2D"], rel=1e-9)
    assert cal["CD0_plus_fus"] == pytest.approx(fp["CD0"] + fp["CD_fus"], rel=1e-12)
    assert cal["k_induced"] == fp["k_induced"] == 0.0
    # with the printed induced term held at 1/(pi e AR) the best fit needs K2D < 0
    held = drag.calibrate_flap_polar(CDmin=a["CDmin"], CLmind=a["CLmind"], osw=a["osw"],
                                     AR=aerosonde.data.AR, CL_range=fp["CL_range"],
                                     k_induced=1 / (math.pi * a["osw"] * aerosonde.data.AR))
    assert held["K2D"] < 0 and held["max_error"] > 1e-3


def test_flap_shifts_the_bucket_to_the_ideal_lift(adaptive):
    """Eq. 2.8: at a given CL the profile term vanishes at flap = (CL - CL_ideal0)/(2 sin
    theta_f), which is the cruise-flap law (Eq. 4.1)."""
    fp = adaptive.data.sections["flap_polar"]
    th = ta.hinge_angle(fp["hinge_x_c"])
    CL = 0.7
    flaps = np.linspace(-0.4, 0.4, 8001)
    cd = drag.drag_flap_polar(CL, 0.0, flaps, CD0=fp["CD0"], CD_fus=fp["CD_fus"],
                              K2D=fp["K2D"], k_induced=fp["k_induced"],
                              CL_ideal0=fp["CL_ideal0"], theta_f=th, CDde=0.0)
    best = flaps[np.argmin(cd)]
    assert best == pytest.approx(ta.cruise_flap_law(CL, fp["CL_ideal0"], th), abs=1e-4)

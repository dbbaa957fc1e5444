"""Longitudinal aerodynamic coefficients of a rigid aircraft (AeroSim's build-up).

CL = CL0 + CLa alpha + CLdf flap + CLde elevator + (c/2V)(CLalphadot alpha_dot + CLq q) + CLM M
Cm = Cm0 + Cma alpha + Cmdf flap + Cmde elevator + (c/2V)(Cmalphadot alpha_dot + Cmq q) + CmM M

with Cm about the aerodynamic reference point ``r_ac`` (AeroSim, ``aerosondecfg.m``;
thesis App. B). The flap derivatives come either from the file (``flap_aero = "aerosim"``)
or from thin-airfoil theory (``"thin_airfoil"``, thesis Eqs. 2.1-2.6), see
:func:`flap_derivatives`.
"""

from __future__ import annotations

import math
from typing import Any

from trimopt.physics import thin_airfoil as ta
from trimopt.physics.numeric import Scalar

__all__ = ["flap_derivatives", "lift_coefficient", "moment_coefficient"]


def flap_derivatives(data: Any) -> dict[str, float]:
    """CL and Cm flap derivatives (per rad) for the model's ``flap_aero`` option.

    For ``"thin_airfoil"`` (thesis Eqs. 2.1-2.6, signs as fixed in ``docs/model.md``):

    - theta_f = acos(1 - 2 x_f/c)                                  (2.1)
    - Cl_df = 2 (pi - theta_f) + 2 sin(theta_f)                     (2.2)
    - Cm_df = sin(2 theta_f)/4 - sin(theta_f)/2  (about c/4)        (2.3)
    - CL_df = K_3d K_f Cl_df S_flapped/S_ref                        (2.4)
    - CM_df = Cm_df + eta CLa_t V_H d(eps)/d(flap)                  (2.5)
    - d(eps)/d(flap) = 2 CL_df/(pi AR)                              (2.6)

    with V_H = S_t l_t/(S c).

    Parameters
    ----------
    data : trimopt.io.aircraft_file.AircraftData
        Validated model-file data (``[aero]``, ``[thin_airfoil_flap]``, ``[geometry]``).

    Returns
    -------
    dict
        ``{"CLdf", "Cmdf", "deps_dflap", "theta_f"}`` (NaN for the last two with the
        ``"aerosim"`` option).
    """
    a = data.sections["aero"]
    if data.options["flap_aero"] == "aerosim":
        return {"CLdf": a["CLdf"], "Cmdf": a["Cmdf"], "deps_dflap": float("nan"),
                "theta_f": float("nan")}
    t = data.sections["thin_airfoil_flap"]
    g = data.sections["geometry"]
    theta_f = ta.hinge_angle(t["hinge_x_c"])
    CLdf = t["K_3d"] * t["K_f"] * ta.cl_delta(theta_f) * t["S_flapped_ratio"]
    deps = 2 * CLdf / (math.pi * data.AR)
    VH = t["S_t"] * t["l_t"] / (g["S"] * g["c"])
    Cmdf = ta.cm_c4_delta(theta_f) + t["eta_CLa_t"] * VH * deps
    return {"CLdf": CLdf, "Cmdf": Cmdf, "deps_dflap": deps, "theta_f": theta_f}


def lift_coefficient(a: dict, CLdf: Scalar, alpha: Scalar, elevator: Scalar, flap: Scalar,
                     qhat: Scalar, adhat: Scalar, mach: Scalar = 0.0) -> Scalar:
    """CL with non-dimensional rates qhat = q c/(2V), adhat = alpha_dot c/(2V).

    Parameters
    ----------
    a : dict
        The ``[aero]`` section (``CL0, CLa, CLde, CLalphadot, CLq, CLM``).
    CLdf : float or casadi.SX/MX
        Flap lift derivative, per rad (:func:`flap_derivatives`).
    alpha, elevator, flap : float or casadi.SX/MX
        Angle of attack and deflections, rad.
    qhat, adhat : float or casadi.SX/MX
        Non-dimensional pitch rate and angle-of-attack rate.
    mach : float or casadi.SX/MX
        Mach number.

    Returns
    -------
    float or casadi.SX/MX
        Lift coefficient.
    """
    return (a["CL0"] + a["CLa"] * alpha + CLdf * flap + a["CLde"] * elevator
            + a["CLalphadot"] * adhat + a["CLq"] * qhat + a["CLM"] * mach)


def moment_coefficient(a: dict, Cmdf: Scalar, alpha: Scalar, elevator: Scalar, flap: Scalar,
                       qhat: Scalar, adhat: Scalar, mach: Scalar = 0.0) -> Scalar:
    """Cm about ``r_ac`` with the same non-dimensional rates as :func:`lift_coefficient`.

    Parameters
    ----------
    a : dict
        The ``[aero]`` section (``Cm0, Cma, Cmde, Cmalphadot, Cmq, CmM``).
    Cmdf : float or casadi.SX/MX
        Flap moment derivative, per rad (:func:`flap_derivatives`).
    alpha, elevator, flap : float or casadi.SX/MX
        Angle of attack and deflections, rad.
    qhat, adhat : float or casadi.SX/MX
        Non-dimensional pitch rate and angle-of-attack rate.
    mach : float or casadi.SX/MX
        Mach number.

    Returns
    -------
    float or casadi.SX/MX
        Pitching-moment coefficient about ``r_ac``, nose up positive.
    """
    return (a["Cm0"] + a["Cma"] * alpha + Cmdf * flap + a["Cmde"] * elevator
            + a["Cmalphadot"] * adhat + a["Cmq"] * qhat + a["CmM"] * mach)

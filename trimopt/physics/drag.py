"""Aircraft drag build-ups: AeroSim's (thesis Eq. 2.7) and the flap-shifted polar (Eq. 2.8).

Both are pure functions of floats or CasADi expressions. See ``docs/model.md`` for the
calibration of the flap-shifted polar against Eq. 2.7.
"""

from __future__ import annotations

import math

import numpy as np

from trimopt.physics.numeric import Scalar, fabs, sin

__all__ = ["calibrate_flap_polar", "drag_aerosim", "drag_flap_polar"]


def drag_aerosim(CL: Scalar, elevator: Scalar, flap: Scalar, *, CDmin: float, CLmind: float,
                 osw: float, AR: float, CDdf: float, CDde: float, CDM: float = 0.0,
                 mach: Scalar = 0.0) -> Scalar:
    """AeroSim drag build-up (thesis Eq. 2.7; the OCR's "2(CL - CL0)" is a square):

    CD = CDmin + (CL - CLmind)^2/(pi e AR) + CDdf |flap| + CDde |elevator| + CDM M

    Parameters
    ----------
    CL : float or casadi.SX/MX
        Lift coefficient.
    elevator, flap : float or casadi.SX/MX
        Control deflections, rad.
    CDmin, CLmind, osw, AR : float
        Minimum drag, the CL where it occurs, Oswald factor, aspect ratio.
    CDdf, CDde, CDM : float
        Drag per rad of |flap|, per rad of |elevator|, per unit Mach number.
    mach : float or casadi.SX/MX
        Mach number.

    Returns
    -------
    float or casadi.SX/MX
        Drag coefficient.
    """
    return (
        CDmin
        + (CL - CLmind) ** 2 / (math.pi * osw * AR)
        + CDdf * fabs(flap)
        + CDde * fabs(elevator)
        + CDM * mach
    )


def drag_flap_polar(CL: Scalar, elevator: Scalar, flap: Scalar, *, CD0: float, CD_fus: float,
                    K2D: float, k_induced: float, CL_ideal0: float, theta_f: Scalar,
                    CDde: float, CDM: float = 0.0, mach: Scalar = 0.0) -> Scalar:
    """Flap-shifted polar (thesis Eq. 2.8): the flap moves the profile-drag bucket to the
    ideal lift of the flapped section, CL_ideal0 + 2 sin(theta_f) flap (Eq. 3.5):

    CD = CD0 + K2D (CL - CL_ideal0 - 2 sin(theta_f) flap)^2 + k_induced CL^2 + CD_fus
         + CDde |elevator| + CDM M

    ``k_induced`` is the 1/(pi AR e) of the printed equation, kept as its own parameter (see
    :func:`calibrate_flap_polar` for why the calibrated value is 0).

    Parameters
    ----------
    CL : float or casadi.SX/MX
        Lift coefficient.
    elevator, flap : float or casadi.SX/MX
        Control deflections, rad.
    CD0, CD_fus : float
        Profile drag at the ideal lift and fuselage drag.
    K2D, k_induced : float
        Curvature of the profile-drag bucket and induced-drag factor.
    CL_ideal0 : float
        Ideal lift coefficient at zero flap.
    theta_f : float or casadi.SX/MX
        Hinge angle, rad.
    CDde, CDM : float
        Drag per rad of |elevator| and per unit Mach number.
    mach : float or casadi.SX/MX
        Mach number.

    Returns
    -------
    float or casadi.SX/MX
        Drag coefficient.
    """
    shift = 2 * sin(theta_f)
    return (
        CD0
        + K2D * (CL - CL_ideal0 - shift * flap) ** 2
        + k_induced * CL**2
        + CD_fus
        + CDde * fabs(elevator)
        + CDM * mach
    )


def calibrate_flap_polar(*, CDmin: float, CLmind: float, osw: float, AR: float,
                         CL_range: tuple[float, float], k_induced: float | None = None,
                         n: int = 401) -> dict:
    """Least-squares fit of Eq. 2.8 at zero flap to Eq. 2.7 over ``CL_range``.

    Unknowns: K2D >= 0, the constant CD0 + CD_fus (only their sum is identifiable from
    Eq. 2.7), and, unless given, k_induced >= 0.

    Parameters
    ----------
    CDmin, CLmind, osw, AR : float
        The Eq. 2.7 polar (see :func:`drag_aerosim`).
    CL_range : tuple of float
        Lift-coefficient range of the fit.
    k_induced : float, optional
        Hold the induced-drag factor at this value instead of fitting it.
    n : int
        Number of CL samples.

    Returns
    -------
    dict
        ``K2D``, ``CD0_plus_fus``, ``k_induced``, ``max_error`` and ``rms_error`` (in CD) over
        the range.

    Notes
    -----
    Eq. 2.7's quadratic k (CL - CLmind)^2 has its minimum at CLmind > 0; an added
    k_induced CL^2 has it at 0. Matching both the curvature and the minimum location forces
    k_induced = 0 and K2D = k = 1/(pi e AR): the fit is then exact. Holding k_induced at
    1/(pi e AR) instead needs K2D < 0 (drag *highest* at the ideal flap), which is
    unphysical; the function reports that fit when ``k_induced`` is given.
    """
    CL = np.linspace(CL_range[0], CL_range[1], n)
    target = CDmin + (CL - CLmind) ** 2 / (math.pi * osw * AR)
    if k_induced is None:
        A = np.c_[(CL - CLmind) ** 2, CL**2, np.ones_like(CL)]
        coef = _nnls_first_two(A, target)
        K2D, kind, const = coef
    else:
        A = np.c_[(CL - CLmind) ** 2, np.ones_like(CL)]
        K2D, const = np.linalg.lstsq(A, target - k_induced * CL**2, rcond=None)[0]
        kind = k_induced
    fit = const + K2D * (CL - CLmind) ** 2 + kind * CL**2
    err = fit - target
    return {
        "K2D": float(K2D),
        "CD0_plus_fus": float(const),
        "k_induced": float(kind),
        "max_error": float(np.max(np.abs(err))),
        "rms_error": float(np.sqrt(np.mean(err**2))),
    }


def _nnls_first_two(A, b):
    """Least squares with the first two coefficients >= 0 (active-set over 4 cases)."""
    best = None
    for active in ((), (0,), (1,), (0, 1)):
        free = [j for j in range(A.shape[1]) if j not in active]
        c = np.zeros(A.shape[1])
        c[free] = np.linalg.lstsq(A[:, free], b, rcond=None)[0]
        if c[0] < -1e-14 or c[1] < -1e-14:
            continue
        r = float(np.sum((A @ c - b) ** 2))
        if best is None or r < best[0] - 1e-30:
            best = (r, c)
    return np.clip(best[1], [0, 0, -np.inf], np.inf)

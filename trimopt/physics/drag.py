"""Aircraft drag build-ups: AeroSim's (thesis Eq. 2.7) and the flap-shifted polar (Eq. 2.8).

Both are pure functions of floats or CasADi expressions. See ``docs/model.md`` for the
calibration of the flap-shifted polar against Eq. 2.7.
"""

from __future__ import annotations

import math

import numpy as np

from trimopt.physics.numeric import fabs, sin

__all__ = ["calibrate_flap_polar", "drag_aerosim", "drag_flap_polar"]


def drag_aerosim(CL, elevator, flap, *, CDmin, CLmind, osw, AR, CDdf, CDde, CDM=0.0, mach=0.0):
    """AeroSim drag build-up (thesis Eq. 2.7; the OCR's "2(CL - CL0)" is a square):

    CD = CDmin + (CL - CLmind)^2/(pi e AR) + CDdf |flap| + CDde |elevator| + CDM M
    """
    return (
        CDmin
        + (CL - CLmind) ** 2 / (math.pi * osw * AR)
        + CDdf * fabs(flap)
        + CDde * fabs(elevator)
        + CDM * mach
    )


def drag_flap_polar(CL, elevator, flap, *, CD0, CD_fus, K2D, k_induced, CL_ideal0, theta_f,
                    CDde, CDM=0.0, mach=0.0):
    """Flap-shifted polar (thesis Eq. 2.8): the flap moves the profile-drag bucket to the
    ideal lift of the flapped section, CL_ideal0 + 2 sin(theta_f) flap (Eq. 3.5):

    CD = CD0 + K2D (CL - CL_ideal0 - 2 sin(theta_f) flap)^2 + k_induced CL^2 + CD_fus
         + CDde |elevator| + CDM M

    ``k_induced`` is the 1/(pi AR e) of the printed equation, kept as its own parameter (see
    :func:`calibrate_flap_polar` for why the calibrated value is 0).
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


def calibrate_flap_polar(*, CDmin, CLmind, osw, AR, CL_range, k_induced=None, n=401):
    """Least-squares fit of Eq. 2.8 at zero flap to Eq. 2.7 over ``CL_range``.

    Unknowns: K2D >= 0, the constant CD0 + CD_fus (only their sum is identifiable from
    Eq. 2.7), and, unless given, k_induced >= 0.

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

"""Thin-airfoil theory of a camber line with a plain trailing-edge flap.

Conventions: chordwise coordinate x/c = (1 - cos(theta))/2 (thesis Eq. A.2), flap angle
``delta`` positive trailing edge down, lift up, pitching moment nose up positive. The flap
is a hinged flat plate: dz/dx = 0 ahead of the hinge and -delta behind it.

Hinge moments are Theodorsen's (pressure on the flap only, about the hinge, positive in the
sense of ``delta``) normalised by ``q c^2`` with the whole chord ``c``; multiply by
``(c/c_f)^2`` for the flap-chord normalisation some texts use.

Sources: Katz & Plotkin, *Low-Speed Aerodynamics*, Sec. 5.2-5.4; thesis App. A
(Eqs. A.5-A.8), Eqs. 2.1-2.3 and 3.5-3.7. See ``docs/thin_airfoil.md`` for the forms used.
"""

from __future__ import annotations

import math

from trimopt.physics.numeric import Scalar, acos, cos, sin

__all__ = [
    "alpha_ideal",
    "ch_alpha",
    "ch_delta",
    "cl_alpha",
    "cl_delta",
    "cl_ideal_delta",
    "cm_c4_delta",
    "cruise_flap_law",
    "fourier_coefficients",
    "hinge_angle",
    "hinge_moment_coefficient",
    "lift_coefficient",
    "moment_coefficient_c4",
]


def hinge_angle(hinge_x_c: Scalar) -> Scalar:
    """Angular hinge position theta_f = acos(1 - 2 x_f/c) (thesis Eq. 2.1), in rad.

    Parameters
    ----------
    hinge_x_c : float or casadi.SX/MX
        Hinge position as a fraction of the chord from the leading edge.

    Returns
    -------
    float or casadi.SX/MX
        theta_f in rad (pi - theta_f is the flap's angular extent).

    Examples
    --------
    >>> round(hinge_angle(0.8), 4)
    2.2143
    """
    return acos(1 - 2 * hinge_x_c)


def fourier_coefficients(alpha: Scalar, delta: Scalar, theta_f: Scalar,
                         n: int = 3) -> tuple[Scalar, list]:
    """Fourier coefficients A0, A1..An of the vorticity of a flapped flat plate.

    A0 = alpha + delta (pi - theta_f)/pi, An = 2 delta sin(n theta_f)/(n pi)
    (thesis Eqs. A.5-A.6, with dz/dx = -delta behind the hinge).

    Parameters
    ----------
    alpha : float or casadi.SX/MX
        Angle of attack, rad.
    delta : float or casadi.SX/MX
        Flap angle, rad, trailing edge down positive.
    theta_f : float or casadi.SX/MX
        Hinge angle (:func:`hinge_angle`), rad.
    n : int
        Highest coefficient index.

    Returns
    -------
    A0 : float or casadi.SX/MX
        The leading-edge coefficient.
    An : list
        ``[A1, ..., An]``.
    """
    A0 = alpha + delta * (math.pi - theta_f) / math.pi
    An = [2 * delta * sin(k * theta_f) / (k * math.pi) for k in range(1, n + 1)]
    return A0, An


def lift_coefficient(alpha: Scalar, delta: Scalar, theta_f: Scalar) -> Scalar:
    """Cl = pi (2 A0 + A1) = 2 pi alpha + cl_delta(theta_f) delta (thesis Eq. A.7).

    Parameters
    ----------
    alpha, delta, theta_f : float or casadi.SX/MX
        Angle of attack, flap angle and hinge angle, rad.

    Returns
    -------
    float or casadi.SX/MX
        Section lift coefficient.
    """
    return cl_alpha() * alpha + cl_delta(theta_f) * delta


def cl_alpha() -> float:
    """Thin-airfoil lift slope.

    Returns
    -------
    float
        2 pi, per rad.
    """
    return 2 * math.pi


def cl_delta(theta_f: Scalar) -> Scalar:
    """dCl/d delta = 2 (pi - theta_f) + 2 sin(theta_f) (thesis Eq. 2.2).

    Parameters
    ----------
    theta_f : float or casadi.SX/MX
        Hinge angle, rad.

    Returns
    -------
    float or casadi.SX/MX
        Flap lift effectiveness, per rad.
    """
    return 2 * (math.pi - theta_f) + 2 * sin(theta_f)


def cm_c4_delta(theta_f: Scalar) -> Scalar:
    """dCm_c/4 / d delta = (pi/4)(A2 - A1)/delta = sin(2 theta_f)/4 - sin(theta_f)/2
    (thesis Eq. 2.3).

    Parameters
    ----------
    theta_f : float or casadi.SX/MX
        Hinge angle, rad.

    Returns
    -------
    float or casadi.SX/MX
        Per rad; negative (a trailing-edge-down flap pitches nose down).
    """
    return sin(2 * theta_f) / 4 - sin(theta_f) / 2


def cl_ideal_delta(theta_f: Scalar) -> Scalar:
    """d Cl_ideal / d delta = pi A1/delta = 2 sin(theta_f) (thesis Eq. 3.5).

    Parameters
    ----------
    theta_f : float or casadi.SX/MX
        Hinge angle, rad.

    Returns
    -------
    float or casadi.SX/MX
        Shift of the ideal lift coefficient per rad of flap.
    """
    return 2 * sin(theta_f)


def alpha_ideal(delta: Scalar, theta_f: Scalar, alpha_ideal0: Scalar = 0.0) -> Scalar:
    """Angle of attack at which A0 = 0 (stagnation point at the leading edge):
    alpha_ideal = alpha_ideal0 - delta (pi - theta_f)/pi (thesis Eq. 3.6).

    Parameters
    ----------
    delta, theta_f : float or casadi.SX/MX
        Flap angle and hinge angle, rad.
    alpha_ideal0 : float or casadi.SX/MX
        Ideal angle of attack of the unflapped section, rad.

    Returns
    -------
    float or casadi.SX/MX
        Ideal angle of attack, rad.
    """
    return alpha_ideal0 - delta * (math.pi - theta_f) / math.pi


def cruise_flap_law(CL: Scalar, CL_ideal0: Scalar, theta_f: Scalar) -> Scalar:
    """The automated cruise-flap law delta = (CL - CL_ideal0)/(2 sin theta_f)
    (thesis Eqs. 3.7 and 4.1): the flap angle whose ideal lift equals ``CL``.

    Parameters
    ----------
    CL : float or casadi.SX/MX
        Lift coefficient to match.
    CL_ideal0 : float or casadi.SX/MX
        Ideal lift coefficient at zero flap.
    theta_f : float or casadi.SX/MX
        Hinge angle, rad.

    Returns
    -------
    float or casadi.SX/MX
        Flap angle, rad.
    """
    return (CL - CL_ideal0) / cl_ideal_delta(theta_f)


def moment_coefficient_c4(alpha: Scalar, delta: Scalar, theta_f: Scalar) -> Scalar:
    """Cm about the quarter chord, (pi/4)(A2 - A1) = cm_c4_delta(theta_f) delta
    (thesis Eq. A.8); independent of ``alpha`` for a flat plate.

    Parameters
    ----------
    alpha, delta, theta_f : float or casadi.SX/MX
        Angle of attack, flap angle and hinge angle, rad.

    Returns
    -------
    float or casadi.SX/MX
        Quarter-chord pitching-moment coefficient, nose up positive.
    """
    return 0 * alpha + cm_c4_delta(theta_f) * delta


def _hinge_terms(theta_f):
    # Theodorsen's hinge position c = x_h/b = -cos(theta_f), arccos(c) = pi - theta_f
    cT = -cos(theta_f)
    s = sin(theta_f)
    ph = math.pi - theta_f
    T4 = -ph + cT * s  # Theodorsen 1935, T4
    T5 = -(1 - cT**2) - ph**2 + 2 * cT * s * ph  # T5
    T10 = s + ph  # T10
    T12 = s * (2 + cT) - ph * (2 * cT + 1)  # T12
    return T4, T5, T10, T12


def ch_alpha(theta_f: Scalar) -> Scalar:
    """d C_H / d alpha = -T12/2 (steady thin-airfoil hinge moment, C_H = M_h/(q c^2)).

    The load of the whole plate at incidence, acting on the flap behind the hinge; negative
    (it pushes the trailing edge up). Theodorsen 1935: the steady part of M_beta is
    ``-rho U^2 b^2 T12 alpha``.

    Parameters
    ----------
    theta_f : float or casadi.SX/MX
        Hinge angle, rad.

    Returns
    -------
    float or casadi.SX/MX
        Per rad.
    """
    _, _, _, T12 = _hinge_terms(theta_f)
    return -T12 / 2


def ch_delta(theta_f: Scalar) -> Scalar:
    """d C_H / d delta = -(T5 - T4 T10 + T10 T12)/(2 pi) (steady, C_H = M_h/(q c^2)).

    Theodorsen 1935: the steady parts of M_beta from beta are
    ``-rho U^2 b^2 [(T5 - T4 T10)/pi + T12 T10/pi] beta``.

    Parameters
    ----------
    theta_f : float or casadi.SX/MX
        Hinge angle, rad.

    Returns
    -------
    float or casadi.SX/MX
        Per rad.
    """
    T4, T5, T10, T12 = _hinge_terms(theta_f)
    return -(T5 - T4 * T10 + T10 * T12) / (2 * math.pi)


def hinge_moment_coefficient(alpha: Scalar, delta: Scalar, theta_f: Scalar) -> Scalar:
    """Steady hinge-moment coefficient C_H = ch_alpha alpha + ch_delta delta.

    Parameters
    ----------
    alpha, delta, theta_f : float or casadi.SX/MX
        Angle of attack, flap angle and hinge angle, rad.

    Returns
    -------
    float or casadi.SX/MX
        C_H about the hinge, positive trailing edge down, normalised by q c^2.
    """
    return ch_alpha(theta_f) * alpha + ch_delta(theta_f) * delta

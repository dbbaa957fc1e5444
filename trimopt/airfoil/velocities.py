"""The normal ("upwash") velocity of the boundary condition and its Fourier coefficients.

``w = U alpha - h' + (x - a b) alpha' + [U delta + (x - c b) delta'] (x > c b)`` (plunge h
up positive) is split as in paper Fig. 2 into an airfoil part (whole chord, flap
undeflected) and a flap part (the flap relative to the airfoil); each is expanded in
``w = sum w_n cos(n theta)`` with ``x = b cos(theta)``. Every function works on floats and
CasADi expressions alike (:mod:`trimopt.physics.numeric`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from trimopt.physics.numeric import Scalar, acos, sin

__all__ = ["airfoil_velocity", "circulatory_input", "flap_fourier", "flap_velocity"]


def airfoil_velocity(U: Scalar, U_dot: Scalar, h_dot: Scalar, h_ddot: Scalar, alpha: Scalar,
                     alpha_dot: Scalar, alpha_ddot: Scalar, b: float,
                     a: float) -> tuple[tuple, tuple]:
    """Fourier coefficients (w_0..w_3) of the airfoil's normal velocity and their rates.

    ``w = U alpha - h' + (x - a b) alpha'`` on the whole chord (plunge up positive), so
    ``w_0 = U alpha - h' - a b alpha'``, ``w_1 = b alpha'``, ``w_2 = w_3 = 0``.

    Parameters
    ----------
    U, U_dot : float or casadi
        Flow speed (m/s) and its rate.
    h_dot, h_ddot : float or casadi
        Plunge (up) velocity and acceleration.
    alpha, alpha_dot, alpha_ddot : float or casadi
        Pitch angle (rad, nose up), rate and acceleration.
    b : float
        Half chord, m.
    a : float
        Pitch axis from midchord in half chords.

    Returns
    -------
    w, w_dot : tuple of 4
        ``(w_0, w_1, w_2, w_3)`` and their time derivatives.
    """
    w0 = U * alpha - h_dot - a * b * alpha_dot
    w1 = b * alpha_dot
    w0d = U_dot * alpha + U * alpha_dot - h_ddot - a * b * alpha_ddot
    w1d = b * alpha_ddot
    return (w0, w1, 0 * w0, 0 * w0), (w0d, w1d, 0 * w0, 0 * w0)


def flap_velocity(U: Scalar, U_dot: Scalar, delta: Scalar, delta_dot: Scalar,
                  delta_ddot: Scalar, b: float, c: float) -> tuple[tuple, tuple]:
    """The flap's own normal velocity ``w_d0 + w_d1 cos(theta)`` on the flap, and rates.

    ``U delta + (x - c b) delta'`` behind the hinge: ``w_d0 = U delta - c b delta'``,
    ``w_d1 = b delta'`` (the "flap velocities relative to the airfoil" of paper Eqs. 12-15).

    Parameters
    ----------
    U, U_dot : float or casadi
        Flow speed (m/s) and its rate.
    delta, delta_dot, delta_ddot : float or casadi
        Flap angle (rad, trailing edge down), rate and acceleration.
    b : float
        Half chord, m.
    c : float
        Hinge from midchord in half chords.

    Returns
    -------
    w, w_dot : tuple of 2
        ``(w_d0, w_d1)`` and their time derivatives.
    """
    wd0 = U * delta - c * b * delta_dot
    wd1 = b * delta_dot
    wd0d = U_dot * delta + U * delta_dot - c * b * delta_ddot
    wd1d = b * delta_ddot
    return (wd0, wd1), (wd0d, wd1d)


def flap_fourier(wd0: Scalar, wd1: Scalar, c: Scalar) -> tuple[Scalar, Scalar, Scalar, Scalar]:
    """Whole-chord Fourier coefficients of a velocity that acts on the flap only.

    ``w = wd0 + wd1 cos(theta)`` on ``0 <= theta <= phi = arccos c``, zero ahead of the
    hinge; ``w_0 = (1/pi) int_0^phi w dtheta``, ``w_n = (2/pi) int_0^phi w cos(n theta)
    dtheta`` (corrected paper Eqs. 12-15: the print drops the common factor 1/pi and prints
    0.5 w_d1 sin(phi) in Eq. 12 and 0.5 w_d1 [...] in Eq. 14 where the integrals give
    w_d1 sin(phi) and w_d1 [...]).

    Parameters
    ----------
    wd0, wd1 : float or casadi
        The flap velocity's constant and ``cos(theta)`` parts.
    c : float or casadi
        Hinge from midchord in half chords.

    Returns
    -------
    tuple of 4
        ``(w_0, w_1, w_2, w_3)``.
    """
    phi = acos(c)  # paper Eq. 11
    s1, s2, s3, s4 = sin(phi), sin(2 * phi), sin(3 * phi), sin(4 * phi)
    w0 = (phi * wd0 + s1 * wd1) / math.pi  # paper Eq. 12 (corrected)
    w1 = (2 * s1 * wd0 + (phi + s2 / 2) * wd1) / math.pi  # Eq. 13
    w2 = (s2 * wd0 + (s1 + s3 / 3) * wd1) / math.pi  # Eq. 14 (corrected)
    w3 = ((2.0 / 3.0) * s3 * wd0 + 0.5 * (s2 + s4 / 2) * wd1) / math.pi  # Eq. 15
    return w0, w1, w2, w3


def circulatory_input(U: Scalar, w: Sequence[Scalar]) -> Scalar:
    """``Q = U (w_0 + w_1/2)``: U times the normal velocity at 3/4 chord (paper Eq. 19).

    Parameters
    ----------
    U : float or casadi
        Flow speed, m/s.
    w : sequence
        Fourier coefficients ``w_0, w_1, ...`` of one velocity part.

    Returns
    -------
    float or casadi
        The circulatory input of the lift-deficiency filter, m^2/s^2.
    """
    return U * (w[0] + w[1] / 2)

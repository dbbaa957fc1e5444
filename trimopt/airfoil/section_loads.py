"""Lift, pitching moment and hinge moment of the airfoil with its flap (paper Eqs. 16-23).

Lift and moment of each velocity part (:mod:`trimopt.airfoil.velocities`) follow from its
Fourier coefficients w_0..w_3 (paper Eqs. 16-23); the hinge moment follows from flap
integrals of the same noncirculatory potentials (Theodorsen's T-functions) and the
circulatory flow of both wakes. Signs: lift up, moments nose up, the hinge moment positive
in the sense of ``delta`` (trailing edge down). Every function works on floats and CasADi
expressions alike; the corrections to the printed equations are listed in
``docs/unsteady.md``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from trimopt.airfoil.velocities import (
    airfoil_velocity,
    circulatory_input,
    flap_fourier,
    flap_velocity,
)
from trimopt.physics.numeric import Scalar, acos, sin

__all__ = [
    "INPUTS",
    "OUTPUTS",
    "circulatory_inputs",
    "flap_integrals",
    "hinge_moment",
    "load_coefficients",
    "part_loads",
]

INPUTS = ("U", "U_dot", "h_dot", "h_ddot", "alpha", "alpha_dot", "alpha_ddot",
          "delta", "delta_dot", "delta_ddot")
"""The motion inputs of the model, in the order of its input vector."""
OUTPUTS = ("CL", "CM_c4", "CM_axis", "CH", "CL_airfoil", "CL_flap", "CL_circulatory",
           "CM_c4_airfoil", "CM_c4_flap")
"""The load coefficients of the model, in the order of its output vector."""


def part_loads(U: Scalar, w: Sequence[Scalar], w_dot: Sequence[Scalar], QC: Scalar,
               b: float) -> tuple[Scalar, Scalar, Scalar]:
    """Lift and moment about midchord, per unit density, of one velocity part.

    ``L = pi b^2 (w_0' - w_2'/2) + 2 pi b QC`` (paper Eqs. 16-18, Eq. 17 with its lost
    factor b) and ``M_mid = -(pi b^3/8)(w_1' - w_3') - (pi b^2 U/2)(w_1 + w_2) + (b/2) L_C``
    (paper Eqs. 21-23 about midchord; the circulatory lift acts at the quarter chord,
    Theodorsen's wake-moment term is the C-independent -pi b^2 U Q that the noncirculatory
    U-term absorbs).

    Parameters
    ----------
    U : float or casadi
        Flow speed.
    w, w_dot : sequence of 4
        Fourier coefficients w_0..w_3 and their time derivatives.
    QC : float or casadi
        The circulatory input after the lift-deficiency filter (C(k) Q in the frequency
        domain).
    b : float
        Half chord.

    Returns
    -------
    L, M_mid, L_C : float or casadi
        Lift, moment about midchord and the circulatory lift, per unit density.
    """
    L_N = math.pi * b**2 * (w_dot[0] - w_dot[2] / 2)  # paper Eq. 18
    L_C = 2 * math.pi * b * QC  # paper Eq. 17 / 29
    M = (-(math.pi * b**3 / 8) * (w_dot[1] - w_dot[3])
         - (math.pi * b**2 * U / 2) * (w[1] + w[2]) + (b / 2) * L_C)  # paper Eq. 23, corrected
    return L_N + L_C, M, L_C


def flap_integrals(c: Scalar) -> dict[str, Scalar]:
    """Flap integrals of the noncirculatory potentials, for the hinge moment.

    ``K[i, j] = int Delta_phi[i] w_j dx`` for the unit velocity shapes u (1 on the chord),
    x (``x = b cos theta`` on the chord), F (1 on the flap) and R (``x - c b`` on the flap);
    the kernel is symmetric. Returned without the powers of b (``K_uR`` is ``-T1 b^3``,
    ``K_xR`` is ``-(T7 + c T1) b^4``, and so on, see docs/unsteady.md): ``K_uR = -T1``,
    ``K_xR = -(T7 + c T1)``, ``K_FR = -T2/pi``, ``K_RR = -T3/pi``, ``K_uF = -T4``,
    ``K_xF = sin(phi)^3/3``, ``K_FF = -T5/pi``, with Theodorsen's T-functions (NACA Report
    496, Eq. list p. 6), and ``T4``, ``T12`` for the circulatory part.

    Parameters
    ----------
    c : float or casadi
        Hinge from midchord in half chords.

    Returns
    -------
    dict
        Keys ``uR, xR, FR, RR, uF, xF, FF, T4, T12``.
    """
    phi = acos(c)
    s = sin(phi)
    T1 = -(1.0 / 3.0) * s * (2 + c**2) + c * phi  # Theodorsen 1935, T1
    T2 = c * (1 - c**2) - s * (1 + c**2) * phi + c * phi**2  # T2
    T3 = (-(1.0 / 8 + c**2) * phi**2 + 0.25 * c * s * phi * (7 + 2 * c**2)
          - (1.0 / 8) * (1 - c**2) * (5 * c**2 + 4))  # T3
    T4 = -phi + c * s  # T4
    T5 = -(1 - c**2) - phi**2 + 2 * c * s * phi  # T5
    T7 = -(1.0 / 8 + c**2) * phi + (1.0 / 8) * c * s * (7 + 2 * c**2)  # T7
    T12 = s * (2 + c) - phi * (2 * c + 1)  # T12
    return {
        "uR": -T1, "xR": -(T7 + c * T1), "FR": -T2 / math.pi, "RR": -T3 / math.pi,
        "uF": -T4, "xF": s**3 / 3, "FF": -T5 / math.pi, "T4": T4, "T12": T12,
    }


def hinge_moment(U: Scalar, w_air: Sequence[Scalar], w_air_dot: Sequence[Scalar],
                 w_flap: Sequence[Scalar], w_flap_dot: Sequence[Scalar], Q: Scalar, QC: Scalar,
                 b: float, c: float) -> Scalar:
    """Hinge moment per unit density (pressure on the flap about the hinge, + like delta).

    ``M_h = -d/dt int_flap Delta_phi (x - c b) dx + U int_flap Delta_phi dx
    + b^2 (T4 Q - T12 QC)``: the unsteady-Bernoulli load on the flap (paper Eq. 5 integrated
    over the flap only) with the noncirculatory potentials of both velocity parts and the
    circulatory flow of both wakes. The paper's Eq. 10 (``M_h = M_delta(a = c_delta)``, a
    moment of the flap part about the hinge over the whole chord) is not the hinge moment;
    this is Theodorsen's.

    Parameters
    ----------
    U : float or casadi
        Flow speed.
    w_air, w_air_dot : sequence
        Airfoil-part coefficients (w_0, w_1, ...) and rates.
    w_flap, w_flap_dot : sequence of 2
        The flap's own velocity ``(w_d0, w_d1)`` and rates (:func:`flap_velocity`).
    Q, QC : float or casadi
        Total circulatory input (both parts) before and after the lift-deficiency filter.
    b : float
        Half chord.
    c : float
        Hinge from midchord in half chords.

    Returns
    -------
    float or casadi
        The hinge moment per unit density.
    """
    K = flap_integrals(c)
    # amplitudes of the shapes u, x, F, R (w = w_0 u + (w_1/b) x on the chord;
    # w_d0 + w_d1 cos = (w_d0 + c w_d1) F + (w_d1/b) R on the flap)
    Fa, Ra = w_flap[0] + c * w_flap[1], w_flap[1] / b
    Fd, Rd = w_flap_dot[0] + c * w_flap_dot[1], w_flap_dot[1] / b
    unsteady = (K["uR"] * b**3 * w_air_dot[0] + K["xR"] * b**4 * w_air_dot[1] / b
                + K["FR"] * b**3 * Fd + K["RR"] * b**4 * Rd)
    steady = (K["uF"] * b**2 * w_air[0] + K["xF"] * b**3 * w_air[1] / b
              + K["FF"] * b**2 * Fa + K["FR"] * b**3 * Ra)
    return -unsteady + U * steady + b**2 * (K["T4"] * Q - K["T12"] * QC)  # Theodorsen M_beta


def circulatory_inputs(u: Sequence[Scalar],
                       geom: tuple[float, float, float]) -> tuple[Scalar, Scalar]:
    """The circulatory inputs ``Q`` of the airfoil part and of the flap part (paper Eq. 19).

    Parameters
    ----------
    u : sequence of 10
        The motion inputs in :data:`INPUTS` order (the rates of U and the accelerations do
        not enter).
    geom : tuple
        ``(b, a, c)``: half chord, pitch axis and hinge from midchord in half chords.

    Returns
    -------
    Q_airfoil, Q_flap : float or casadi
        ``U (w_0 + w_1/2)`` of each part.
    """
    b, a, c = geom
    U, _, h_dot, _, al, ald, _, de, ded, _ = u
    zero = 0 * U
    wa, _ = airfoil_velocity(U, zero, h_dot, zero, al, ald, zero, b, a)
    wf, _ = flap_velocity(U, zero, de, ded, zero, b, c)
    return circulatory_input(U, wa), circulatory_input(U, flap_fourier(wf[0], wf[1], c))


def load_coefficients(u: Sequence[Scalar], qc_airfoil: Scalar, qc_flap: Scalar,
                      geom: tuple[float, float, float]) -> dict[str, Scalar]:
    """All output coefficients from the motion inputs and the filtered circulatory inputs.

    Parameters
    ----------
    u : sequence of 10
        The motion inputs in :data:`INPUTS` order.
    qc_airfoil, qc_flap : float or casadi
        The circulatory inputs of the two parts after the lift-deficiency filter.
    geom : tuple
        ``(b, a, c)``: half chord, pitch axis and hinge from midchord in half chords.

    Returns
    -------
    dict
        :data:`OUTPUTS` -> coefficient (per ``q c`` for lift, ``q c^2`` for moments).
    """
    b, a, c = geom
    U, U_dot, h_dot, h_ddot, al, ald, aldd, de, ded, dedd = u
    wa, wad = airfoil_velocity(U, U_dot, h_dot, h_ddot, al, ald, aldd, b, a)
    wf, wfd = flap_velocity(U, U_dot, de, ded, dedd, b, c)
    wd = flap_fourier(wf[0], wf[1], c)
    wdd = flap_fourier(wfd[0], wfd[1], c)
    La, Ma, LCa = part_loads(U, wa, wad, qc_airfoil, b)
    Ld, Md, LCd = part_loads(U, wd, wdd, qc_flap, b)
    Q = circulatory_input(U, wa) + circulatory_input(U, wd)
    Mh = hinge_moment(U, wa, wad, wf, wfd, Q, qc_airfoil + qc_flap, b, c)
    L = La + Ld
    Mmid = Ma + Md
    qc = U**2 * b  # q c / rho = U^2/2 * 2b
    qc2 = 2 * U**2 * b**2  # q c^2 / rho
    return {
        "CL": L / qc,
        "CM_c4": (Mmid - (b / 2) * L) / qc2,  # moment about x = -b/2
        "CM_axis": (Mmid + a * b * L) / qc2,  # about x = a b
        "CH": Mh / qc2,
        "CL_airfoil": La / qc,
        "CL_flap": Ld / qc,
        "CL_circulatory": (LCa + LCd) / qc,
        "CM_c4_airfoil": (Ma - (b / 2) * La) / qc2,
        "CM_c4_flap": (Md - (b / 2) * Ld) / qc2,
    }

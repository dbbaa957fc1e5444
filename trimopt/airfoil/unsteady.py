"""Unsteady loads on an airfoil with a trailing-edge flap: the state-space model of paper Sec. III.

Thin airfoil in two-dimensional, inviscid, incompressible flow (Krzysiak & Narkiewicz, J.
Aircraft, Sec. III; Theodorsen 1935, NACA Report 496). Notation and conventions:

- half chord ``b``; chordwise coordinate ``x = b cos(theta)`` from midchord (theta = 0 at
  the trailing edge); pitch axis at ``x = a b``, hinge at ``x = c b``; ``phi = arccos(c)``
  (paper Eq. 11);
- ``alpha`` nose up, ``delta`` trailing edge down, plunge ``h`` **up** (Theodorsen's h is
  down), lift up, moments nose up; the hinge moment is Theodorsen's (pressure on the flap
  about the hinge) positive in the sense of ``delta``;
- coefficients: ``CL = L/(q c)``, ``CM = M/(q c^2)``, ``CH = M_h/(q c^2)`` with
  ``q = rho U^2/2`` at the instantaneous U and the whole chord c.

The normal ("upwash") velocity of the boundary condition, ``w = U alpha - h' + (x - a b)
alpha' + [U delta + (x - c b) delta'] (x > c b)``, is split as in paper Fig. 2 into an
airfoil part (whole chord, flap undeflected) and a flap part (the flap relative to the
airfoil); each is expanded in ``w = sum w_n cos(n theta)``. Lift and moment of each part
follow from w_0..w_3 (paper Eqs. 16-23), the circulatory input ``Q = U (w_0 + w_1/2)``
(Eq. 19) drives separate lift-deficiency states for each part (Eqs. 26-29), and the hinge
moment follows from the flap integrals of the same potentials (Theodorsen's T-functions).
The printed equations contain OCR and typesetting errors; each correction is listed in
``docs/unsteady.md``. With the exact C(k) the harmonic loads equal Theodorsen's closed forms.

Time-varying U(t) enters the way the paper writes it: instantaneous U in the boundary
condition and in ``U d/dx``, ``dw/dt`` including ``U' alpha`` and ``U' delta``, and the
lift-deficiency states in reduced time ``d tau = U dt / b``; this is exact for constant U.
"""

from __future__ import annotations

import math
import time as _time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from trimopt.errors import InputError
from trimopt.io.airfoil_file import AirfoilFlapData, check_mach
from trimopt.airfoil.theodorsen import get_approximation, lift_deficiency

__all__ = [
    "INPUTS",
    "OUTPUTS",
    "HarmonicMotion",
    "LoadsResult",
    "Motion",
    "PhaseScan",
    "UnsteadyAirfoil",
    "airfoil_velocity",
    "build_unsteady_model",
    "circulatory_input",
    "flap_fourier",
    "flap_integrals",
    "flap_velocity",
    "frequency_response",
    "hinge_moment",
    "loads_case",
    "paper_motion",
    "part_loads",
    "periodic_response",
    "phase_scan",
    "prandtl_glauert_factor",
    "run_problem",
    "simulate",
]

INPUTS = ("U", "U_dot", "h_dot", "h_ddot", "alpha", "alpha_dot", "alpha_ddot",
          "delta", "delta_dot", "delta_ddot")
OUTPUTS = ("CL", "CM_c4", "CM_axis", "CH", "CL_airfoil", "CL_flap", "CL_circulatory",
           "CM_c4_airfoil", "CM_c4_flap")
#: a float or a CasADi expression: the pure functions below work on both
Num = float | ca.SX | ca.MX

_UNITS = {"U": "m/s", "U_dot": "m/s^2", "h_dot": "m/s", "h_ddot": "m/s^2", "alpha": "rad",
          "alpha_dot": "rad/s", "alpha_ddot": "rad/s^2", "delta": "rad", "delta_dot": "rad/s",
          "delta_ddot": "rad/s^2"}


def _acos(x):
    return math.acos(x) if isinstance(x, (int, float)) else ca.acos(x)


def _sin(x):
    return math.sin(x) if isinstance(x, (int, float)) else ca.sin(x)


# ----------------------------------------------------------------------------------------
# normal velocity and its Fourier coefficients
# ----------------------------------------------------------------------------------------


def airfoil_velocity(U: Num, U_dot: Num, h_dot: Num, h_ddot: Num, alpha: Num, alpha_dot: Num,
                     alpha_ddot: Num, b: float, a: float) -> tuple[tuple, tuple]:
    """Fourier coefficients (w_0..w_3) of the airfoil's normal velocity and their rates.

    ``w = U alpha - h' + (x - a b) alpha'`` on the whole chord (plunge up positive), so
    ``w_0 = U alpha - h' - a b alpha'``, ``w_1 = b alpha'``, ``w_2 = w_3 = 0``.

    Returns
    -------
    w, w_dot : tuple of 4
    """
    w0 = U * alpha - h_dot - a * b * alpha_dot
    w1 = b * alpha_dot
    w0d = U_dot * alpha + U * alpha_dot - h_ddot - a * b * alpha_ddot
    w1d = b * alpha_ddot
    return (w0, w1, 0 * w0, 0 * w0), (w0d, w1d, 0 * w0, 0 * w0)


def flap_velocity(U: Num, U_dot: Num, delta: Num, delta_dot: Num, delta_ddot: Num, b: float,
                  c: float) -> tuple[tuple, tuple]:
    """The flap's own normal velocity ``w_d0 + w_d1 cos(theta)`` on the flap, and rates.

    ``U delta + (x - c b) delta'`` behind the hinge: ``w_d0 = U delta - c b delta'``,
    ``w_d1 = b delta'`` (the "flap velocities relative to the airfoil" of paper Eqs. 12-15).
    """
    wd0 = U * delta - c * b * delta_dot
    wd1 = b * delta_dot
    wd0d = U_dot * delta + U * delta_dot - c * b * delta_ddot
    wd1d = b * delta_ddot
    return (wd0, wd1), (wd0d, wd1d)


def flap_fourier(wd0: Num, wd1: Num, c: float) -> tuple[Num, Num, Num, Num]:
    """Whole-chord Fourier coefficients w_0..w_3 of a velocity ``wd0 + wd1 cos(theta)`` that
    acts on the flap only (0 <= theta <= phi = arccos c), corrected paper Eqs. 12-15.

    ``w_0 = (1/pi) int_0^phi w dtheta``, ``w_n = (2/pi) int_0^phi w cos(n theta) dtheta``.
    The printed Eqs. 12-15 drop the common factor 1/pi and print 0.5 w_d1 sin(phi) in Eq. 12
    and 0.5 w_d1 [...] in Eq. 14 where the integrals give w_d1 sin(phi) and w_d1 [...].
    """
    phi = _acos(c)  # paper Eq. 11
    s1, s2, s3, s4 = _sin(phi), _sin(2 * phi), _sin(3 * phi), _sin(4 * phi)
    w0 = (phi * wd0 + s1 * wd1) / math.pi  # paper Eq. 12 (corrected)
    w1 = (2 * s1 * wd0 + (phi + s2 / 2) * wd1) / math.pi  # Eq. 13
    w2 = (s2 * wd0 + (s1 + s3 / 3) * wd1) / math.pi  # Eq. 14 (corrected)
    w3 = ((2.0 / 3.0) * s3 * wd0 + 0.5 * (s2 + s4 / 2) * wd1) / math.pi  # Eq. 15
    return w0, w1, w2, w3


def circulatory_input(U: Num, w: Sequence[Num]) -> Num:
    """``Q = U (w_0 + w_1/2)``: U times the normal velocity at 3/4 chord (paper Eq. 19)."""
    return U * (w[0] + w[1] / 2)


def part_loads(U: Num, w: Sequence[Num], w_dot: Sequence[Num], QC: Num,
               b: float) -> tuple[Num, Num, Num]:
    """Lift and moment about midchord, per unit density, of one velocity part.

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
    L, M_mid, L_C
        ``L = pi b^2 (w_0' - w_2'/2) + 2 pi b QC`` (paper Eqs. 16-18, Eq. 17 with its lost
        factor b) and ``M_mid = -(pi b^3/8)(w_1' - w_3') - (pi b^2 U/2)(w_1 + w_2)
        + (b/2) L_C`` (paper Eqs. 21-23 about midchord; the circulatory lift acts at the
        quarter chord, Theodorsen's wake-moment term is the C-independent -pi b^2 U Q that
        the noncirculatory U-term absorbs).
    """
    L_N = math.pi * b**2 * (w_dot[0] - w_dot[2] / 2)  # paper Eq. 18
    L_C = 2 * math.pi * b * QC  # paper Eq. 17 / 29
    M = (-(math.pi * b**3 / 8) * (w_dot[1] - w_dot[3])
         - (math.pi * b**2 * U / 2) * (w[1] + w[2]) + (b / 2) * L_C)  # paper Eq. 23, corrected
    return L_N + L_C, M, L_C


def flap_integrals(c: Num) -> dict:
    """Flap integrals of the noncirculatory potentials, for the hinge moment.

    ``K[i, j] = int Delta_phi[i] w_j dx`` for the unit velocity shapes u (1 on the chord),
    x (``x = b cos theta`` on the chord), F (1 on the flap) and R (``x - c b`` on the flap);
    the kernel is symmetric. Returned without the powers of b (``K_uR`` is ``-T1 b^3``,
    ``K_xR`` is ``-(T7 + c T1) b^4``, and so on, see docs/unsteady.md): ``K_uR = -T1``, ``K_xR = -(T7 + c T1)``,
    ``K_FR = -T2/pi``, ``K_RR = -T3/pi``, ``K_uF = -T4``, ``K_xF = sin(phi)^3/3``,
    ``K_FF = -T5/pi``, with Theodorsen's T-functions (NACA Report 496, Eq. list p. 6), and
    ``T4``, ``T12`` for the circulatory part.
    """
    phi = _acos(c)
    s = _sin(phi)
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


def hinge_moment(U: Num, w_air: Sequence[Num], w_air_dot: Sequence[Num], w_flap: Sequence[Num],
                 w_flap_dot: Sequence[Num], Q: Num, QC: Num, b: float, c: float) -> Num:
    """Hinge moment per unit density (pressure on the flap about the hinge, + like delta).

    ``M_h = -d/dt int_flap Delta_phi (x - c b) dx + U int_flap Delta_phi dx
    + b^2 (T4 Q - T12 QC)``: the unsteady-Bernoulli load on the flap (paper Eq. 5 integrated
    over the flap only) with the noncirculatory potentials of both velocity parts and the
    circulatory flow of both wakes. The paper's Eq. 10 (``M_h = M_delta(a = c_delta)``, a
    moment of the flap part about the hinge over the whole chord) is not the hinge moment;
    this is Theodorsen's.

    Parameters
    ----------
    w_air, w_air_dot : sequence
        Airfoil-part coefficients (w_0, w_1, ...) and rates.
    w_flap, w_flap_dot : sequence of 2
        The flap's own velocity ``(w_d0, w_d1)`` and rates (:func:`flap_velocity`).
    Q, QC : float or casadi
        Total circulatory input (both parts) before and after the lift-deficiency filter.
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


def _loads(U, U_dot, h_dot, h_ddot, al, ald, aldd, de, ded, dedd, QCa, QCd, geom):
    """All outputs (coefficients) from the inputs and the filtered circulatory inputs."""
    b, a, c = geom
    wa, wad = airfoil_velocity(U, U_dot, h_dot, h_ddot, al, ald, aldd, b, a)
    wf, wfd = flap_velocity(U, U_dot, de, ded, dedd, b, c)
    wd = flap_fourier(wf[0], wf[1], c)
    wdd = flap_fourier(wfd[0], wfd[1], c)
    La, Ma, LCa = part_loads(U, wa, wad, QCa, b)
    Ld, Md, LCd = part_loads(U, wd, wdd, QCd, b)
    Q = circulatory_input(U, wa) + circulatory_input(U, wd)
    Mh = hinge_moment(U, wa, wad, wf, wfd, Q, QCa + QCd, b, c)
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


def _q_inputs(U, h_dot, al, ald, de, ded, geom):
    b, a, c = geom
    zero = 0 * U
    wa, _ = airfoil_velocity(U, zero, h_dot, zero, al, ald, zero, b, a)
    wf, _ = flap_velocity(U, zero, de, ded, zero, b, c)
    return circulatory_input(U, wa), circulatory_input(U, flap_fourier(wf[0], wf[1], c))


def prandtl_glauert_factor(mach: float) -> float:
    """``1/sqrt(1 - M^2)`` for ``0 < M <= MACH_LIMIT`` (checked)."""
    check_mach(mach)
    return 1.0 / math.sqrt(1.0 - mach**2)


# ----------------------------------------------------------------------------------------
# the model
# ----------------------------------------------------------------------------------------


@dataclass
class UnsteadyAirfoil:
    """The airfoil-and-flap model as CasADi Functions.

    Attributes
    ----------
    data : AirfoilFlapData
        Geometry.
    approximation : str
        ``"table1"``, ``"jones"`` (state-space) or ``"exact"`` (frequency domain only).
    states : tuple of str
        Lift-deficiency states, first the airfoil's, then the flap's.
    f : casadi.Function or None
        ``f(x, u) -> xdot`` (None for ``"exact"``).
    g : casadi.Function or None
        ``g(x, u, p) -> y``, ``p = [pg]`` (a compressibility factor multiplying all
        coefficients, 1 for incompressible).
    loads : casadi.Function
        ``loads(u, qc, p) -> y`` with the filtered circulatory inputs ``qc = [QC_airfoil,
        QC_flap]`` given explicitly (any C(k) in the frequency domain).
    q : casadi.Function
        ``q(u) -> [Q_airfoil, Q_flap]`` (paper Eq. 19).
    """

    data: AirfoilFlapData
    approximation: str
    states: tuple
    f: ca.Function | None
    g: ca.Function | None
    loads: ca.Function
    q: ca.Function
    inputs: tuple = INPUTS
    outputs: tuple = OUTPUTS

    @property
    def geom(self) -> tuple[float, float, float]:
        """``(b, a, c)``."""
        return (self.data.b, self.data.a, self.data.c)

    @property
    def nx(self) -> int:
        return len(self.states)

    def steady_state(self, u) -> np.ndarray:
        """Lift-deficiency states in equilibrium with the circulatory inputs of ``u``."""
        if self.nx == 0:
            return np.zeros(0)
        Qa, Qd = (float(v) for v in self.q(np.asarray(u, float)).elements())
        n = self.nx // 2
        x = np.zeros(self.nx)
        x[0], x[n] = Qa, Qd  # states b0 [y, y', ...]: y = Q/b0 at rest
        return x

    def linear_system(self, U: float, pg: float = 1.0):
        """The model at constant speed ``U`` as a ``control.StateSpace`` (dimensional time).

        Inputs are the motion inputs (``INPUTS`` without ``U`` and ``U_dot``), outputs
        ``OUTPUTS``, states the lift-deficiency states; the model is linear in the motion at
        constant U, so this is exact, not a small-perturbation approximation.
        """
        import control

        if self.f is None:
            raise InputError("the exact C(k) has no state-space form; build the model with "
                             "approximation 'table1' or 'jones'")
        if not (math.isfinite(U) and U > 0):
            raise InputError(f"U = {U!r} m/s: must be > 0")
        x = ca.SX.sym("x", self.nx)
        u = ca.SX.sym("u", len(INPUTS))
        fx, gx = self.f(x, u), self.g(x, u, pg)
        jac = ca.Function("j", [x, u], [ca.jacobian(fx, x), ca.jacobian(fx, u),
                                        ca.jacobian(gx, x), ca.jacobian(gx, u)])
        u0 = np.zeros(len(INPUTS))
        u0[0] = U
        A, B, C, D = (np.array(mat) for mat in jac(np.zeros(self.nx), u0))
        return control.ss(A, B[:, 2:], C, D[:, 2:], states=list(self.states),
                          inputs=list(INPUTS[2:]), outputs=list(OUTPUTS))

    def to_model(self):
        """A :class:`trimopt.model.Model` (states, inputs, outputs, f, g) for linearisation."""
        from trimopt.model import Model

        if self.f is None:
            raise InputError("the exact C(k) has no state-space form; build the model with "
                             "approximation 'table1' or 'jones'")
        units = dict(_UNITS)
        units.update({o: "-" for o in OUTPUTS})
        units.update({s: "m^2/s^2" for s in self.states})
        x = ca.SX.sym("x", self.nx)
        u = ca.SX.sym("u", len(INPUTS))
        p = ca.SX.sym("p", 1)
        return Model(
            name=self.data.name, states=tuple(self.states), inputs=INPUTS, params=("pg",),
            outputs=OUTPUTS, f=ca.Function("f", [x, u, p], [self.f(x, u)]),
            g=self.g, units=units, data=self.data,
            options={"approximation": self.approximation},
            source=self.data.source,
        )


def build_unsteady_model(data: AirfoilFlapData, approximation: str = "table1") -> UnsteadyAirfoil:
    """Build the unsteady airfoil-and-flap model of paper Sec. III.

    Parameters
    ----------
    data : AirfoilFlapData
        Chord, pitch axis and hinge (from a model file, :func:`trimopt.io.airfoil_file.read_airfoil`).
    approximation : str
        ``"table1"`` (paper Table 1, default), ``"jones"`` or ``"exact"``.

    Returns
    -------
    UnsteadyAirfoil

    Examples
    --------
    >>> from trimopt.io.catalog import load_model
    >>> m = load_model("naca0012_flap")
    >>> m.states
    ('y_airfoil_0', 'y_airfoil_1', 'y_airfoil_2', 'y_flap_0', 'y_flap_1', 'y_flap_2')
    """
    geom = (data.b, data.a, data.c)
    u = ca.SX.sym("u", len(INPUTS))
    U, Ud, hd, hdd, al, ald, aldd, de, ded, dedd = ca.vertsplit(u)
    p = ca.SX.sym("p", 1)
    qc = ca.SX.sym("qc", 2)
    Qa, Qd = _q_inputs(U, hd, al, ald, de, ded, geom)
    q_fn = ca.Function("q", [u], [ca.vertcat(Qa, Qd)], ["u"], ["Q"])

    def ycat(QCa, QCd):
        out = _loads(U, Ud, hd, hdd, al, ald, aldd, de, ded, dedd, QCa, QCd, geom)
        return p * ca.vertcat(*[out[n] for n in OUTPUTS])

    loads_fn = ca.Function("loads", [u, qc, p], [ycat(qc[0], qc[1])], ["u", "qc", "p"], ["y"])
    if approximation == "exact":
        return UnsteadyAirfoil(data, "exact", (), None, None, loads_fn, q_fn)
    A, B, C, D = get_approximation(approximation).state_space()
    n = A.shape[0]
    x = ca.SX.sym("x", 2 * n)
    xa, xd = x[:n], x[n:]
    A_, B_, C_ = ca.DM(A), ca.DM(B), ca.DM(C)
    rate = U / data.b  # reduced time d tau = U dt / b
    xdot = ca.vertcat(rate * (A_ @ xa + B_ * Qa), rate * (A_ @ xd + B_ * Qd))  # paper Eq. 28
    QCa = C_ @ xa + D[0, 0] * Qa  # paper Eq. 29 (with the n = 0 term)
    QCd = C_ @ xd + D[0, 0] * Qd
    f = ca.Function("f", [x, u], [xdot], ["x", "u"], ["xdot"])
    g = ca.Function("g", [x, u, p], [ycat(QCa, QCd)], ["x", "u", "p"], ["y"])
    states = tuple(f"y_airfoil_{i}" for i in range(n)) + tuple(f"y_flap_{i}" for i in range(n))
    return UnsteadyAirfoil(data, approximation, states, f, g, loads_fn, q_fn)


# ----------------------------------------------------------------------------------------
# motions
# ----------------------------------------------------------------------------------------


@dataclass
class Motion:
    """An arbitrary motion: U(t), h(t), alpha(t), delta(t) as functions of a CasADi time.

    Each callable maps a CasADi SX time to an SX expression (``casadi.sin(t)``, ...);
    rates and accelerations are taken by automatic differentiation.
    """

    U: Callable
    alpha: Callable
    delta: Callable
    h: Callable = lambda t: 0 * t

    def inputs(self, t: ca.SX) -> ca.SX:
        """The model's input vector (``INPUTS`` order) as an expression of ``t``."""
        def d(e):
            return ca.jacobian(e, t)

        U = self.U(t) + 0 * t
        h = self.h(t) + 0 * t
        al = self.alpha(t) + 0 * t
        de = self.delta(t) + 0 * t
        hd, ald, ded = d(h), d(al), d(de)
        return ca.vertcat(U, d(U), hd, d(hd), al, ald, d(ald), de, ded, d(ded))


@dataclass
class HarmonicMotion:
    """Harmonic pitch, flap and plunge motion at constant speed (paper Eq. 32).

    ``alpha = alpha0 + dalpha sin(2 pi f_alpha t + phase_alpha)``,
    ``delta = delta0 + ddelta sin(2 pi f_delta t + phase_delta)``,
    ``h = dh sin(2 pi f_h t + phase_h)``; angles in rad, frequencies in Hz, ``U`` in m/s.
    The paper's phase shift phi (Eq. 31) is ``phase_delta`` with ``phase_alpha = 0``.
    """

    U: float
    alpha0: float = 0.0
    dalpha: float = 0.0
    f_alpha: float = 1.0
    delta0: float = 0.0
    ddelta: float = 0.0
    f_delta: float = 1.0
    phase_delta: float = 0.0
    phase_alpha: float = 0.0
    dh: float = 0.0
    f_h: float = 1.0
    phase_h: float = 0.0

    def __post_init__(self):
        for name in ("U", "f_alpha", "f_delta", "f_h"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                unit = "m/s" if name == "U" else "Hz"
                raise InputError(f"{name} = {v!r} {unit}: must be > 0")
        for name in ("alpha0", "dalpha", "delta0", "ddelta", "phase_delta", "phase_alpha",
                     "dh", "phase_h"):
            if not math.isfinite(getattr(self, name)):
                raise InputError(f"{name} = {getattr(self, name)!r}: must be finite")

    @property
    def period(self) -> float:
        """Period of the pitch motion, s (the paper plots one of these)."""
        return 1.0 / self.f_alpha

    def components(self) -> list[tuple[float, np.ndarray]]:
        """``[(omega, X)]`` with ``X`` the complex amplitudes of ``(h, alpha, delta)``:
        the motion is ``sum Re(X exp(i omega t))``; the mean is the ``omega = 0`` term."""
        out = [(0.0, np.array([0.0, self.alpha0, self.delta0], complex))]

        def amp(d, ph):  # d sin(w t + ph) = Re(-i d e^{i ph} e^{i w t})
            return -1j * d * np.exp(1j * ph)

        parts = [(2 * math.pi * self.f_h, 0, amp(self.dh, self.phase_h)),
                 (2 * math.pi * self.f_alpha, 1, amp(self.dalpha, self.phase_alpha)),
                 (2 * math.pi * self.f_delta, 2, amp(self.ddelta, self.phase_delta))]
        for w, i, X in parts:
            if X == 0:
                continue
            for wk, Xk in out:
                if abs(wk - w) < 1e-12 * w:
                    Xk[i] += X
                    break
            else:
                vec = np.zeros(3, complex)
                vec[i] = X
                out.append((w, vec))
        return out

    def as_motion(self) -> Motion:
        """The same motion as a :class:`Motion` (for time-domain simulation)."""
        wa, wd, wh = (2 * math.pi * f for f in (self.f_alpha, self.f_delta, self.f_h))
        return Motion(
            U=lambda t: self.U + 0 * t,
            alpha=lambda t: self.alpha0 + self.dalpha * ca.sin(wa * t + self.phase_alpha),
            delta=lambda t: self.delta0 + self.ddelta * ca.sin(wd * t + self.phase_delta),
            h=lambda t: self.dh * ca.sin(wh * t + self.phase_h),
        )

    def angles(self, t) -> tuple[np.ndarray, np.ndarray]:
        """``alpha(t), delta(t)`` in rad on a numpy time grid."""
        t = np.asarray(t, float)
        a = self.alpha0 + self.dalpha * np.sin(2 * math.pi * self.f_alpha * t + self.phase_alpha)
        d = self.delta0 + self.ddelta * np.sin(2 * math.pi * self.f_delta * t + self.phase_delta)
        return a, d


# ----------------------------------------------------------------------------------------
# results
# ----------------------------------------------------------------------------------------


@dataclass
class LoadsResult:
    """A load history: time, angles and the coefficient outputs.

    Attributes
    ----------
    t : numpy.ndarray
        Time, s.
    alpha, delta : numpy.ndarray
        Angles, rad.
    outputs : dict of str to numpy.ndarray
        ``OUTPUTS`` histories.
    meta : dict
        Conditions and how the result was computed (method, approximation, seconds, ...).
    """

    t: np.ndarray
    alpha: np.ndarray
    delta: np.ndarray
    outputs: dict
    meta: dict = field(default_factory=dict)

    CSV_COLUMNS = ("t_s", "alpha_deg", "delta_deg", "CL", "CM_c4", "CM_axis", "CH")

    def __getitem__(self, name: str) -> np.ndarray:
        return self.outputs[name]

    def columns(self) -> dict[str, np.ndarray]:
        """The CSV columns (``t_s, alpha_deg, delta_deg, CL, CM_c4, CM_axis, CH`` and the
        airfoil/flap split)."""
        cols = {"t_s": self.t, "alpha_deg": np.degrees(self.alpha),
                "delta_deg": np.degrees(self.delta)}
        cols.update({k: self.outputs[k] for k in OUTPUTS})
        return cols

    def to_csv(self) -> str:
        """CSV text, one row per time."""
        cols = self.columns()
        names = list(cols)
        lines = [",".join(names)]
        for i in range(len(self.t)):
            lines.append(",".join(f"{cols[n][i]:.10g}" for n in names))
        return "\n".join(lines) + "\n"

    def to_json(self) -> dict:
        """A JSON-ready dict: ``meta`` and the columns as lists."""
        return {"meta": self.meta, **{k: v.tolist() for k, v in self.columns().items()}}

    def last_period(self, period: float) -> LoadsResult:
        """The samples in the last ``period`` seconds (both ends included)."""
        t_end = self.t[-1]
        keep = self.t >= t_end - period - 1e-9 * max(1.0, t_end)
        return LoadsResult(self.t[keep], self.alpha[keep], self.delta[keep],
                           {k: v[keep] for k, v in self.outputs.items()}, dict(self.meta))


# ----------------------------------------------------------------------------------------
# time and frequency domain
# ----------------------------------------------------------------------------------------


def simulate(model: UnsteadyAirfoil, motion: Motion | HarmonicMotion, t: Sequence[float], *,
             pg: float = 1.0, x0=None, rtol: float = 1e-10, atol: float | None = None) -> LoadsResult:
    """Time-domain simulation of the state-space model (CasADi CVODES).

    Parameters
    ----------
    model : UnsteadyAirfoil
        A state-space model (``table1`` or ``jones``).
    motion : Motion or HarmonicMotion
        The prescribed motion.
    t : sequence of float
        Increasing output times, s; the simulation starts at ``t[0]``.
    pg : float
        Compressibility factor multiplying the coefficients (1: incompressible).
    x0 : array_like, optional
        Initial lift-deficiency states; default the equilibrium with the initial inputs.
    rtol, atol : float
        Integrator tolerances (``atol`` default ``rtol`` times the initial Q scale).

    Returns
    -------
    LoadsResult
    """
    if model.f is None:
        raise InputError("the exact C(k) has no time-domain state-space form: simulate with "
                         "'table1' or 'jones', or use periodic_response for harmonic motion")
    t = np.asarray(t, float)
    if t.ndim != 1 or len(t) < 2 or np.any(np.diff(t) <= 0) or not np.all(np.isfinite(t)):
        raise InputError("output times must be at least two finite, increasing values")
    if isinstance(motion, HarmonicMotion):
        harmonic = motion
        motion = motion.as_motion()
    else:
        harmonic = None
    ts = ca.SX.sym("t")
    u_expr = motion.inputs(ts)
    x = ca.SX.sym("x", model.nx)
    u_fn = ca.Function("u", [ts], [u_expr])
    u_all = np.array(u_fn.map(len(t))(t.reshape(1, -1)))  # (nu, nt)
    if np.any(u_all[0] <= 0):
        raise InputError("the flow speed U(t) must stay > 0 (coefficients are per q = rho U^2/2)")
    if x0 is None:
        x0 = model.steady_state(u_all[:, 0])
    scale = max(1.0, float(np.max(np.abs(x0))) if model.nx else 1.0,
                float(np.max(u_all[0]) ** 2) * 1e-3)
    opts = {"reltol": rtol, "abstol": atol if atol is not None else rtol * scale,
            "max_num_steps": 100000}
    time_start = _time.perf_counter()
    F = ca.integrator("F", "cvodes", {"x": x, "t": ts, "ode": model.f(x, u_expr)},
                      float(t[0]), t[1:].tolist(), opts)
    sol = F(x0=x0)
    X = np.hstack([np.asarray(x0, float).reshape(-1, 1), np.array(sol["xf"])])
    Y = np.array(model.g.map(len(t))(X, u_all, pg))
    seconds = _time.perf_counter() - time_start
    outputs = {n: Y[i] for i, n in enumerate(OUTPUTS)}
    meta = {"method": "time domain (CVODES)", "approximation": model.approximation,
            "rtol": rtol, "seconds": seconds, "pg_factor": pg}
    if harmonic is not None:
        alpha, delta = harmonic.angles(t)
    else:
        alpha, delta = u_all[4], u_all[7]
    return LoadsResult(t, alpha, delta, outputs, meta)


def _input_map(omega: float) -> np.ndarray:
    """Map displacement amplitudes (h, alpha, delta) to the motion inputs at ``omega``."""
    iw, w2 = 1j * omega, -omega**2
    E = np.zeros((len(INPUTS), 3), complex)
    E[2, 0], E[3, 0] = iw, w2  # h_dot, h_ddot
    E[4, 1], E[5, 1], E[6, 1] = 1, iw, w2
    E[7, 2], E[8, 2], E[9, 2] = 1, iw, w2
    return E


def frequency_response(model: UnsteadyAirfoil, omega: float, U: float, *, pg: float = 1.0,
                       approximation: str | None = None, state_space: bool | None = None):
    """Output amplitudes per unit amplitude of h (m), alpha (rad) and delta (rad).

    Returns the complex ``(len(OUTPUTS), 3)`` matrix ``H`` with ``y = Re(H X e^{i w t})`` for
    the motion ``Re(X e^{i w t})``, ``X = (h, alpha, delta)``, at constant speed U.

    Parameters
    ----------
    omega : float
        Angular frequency, rad/s (0 gives the steady derivatives).
    approximation : str, optional
        C(k) to use: default the model's; ``"exact"`` for Theodorsen's function.
    state_space : bool, optional
        Evaluate ``Cg (i w - Af)^-1 Bf + Dg`` of the model's own states (default when the
        approximation is the model's) instead of ``C(k)`` times Q.
    """
    if not (math.isfinite(U) and U > 0):
        raise InputError(f"U = {U!r} m/s: must be > 0")
    if not (math.isfinite(omega) and omega >= 0):
        raise InputError(f"omega = {omega!r} rad/s: must be >= 0")
    approximation = approximation or model.approximation
    if state_space is None:
        state_space = approximation == model.approximation and model.f is not None
    u0 = np.zeros(len(INPUTS))
    u0[0] = U
    E = _input_map(omega)
    if state_space:
        x = ca.SX.sym("x", model.nx)
        u = ca.SX.sym("u", len(INPUTS))
        jac = ca.Function("j", [x, u], [ca.jacobian(model.f(x, u), x), ca.jacobian(model.f(x, u), u),
                                        ca.jacobian(model.g(x, u, pg), x),
                                        ca.jacobian(model.g(x, u, pg), u)])
        A, B, C, D = (np.array(m) for m in jac(np.zeros(model.nx), u0))
        G = C @ np.linalg.solve(1j * omega * np.eye(model.nx) - A, B) + D
        return G @ E
    u = ca.SX.sym("u", len(INPUTS))
    qc = ca.SX.sym("qc", 2)
    y = model.loads(u, qc, pg)
    jac = ca.Function("j", [u, qc], [ca.jacobian(y, u), ca.jacobian(y, qc),
                                     ca.jacobian(model.q(u), u)])
    Dyu, Dyq, DQu = (np.array(m) for m in jac(u0, np.zeros(2)))
    k = omega * model.data.b / U
    Ck = lift_deficiency(k, approximation)
    return (Dyu + Ck * Dyq @ DQu) @ E


def periodic_response(model: UnsteadyAirfoil, motion: HarmonicMotion, t, *, pg: float = 1.0,
                      approximation: str | None = None) -> LoadsResult:
    """The periodic (after-transient) response to a harmonic motion, from the frequency
    domain: the sum over the motion's harmonics of ``Re(H(omega) X e^{i omega t})``."""
    t = np.asarray(t, float)
    approximation = approximation or model.approximation
    Y = np.zeros((len(OUTPUTS), len(t)))
    t0 = _time.perf_counter()
    for omega, X in motion.components():
        H = frequency_response(model, omega, motion.U, pg=pg, approximation=approximation)
        Y += np.real(np.outer(H @ X, np.exp(1j * omega * t)))
    alpha, delta = motion.angles(t)
    meta = {"method": "frequency domain", "approximation": approximation, "pg_factor": pg,
            "seconds": _time.perf_counter() - t0}
    return LoadsResult(t, alpha, delta, {n: Y[i] for i, n in enumerate(OUTPUTS)}, meta)


# ----------------------------------------------------------------------------------------
# the paper's study: harmonic pitch and flap motion at different frequencies
# ----------------------------------------------------------------------------------------


def _count(value, name: str, minimum: int) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < minimum:
        raise InputError(f"{name} = {value!r}: must be an integer >= {minimum}")
    return int(value)


def _model_for(model, approximation: str) -> UnsteadyAirfoil:
    if isinstance(model, UnsteadyAirfoil):
        if model.approximation != approximation:
            return build_unsteady_model(model.data, approximation)
        return model
    if isinstance(model, AirfoilFlapData):
        return build_unsteady_model(model, approximation)
    from trimopt.io.catalog import load_model

    m = load_model(model, approximation=approximation)
    if not isinstance(m, UnsteadyAirfoil):
        raise InputError(f"model {model!r} is not an airfoil_flap model")
    return m


def paper_motion(data: AirfoilFlapData, *, mach: float, alpha0_deg: float, dalpha_deg: float,
                 f_alpha: float, delta0_deg: float, ddelta_deg: float, f_delta: float,
                 phase_deg: float) -> HarmonicMotion:
    """The motion of paper Eq. 32 with the airfoil phase 0 and the flap phase equal to the
    phase shift phi of Eq. 31, at ``U = M a`` (Mach number checked)."""
    check_mach(mach)
    r = math.radians
    return HarmonicMotion(U=mach * data.speed_of_sound, alpha0=r(alpha0_deg),
                          dalpha=r(dalpha_deg), f_alpha=f_alpha, delta0=r(delta0_deg),
                          ddelta=r(ddelta_deg), f_delta=f_delta, phase_delta=r(phase_deg))


def loads_case(model="naca0012_flap", *, mach: float, alpha0_deg: float, dalpha_deg: float,
               f_alpha: float, delta0_deg: float, ddelta_deg: float, f_delta: float,
               phase_deg: float, periods: int = 6, samples_per_period: int = 72,
               approximation: str = "table1", prandtl_glauert: bool = False) -> LoadsResult:
    """Loads over the last pitch period of the paper's harmonic pitch-and-flap motion.

    The state-space approximations are simulated in time from rest-equilibrium for
    ``periods`` pitch periods; ``"exact"`` uses the periodic response from the frequency
    domain. Returns ``samples_per_period + 1`` samples of the last period (the loop closes),
    at their absolute times ``(periods - 1) T .. periods T`` so that the angles follow
    Eq. 32 at the written times also when ``f_delta/f_alpha`` is not an integer.

    Raises
    ------
    InputError
        For a Mach number outside ``0 < M <= 0.7``, non-positive frequencies, fewer than one
        period or two samples per period.
    """
    periods = _count(periods, "periods", 1)
    samples_per_period = _count(samples_per_period, "samples per period", 2)
    if approximation not in ("table1", "jones", "exact"):
        raise InputError(f"approximation {approximation!r}: choose table1, jones or exact")
    m = _model_for(model, approximation)
    motion = paper_motion(m.data, mach=mach, alpha0_deg=alpha0_deg, dalpha_deg=dalpha_deg,
                          f_alpha=f_alpha, delta0_deg=delta0_deg, ddelta_deg=ddelta_deg,
                          f_delta=f_delta, phase_deg=phase_deg)
    pg = prandtl_glauert_factor(mach) if prandtl_glauert else 1.0
    T = motion.period
    n = periods * samples_per_period
    t = np.linspace(0.0, periods * T, n + 1)
    if approximation == "exact":
        res = periodic_response(m, motion, t[-samples_per_period - 1:], pg=pg)
    else:
        res = simulate(m, motion, t, pg=pg).last_period(T)
    res.meta.update({
        "model": m.data.name, "mach": mach, "U_m_s": motion.U, "prandtl_glauert": prandtl_glauert,
        "k_alpha": 2 * math.pi * f_alpha * m.data.b / motion.U,
        "k_delta": 2 * math.pi * f_delta * m.data.b / motion.U,
        "alpha0_deg": alpha0_deg, "dalpha_deg": dalpha_deg, "f_alpha_Hz": f_alpha,
        "delta0_deg": delta0_deg, "ddelta_deg": ddelta_deg, "f_delta_Hz": f_delta,
        "phase_deg": phase_deg, "periods": periods, "samples_per_period": samples_per_period,
    })
    return res


@dataclass
class PhaseScan:
    """Extremes of the loads over one pitch period against the phase shift phi.

    Attributes
    ----------
    phase_deg : numpy.ndarray
        Phase shifts, deg.
    CL_max, CL_min, CM_max, CM_min : numpy.ndarray
        Extremes of CL and CM about the quarter chord over the period.
    meta : dict
        Conditions.
    """

    phase_deg: np.ndarray
    CL_max: np.ndarray
    CL_min: np.ndarray
    CM_max: np.ndarray
    CM_min: np.ndarray
    meta: dict = field(default_factory=dict)

    def to_csv(self) -> str:
        """CSV with columns ``phase_deg, CL_max, CL_min, CM_c4_max, CM_c4_min``."""
        lines = ["phase_deg,CL_max,CL_min,CM_c4_max,CM_c4_min"]
        for row in zip(self.phase_deg, self.CL_max, self.CL_min, self.CM_max, self.CM_min):
            lines.append(",".join(f"{v:.8g}" for v in row))
        return "\n".join(lines) + "\n"


def phase_scan(model="naca0012_flap", *, phases_deg, mach: float, alpha0_deg: float,
               dalpha_deg: float, f_alpha: float, delta0_deg: float, ddelta_deg: float,
               f_delta: float, approximation: str = "table1", prandtl_glauert: bool = False,
               samples_per_period: int = 720) -> PhaseScan:
    """CL max and min (and CM) over the phase shift, from the periodic (after-transient)
    response in the frequency domain; the frequency responses are computed once."""
    samples_per_period = _count(samples_per_period, "samples per period", 2)
    m = _model_for(model, approximation)
    phases = np.asarray(list(phases_deg), float)
    if phases.size == 0 or not np.all(np.isfinite(phases)):
        raise InputError("phase shifts must be a non-empty list of finite numbers (deg)")
    base = paper_motion(m.data, mach=mach, alpha0_deg=alpha0_deg, dalpha_deg=dalpha_deg,
                        f_alpha=f_alpha, delta0_deg=delta0_deg, ddelta_deg=ddelta_deg,
                        f_delta=f_delta, phase_deg=0.0)
    pg = prandtl_glauert_factor(mach) if prandtl_glauert else 1.0
    t = np.linspace(0, base.period, samples_per_period + 1)
    cache = {}
    out = np.zeros((4, phases.size))
    for j, ph in enumerate(phases):
        motion = HarmonicMotion(**{**base.__dict__, "phase_delta": math.radians(ph)})
        Y = np.zeros((len(OUTPUTS), len(t)))
        for omega, X in motion.components():
            if omega not in cache:
                cache[omega] = frequency_response(m, omega, motion.U, pg=pg)
            Y += np.real(np.outer(cache[omega] @ X, np.exp(1j * omega * t)))
        cl, cm = Y[OUTPUTS.index("CL")], Y[OUTPUTS.index("CM_c4")]
        out[:, j] = cl.max(), cl.min(), cm.max(), cm.min()
    meta = {"model": m.data.name, "mach": mach, "approximation": m.approximation,
            "alpha0_deg": alpha0_deg, "dalpha_deg": dalpha_deg, "delta0_deg": delta0_deg,
            "ddelta_deg": ddelta_deg, "f_alpha_Hz": f_alpha, "f_delta_Hz": f_delta,
            "prandtl_glauert": prandtl_glauert}
    return PhaseScan(phases, *out, meta=meta)


def run_problem(problem) -> tuple[list[LoadsResult], PhaseScan | None]:
    """Run an unsteady-load problem (:class:`trimopt.io.airfoil_file.LoadsProblem`): one loop
    per phase shift and, if the file asks for it, the phase scan."""
    m = _model_for(problem.model, problem.approximation)
    common = {"mach": problem.mach, "alpha0_deg": problem.alpha0_deg,
                  "dalpha_deg": problem.dalpha_deg, "f_alpha": problem.f_alpha,
                  "delta0_deg": problem.delta0_deg, "ddelta_deg": problem.ddelta_deg,
                  "f_delta": problem.f_delta, "approximation": problem.approximation,
                  "prandtl_glauert": problem.prandtl_glauert}
    loops = [loads_case(m, phase_deg=ph, periods=problem.periods,
                        samples_per_period=problem.samples_per_period, **common)
             for ph in problem.phases_deg]
    scan = None
    if problem.scan_phase_deg is not None:
        a, b, s = problem.scan_phase_deg
        phases = a + s * np.arange(math.floor((b - a) / s + 1e-9) + 1)
        scan = phase_scan(m, phases_deg=phases, **common)
    return loops, scan

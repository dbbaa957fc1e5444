"""The airfoil-and-flap model of paper Sec. III as CasADi Functions.

The circulatory input ``Q = U (w_0 + w_1/2)`` of each velocity part (paper Eq. 19) drives
its own lift-deficiency states (paper Eqs. 26-29) in reduced time ``d tau = U dt / b``;
the loads (:mod:`trimopt.airfoil.section_loads`) follow from the motion inputs and the
filtered inputs. Time-varying U(t) enters the way the paper writes it: instantaneous U in
the boundary condition and in ``U d/dx``, ``dw/dt`` including ``U' alpha`` and
``U' delta``, and the states in reduced time; this is exact for constant U.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import casadi as ca
import numpy as np

from trimopt.airfoil.geometry import AirfoilFlapData
from trimopt.airfoil.section_loads import (
    INPUTS,
    OUTPUTS,
    circulatory_inputs,
    load_coefficients,
)
from trimopt.airfoil.theodorsen import get_approximation
from trimopt.errors import InputError

__all__ = ["INPUTS", "OUTPUTS", "APPROXIMATION_NAMES", "UnsteadyAirfoil",
           "build_unsteady_model"]

APPROXIMATION_NAMES = ("table1", "jones", "exact")
"""The lift-deficiency functions a model can be built with."""

_UNITS = {"U": "m/s", "U_dot": "m/s^2", "h_dot": "m/s", "h_ddot": "m/s^2", "alpha": "rad",
          "alpha_dot": "rad/s", "alpha_ddot": "rad/s^2", "delta": "rad", "delta_dot": "rad/s",
          "delta_ddot": "rad/s^2"}

_NO_STATES = ("the exact C(k) has no state-space form; build the model with "
              "approximation 'table1' or 'jones'")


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
    inputs, outputs : tuple of str
        :data:`INPUTS` and :data:`OUTPUTS`.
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
        """``(b, a, c)``: half chord (m), pitch axis and hinge in half chords."""
        return (self.data.b, self.data.a, self.data.c)

    @property
    def nx(self) -> int:
        """Number of lift-deficiency states."""
        return len(self.states)

    def steady_state(self, u: Sequence[float]) -> np.ndarray:
        """Lift-deficiency states in equilibrium with the circulatory inputs of ``u``.

        Parameters
        ----------
        u : sequence of float
            Motion inputs in :data:`INPUTS` order.

        Returns
        -------
        numpy.ndarray
            ``(nx,)`` states (empty for the exact C(k)).
        """
        if self.nx == 0:
            return np.zeros(0)
        Qa, Qd = (float(v) for v in self.q(np.asarray(u, float)).elements())
        n = self.nx // 2
        x = np.zeros(self.nx)
        x[0], x[n] = Qa, Qd  # states b0 [y, y', ...]: y = Q/b0 at rest
        return x

    def jacobians(self, U: float,
                  pg: float = 1.0) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """``A, B, C, D`` of the model at constant speed ``U`` and rest (exact: it is linear).

        Parameters
        ----------
        U : float
            Flow speed, m/s (> 0).
        pg : float
            Compressibility factor multiplying the coefficients.

        Returns
        -------
        A, B, C, D : numpy.ndarray
            Jacobians of ``f`` and ``g`` with respect to the states and all of
            :data:`INPUTS`.

        Raises
        ------
        InputError
            For the exact C(k) (no states) or a speed that is not > 0.
        """
        if self.f is None:
            raise InputError(_NO_STATES)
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
        return A, B, C, D

    def linear_system(self, U: float, pg: float = 1.0) -> Any:
        """The model at constant speed ``U`` as a ``control.StateSpace`` (dimensional time).

        Inputs are the motion inputs (``INPUTS`` without ``U`` and ``U_dot``), outputs
        ``OUTPUTS``, states the lift-deficiency states; the model is linear in the motion at
        constant U, so this is exact, not a small-perturbation approximation.

        Parameters
        ----------
        U : float
            Flow speed, m/s.
        pg : float
            Compressibility factor multiplying the coefficients.

        Returns
        -------
        control.StateSpace
            Named states, inputs and outputs.
        """
        import control

        A, B, C, D = self.jacobians(U, pg)
        return control.ss(A, B[:, 2:], C, D[:, 2:], states=list(self.states),
                          inputs=list(INPUTS[2:]), outputs=list(OUTPUTS))

    def to_model(self) -> Any:
        """A :class:`trimopt.model.Model` (states, inputs, outputs, f, g) for linearisation.

        Returns
        -------
        trimopt.model.Model
            ``f(x, u, p)``, ``g(x, u, p)`` with the parameter ``pg``.
        """
        from trimopt.model import Model

        if self.f is None:
            raise InputError(_NO_STATES)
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


def build_unsteady_model(data: AirfoilFlapData,
                         approximation: str = "table1") -> UnsteadyAirfoil:
    """Build the unsteady airfoil-and-flap model of paper Sec. III.

    Parameters
    ----------
    data : AirfoilFlapData
        Chord, pitch axis and hinge (from a model file through ``trimopt.load_model`` or
        built in code).
    approximation : str
        ``"table1"`` (paper Table 1, default), ``"jones"`` or ``"exact"``.

    Returns
    -------
    UnsteadyAirfoil
        The model; no states and no ``f``, ``g`` for ``"exact"``.

    Examples
    --------
    >>> from trimopt import load_model
    >>> m = load_model("naca0012_flap")
    >>> m.states
    ('y_airfoil_0', 'y_airfoil_1', 'y_airfoil_2', 'y_flap_0', 'y_flap_1', 'y_flap_2')
    """
    if approximation not in APPROXIMATION_NAMES:
        raise InputError(f"approximation {approximation!r}: choose table1, jones or exact")
    geom = (data.b, data.a, data.c)
    u = ca.SX.sym("u", len(INPUTS))
    us = ca.vertsplit(u)
    p = ca.SX.sym("p", 1)
    qc = ca.SX.sym("qc", 2)
    Qa, Qd = circulatory_inputs(us, geom)
    q_fn = ca.Function("q", [u], [ca.vertcat(Qa, Qd)], ["u"], ["Q"])

    def ycat(QCa, QCd):
        out = load_coefficients(us, QCa, QCd, geom)
        return p * ca.vertcat(*[out[n] for n in OUTPUTS])

    loads_fn = ca.Function("loads", [u, qc, p], [ycat(qc[0], qc[1])], ["u", "qc", "p"], ["y"])
    if approximation == "exact":
        return UnsteadyAirfoil(data, "exact", (), None, None, loads_fn, q_fn)
    A, B, C, D = get_approximation(approximation).state_space()
    n = A.shape[0]
    x = ca.SX.sym("x", 2 * n)
    xa, xd = x[:n], x[n:]
    A_, B_, C_ = ca.DM(A), ca.DM(B), ca.DM(C)
    rate = us[0] / data.b  # reduced time d tau = U dt / b
    xdot = ca.vertcat(rate * (A_ @ xa + B_ * Qa), rate * (A_ @ xd + B_ * Qd))  # paper Eq. 28
    QCa = C_ @ xa + D[0, 0] * Qa  # paper Eq. 29 (with the n = 0 term)
    QCd = C_ @ xd + D[0, 0] * Qd
    f = ca.Function("f", [x, u], [xdot], ["x", "u"], ["xdot"])
    g = ca.Function("g", [x, u, p], [ycat(QCa, QCd)], ["x", "u", "p"], ["y"])
    states = tuple(f"y_airfoil_{i}" for i in range(n)) + tuple(f"y_flap_{i}" for i in range(n))
    return UnsteadyAirfoil(data, approximation, states, f, g, loads_fn, q_fn)

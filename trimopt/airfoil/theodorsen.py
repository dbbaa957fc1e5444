"""Theodorsen's lift-deficiency function C(k) and its rational approximations.

Time dependence ``exp(i omega t)``, reduced frequency ``k = omega b / U`` and the
non-dimensional Laplace variable ``s = p b / U`` (so ``s = i k`` on the imaginary axis).

- :func:`theodorsen_exact`: the exact ``C(k) = H1(k) / (H1(k) + i H0(k))`` with Hankel
  functions of the second kind (Theodorsen 1935, NACA Report 496, Eq. XVI).
- :data:`TABLE1`: the paper's third-order rational approximation (Krzysiak & Narkiewicz,
  Table 1, Eq. 26), the default.
- :data:`JONES`: R. T. Jones's two-state approximation,
  ``C(k) ~ 1 - 0.165 k/(k - 0.0455 i) - 0.335 k/(k - 0.3 i)`` (NACA Report 681, 1940),
  written here as ``1 - 0.165 s/(s + 0.0455) - 0.335 s/(s + 0.3)``.

Each approximation is a :class:`RationalApproximation` that is also a state-space system in
reduced time ``tau = integral(U dt)/b`` (:meth:`RationalApproximation.state_space`), built in
the controllable canonical form of paper Eqs. 27-29. The exact function has no finite state
realisation; it is used in the frequency domain only.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from trimopt.errors import InputError
from trimopt.results import RAD_TO_DEG, TabularResult

__all__ = [
    "APPROXIMATIONS",
    "JONES",
    "TABLE1",
    "ApproximationError",
    "RationalApproximation",
    "approximation_error",
    "get_approximation",
    "lift_deficiency",
    "theodorsen_exact",
]


def theodorsen_exact(k: float | np.ndarray) -> complex | np.ndarray:
    """Theodorsen's function C(k) = F + iG, exact (NACA Report 496, Eq. XVI).

    ``C(k) = H1(2)(k) / (H1(2)(k) + i H0(2)(k))`` for ``exp(i omega t)``; C(0) = 1 and
    C -> 1/2 as k -> infinity; G < 0 for k > 0.

    Uses :func:`scipy.special.hankel2`, imported inside the function: scipy is needed only
    when the exact function is asked for.

    Parameters
    ----------
    k : float or array_like
        Reduced frequency ``omega b / U`` (>= 0).

    Returns
    -------
    complex or numpy.ndarray of complex
        C(k) (a complex scalar for a scalar k).

    Examples
    --------
    >>> c = theodorsen_exact(0.1)
    >>> round(c.real, 4), round(c.imag, 4)
    (0.8319, -0.1723)
    """
    from scipy.special import hankel2  # lazy: scipy only for the exact function

    k_arr = np.asarray(k, dtype=float)
    if np.any(k_arr < 0) or not np.all(np.isfinite(k_arr)):
        raise InputError(f"reduced frequency k = {k!r}: must be finite and >= 0")
    out = np.ones(k_arr.shape, dtype=complex)
    pos = k_arr > 0
    kk = k_arr[pos]
    h1 = hankel2(1, kk)
    h0 = hankel2(0, kk)
    out[pos] = h1 / (h1 + 1j * h0)
    return complex(out) if out.ndim == 0 else out


@dataclass(frozen=True)
class RationalApproximation:
    """A rational approximation ``C(s) = H(s)/K(s)`` of Theodorsen's function (paper Eq. 26).

    Attributes
    ----------
    name : str
        Short name (``"table1"``, ``"jones"``).
    num : tuple of float
        Coefficients of H(s), highest power first (``a_N ... a_0``).
    den : tuple of float
        Coefficients of K(s), highest power first, ``den[0] == 1`` (``1, b_{N-1} ... b_0``).
    source : str
        Where the coefficients come from.
    """

    name: str
    num: tuple[float, ...]
    den: tuple[float, ...]
    source: str = ""

    @property
    def order(self) -> int:
        """Number of states N."""
        return len(self.den) - 1

    def __call__(self, k):
        """C at reduced frequency ``k`` (``s = i k``); complex scalar or array."""
        s = 1j * np.asarray(k, dtype=float)
        val = np.polyval(self.num, s) / np.polyval(self.den, s)
        return complex(val) if np.ndim(val) == 0 else val

    def state_space(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """``(A, B, C, D)`` in reduced time with ``C(s) = C (sI - A)^-1 B + D``.

        Controllable canonical form of paper Eqs. 27-29: ``y = Q/K(s)``, states
        ``x = b_0 [y, y', ..., y^(N-1)]`` (scaled by ``b_0`` so that a steady input Q gives
        states of the size of Q), ``D = a_N`` and output weights
        ``(a_n - a_N b_n)/b_0`` for n = 0..N-1 (paper Eq. 29, whose printed sum omits
        n = 0; see docs/unsteady.md).

        Returns
        -------
        A, B, C, D : numpy.ndarray
            ``(N, N)``, ``(N, 1)``, ``(1, N)`` and ``(1, 1)``.
        """
        N = self.order
        den = np.asarray(self.den, float) / self.den[0]
        num = np.zeros(N + 1)
        num[N + 1 - len(self.num):] = self.num
        num = num / self.den[0]
        bcoef = den[::-1]  # b_0 .. b_N
        acoef = num[::-1]  # a_0 .. a_N
        b0 = bcoef[0]
        A = np.zeros((N, N))
        A[:-1, 1:] = np.eye(N - 1)
        A[-1, :] = -bcoef[:N]  # paper Eq. 28
        B = np.zeros((N, 1))
        B[-1, 0] = b0
        C = ((acoef[:N] - acoef[N] * bcoef[:N]) / b0).reshape(1, N)  # paper Eq. 29
        D = np.array([[acoef[N]]])
        return A, B, C, D

    def to_control(self) -> Any:
        """The state-space system as a ``control.StateSpace`` in reduced time.

        Returns
        -------
        control.StateSpace
            Input ``Q``, output ``Q_C``, states ``y0 ..``.
        """
        import control

        A, B, C, D = self.state_space()
        return control.ss(A, B, C, D, inputs=["Q"], outputs=["Q_C"],
                          states=[f"y{i}" for i in range(self.order)])

    def indicial(self, tau: float | np.ndarray) -> np.ndarray:
        """Indicial (Wagner-type) response phi(tau): the step response of C(s).

        phi(0) = C(infinity) = a_N, phi(infinity) = C(0) = 1; computed from the poles and
        residues of C(s)/s.

        Parameters
        ----------
        tau : float or array_like
            Reduced time ``integral(U dt)/b``.

        Returns
        -------
        numpy.ndarray
            phi(tau), of the shape of ``tau``.
        """
        tau = np.asarray(tau, dtype=float)
        A, B, C, D = self.state_space()
        lam, V = np.linalg.eig(A)
        w = np.linalg.solve(V, B[:, 0])
        cv = C[0] @ V
        # step response: D + sum_i cv_i w_i (exp(lam_i tau) - 1)/lam_i
        terms = (cv * w)[:, None] * (np.exp(np.outer(lam, tau)) - 1.0) / lam[:, None]
        return (D[0, 0] + terms.sum(axis=0)).real.reshape(tau.shape)


# paper Table 1 (third-order approximation of the lift-deficiency function, Eq. 26)
TABLE1 = RationalApproximation(
    "table1",
    num=(0.50465, 0.4414, 0.07566, 0.00189),
    den=(1.0, 0.6475, 0.08512, 0.00189),
    source="Krzysiak & Narkiewicz, J. Aircraft, Table 1",
)

# R. T. Jones (NACA Report 681): 1 - 0.165 s/(s+0.0455) - 0.335 s/(s+0.3), expanded
_p1, _p2 = 0.0455, 0.3
JONES = RationalApproximation(
    "jones",
    num=(0.5, (1 - 0.335) * _p1 + (1 - 0.165) * _p2, _p1 * _p2),
    den=(1.0, _p1 + _p2, _p1 * _p2),
    source="R. T. Jones, NACA Report 681 (1940)",
)

APPROXIMATIONS: dict[str, RationalApproximation] = {"table1": TABLE1, "jones": JONES}


def get_approximation(name: str) -> RationalApproximation:
    """The rational approximation called ``name``.

    Parameters
    ----------
    name : str
        ``"table1"`` or ``"jones"``.

    Returns
    -------
    RationalApproximation
        The approximation.

    Raises
    ------
    InputError
        For any other name.
    """
    try:
        return APPROXIMATIONS[name]
    except KeyError:
        raise InputError(
            f"approximation {name!r} is not a state-space approximation; choose one of "
            + ", ".join(APPROXIMATIONS)
        ) from None


def lift_deficiency(k: float | np.ndarray,
                    approximation: str = "table1") -> complex | np.ndarray:
    """Theodorsen's function, exact or approximated.

    Parameters
    ----------
    k : float or array_like
        Reduced frequency ``omega b / U``.
    approximation : str
        ``"exact"``, ``"table1"`` or ``"jones"``.

    Returns
    -------
    complex or numpy.ndarray of complex
        C(k).
    """
    if approximation == "exact":
        return theodorsen_exact(k)
    return get_approximation(approximation)(k)


@dataclass
class ApproximationError(TabularResult):
    """Error of an approximation of C(k) against the exact function on a grid of k.

    A table with columns ``k, F, G, F_approx, G_approx, rel_error`` (``to_csv``,
    ``to_dataframe``, ``to_xarray`` on the axis ``k``).

    Attributes
    ----------
    name : str
        The approximation.
    k : numpy.ndarray
        Reduced frequencies.
    exact, approx : numpy.ndarray of complex
        C(k), exact and approximated.
    relative : numpy.ndarray
        ``|C_approx - C| / |C|``.
    status : str
        ``"converged"`` (closed-form evaluation).
    message : str
        ''.
    """

    name: str
    k: np.ndarray
    exact: np.ndarray
    approx: np.ndarray
    relative: np.ndarray
    status: str = "converged"
    message: str = ""

    @property
    def worst(self) -> float:
        """Largest relative error on the grid."""
        return float(self.relative.max())

    @property
    def k_worst(self) -> float:
        """Reduced frequency of the largest relative error."""
        return float(self.k[int(np.argmax(self.relative))])

    def magnitude_error(self) -> np.ndarray:
        """``|C_approx| / |C| - 1``.

        Returns
        -------
        numpy.ndarray
            On the grid ``k``.
        """
        return np.abs(self.approx) / np.abs(self.exact) - 1

    def phase_error_deg(self) -> np.ndarray:
        """``arg C_approx - arg C`` in degrees.

        Returns
        -------
        numpy.ndarray
            On the grid ``k``.
        """
        return np.angle(self.approx / self.exact) * RAD_TO_DEG

    def table_columns(self) -> dict[str, np.ndarray]:
        """Columns ``k, F, G, F_approx, G_approx, rel_error`` (C = F + iG).

        Returns
        -------
        dict
            Column key -> array.
        """
        return {"k": self.k, "F": self.exact.real, "G": self.exact.imag,
                "F_approx": self.approx.real, "G_approx": self.approx.imag,
                "rel_error": self.relative}

    def grid_axes(self) -> dict[str, np.ndarray]:
        """The one axis, the reduced frequency.

        Returns
        -------
        dict
            ``{"k": k}``.
        """
        return {"k": self.k}

    def _payload(self) -> dict:
        return {"name": self.name, "worst": self.worst, "k_worst": self.k_worst,
                **self.table_columns()}


def approximation_error(name: str, k: np.ndarray | None = None) -> ApproximationError:
    """Relative error of approximation ``name`` against the exact C(k).

    Parameters
    ----------
    name : str
        ``"table1"`` or ``"jones"``.
    k : array_like, optional
        Reduced frequencies; default 2001 log-spaced points on [0.01, 1], the range that
        matters for rotor blades (paper Eq. 2) and the wind-tunnel tests.

    Returns
    -------
    ApproximationError
        Exact and approximated C(k) and the relative error on the grid.
    """
    if k is None:
        k = np.logspace(-2, 0, 2001)
    k = np.asarray(k, dtype=float)
    ex = np.asarray(theodorsen_exact(k))
    ap = np.asarray(get_approximation(name)(k))
    return ApproximationError(name, k, ex, ap, np.abs(ap - ex) / np.abs(ex))

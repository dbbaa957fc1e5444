"""A grid linearised: every point's trim, A, B, C, D, eigenvalues and modes in one table.

:func:`linear_table` trims and linearises every point of a grid in one pass of the batch
engine (:func:`trimopt.linear.sweep.run_sweep`: the fused, compiled Function evaluates
the trim and the Jacobians together) and names the short period and the phugoid of each
point with the modal analysis of the one-point ``trimopt linearize``
(:func:`trimopt.linear.modal.modal_analysis`, the same identification). The result is a
table (:class:`LinearTable`): the trim table's columns, then every matrix entry
``A_<row>_<column>`` (``A_V_alpha`` is dV_dot/dalpha), the eigenvalues, the two modes'
frequency and damping and whether the point is stable. A point that is not a converged
trim has no linearisation: NaN matrices, its status says why.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from trimopt.linear.linearization_result import LinearizationBatch
from trimopt.linear.modal import modal_analysis
from trimopt.model import Model
from trimopt.results import Summary, TabularResult, json_ready, status_counts
from trimopt.steady.table_result import TrimTable
from trimopt.sweeps.grid import Grid

__all__ = ["LinearTable", "linear_table", "MODE_COLUMNS"]

MODE_COLUMNS = ("short_period_wn_rad_s", "short_period_zeta", "phugoid_wn_rad_s",
                "phugoid_zeta")
"""The mode columns of a :class:`LinearTable`, in order."""


@dataclass
class LinearTable(TabularResult):
    """Trim, A, B, C, D and modes at every point of a grid (one row per point).

    Attributes
    ----------
    table : TrimTable
        The trim table (conditions, trimmed states and inputs, statuses).
    linear : LinearizationBatch
        The matrices of every point (NaN where the point is not a converged trim).
    modes : dict
        :data:`MODE_COLUMNS` -> ``(N,)`` arrays (NaN where not linearised or where the
        mode was not identified).
    stable : ndarray
        ``(N,)`` object array: True, False, or None where not linearised.
    eigenvalues : ndarray
        ``(N, n)`` complex, sorted by real part (NaN rows where not linearised).
    """

    table: TrimTable
    linear: LinearizationBatch
    modes: dict
    stable: np.ndarray
    eigenvalues: np.ndarray
    extra: dict = field(default_factory=dict, repr=False, compare=False)

    def __len__(self) -> int:
        return self.table.n

    @property
    def status(self) -> np.ndarray:  # type: ignore[override]
        """Per point, the trim table's status (``converged`` points are linearised)."""
        return np.asarray(self.table.status, str)

    @property
    def ok(self) -> bool:  # type: ignore[override]
        """Whether every point was trimmed and linearised."""
        return bool(np.all(self.status == "converged"))

    @property
    def message(self) -> str:
        """How many points were not linearised ('' when all were)."""
        bad = int(np.sum(self.status != "converged"))
        return "" if bad == 0 else (f"{bad} of {len(self)} points are not converged trims: "
                                    "no linearisation there (NaN)")

    def summary_table(self) -> Summary:
        """The grid, the statuses and the spans of the modes.

        Returns
        -------
        Summary
            What ``print(result)`` shows.
        """
        s = Summary(f"LinearTable: {self.linear.model}, {len(self)} points, wind axes")
        s.add("status", status_counts(self.status))
        s.add("states x", ", ".join(self.linear.states))
        s.add("inputs u", ", ".join(self.linear.inputs))
        for k in MODE_COLUMNS:
            v = self.modes[k]
            if np.isfinite(v).any():
                s.add(k, f"{np.nanmin(v):.4g} .. {np.nanmax(v):.4g}")
        st = [x for x in self.stable if x is not None]
        s.add("stable points", f"{sum(bool(x) for x in st)} of {len(st)}")
        return s.note(self.message)

    def grid_axes(self) -> dict[str, np.ndarray] | None:
        """The trim table's varying axes keyed as their columns.

        Returns
        -------
        dict or None
        """
        return self.table.grid_axes()

    def matrix_columns(self) -> dict[str, np.ndarray]:
        """Every entry of A, B, C, D as a column ``M_<row>_<column>``.

        Returns
        -------
        dict
            ``A_V_alpha`` (row state V, column state alpha), ``B_q_elevator``,
            ``C_<output>_<state>``, ``D_<output>_<input>`` -> ``(N,)``.
        """
        lin = self.linear
        cols: dict[str, np.ndarray] = {}
        for M, rows, names in (("A", lin.states, lin.states), ("B", lin.states, lin.inputs),
                               ("C", lin.outputs, lin.states),
                               ("D", lin.outputs, lin.inputs)):
            mat = getattr(lin, M)
            for i, r in enumerate(rows):
                for j, c in enumerate(names):
                    cols[f"{M}_{r}_{c}"] = mat[:, i, j]
        return cols

    def table_columns(self) -> dict[str, np.ndarray]:
        """The trim table's columns, the matrix entries, eigenvalues, modes, stability.

        Returns
        -------
        dict
            Column key -> ``(N,)`` array: the columns of ``trimopt table`` (conditions,
            trim, residual, iterations, status, reason), then :meth:`matrix_columns`,
            ``eig_k_re`` / ``eig_k_im`` (sorted by real part), :data:`MODE_COLUMNS` and
            ``stable``.
        """
        cols = dict(self.table.table_columns())
        cols.update(self.matrix_columns())
        for k in range(self.eigenvalues.shape[1]):
            cols[f"eig_{k}_re"] = self.eigenvalues[:, k].real
            cols[f"eig_{k}_im"] = self.eigenvalues[:, k].imag
        cols.update({k: self.modes[k] for k in MODE_COLUMNS})
        cols["stable"] = np.array(["" if s is None else ("true" if s else "false")
                                   for s in self.stable], dtype=object)
        return cols

    def point_dict(self, i: int) -> dict:
        """Point ``i`` as a JSON-ready dict (conditions, status, trim, matrices, modes).

        Parameters
        ----------
        i : int
            Row index.

        Returns
        -------
        dict
        """
        t, lin = self.table, self.linear
        cond = {k: float(np.asarray(v)[i]) for k, v in t.conditions.items()}
        ev = self.eigenvalues[i]
        return json_ready({
            "conditions": cond, "status": str(t.status[i]), "reason": str(t.reason[i]),
            "states": dict(zip(t.states, np.asarray(t.x, float)[i].tolist())),
            "inputs": dict(zip(t.inputs, np.asarray(t.u, float)[i].tolist())),
            "A": lin.A[i], "B": lin.B[i], "C": lin.C[i], "D": lin.D[i],
            "eigenvalues": [{"re": float(e.real), "im": float(e.imag)} for e in ev]
            if np.isfinite(ev).all() else None,
            "modes": {name: {"wn_rad_s": self.modes[f"{name}_wn_rad_s"][i],
                             "zeta": self.modes[f"{name}_zeta"][i]}
                      for name in ("short_period", "phugoid")},
            "stable": self.stable[i]})

    def _payload(self) -> dict:
        lin = self.linear
        return {"model": lin.model, "axes": lin.axes, "states": list(lin.states),
                "inputs": list(lin.inputs), "outputs": list(lin.outputs),
                "residualized": list(lin.residualized),
                "table_axes": {k: np.asarray(v, float) for k, v in self.table.axes.items()},
                "points": [self.point_dict(i) for i in range(len(self))]}


def _modes(batch: LinearizationBatch, x0: np.ndarray, state_names: tuple) -> tuple:
    """Mode columns, stability and sorted eigenvalues of every valid point."""
    N, n = batch.A.shape[:2]
    modes = {k: np.full(N, np.nan) for k in MODE_COLUMNS}
    stable = np.full(N, None, dtype=object)
    ev = np.full((N, n), np.nan + 0j)
    iV = state_names.index("V") if "V" in state_names else None
    iw = state_names.index("omega") if "omega" in state_names else None
    for i in np.flatnonzero(np.asarray(batch.valid, bool)):
        A = batch.A[i]
        if not np.all(np.isfinite(A)):
            continue
        # V0 and refs as the one-point analysis takes them from its linearisation
        ms = modal_analysis(A, batch.states, None if iV is None else float(x0[i, iV]),
                            refs=None if iw is None else {"omega": float(x0[i, iw])})
        for name in ("short_period", "phugoid"):
            if name in ms.names():
                modes[f"{name}_wn_rad_s"][i] = ms[name].wn
                modes[f"{name}_zeta"][i] = ms[name].zeta
        stable[i] = ms.stable
        e = np.asarray(ms.eigenvalues)
        ev[i] = e[np.argsort(e.real, kind="stable")]
    return modes, stable, ev


def linear_table(model: Model, grid: Grid, *, states: Any = None, inputs: Any = None,
                 outputs: Any = None, chunk_size: int | None = None,
                 progress: Callable[[int, int], None] | None = None,
                 compile: bool | None = None) -> LinearTable:
    """Trim and linearise every point of ``grid`` (wind axes) and name its modes.

    Parameters
    ----------
    model : Model
        The longitudinal aircraft model.
    grid : Grid
        From :func:`trimopt.sweeps.grid.make_grid`.
    states, inputs, outputs : sequence of str or comma string, optional
        Selection as for :func:`trimopt.linearize` (default ``V, alpha, q, theta``, every
        input, the states).
    chunk_size : int, optional
        Points per chunk of the engine (the result does not depend on it).
    progress : callable, optional
        ``progress(chunks_done, chunks_total)``.
    compile : bool or None
        Native code through the compiled-Function cache (None: when a compiler exists).

    Returns
    -------
    LinearTable
        One row per grid point.

    Raises
    ------
    InputError
        Unknown state, input or output names.

    Examples
    --------
    >>> from trimopt import load_model
    >>> from trimopt.sweeps.grid import make_grid
    >>> m = load_model("aerosonde")
    >>> lt = linear_table(m, make_grid(speed=[25.0, 30.0], altitude=200.0, mass=11.0,
    ...                                model=m))
    >>> lt.status.tolist(), [round(float(w), 3) for w in lt.modes["short_period_wn_rad_s"]]
    (['converged', 'converged'], [11.846, 13.998])
    """
    from trimopt.linear.sweep import run_sweep
    from trimopt.steady.engine import CHUNK_SIZE

    sw = run_sweep(model, grid, chunk_size=chunk_size or CHUNK_SIZE, progress=progress,
                   compile=compile, states=states, inputs=inputs, outputs=outputs)
    modes, stable, ev = _modes(sw.linear, np.asarray(sw.table.x, float), tuple(model.states))
    return LinearTable(table=sw.table, linear=sw.linear, modes=modes, stable=stable,
                       eigenvalues=ev, extra={"sweep": sw})

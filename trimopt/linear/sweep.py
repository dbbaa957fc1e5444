"""Linearising sweeps: trim and A, B, C, D at every grid point in one pass of the engine.

:class:`LinearPart` is what the linearisation adds to the trim engine's fused Function
(:class:`trimopt.steady.engine.TrimPlan`): the Jacobians of the selected states, inputs
and outputs at each point's answer, and how to turn them into per-point matrices (the
residualisation, NaN where the point is not a converged trim). The engine does not know
what a linearisation is; this layer hands it in, so ``linear`` calls ``steady`` and never
the reverse. :func:`run_sweep` is the sweep of ``trimopt linearize`` over a grid, of
``trimopt table`` with a store and of the benchmarks: a table carrying its matrices and
the :class:`~trimopt.linear.linearization.LinearizationBatch` of them.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from typing import Any

import casadi as ca
import numpy as np

from trimopt.errors import InputError
from trimopt.linear.coordinates import _reduce, _select, _selected_function
from trimopt.linear.linearization_result import LinearizationBatch
from trimopt.model import Model
from trimopt.steady.engine import CHUNK_SIZE, STATUS_CODES, sweep_table
from trimopt.sweeps.grid import Grid
from trimopt.sweeps.runner import Sweep

__all__ = ["LinearPart", "linear_from_arrays", "run_sweep"]

_LIN_NAMES = ("fc", "ysel", "A", "B", "C", "D")


class LinearPart:
    """The Jacobians a linearising sweep evaluates with each trim (wind axes).

    Parameters
    ----------
    model : Model
    states, inputs, outputs, residualize : optional
        Selection as for :func:`trimopt.linearize`.
    """

    def __init__(self, model: Model, states: Any = None, inputs: Any = None,
                 outputs: Any = None, residualize: Any = None):
        st, ins, outs, res, coords, y_names = _select(model, "wind", states, inputs, outputs,
                                                      residualize)
        self.model = model
        self.sel = (st, ins, outs, res)
        self.ik = [coords.index(v) for v in st]
        self.ir = [coords.index(v) for v in res]
        self.iu = [model.inputs.index(v) for v in ins]
        self.iy = [y_names.index(v) for v in outs]
        if not self.ik + self.ir:
            raise InputError("linearise: no states selected")

    def options(self) -> dict:
        """The selection (part of the engine's cache key and a store's options).

        Returns
        -------
        dict
        """
        st, ins, outs, res = self.sel
        return {"states": list(st), "inputs": list(ins), "outputs": list(outs),
                "residualize": list(res)}

    def names(self) -> dict:
        """Names and units of the linearisation (a store's ``meta["names"]`` entries).

        Returns
        -------
        dict
        """
        m = self.model
        st, ins, outs, res = self.sel
        lin_units = {k: m.units.get(k, "-") for k in (*m.states, *m.inputs, *m.outputs)}
        return {"lin_states": list(st), "lin_inputs": list(ins), "lin_outputs": list(outs),
                "residualized": list(res), "lin_units": lin_units}

    def outputs(self, x: Any, u: Any, p: Any) -> tuple[list, list[str]]:
        """The symbolic outputs added to the engine's one-point Function.

        Parameters
        ----------
        x, u, p : casadi.SX
            The trimmed states, inputs and parameters.

        Returns
        -------
        outputs : list of casadi.SX
        names : list of str
        """
        sel = _selected_function(self.model, "wind", self.ik, self.ir, self.iu, self.iy)
        fc, ys, A, B, C, D = sel(x, u, p, 0)
        return [fc, ys] + [ca.vec(M) for M in (A, B, C, D)], list(_LIN_NAMES)

    def finish(self, P: dict, ok: np.ndarray) -> dict:
        """Per-point matrices from the Function's outputs; NaN where ``ok`` is False.

        Parameters
        ----------
        P : dict
            Point-major ``(M, rows)`` outputs of the fused Function.
        ok : ndarray of bool
            Converged trims.

        Returns
        -------
        dict
            ``A, B, C, D`` (leading point axis), ``xdot0``, ``y0``.
        """
        nk, nr = len(self.ik), len(self.ir)
        n, m, q = nk + nr, len(self.iu), len(self.iy)
        M = P["fc"].shape[0]

        def mat(name, r, k):  # column-major vec per point -> (M, r, k)
            return P[name].reshape(M, k, r).transpose(0, 2, 1)

        Af, Bf, Cf, Df = mat("A", n, n), mat("B", n, m), mat("C", q, n), mat("D", q, m)
        if nr:
            good = np.isfinite(Af).all(axis=(1, 2)) & ok
            Af = np.where(good[:, None, None], Af, np.eye(n))  # invertible stand-ins
            A, B, C, D = _reduce(Af, Bf, Cf, Df, list(range(nk)), list(range(nk, n)),
                                 list(range(m)), list(range(q)))
        else:
            A, B, C, D = (np.array(v) for v in (Af, Bf, Cf, Df))
        fc, y0 = np.array(P["fc"][:, :nk]), np.array(P["ysel"])
        bad = ~np.asarray(ok, bool)
        if bad.any():
            for arr in (A, B, C, D, fc, y0):
                arr[bad] = np.nan
        return {"A": A, "B": B, "C": C, "D": D, "xdot0": fc, "y0": y0}


def linear_from_arrays(info: dict, arr: dict, model: Model | None = None,
                       grid: Grid | None = None) -> LinearizationBatch:
    """A ``LinearizationBatch`` from the arrays of a linearising sweep.

    Parameters
    ----------
    info : dict
        The sweep's names (a store's ``meta["names"]``) with ``lin_states, lin_inputs,
        lin_outputs, residualized, lin_units``.
    arr : dict
        The sweep's arrays.
    model : Model, optional
        Attached as the batch's source (for ``.point(i)``).
    grid : Grid, optional
        Gives the batch its grid axes.

    Returns
    -------
    LinearizationBatch
    """
    status = np.array(STATUS_CODES)[np.asarray(arr["status"]).astype(np.intp)]
    ok = status == "converged"
    names = {f.name for f in dataclasses.fields(LinearizationBatch)}
    mask = {"valid" if "valid" in names else "ok": ok}  # the per-point mask's field
    return LinearizationBatch(
        model=info["model"], axes="wind", A=arr["A"], B=arr["B"], C=arr["C"], D=arr["D"],
        states=tuple(info["lin_states"]), inputs=tuple(info["lin_inputs"]),
        outputs=tuple(info["lin_outputs"]), residualized=tuple(info["residualized"]),
        units=dict(info["lin_units"]), x0=arr["x"], u0=arr["u"], p0=arr["p"],
        xdot0=arr["xdot0"], y0=arr["y0"], status=status.astype(object), **mask,
        axes_values={k: grid.values[k] for k in grid.axes} if grid is not None else {},
        source=model)


def run_sweep(model: Model, grid: Grid, *, linearize: bool = True,
              chunk_size: int = CHUNK_SIZE, executor: Any = None, store: Any = None,
              resume: bool = False, collect: bool = True,
              progress: Callable[[int, int], None] | None = None,
              compile: bool | None = None, tol: float = 1e-10, max_iter: int = 30,
              states: Any = None, inputs: Any = None, outputs: Any = None,
              residualize: Any = None, max_pending: int | None = None) -> Sweep:
    """Trim (and linearise) every point of ``grid`` on the batch engine.

    Parameters
    ----------
    model : Model
        The aircraft model.
    grid : Grid
        From :func:`trimopt.sweeps.grid.make_grid`.
    linearize : bool
        Also A, B, C, D at every converged point, in the same pass.
    chunk_size, executor, store, resume, collect, progress, compile, tol, max_iter : optional
        The engine's options, as for :func:`trimopt.steady.engine.sweep_table` (points
        per chunk, executor, SQLite store and resuming it, whether to return the whole
        table, progress callback, native code, accepted residual, retry iterations).
    states, inputs, outputs, residualize : optional
        Linearisation selection (as for :func:`trimopt.linearize`).
    max_pending : int, optional
        Chunks in flight on the executor (as for ``sweep_table``).

    Returns
    -------
    Sweep
        ``.table`` (carrying its matrices when linearised) and ``.linear``.
    """
    part = LinearPart(model, states, inputs, outputs, residualize) if linearize else None
    sw = sweep_table(model, grid, linear=part, chunk_size=chunk_size, executor=executor,
                     store=store, resume=resume, collect=collect, progress=progress,
                     compile=compile, tol=tol, max_iter=max_iter, max_pending=max_pending)
    if part is not None and sw.table is not None:
        t = sw.table
        codes = np.zeros(t.n, np.int8)
        for i, name in enumerate(STATUS_CODES):
            codes[np.asarray(t.status, str) == name] = i
        arr = {**t.linear, "status": codes, "x": t.x, "u": t.u, "p": t.p}
        sw.linear = linear_from_arrays(sw.extra["plan"].names(), arr, model, grid)
    return sw

"""Exact derivatives of a block-structured NLP, assembled from its blocks' derivatives.

A transcribed OCP is made of a few Functions (the interval, the terminal trim, the flap
law), each called on fixed selections of the NLP variables ``w`` and usually mapped over
the intervals, whose outputs enter the constraints ``g`` linearly; the remaining terms of
``g`` are linear in ``w``. CasADi, given the whole MX graph, finds the sparsity of the
constraint Jacobian and of the Lagrangian Hessian over all variables, colours them and
builds directional derivatives through the map: 0.2-0.3 s at N = 300 with the engine
model, a seventh of the warm solve (docs/ocp.md, "Compiled: measured").

The structure is known, so :class:`BlockStructure` writes the two matrices down instead:

- the Jacobian is the constant linear part plus, for every block output that enters
  ``g`` with coefficient ``c``, ``c`` times the block's own Jacobian (``fn.jacobian()``,
  compiled with the interval), placed at the rows of that output and the columns of the
  block's inputs;
- the upper triangle of the Lagrangian Hessian is the objective's Hessian times
  ``lam_f`` plus, for every block instance, the Jacobian of its reverse derivative
  (``fn.reverse(1).jacobian()``, the compiled ``jac_adj1``) with the constraint
  multipliers as seeds, placed at the block's inputs; overlapping blocks add up.

Both are the same derivatives CasADi would take (of the same Functions), only summed in
another order: equal to rounding, so Ipopt follows the same path (tested against
CasADi's own ``nlp_jac_g`` and ``nlp_hess_l`` in ``tests/test_ocp.py``). The two Functions
go to Ipopt through ``nlpsol``'s ``jac_g`` and ``hess_lag`` options.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import casadi as ca
import numpy as np

__all__ = ["BlockStructure"]


@dataclass
class _Block:
    fn: ca.Function
    n: int
    inputs: list  # per input: int array (n, numel), positions in w, column-major
    outputs: dict = field(default_factory=dict)  # output -> (rows (n, numel), coef)


def _instances(index: np.ndarray, n: int) -> np.ndarray:
    """Positions per instance, ``(n, numel)``, of a mapped argument's index matrix.

    A Function mapped over ``n`` instances takes its argument as ``n`` blocks of columns
    side by side; instance ``k`` reads columns ``k*c .. k*c + c - 1`` (column-major).
    """
    r, cn = index.shape
    return np.asarray(index).T.reshape(n, (cn // n) * r)


def _select(v: ca.MX, idx: np.ndarray) -> ca.MX:
    """``v[idx]`` (a column), as a slice when ``idx`` is a contiguous ascending range
    (handing CasADi a list of 10^4 positions costs milliseconds)."""
    idx = np.asarray(idx).ravel()
    if idx.size and np.all(np.diff(idx) == 1):
        return v[int(idx[0]):int(idx[-1]) + 1]
    return v[idx.tolist()]


def _map(fn: ca.Function, n: int, mode: str, threads: int) -> ca.Function:
    return fn.map(n, mode, threads) if n > 1 else fn


class BlockStructure:
    """The constraints of an NLP as blocks and linear terms, and their exact derivatives.

    Parameters
    ----------
    nw : int
        Number of NLP variables (``w``).
    map_mode : str
        CasADi ``map`` parallelisation of the mapped blocks (``"serial"``).
    map_threads : int
        Threads for ``map_mode = "thread"``.
    """

    def __init__(self, nw: int, map_mode: str = "serial", map_threads: int = 1):
        self.nw = int(nw)
        self.ng = 0
        self.map_mode, self.map_threads = map_mode, map_threads
        self.blocks: list[_Block] = []
        self._lin_rows: list[np.ndarray] = []
        self._lin_cols: list[np.ndarray] = []
        self._lin_vals: list[np.ndarray] = []

    def call(self, fn: ca.Function, n: int, w: ca.MX, args: list) -> tuple[int, list]:
        """Call ``fn`` mapped over ``n`` instances on selections of ``w``, and record it.

        Parameters
        ----------
        fn : casadi.Function
            One instance (SX, or a compiled library with its derivatives).
        n : int
            Number of instances (1: called once).
        w : casadi.MX
            The NLP variables (a column symbol).
        args : list of ndarray
            Per input of ``fn``, the positions in ``w`` of the mapped argument, shaped as
            that argument (rows of the input by ``n`` times its columns).

        Returns
        -------
        block : int
            The block's number, for :meth:`output`.
        outputs : list of casadi.MX
            The mapped outputs (an instance's columns side by side).
        """
        idx = [np.asarray(a, dtype=np.int64) for a in args]
        for j, a in enumerate(idx):
            if a.shape != (fn.size1_in(j), fn.size2_in(j) * n):
                raise ValueError(f"argument {j} of {fn.name()} has shape {a.shape}, "
                                 f"expected {(fn.size1_in(j), fn.size2_in(j) * n)}")
        inst = [_instances(a, n) for a in idx]
        allpos = np.concatenate(inst, axis=1)
        srt = np.sort(allpos, axis=1)
        if np.any(srt[:, 1:] == srt[:, :-1]):
            raise ValueError(f"{fn.name()}: an instance reads a variable twice")
        self.blocks.append(_Block(fn, int(n), inst))
        mx = [ca.reshape(_select(w, a.ravel(order="F")), a.shape[0], a.shape[1])
              for a in idx]
        out = _map(fn, n, self.map_mode, self.map_threads).call(mx)
        return len(self.blocks) - 1, list(out)

    def rows(self, n: int) -> np.ndarray:
        """Reserve the next ``n`` constraint rows.

        Parameters
        ----------
        n : int
            Number of rows (the elements of a constraint group, in ``vec`` order).

        Returns
        -------
        ndarray
            Their row numbers.
        """
        r = np.arange(self.ng, self.ng + n)
        self.ng += n
        return r

    def output(self, block: int, output: int, rows: np.ndarray, coef: float = 1.0) -> None:
        """Say that a block output enters constraint ``rows`` (``vec`` order) times ``coef``.

        Parameters
        ----------
        block : int
            From :meth:`call`.
        output : int
            The output of the block's Function.
        rows : ndarray
            Constraint rows of the mapped output's elements (``vec`` of the mapped
            output: instance by instance, column-major within one).
        coef : float
            Constant factor.
        """
        b = self.blocks[block]
        numel = b.fn.numel_out(output)
        r = np.asarray(rows, dtype=np.int64).reshape(b.n, numel)
        if output in b.outputs:
            raise ValueError(f"output {output} of block {block} is placed twice")
        b.outputs[output] = (r, float(coef))

    def linear(self, rows: np.ndarray, cols: np.ndarray, values: float | np.ndarray) -> None:
        """Add the constant Jacobian entries of terms of ``g`` linear in ``w``.

        Parameters
        ----------
        rows, cols : ndarray
            Constraint rows and variable positions.
        values : float or ndarray
            The coefficients.
        """
        rows = np.asarray(rows, dtype=np.int64).ravel()
        cols = np.asarray(cols, dtype=np.int64).ravel()
        self._lin_rows.append(rows)
        self._lin_cols.append(cols)
        self._lin_vals.append(np.broadcast_to(np.asarray(values, dtype=float),
                                              rows.shape).copy())

    # -- derivatives ----------------------------------------------------------------------
    def jacobian(self, g_fn: ca.Function) -> ca.Function:
        """The constraint Jacobian, as ``nlpsol``'s ``jac_g`` option wants it.

        Parameters
        ----------
        g_fn : casadi.Function
            ``g(w)``, the constraints the structure describes.

        Returns
        -------
        casadi.Function
            ``structured_jac_g(x, p) -> (g, jac_g_x)``.
        """
        W = ca.MX.sym("x", self.nw)
        P = ca.MX.sym("p", 0, 1)
        acc = _Sum(self.ng, self.nw)
        for b in self.blocks:
            used = sorted(b.outputs)
            if not used:
                continue
            jfn = b.fn.jacobian()
            nin, nout = b.fn.n_in(), b.fn.n_out()
            args = self._args(b, W) + [ca.MX(b.fn.size1_out(o), b.fn.size2_out(o) * b.n)
                                       for o in range(nout)]
            res = _map(jfn, b.n, self.map_mode, self.map_threads).call(args)
            for o in used:
                orows, c = b.outputs[o]
                for j in range(nin):
                    sp = jfn.sparsity_out(o * nin + j)
                    if sp.nnz() == 0:
                        continue
                    lr, lc = (np.asarray(v, dtype=np.int64) for v in sp.get_triplet())
                    v = ca.vec(res[o * nin + j].nz[:])  # instance by instance
                    acc.add(orows[:, lr].ravel(), b.inputs[j][:, lc].ravel(),
                            v if c == 1.0 else c * v)
        if self._lin_rows:
            acc.add(np.concatenate(self._lin_rows), np.concatenate(self._lin_cols),
                    ca.DM(np.concatenate(self._lin_vals)))
        return ca.Function("structured_jac_g", [W, P], [g_fn(W), acc.matrix()],
                           ["x", "p"], ["g", "jac_g_x"])

    def hessian(self, f_fn: ca.Function) -> ca.Function:
        """The upper triangle of the Lagrangian Hessian, as ``nlpsol``'s ``hess_lag``.

        Parameters
        ----------
        f_fn : casadi.Function
            ``f(w)``, the objective (it must not call the blocks; its Hessian is taken
            by CasADi, expanded to SX).

        Returns
        -------
        casadi.Function
            ``structured_hess_l(x, p, lam_f, lam_g) -> triu_hess_gamma_x_x``.
        """
        W = ca.MX.sym("x", self.nw)
        P = ca.MX.sym("p", 0, 1)
        LF = ca.MX.sym("lam_f")
        LG = ca.MX.sym("lam_g", self.ng)
        acc = _Sum(self.nw, self.nw)
        # the objective: its own (small) Hessian, on the variables it depends on
        dep = np.flatnonzero(np.array(ca.DM(f_fn.sparsity_jac(0, 0), 1)).ravel())
        if dep.size:
            ws = ca.SX.sym("w", self.nw)
            fx = f_fn.expand() if f_fn.is_a("MXFunction") else f_fn
            sub = ws[dep.tolist()]
            fsub = ca.Function("f_sub", [ws], [fx(ws)])
            hf = ca.Function("hess_f", [ws], [ca.triu(ca.hessian(fsub(ws), sub)[0])])
            sp = hf.sparsity_out(0)
            if sp.nnz():
                r, c = (np.asarray(v, dtype=np.int64) for v in sp.get_triplet())
                acc.add(dep[r], dep[c], LF * ca.vec(hf(W).nz[:]))
        for b in self.blocks:
            if not b.outputs:
                continue
            rfn = b.fn.reverse(1)
            hfn = rfn.jacobian()
            nin, nout = b.fn.n_in(), b.fn.n_out()
            seeds = []
            for o in range(nout):
                shape = (b.fn.size1_out(o), b.fn.size2_out(o) * b.n)
                if o in b.outputs:
                    orows, c = b.outputs[o]
                    seeds.append(c * ca.reshape(_select(LG, orows.ravel()), *shape))
                else:
                    seeds.append(ca.MX(*shape))
            args = (self._args(b, W)
                    + [ca.MX(b.fn.size1_out(o), b.fn.size2_out(o) * b.n) for o in range(nout)]
                    + seeds
                    + [ca.MX(b.fn.size1_in(j), b.fn.size2_in(j) * b.n) for j in range(nin)])
            res = _map(hfn, b.n, self.map_mode, self.map_threads).call(args)
            stride = nin + 2 * nout
            # one entry per unordered pair of an instance's inputs: (a, j) and (j, a) hold
            # the same second derivative, so the first found is kept (the other's
            # nonzeros are not used)
            offs = np.r_[0, np.cumsum([x.shape[1] for x in b.inputs])]
            pos = np.concatenate(b.inputs, axis=1)  # (n, sum of numels)
            parts = []
            for a in range(nin):
                for j in range(nin):
                    sp = hfn.sparsity_out(a * stride + j)
                    if sp.nnz():
                        lr, lc = (np.asarray(v, dtype=np.int64) for v in sp.get_triplet())
                        parts.append((a * stride + j, offs[a] + lr, offs[j] + lc))
            if not parts:
                continue
            la = np.concatenate([p[1] for p in parts])
            lb = np.concatenate([p[2] for p in parts])
            _, first = np.unique(np.minimum(la, lb) * int(offs[-1]) + np.maximum(la, lb),
                                 return_index=True)
            keep = np.zeros(la.size, bool)
            keep[first] = True
            start = 0
            for out, pa, pb in parts:
                nnz = pa.size
                k = keep[start:start + nnz]
                start += nnz
                if not k.any():
                    continue
                ga, gb = pos[:, pa], pos[:, pb]  # (n, nnz)
                used = np.broadcast_to(k, ga.shape).ravel()
                acc.add(np.minimum(ga, gb).ravel(), np.maximum(ga, gb).ravel(),
                        ca.vec(res[out].nz[:]), used)
        return ca.Function("structured_hess_l", [W, P, LF, LG], [acc.matrix()],
                           ["x", "p", "lam_f", "lam_g"], ["triu_hess_gamma_x_x"])

    def _args(self, b: _Block, W: ca.MX) -> list:
        """A block's mapped arguments, selected from ``W``."""
        out = []
        for j, inst in enumerate(b.inputs):
            r, c = b.fn.size1_in(j), b.fn.size2_in(j) * b.n
            out.append(ca.reshape(_select(W, inst.ravel()), r, c))
        return out


class _Sum:
    """A sparse matrix whose nonzeros are sums of entries of column vectors (MX or DM).

    ``add(rows, cols, v, used)`` places ``v[i]`` at ``(rows[i], cols[i])`` for the ``i``
    with ``used[i]``; entries at the same place add up (overlapping blocks). The
    nonzeros are gathers from the stacked vectors, one per level of overlap (a zero
    where a nonzero has fewer terms): a sparse product would cost ~50 ms to build.
    """

    def __init__(self, nrow: int, ncol: int):
        self.nrow, self.ncol = nrow, ncol
        self.rows, self.cols, self.src, self.vals = [], [], [], []
        self.n_src = 0

    def add(self, rows, cols, v, used=None):
        n = v.numel()
        if rows.size != n:
            raise ValueError(f"{rows.size} places for {n} values")
        i = np.arange(n) if used is None else np.flatnonzero(used)
        self.rows.append(rows[i])
        self.cols.append(cols[i])
        self.src.append(self.n_src + i)
        self.vals.append(v)
        self.n_src += n

    def matrix(self) -> ca.MX:
        if not self.vals:
            return ca.MX(self.nrow, self.ncol)
        r, c, s = (np.concatenate(x) for x in (self.rows, self.cols, self.src))
        keys = c * self.nrow + r  # column-major order, as CasADi stores nonzeros
        order = np.lexsort((s, keys))
        keys, s = keys[order], s[order]
        uniq, first, counts = np.unique(keys, return_index=True, return_counts=True)
        colind = np.r_[0, np.cumsum(np.bincount(uniq // self.nrow, minlength=self.ncol))]
        sp = ca.Sparsity(self.nrow, self.ncol, colind.tolist(), (uniq % self.nrow).tolist())
        stacked = ca.vertcat(*self.vals, ca.DM.zeros(1))
        value = None
        for t in range(int(counts.max())):
            idx = np.full(uniq.size, self.n_src)  # the appended zero
            more = counts > t
            idx[more] = s[first[more] + t]
            term = stacked[idx.tolist()]
            value = term if value is None else value + term
        return ca.MX(sp, value)

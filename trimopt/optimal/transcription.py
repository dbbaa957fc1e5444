"""Transcriptions of the speed-change OCP into one Ipopt NLP each.

Both keep the controls constant over each of ``N`` equal intervals and build one CasADi
Function per interval, ``map``-ped over all intervals:

- :class:`Collocation`: Radau IIA collocation of degree ``d`` (default 3) in every
  interval; the quadratures (distance, running cost) use the Radau weights;
- :class:`MultipleShooting`: an explicit Runge-Kutta 4 integrator with ``M`` sub-steps per
  interval (``M`` chosen so the sub-step stays below ``max_substep``, inside RK4's
  stability region for the short-period mode), the quadratures on the same stages.

All variables are scaled by the :class:`~trimopt.optimal.ocp_problem.OCP`'s scales; the NLP
is an MX graph of the mapped SX interval Functions (``expand=True`` is an option: faster
evaluations, but a much slower build). Its constraint Jacobian and Lagrangian Hessian are
assembled from the blocks' own derivatives
(:class:`~trimopt.optimal.block_derivatives.BlockStructure`, ``nlpsol``'s ``jac_g`` and
``hess_lag``) instead of CasADi differentiating the whole graph. A solve returns an
:class:`~trimopt.optimal.ocp_result.OCPResult` with the constraint violation per named
constraint group; a solve that fails says which group is violated, by name.
"""

from __future__ import annotations

import math
import time

import casadi as ca
import numpy as np

import trimopt.interrupts as interrupts
from trimopt.model import model_name
from trimopt.optimal.block_derivatives import BlockStructure
from trimopt.optimal.ocp_problem import OCP
from trimopt.optimal.ocp_result import OCPResult
from trimopt.results import ipopt_status

__all__ = ["TRANSCRIPTIONS", "Collocation", "MultipleShooting", "Transcription"]

# How the interval Functions are mapped: serially. Two threads (the machine has 2 cores)
# were slower on a loaded machine: thread start-up and waiting cost system time on every
# call (measured at N = 300 with the engine, compiled: evaluations 0.85 -> 0.62 s, process
# system time 1.2 -> 0.3 s, benchmarks/ocp_cached.py).
_MAP_MODE, _MAP_THREADS = "serial", 1


class Transcription:
    """Shared NLP assembly: variables, bounds, boundary conditions, objective, groups.

    A subclass names itself, gives the shapes of its extra variables
    (``_extra_shapes``) and implements ``_dynamics(w, Xs, extra, Us, add)``: it calls its
    interval Function through ``self.structure`` (a
    :class:`~trimopt.optimal.block_derivatives.BlockStructure`), adds its defect groups
    with ``add`` and says where the interval's outputs enter them; it sets ``_qinc``, the
    quadratures' increments per interval.

    Parameters
    ----------
    ocp : OCP
        The continuous-time problem on its model.
    """

    name = ""

    def __init__(self, ocp: OCP):
        t0 = time.perf_counter()
        self.ocp = ocp
        prob = ocp.prob
        self.N = N = prob.intervals
        self.h = prob.horizon / N
        self.t = np.linspace(0.0, prob.horizon, N + 1)
        self.nX, self.nU = nX, nU = len(ocp.states), len(ocp.controls)
        sx, su = ca.DM(ocp.scale_x), ca.DM(ocp.scale_u)
        self.sx, self.su = sx, su
        # one column of variables: the scaled node states, the transcription's extra
        # variables (collocation points), the scaled controls; the index matrices say
        # where each element sits, for the structured derivatives (block_derivatives)
        self.n_extra = self._extra_shapes()
        n_ex = sum(r * c for r, c in self.n_extra)
        nw = nX * (N + 1) + n_ex + nU * N
        w = ca.MX.sym("w", nw)
        self.iX = np.arange(nX * (N + 1)).reshape(N + 1, nX).T
        off = nX * (N + 1)
        self.iextra = []
        for r, c in self.n_extra:
            self.iextra.append(off + np.arange(r * c).reshape(c, r).T)
            off += r * c
        self.iU = off + np.arange(nU * N).reshape(N, nU).T
        Xs = ca.reshape(w[:nX * (N + 1)], nX, N + 1)  # scaled node states
        extra = [ca.reshape(w[int(i[0, 0]):int(i[0, 0]) + i.size], *i.shape)
                 for i in self.iextra]
        Us = ca.reshape(w[off:], nU, N)  # scaled controls
        self.structure = st = BlockStructure(nw, _MAP_MODE, _MAP_THREADS)
        g, lbg, ubg, groups = [], [], [], []

        def add(expr, lo, hi, group):
            n = expr.numel()
            g.append(ca.vec(expr))
            lbg.append(np.broadcast_to(lo, n).astype(float))
            ubg.append(np.broadcast_to(hi, n).astype(float))
            groups.append((group, n))
            return st.rows(n)

        self._dynamics(w, Xs, extra, Us, add)
        # the initial state (the mode's trim) is fixed through the bounds of node 0, so
        # Ipopt removes those variables instead of carrying redundant equalities
        # terminal speed and trim (with the last interval's control)
        iV = ocp.states.index("V")
        rows = add(Xs[iV, N] - prob.speed_end / ocp.scale_x[iV], 0.0, 0.0, "terminal speed")
        st.linear(rows, [self.iX[iV, N]], 1.0)
        xs, us = ca.SX.sym("xs", nX), ca.SX.sym("us", nU)
        trim_s = ca.Function("end_trim_scaled", [xs, us],
                             [ocp.trim_fn(xs * sx, us * su)])
        b, (tr,) = st.call(trim_s, 1, w, [self.iX[:, N:N + 1], self.iU[:, N - 1:N]])
        st.output(b, 0, add(tr, 0.0, 0.0, "terminal trim"))
        if ocp.law_fn is not None:
            law_s = ca.Function("flap_law_scaled", [xs, us],
                                [ocp.law_fn(xs * sx, us * su) * 10])
            b, (lw,) = st.call(law_s, N, w, [self.iX[:, :N], self.iU])
            st.output(b, 0, add(lw, 0.0, 0.0, "flap law (Eq. 4.1)"))
        # objective: the running cost's quadrature (scaled), plus the control-rate
        # regularisation
        dU = Us[:, 1:] - Us[:, :-1]
        reg = prob.regularisation * ca.sumsqr(dU) / self.h / prob.horizon
        J = Xs[ocp.states.index("cost"), N] + reg
        self.qinc_fn = ca.Function("quadratures", [w], [self._qinc])
        self.nlp = nlp = {"x": w, "f": J, "g": ca.vertcat(*g)}
        opts = {"expand": bool(prob.expand), "print_time": False, "error_on_fail": False,
                "ipopt.print_level": 0, "ipopt.sb": "yes", "ipopt.tol": prob.tol,
                "ipopt.constr_viol_tol": 1e-8, "ipopt.max_iter": 1000,
                "ipopt.linear_solver": "mumps", "ipopt.mu_strategy": "adaptive",
                # LOQO's barrier-parameter oracle: at N = 300 with the engine 28 instead
                # of 29 iterations and 1.34 instead of 1.53 s of solve, the same optimum
                # to 3e-13 (benchmarks/ocp_cached.py, docs/scaling.md)
                "ipopt.mu_oracle": "loqo",
                # AMD ordering: on today's NLP (fixed initial node, compiled intervals)
                # the cheapest of METIS (5), AMD (0) and QAMD (6), same 29 iterations and
                # optimum: Ipopt without evaluations at N = 300 with the engine 1.39 ->
                # 1.07 s, at N = 100 0.30 -> 0.24 s (same process, medians of 3). METIS
                # had been chosen on an earlier formulation (10.4 -> 6.1 s then).
                "ipopt.mumps_pivot_order": 0,
                # no relaxation of the variable bounds: the models have kinks exactly at
                # bounds (CDde |elevator| at the elevator-sign bound 0, JSBSim's flap
                # tables at the flap's lower bound 0). With Ipopt's default relaxation
                # (1e-8) iterates stepped 1e-9 across the bound, the slope flipped and the
                # zero-flap fuel OCP took 125 iterations (24 now, the same optimum to 4e-8)
                "ipopt.bound_relax_factor": 0.0,
                # MUMPS' workspace: 100 % above its own estimate instead of Ipopt's 1000 %.
                # Memory only (the pivoting and the numbers are the same, bit for bit; a
                # factorization that needs more is retried by Ipopt with more): allocating
                # and touching ten times the estimate cost 0.16 s of system time at
                # N = 300 with the engine (solve 1.80 -> 1.55 s, same 25 iterations and
                # objective, benchmarks/ocp_cached.py)
                "ipopt.mumps_mem_percent": 100}
        opts.update({f"ipopt.{k}": v for k, v in prob.ipopt_options})
        if not prob.expand:
            # the constraint Jacobian and the Lagrangian Hessian written down from the
            # blocks' own derivatives instead of CasADi differentiating the whole graph
            # (detecting and colouring both sparsities: 0.2-0.3 s at N = 300, the same
            # derivatives to rounding; trimopt.optimal.block_derivatives)
            opts["jac_g"] = st.jacobian(ca.Function("g", [w], [nlp["g"]]))
            opts["hess_lag"] = st.hessian(ca.Function("f", [w], [J]))
        self.solver = ca.nlpsol(f"ocp_{self.name}", "ipopt", nlp, opts)
        self.lbg, self.ubg = np.concatenate(lbg), np.concatenate(ubg)
        self.groups = groups
        self.build_seconds = time.perf_counter() - t0

    def _extra_shapes(self) -> list[tuple[int, int]]:
        """Shapes of the transcription's extra variables (none by default)."""
        return []

    # variable bounds and guess, in the order of w
    def _var_bounds(self):
        ocp = self.ocp
        xl, xu = ocp.x_lb / ocp.scale_x, ocp.x_ub / ocp.scale_x
        ul, uu = ocp.u_lb / ocp.scale_u, ocp.u_ub / ocp.scale_u
        N = self.N
        x0 = ocp.x0 / ocp.scale_x
        # collocation points: the flap of mode "zero" is left free there (the defects fix it)
        cl, cu = ocp.xc_lb / ocp.scale_x, ocp.xc_ub / ocp.scale_x
        lb = [x0, np.tile(xl, N)] + [np.tile(cl, s[1]) for s in self.n_extra] \
            + [np.tile(ul, N)]
        ub = [x0, np.tile(xu, N)] + [np.tile(cu, s[1]) for s in self.n_extra] \
            + [np.tile(uu, N)]
        lb, ub = np.concatenate(lb), np.concatenate(ub)
        # V(T) is fixed by the terminal-speed equality; bounding it too (it sits on the
        # band's edge) would make the bound and the equality multipliers non-unique
        # (LICQ fails and Ipopt's duals diverge), so the last node is left unbounded in V,
        # and so is the last collocation point, which equals it.
        iV = ocp.states.index("V")
        for k in self._end_indices(iV):
            lb[k], ub[k] = -np.inf, np.inf
        ie = self.nX * (N + 1) + sum(s[0] * s[1] for s in self.n_extra)
        if ocp.elevator_sign > 0:
            lb[ie::self.nU] = 0.0
        elif ocp.elevator_sign < 0:
            ub[ie::self.nU] = 0.0
        return lb, ub

    def _end_indices(self, i):
        """Positions in w of state ``i`` at the final node (and equal points)."""
        return [self.nX * self.N + i]

    def _guess(self):
        ocp = self.ocp
        X, U = ocp.guess(self.t)
        Xs = X / ocp.scale_x[:, None]
        Us = U / ocp.scale_u[:, None]
        extra = self._extra_guess(X, U)
        parts = [Xs.ravel(order="F")] + [(e / ocp.scale_x[:, None]).ravel(order="F")
                                         for e in extra] + [Us.ravel(order="F")]
        return np.concatenate(parts)

    def _extra_guess(self, X, U):
        return []

    def solve(self, w0: np.ndarray | None = None) -> OCPResult:
        """Solve the NLP (from the trims' guess unless ``w0`` is given).

        Parameters
        ----------
        w0 : ndarray, optional
            Scaled initial guess of every NLP variable.

        Returns
        -------
        OCPResult
            Histories and evidence; a failed solve is marked by its status and message
            (naming the violated constraint groups), never raised.
        """
        ocp, prob = self.ocp, self.ocp.prob
        lbx, ubx = self._var_bounds()
        x0 = self._guess() if w0 is None else w0
        x0 = np.clip(x0, lbx, ubx)
        t0 = time.perf_counter()
        sol = self.solver(x0=x0, lbx=lbx, ubx=ubx, lbg=self.lbg, ubg=self.ubg)
        solve_s = time.perf_counter() - t0
        st = self.solver.stats()
        interrupts.check(st.get("return_status"))  # Ctrl-C inside Ipopt stops every solve
        w = np.array(sol["x"]).ravel()
        self.w_opt = w
        N = self.N
        Xs = w[:self.nX * (N + 1)].reshape((self.nX, N + 1), order="F") * ocp.scale_x[:, None]
        Us = w[-self.nU * N:].reshape((self.nU, N), order="F") * ocp.scale_u[:, None]
        viol = self._violations(np.array(sol["g"]).ravel(), Xs, Us)
        states, outputs = self._histories(w, Xs, Us)
        raw = st["return_status"]
        status = ipopt_status(raw)
        if status == "converged":
            msg = f"Ipopt: {raw} in {st['iter_count']} iterations"
        else:
            worst = sorted(((v, n) for n, v in viol.items() if v > 1e-6), reverse=True)
            msg = (f"Ipopt: {raw} after {st['iter_count']} iterations; violated: "
                   + (", ".join(f"{n} ({v:.2g})" for v, n in worst[:4]) if worst else
                      "no constraint group above 1e-6 (not converged in optimality)"))
        return OCPResult(
            model=ocp.model.name, objective=prob.objective, flap_mode=prob.flap,
            transcription=self.name, intervals=N, t=self.t.copy(),
            states=states,
            controls={n: Us[i] for i, n in enumerate(ocp.controls)}, outputs=outputs,
            objective_value=float(Xs[ocp.states.index("cost"), N]),
            nlp_objective=float(sol["f"]), status=status, solver_status=raw,
            iterations=int(st["iter_count"]), build_seconds=self.build_seconds,
            solve_seconds=solve_s, constraint_violation=max(viol.values()), violations=viol,
            message=msg,
            problem={k: model_name(v) if k == "model" else v
                     for k, v in prob.__dict__.items() if not k.startswith("_")},
            notes=list(ocp.notes) + _section_notes(ocp.model, states, outputs))

    def _violations(self, gval, Xs, Us) -> dict:
        """Largest violation per named group: constraints, then state and control bounds."""
        ocp = self.ocp
        viol: dict = {}
        k = 0
        for name, n in self.groups:
            gv, lo, hi = gval[k:k + n], self.lbg[k:k + n], self.ubg[k:k + n]
            viol[name] = max(viol.get(name, 0.0),
                             float(np.max(np.maximum(lo - gv, gv - hi), initial=0.0)))
            k += n
        for i, nm in enumerate(ocp.states):
            grp = ocp.x_groups.get(nm)
            if grp:
                v = np.maximum(ocp.x_lb[i] - Xs[i], Xs[i] - ocp.x_ub[i])
                viol[grp] = max(viol.get(grp, 0.0), float(np.max(v, initial=0.0)))
        for i, nm in enumerate(ocp.controls):
            v = np.maximum(ocp.u_lb[i] - Us[i], Us[i] - ocp.u_ub[i])
            grp = ocp.u_groups[nm]
            viol[grp] = max(viol.get(grp, 0.0), float(np.max(v, initial=0.0)))
        return viol

    def _histories(self, w, Xs, Us) -> tuple[dict, dict]:
        """States (with the distance quadrature, in the model's order) and outputs."""
        ocp, N = self.ocp, self.N
        Uext = np.c_[Us, Us[:, -1:]]
        Y = np.array(ocp.Y.map(N + 1)(Xs, Uext))
        outputs = {n: Y[i] for i, n in enumerate(ocp.model.outputs)}
        qinc = np.array(self.qinc_fn(w))
        quad = np.c_[np.zeros((1, 1)), np.cumsum(qinc, axis=1)]
        states = {n: Xs[i] for i, n in enumerate(ocp.states)}
        states["x"] = quad[0]
        order = list(ocp.model.states) + ["flap", "cost"]
        return {n: states[n] for n in order}, outputs


def _radau(d: int):
    """Radau IIA collocation points and the matrices of the interval polynomial."""
    tau = np.r_[0.0, ca.collocation_points(d, "radau")]
    C = np.zeros((d + 1, d + 1))  # C[r, j]: derivative of basis r at tau_j
    D = np.zeros(d + 1)  # basis values at tau = 1
    for r in range(d + 1):
        coef = np.poly1d([1.0])
        for s in range(d + 1):
            if s != r:
                coef *= np.poly1d([1.0, -tau[s]]) / (tau[r] - tau[s])
        D[r] = coef(1.0)
        dcoef = np.polyder(coef)
        for j in range(d + 1):
            C[r, j] = dcoef(tau[j])
    # Radau IIA weights: integrals over [0, 1] of the Lagrange basis on tau_1..tau_d
    B = np.zeros(d)
    for j in range(1, d + 1):
        coef = np.poly1d([1.0])
        for s in range(1, d + 1):
            if s != j:
                coef *= np.poly1d([1.0, -tau[s]]) / (tau[j] - tau[s])
        integ = np.polyint(coef)
        B[j - 1] = integ(1.0) - integ(0.0)
    return tau, C, D, B


class Collocation(Transcription):
    """Radau IIA collocation of degree ``prob.degree``, one interval Function mapped.

    Parameters
    ----------
    ocp : OCP
        The continuous-time problem on its model.
    """

    name = "collocation"

    def _extra_shapes(self):
        return [(self.nX, self.ocp.prob.degree * self.N)]

    def _dynamics(self, w, Xs, extra, Us, add):
        ocp = self.ocp
        d = ocp.prob.degree
        N, nX = self.N, self.nX
        tau, C, D, B = _radau(d)
        self.tau = tau
        sx, su = self.sx, self.su
        xk = ca.SX.sym("xk", nX)
        xc = ca.SX.sym("xc", nX, d)
        uk = ca.SX.sym("uk", self.nU)
        pts = [xk] + [xc[:, j] for j in range(d)]
        defects = []
        for j in range(1, d + 1):
            xp = sum(C[r, j] * pts[r] for r in range(d + 1))  # scaled derivative * h
            fj = ocp.F(pts[j] * sx, uk * su)
            defects.append((xp * sx - self.h * fj) / sx)
        xend = sum(D[r] * pts[r] for r in range(d + 1))
        # quadratures (distance, running cost): the collocation polynomial's exact
        # integral, i.e. the Radau weights B_j applied to the rates at the points
        qinc = self.h * sum(B[j - 1] * ocp.Q(pts[j] * sx, uk * su) for j in range(1, d + 1))
        interval = _compiled(ca.Function("radau_interval", [xk, xc, uk],
                                         [ca.horzcat(*defects), xend, qinc]), ocp.prob)
        st = self.structure
        b, (defs, xends, self._qinc) = st.call(interval, N, w,
                                               [self.iX[:, :N], self.iextra[0], self.iU])
        st.output(b, 0, add(defs, 0.0, 0.0, "dynamics (collocation)"))
        rows = add(Xs[:, 1:] - xends, 0.0, 0.0, "continuity")
        st.output(b, 1, rows, -1.0)
        st.linear(rows, self.iX[:, 1:].T.ravel(), 1.0)

    def _end_indices(self, i):
        # the final node and the last Radau point of the last interval (tau = 1)
        d = self.ocp.prob.degree
        last = self.nX * (self.N + 1) + self.nX * (d * self.N - 1) + i
        return [self.nX * self.N + i, last]

    def _extra_guess(self, X, U):
        tau = self.tau[1:]
        cols = []
        for k in range(self.N):
            for tj in tau:
                cols.append(X[:, k] * (1 - tj) + X[:, k + 1] * tj)
        return [np.array(cols).T]


class MultipleShooting(Transcription):
    """RK4 multiple shooting with ``M`` sub-steps per interval, one step Function mapped.

    Parameters
    ----------
    ocp : OCP
        The continuous-time problem on its model.
    """

    name = "multiple_shooting"

    def _dynamics(self, w, Xs, extra, Us, add):
        ocp = self.ocp
        M = max(1, int(math.ceil(self.h / ocp.prob.max_substep - 1e-9)))
        self.substeps = M
        dt = self.h / M
        sx, su = self.sx, self.su
        # The step calls F and Q 4 M times. Inlined into one SX graph (the virtual
        # machine's fastest form) its compiled derivatives are megabytes of C that take
        # minutes to compile; for native code it stays an MX graph of calls, so F, Q and
        # their derivatives are generated once and called (the same operations).
        native = _native_code(ocp.prob)
        sym = ca.MX if native else ca.SX
        xk = sym.sym("xk", self.nX)
        uk = sym.sym("uk", self.nU)
        x = xk * sx
        u = uk * su
        q = ca.DM.zeros(1)
        for _ in range(M):  # RK4 on the states and, with the same stages, the quadratures
            k1, l1 = ocp.F(x, u), ocp.Q(x, u)
            x2 = x + dt / 2 * k1
            k2, l2 = ocp.F(x2, u), ocp.Q(x2, u)
            x3 = x + dt / 2 * k2
            k3, l3 = ocp.F(x3, u), ocp.Q(x3, u)
            x4 = x + dt * k3
            k4, l4 = ocp.F(x4, u), ocp.Q(x4, u)
            x = x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
            q = q + dt / 6 * (l1 + 2 * l2 + 2 * l3 + l4)
        step = _compiled(ca.Function("rk4_interval", [xk, uk], [x / sx, q]), ocp.prob,
                         expand=not native)
        st = self.structure
        b, (xends, self._qinc) = st.call(step, self.N, w, [self.iX[:, :self.N], self.iU])
        rows = add(Xs[:, 1:] - xends, 0.0, 0.0, "continuity (RK4 shooting)")
        st.output(b, 0, rows, -1.0)
        st.linear(rows, self.iX[:, 1:].T.ravel(), 1.0)


TRANSCRIPTIONS = {"collocation": Collocation, "multiple_shooting": MultipleShooting}
"""Transcription classes by the names of ``SpeedChange.transcription``."""


def _native_code(prob) -> bool:
    """Whether the interval Functions of ``prob`` will be native code.

    Parameters
    ----------
    prob : SpeedChange or Mission
        The problem (its ``compiled`` field: None or True compile, False does not).

    Returns
    -------
    bool
        False when ``prob.compiled`` is False, ``TRIMOPT_NO_COMPILE`` is set or there is
        no C compiler.
    """
    from trimopt.sweeps.cache import compiler

    return prob.compiled is not False and compiler() is not None


def _compiled(fn: ca.Function, prob, expand: bool = True) -> ca.Function:
    """The interval Function, compiled with its derivatives through the cache unless
    ``prob.compiled`` is False (without a C compiler: the Function itself). ``expand``
    False keeps an MX graph of calls as calls in the generated code."""
    if prob.compiled is False:
        return fn
    from trimopt.sweeps.cache import compile_cached

    return compile_cached(fn, {"interval": fn.name()}, derivatives=True,
                          expand=expand).function


def _section_notes(model, states: dict, outputs: dict) -> list[str]:
    """A line when some nodes use a flagged section-polar increment (docs/section_polar.md)."""
    from trimopt.physics.section_polar import history_notes

    if not all(k in states for k in ("V", "h", "flap")) or "CL" not in outputs:
        return []
    return history_notes(getattr(model, "data", None), outputs["CL"], states["flap"],
                         states["V"], states["h"], what="nodes")

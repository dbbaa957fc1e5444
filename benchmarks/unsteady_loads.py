"""Benchmark: the unsteady airfoil-and-flap state-space model against a Duhamel evaluation.

The paper's Fig. 12 motion (M = 0.4, alpha = 4 + 6 sin(2 pi 5 t) deg, delta = 5.4
sin(2 pi 10 t + 148 deg) deg) is evaluated three ways in the same run:

1. the state-space model in time (CasADi CVODES, Table 1 lift-deficiency states);
2. a direct Duhamel integral of the circulatory inputs with the indicial (Wagner-type)
   function of the same Table 1 approximation, ``QC(t) = Q(0) + int phi(tau - s) dQ(s)``,
   evaluated as an O(N^2) sum on the output grid (Q piecewise linear, phi integrated
   exactly over each step), then the same loads
   function;
3. the periodic response from the frequency domain (the reference for both).

Prints simulated periods per second of each time-domain method, their ratio, and the error
of each against the frequency-domain response over the last period.

Run: ``.venv/bin/python benchmarks/unsteady_loads.py [--periods 20] [--samples 144]``
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np

from trimopt import load_model
from trimopt.airfoil.motions import HarmonicMotion
from trimopt.airfoil.responses import periodic_response, simulate
from trimopt.airfoil.section_loads import OUTPUTS
from trimopt.airfoil.theodorsen import TABLE1


def duhamel(model, motion, t):
    """Outputs from the Duhamel integral of Q with the Table 1 indicial function."""
    import casadi as ca

    b, U = model.data.b, motion.U
    ts = ca.SX.sym("t")
    u_expr = motion.as_motion().inputs(ts)
    u = np.array(ca.Function("u", [ts], [u_expr]).map(len(t))(t.reshape(1, -1)))
    Q = np.array(model.q.map(len(t))(u))  # (2, N): airfoil and flap parts
    tau = U * t / b
    # Q piecewise linear between samples; the integral of phi over each interval is exact:
    # phi(s) = D + sum r_i (exp(l_i s) - 1)/l_i
    #   ->  Phi(s) = D s + sum r_i ((e^{l s} - 1)/l^2 - s/l)
    A, B, C, D = TABLE1.state_space()
    lam, V = np.linalg.eig(A)
    r = (C[0] @ V) * np.linalg.solve(V, B[:, 0])

    def Phi(s):
        s = np.asarray(s, float)[..., None]
        return (D[0, 0] * s[..., 0]
                + (r * ((np.exp(lam * s) - 1) / lam**2 - s / lam)).sum(axis=-1).real)

    slope = np.diff(Q, axis=1) / np.diff(tau)  # (2, N-1)
    QC = np.empty_like(Q)
    QC[:, 0] = Q[:, 0]
    for n in range(1, len(t)):  # direct convolution, O(N^2)
        w = Phi(tau[n] - tau[:n]) - Phi(tau[n] - tau[1:n + 1])
        QC[:, n] = Q[:, 0] + slope[:, :n] @ w
    Y = np.array(model.loads.map(len(t))(u, QC, 1.0))
    return {name: Y[i] for i, name in enumerate(OUTPUTS)}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--periods", type=int, default=20)
    ap.add_argument("--samples", type=int, default=144, help="samples per period")
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args(argv)

    m = load_model("naca0012_flap")
    mo = HarmonicMotion(U=0.4 * m.data.speed_of_sound, alpha0=math.radians(4),
                        dalpha=math.radians(6), f_alpha=5.0, ddelta=math.radians(5.4),
                        f_delta=10.0, phase_delta=math.radians(148))
    T = mo.period
    n = args.periods * args.samples
    t = np.linspace(0.0, args.periods * T, n + 1)
    last = t >= t[-1] - T - 1e-12

    best_ss = math.inf
    for _ in range(args.repeat):
        t0 = time.perf_counter()
        ss = simulate(m, mo, t)
        best_ss = min(best_ss, time.perf_counter() - t0)
    t0 = time.perf_counter()
    du = duhamel(m, mo, t)
    t_du = time.perf_counter() - t0
    fd = periodic_response(m, mo, t)

    def err(y):
        return max(np.max(np.abs(y[k][last] - fd[k][last])) / np.max(np.abs(fd[k][last]))
                   for k in ("CL", "CM_c4", "CM_axis", "CH"))

    e_ss, e_du = err(ss.outputs), err(du)
    e_cross = max(np.max(np.abs(ss[k][last] - du[k][last])) / np.max(np.abs(fd[k][last]))
                  for k in ("CL", "CM_c4", "CM_axis", "CH"))
    print(f"unsteady loads benchmark: Fig. 12 motion, {args.periods} periods x "
          f"{args.samples} samples, Table 1 C(k), k = {2 * math.pi * 5 * m.data.b / mo.U:.4f}")
    print(f"{'method':<40} {'wall [s]':>10} {'periods/s':>12} {'error vs freq. domain':>22}")
    print(f"{'state space (CVODES, 6 states)':<40} {best_ss:>10.4f} "
          f"{args.periods / best_ss:>12.1f} {e_ss:>22.2e}")
    print(f"{'Duhamel, Table 1 indicial (O(N^2))':<40} {t_du:>10.4f} "
          f"{args.periods / t_du:>12.1f} {e_du:>22.2e}")
    print(f"state space / Duhamel speed ratio: {t_du / best_ss:.1f}x; "
          f"state space vs Duhamel difference (last period): {e_cross:.2e}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

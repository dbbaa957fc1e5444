"""``trimopt loads``: unsteady loads on the airfoil with its flap for harmonic pitch and flap motion.

``alpha = alpha0 + dalpha sin(2 pi f_alpha t)`` and
``delta = delta0 + ddelta sin(2 pi f_delta t + phase)`` (paper Eqs. 31-32) at ``U = M a``;
writes the last pitch period (absolute times) to ``--csv`` with columns
``t_s, alpha_deg, delta_deg, CL, CM_c4, CM_axis, CH`` (then the airfoil/flap split) and,
with ``--plot``, the dual loops of CL and CM against alpha.
"""

from __future__ import annotations

from trimopt.errors import InputError
from trimopt.cli.common import dump_json, finite_float
from trimopt.io.writers import write_atomic

__all__ = ["register", "run"]


def _count(text: str) -> int:
    import argparse

    try:
        return int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None


def register(sub) -> None:
    p = sub.add_parser("loads", help="unsteady airfoil and flap loads for harmonic pitch and flap")
    p.add_argument("--model", default="naca0012_flap",
                   help="airfoil_flap model, embedded name or path (default naca0012_flap)")
    p.add_argument("--mach", type=finite_float, required=True,
                   help="free-stream Mach number, 0 < M <= 0.7 (U = M times the model's a)")
    p.add_argument("--alpha0-deg", type=finite_float, required=True, help="mean pitch angle, deg")
    p.add_argument("--dalpha-deg", type=finite_float, required=True, help="pitch amplitude, deg")
    p.add_argument("--f-alpha", type=finite_float, required=True, help="pitch frequency, Hz")
    p.add_argument("--delta0-deg", type=finite_float, required=True,
                   help="mean flap angle (trailing edge down), deg")
    p.add_argument("--ddelta-deg", type=finite_float, required=True, help="flap amplitude, deg")
    p.add_argument("--f-delta", type=finite_float, required=True, help="flap frequency, Hz")
    p.add_argument("--phase-deg", type=finite_float, required=True,
                   help="phase shift phi of the flap motion (paper Eq. 31), deg")
    p.add_argument("--periods", type=_count, default=6,
                   help="simulated pitch periods; the last is written (default 6)")
    p.add_argument("--samples-per-period", type=_count, default=72,
                   help="samples per pitch period (default 72)")
    p.add_argument("--approximation", choices=["table1", "jones", "exact"], default="table1",
                   help="lift-deficiency function: paper Table 1 (default), R. T. Jones, or "
                        "the exact C(k) (periodic response from the frequency domain)")
    p.add_argument("--prandtl-glauert", action="store_true",
                   help="scale the coefficients by 1/sqrt(1 - M^2)")
    p.add_argument("--csv", required=True, metavar="FILE", help="CSV file to write")
    p.add_argument("--plot", default=None, metavar="FILE", help="PNG of the dual loops")
    p.add_argument("--json", action="store_true", help="print a JSON summary")
    p.set_defaults(func=run)


def run(args) -> int:
    from trimopt.airfoil.unsteady import loads_case

    if args.f_alpha <= 0 or args.f_delta <= 0:
        raise InputError(f"frequencies --f-alpha {args.f_alpha:g} and --f-delta "
                         f"{args.f_delta:g} Hz: both must be > 0")
    if args.periods < 1:
        raise InputError(f"--periods {args.periods}: at least one period is needed")
    if args.samples_per_period < 2:
        raise InputError(f"--samples-per-period {args.samples_per_period}: at least 2")
    res = loads_case(
        args.model, mach=args.mach, alpha0_deg=args.alpha0_deg, dalpha_deg=args.dalpha_deg,
        f_alpha=args.f_alpha, delta0_deg=args.delta0_deg, ddelta_deg=args.ddelta_deg,
        f_delta=args.f_delta, phase_deg=args.phase_deg, periods=args.periods,
        samples_per_period=args.samples_per_period, approximation=args.approximation,
        prandtl_glauert=args.prandtl_glauert,
    )
    write_atomic(args.csv, res.to_csv())
    if args.plot:
        from trimopt.report.loads import plot_dual_loops

        plot_dual_loops([res], args.plot, labels=[f"phi = {args.phase_deg:g} deg"])
    summary = {
        "csv": args.csv, "plot": args.plot, "approximation": args.approximation,
        "mach": args.mach, "U_m_s": res.meta["U_m_s"], "k_alpha": res.meta["k_alpha"],
        "k_delta": res.meta["k_delta"], "prandtl_glauert": args.prandtl_glauert,
        "CL_max": float(res["CL"].max()), "CL_min": float(res["CL"].min()),
        "CM_c4_max": float(res["CM_c4"].max()), "CM_c4_min": float(res["CM_c4"].min()),
        "CH_max": float(res["CH"].max()), "CH_min": float(res["CH"].min()),
        "samples": len(res.t),
    }
    if args.json:
        print(dump_json(summary))
    else:
        print(f"trimopt loads: M = {args.mach:g} (U = {summary['U_m_s']:.1f} m/s, "
              f"k = {summary['k_alpha']:.4f}), CL {summary['CL_min']:.3f} .. "
              f"{summary['CL_max']:.3f}, CM_c4 {summary['CM_c4_min']:.4f} .. "
              f"{summary['CM_c4_max']:.4f}; wrote {args.csv}"
              + (f" and {args.plot}" if args.plot else ""))
    return 0

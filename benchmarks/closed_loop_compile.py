"""Benchmark: the closed-loop run Function as it was (-O1, single-rate) against as it is
(-O3, multi-rate CL buffer), the same generated code compiled both ways, alternated in one
process (so the machine's load hits both alike); medians of the wall times.

Run: ``.venv/bin/python benchmarks/closed_loop_compile.py [--repeats 10]``.
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import tempfile
import time
from pathlib import Path

import casadi as ca
import numpy as np


def main() -> None:
    from trimopt import load_model
    from trimopt.closed_loop import blocks as bk
    from trimopt.closed_loop.simulation import ClosedLoop, LoopSettings
    from trimopt.optimal.schedule import law_constants
    from trimopt.steady.trimming import trim

    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=10)
    a = ap.parse_args()
    m = load_model("aerosonde-adaptive", propulsion="engine")
    tp = trim(m, 30.0, 200.0, mass=11.0)
    tmp = Path(tempfile.mkdtemp(prefix="trimopt-bench-"))

    def build(tag: str, multirate: bool, flags: str):
        st = LoopSettings(flap_on_at=120.0, record_every=100, multirate=multirate)
        loop = ClosedLoop(m, st, 30.0, 200.0)
        args = (loop.initial_state(tp),
                loop.exogenous(300.0, 30.0, 200.0),
                loop.parameters(tp, coupling_gain=bk.coupling_gain(m, 30.0, 200.0, 11.0),
                                law_constants=law_constants(m)))
        fn = loop.run_fn(args[1].shape[1])
        cg = ca.CodeGenerator(f"{tag}.c", {"with_header": False})
        cg.add(fn)
        cg.generate(str(tmp) + "/")
        subprocess.run(["gcc", "-shared", "-fPIC", flags, str(tmp / f"{tag}.c"), "-o",
                        str(tmp / f"{tag}.so")], check=True)
        return ca.external("closed_loop_run", str(tmp / f"{tag}.so")), args, \
            fn.n_instructions()

    fb, ab, _ = build("before", False, "-O1")
    fa, aa, _ = build("after", True, "-O3")
    wb, wa = [], []
    for _ in range(a.repeats):
        t0 = time.perf_counter()
        ob = fb(*ab)
        wb.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        oa = fa(*aa)
        wa.append(time.perf_counter() - t0)
    d = float(np.max(np.abs(np.array(ob[0]) - np.array(oa[0]))))
    mb, ma = statistics.median(wb), statistics.median(wa)
    print(f"before (-O1, single-rate): {mb * 1e3:.1f} ms per 300 s (realtime {300 / mb:.0f}x)")
    print(f"after  (-O3, multi-rate):  {ma * 1e3:.1f} ms per 300 s (realtime {300 / ma:.0f}x)")
    print(f"speedup {mb / ma:.2f}x (medians of {a.repeats}); max |final state difference| "
          f"{d:.1e}")


if __name__ == "__main__":
    main()

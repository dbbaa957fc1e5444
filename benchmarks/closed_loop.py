"""Benchmark: closed-loop flight, one CasADi Function per run, against python-control.

In one run of this script (medians of repeats, all on the same machine):

1. 300 s of closed-loop flight at a 100 Hz controller rate (the default loop: airspeed
   PID, altitude PI, Eq. 4.1 flap on at 120 s, coupling on), the run Function
   JIT-compiled: the realtime factor (simulated / wall seconds of the call);
2. the same loop simulated by python-control's ``input_output_response``, two ways:

   a. built the python-control way (:func:`trimopt.closed_loop.interconnect.interconnect_loop`):
      every control block and the plant a discrete-time ``NonlinearIOSystem`` with
      ``dt = 0.01`` calling the blocks' own CasADi Functions and the same RK4 step,
      wired by signal name with ``control.interconnect``; identical states to the
      CasADi run (checked);
   b. the lower bound of any python-control baseline: the whole compiled tick of the loop
      as *one* discrete-time ``NonlinearIOSystem`` (python-control then only steps it);

   the ratio of wall times to (1) for each;
3. 1000 runs of 300 s in light Dryden turbulence (seeds 0..999) through the mapped run
   Function, in chunks; medians of the per-run results.

Run: ``.venv/bin/python benchmarks/closed_loop.py [--runs 1000] [--baseline-seconds 60]
[--interconnect-seconds 10]``. The python-control baselines are timed over
``--baseline-seconds`` (b) and ``--interconnect-seconds`` (a) of flight and scaled
linearly to 300 s (their cost per step is constant; stated in the output).
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np


def main() -> None:
    import control as ct

    from trimopt import load_model
    from trimopt.closed_loop.simulation import ClosedLoop, LoopSettings, simulate
    from trimopt.closed_loop.simulation import simulate_batch
    from trimopt.closed_loop import blocks as bk
    from trimopt.closed_loop.interconnect import EXTERNAL, interconnect_loop, state_from_loop
    from trimopt.optimal.schedule import law_constants
    from trimopt.steady.trimming import trim

    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=1000)
    ap.add_argument("--chunk", type=int, default=50)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--baseline-seconds", type=float, default=60.0)
    ap.add_argument("--interconnect-seconds", type=float, default=10.0)
    a = ap.parse_args()

    m = load_model("aerosonde-adaptive", propulsion="engine")
    st = LoopSettings(flap_on_at=120.0, jit=True, record_every=100)
    loop = ClosedLoop(m, st, 30.0, 200.0)
    rtf = []
    build = None
    for _ in range(a.repeats):
        r = simulate(m, 30.0, 200.0, mass=11.0, duration=300.0, settings=st, loop=loop)
        build = r.build_seconds if build is None else build
        rtf.append(r.realtime_factor)
    wall_casadi = 300.0 / statistics.median(rtf)
    print(f"1. 300 s at 100 Hz, JIT: realtime factor median {statistics.median(rtf):.0f}x "
          f"(runs {', '.join(f'{x:.0f}' for x in rtf)}; first build+compile {build:.1f} s)")

    st_vm = LoopSettings(flap_on_at=120.0, record_every=1)
    loop_vm = ClosedLoop(m, st_vm, 30.0, 200.0)
    tp = trim(m, 30.0, 200.0, mass=11.0)
    S0 = loop_vm.initial_state(tp)
    P = loop_vm.parameters(tp, coupling_gain=bk.coupling_gain(m, 30.0, 200.0, 11.0),
                           law_constants=law_constants(m))

    # (a) python-control baseline: the loop's blocks and plant interconnected
    ic = interconnect_loop(loop_vm, P)
    E = loop_vm.exogenous(a.interconnect_seconds, 30.0, 200.0)
    walls = []
    for _ in range(3):
        t0 = time.perf_counter()
        resp = ct.input_output_response(ic, E[0], E[: len(EXTERNAL)],
                                        X0=state_from_loop(loop_vm, ic, S0))
        walls.append(time.perf_counter() - t0)
    wall_ic = statistics.median(walls) * 300.0 / a.interconnect_seconds
    ref = simulate(m, 30.0, 200.0, mass=11.0, duration=a.interconnect_seconds,
                   settings=st_vm, loop=loop_vm)
    dV = np.max(np.abs(resp.outputs[0] - ref.columns["V"]))
    print(f"2a. python-control input_output_response, the loop interconnected block by "
          f"block ({len(ic.syslist)} systems): {wall_ic:.1f} s per 300 s "
          f"(timed {a.interconnect_seconds:g} s x3, scaled), ratio "
          f"{wall_ic / wall_casadi:.0f}x; max |V difference| {dV:.1e} m/s")

    # (b) python-control baseline: the same tick as one discrete-time nonlinear IO system
    tick = loop_vm.tick

    def upd(t, x, u, params):
        return np.array(tick(x, u, P)[0]).ravel()

    sys_ = ct.nlsys(upd, None, inputs=len(u_names := loop_vm.exogenous(0.01, 30, 200)),
                    states=loop_vm.nS, outputs=loop_vm.nS, dt=st_vm.dt, name="loop")
    del u_names
    E = loop_vm.exogenous(a.baseline_seconds, 30.0, 200.0)
    T = E[0]
    walls = []
    for _ in range(3):
        t0 = time.perf_counter()
        resp = ct.input_output_response(sys_, T, E, X0=S0)
        walls.append(time.perf_counter() - t0)
    wall_pc = statistics.median(walls) * 300.0 / a.baseline_seconds
    # same answer check: the python-control states vs the CasADi run at the same ticks
    ref = simulate(m, 30.0, 200.0, mass=11.0, duration=a.baseline_seconds, settings=st_vm,
                   loop=loop_vm)
    dV = np.max(np.abs(resp.states[0, : ref.columns["V"].size] - ref.columns["V"]))
    print(f"2b. python-control input_output_response, the whole tick as one system: "
          f"{wall_pc:.1f} s per 300 s "
          f"(timed {a.baseline_seconds:g} s x3, scaled), ratio {wall_pc / wall_casadi:.0f}x; "
          f"max |V difference| {dV:.1e} m/s")

    # turbulence batch
    st_t = LoopSettings(flap_on_at=120.0, jit=True, record_every=100, turbulence="light")
    loop_t = ClosedLoop(m, st_t, 30.0, 200.0)
    t0 = time.perf_counter()
    peaks, fuel, vstd, div, calls = [], [], [], 0, 0.0
    for i in range(0, a.runs, a.chunk):
        seeds = list(range(i, min(i + a.chunk, a.runs)))
        b = simulate_batch(m, 30.0, 200.0, seeds, mass=11.0, duration=300.0, settings=st_t,
                           loop=loop_t)
        peaks += list(b.peak_speed_deviation)
        fuel += list(b.fuel_burned)
        vstd += list(b.speed_std)
        div += int(np.sum(b.status == "diverged"))
        calls += b.wall_seconds
    total = time.perf_counter() - t0
    print(f"3. {a.runs} runs x 300 s, light turbulence, mapped in chunks of {a.chunk}: "
          f"{calls:.1f} s in the mapped calls ({total:.1f} s with building), "
          f"{calls / a.runs * 1000:.1f} ms per run; medians: peak |V - V_cmd| after switch-on "
          f"{np.median(peaks):.3f} m/s, speed std {np.median(vstd):.3f} m/s, fuel "
          f"{np.median(fuel) * 1000:.3f} g; diverged {div}")


if __name__ == "__main__":
    main()

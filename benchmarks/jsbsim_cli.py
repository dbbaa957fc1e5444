"""Benchmark: the commands on an imported aircraft against the embedded Aerosonde, warm.

New processes (imports, model load, trims, writing included), one warm-up each (fills
the compiled-Function cache, the imported-model cache and Python's bytecode cache), then
``--repeats`` alternating repeats; medians:

- ``trimopt trim --speed 30 --altitude 200 --mass 11`` (the Aerosonde);
- ``trimopt trim --model jsbsim:c172x --speed 50 --altitude 1500``;
- the same with ``TRIMOPT_NO_MODEL_CACHE=1`` (the aircraft built from its XML in every
  process, longitudinal and 6-DOF, as before the model cache);
- ``trimopt table`` of ``jsbsim:c172x``, 18 points (40-65 m/s by 5 x 0, 1500, 3000 m).

In new processes, the phases of the same work for both aircraft (import trimopt,
``load_model``, one ``trim``: the Aerosonde command trims its engine as well). And, in a
new process, the single trim's Newton solve in the CasADi virtual machine
against its step Function obtained through ``compile_cached`` (a disk hit: hashing the
Function's serialisation and loading the library), to show whether compiling it wins.

Issue 18 asks: the c172x trim no longer than the Aerosonde's apart from reading the XML,
and the 18-point table at most the time of 3 single c172x trims. What reading the XML
costs is measured here too (medians of 20, in this process): the warm command reads the
file's bytes and hashes them (the model cache's key); a build parses it as well.

Python's bytecode cache is kept in a temporary folder (``PYTHONPYCACHEPREFIX``, and
``PYTHONDONTWRITEBYTECODE`` unset) so that a warm process is what an installed package
gives; ``--no-bytecode`` leaves the environment as it is (every module compiled from its
source in every process).

Run:  .venv/bin/python benchmarks/jsbsim_cli.py [--repeats 7] [--no-bytecode]
"""

from __future__ import annotations

import argparse
import hashlib
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

TABLE = """[problem]
kind = "trim_table"
name = "c172x_table"
description = "c172x, 18 points"

[model]
name = "jsbsim:c172x"

[grid]
speed_m_s = { start = 40.0, stop = 65.0, step = 5.0 }
altitude_m = [0.0, 1500.0, 3000.0]
flap_deg = 0.0
gamma_deg = 0.0
mass_kg = 1125.0
"""


def _median_of(fn, n: int = 20) -> float:
    times = []
    for _ in range(n):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def xml_read_seconds() -> tuple[float, float]:
    """What reading the c172x file costs: (read and hash its bytes, parse it), s."""
    from trimopt.io.jsbsim.aircraft import read_jsbsim_aircraft
    from trimopt.io.jsbsim.catalog import jsbsim_aircraft_path

    path = jsbsim_aircraft_path("jsbsim:c172x")
    read = _median_of(lambda: hashlib.sha256(path.read_bytes()).hexdigest())
    parse = _median_of(lambda: read_jsbsim_aircraft(path))
    return read, parse


SINGLE_TRIM = r"""
import json, time
import numpy as np
from trimopt import load_model
from trimopt.steady.newton import solve_newton
from trimopt.steady.trimming import _problem_and_start
from trimopt.sweeps.cache import compile_cached

out = {}
for name, V, h, mass in (("jsbsim:c172x", 50.0, 1500.0, None), ("aerosonde", 30.0, 200.0, 11.0)):
    m = load_model(name)
    mass = m.nominal["mass"] if mass is None else mass
    pr, c, z0 = _problem_and_start(m, V, h, 0.0, None, 0.0, mass, None)
    t = time.perf_counter()
    vm = solve_newton(pr.step_fn, pr.residual_fn, z0, c)
    t_vm = time.perf_counter() - t
    t = time.perf_counter()
    cf = compile_cached(pr.step_fn, {"purpose": "benchmark: single trim step"})
    t_load = time.perf_counter() - t
    t = time.perf_counter()
    nat = solve_newton(cf.function, pr.residual_fn, z0, c)
    t_nat = time.perf_counter() - t
    out[name] = {"vm": t_vm, "load": t_load, "native": t_nat, "hit": cf.hit,
                 "same": bool(np.array_equal(vm.z, nat.z))}
print(json.dumps(out))
"""


PHASES = r"""
import json, sys, time
t0 = time.perf_counter()
from trimopt import load_model, trim
t1 = time.perf_counter()
m = load_model(sys.argv[1])
t2 = time.perf_counter()
r = trim(m, float(sys.argv[2]), float(sys.argv[3]), mass=m.nominal["mass"])
t3 = time.perf_counter()
print(json.dumps({"import": t1 - t0, "load": t2 - t1, "trim": t3 - t2, "status": r.status}))
"""


def phases(env: dict, repeats: int) -> dict:
    """Import, ``load_model`` and one ``trim`` of each aircraft, in new processes (the
    same work for both: the Aerosonde command also trims its engine), medians, s."""
    import json

    runs = {"aerosonde": ("aerosonde", "30", "200"), "c172x": ("jsbsim:c172x", "50", "1500")}
    got = {k: [] for k in runs}
    for _ in range(repeats):
        for k, a in runs.items():
            p = subprocess.run([sys.executable, "-c", PHASES, *a], capture_output=True,
                               text=True, env=env)
            if p.returncode:
                raise SystemExit(p.stderr)
            got[k].append(json.loads(p.stdout))
    return {k: {ph: statistics.median(r[ph] for r in v) for ph in ("import", "load", "trim")}
            for k, v in got.items()}


def single_trim_compiled(env: dict) -> dict:
    """The single trim's Newton solve in the CasADi VM against its step Function through
    the compiled cache, in a new process with the library on disk (the second run)."""
    import json

    for _ in range(2):  # the first may compile
        p = subprocess.run([sys.executable, "-c", SINGLE_TRIM], capture_output=True,
                           text=True, env=env)
        if p.returncode:
            raise SystemExit(p.stderr)
    return json.loads(p.stdout)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--no-bytecode", action="store_true",
                    help="leave PYTHONDONTWRITEBYTECODE / PYTHONPYCACHEPREFIX as they are")
    args = ap.parse_args(argv)
    exe = os.path.join(os.path.dirname(sys.executable), "trimopt")

    with tempfile.TemporaryDirectory() as tmp:
        env = dict(os.environ)
        if not args.no_bytecode:
            env.pop("PYTHONDONTWRITEBYTECODE", None)
            env["PYTHONPYCACHEPREFIX"] = str(Path(tmp) / "pycache")
        built = dict(env, TRIMOPT_NO_MODEL_CACHE="1")

        def wall(cmd, environ):
            r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
            t0 = time.perf_counter()
            p = subprocess.run([exe, *cmd], capture_output=True, text=True, env=environ)
            t = time.perf_counter() - t0
            if p.returncode:
                raise SystemExit(p.stderr)
            r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
            return t, r1.ru_utime + r1.ru_stime - r0.ru_utime - r0.ru_stime

        f = Path(tmp) / "c172x_table.toml"
        f.write_text(TABLE)
        c172x = ["trim", "--model", "jsbsim:c172x", "--speed", "50", "--altitude", "1500"]
        cmds = {"trim aerosonde": (["trim", "--speed", "30", "--altitude", "200", "--mass",
                                    "11"], env),
                "trim c172x": (c172x, env),
                "trim c172x, built from the XML": (c172x, built),
                "table c172x 18": (["table", str(f), "--out", str(Path(tmp) / "out"),
                                    "--no-plot"], env)}
        single = single_trim_compiled(env)
        ph = phases(env, args.repeats)
        times = {k: [] for k in cmds}
        for c, e in cmds.values():
            wall(c, e)
        for _ in range(args.repeats):
            for k, (c, e) in cmds.items():
                times[k].append(wall(c, e))
    med = {k: statistics.median(t for t, _ in v) for k, v in times.items()}
    cpu = {k: statistics.median(c for _, c in v) for k, v in times.items()}
    read, parse = xml_read_seconds()
    print(f"warm, new processes, medians of {args.repeats}"
          f"{' (no bytecode cache)' if args.no_bytecode else ''}; wall (CPU user + sys):")
    for k, v in med.items():
        print(f"  {k}: {v:.3f} s ({cpu[k]:.3f} s)")
    trim_c, trim_a = med["trim c172x"], med["trim aerosonde"]
    print(f"c172x trim / Aerosonde trim {trim_c / trim_a:.2f} (CPU "
          f"{cpu['trim c172x'] / cpu['trim aerosonde']:.2f}; target <= 1 apart from the "
          "XML read)")
    print(f"  reading the c172x XML: {read * 1e3:.2f} ms read and hashed (the warm path, "
          f"{read / trim_c:.1%} of the c172x trim), {parse * 1e3:.1f} ms parsed (a build, "
          f"{parse / trim_c:.1%})")
    print(f"  (c172x trim - XML read) / Aerosonde trim {(trim_c - read) / trim_a:.2f}")
    print(f"  built from the XML in every process / model cache "
          f"{med['trim c172x, built from the XML'] / trim_c:.2f}")
    print("in process, new processes, medians: import trimopt / load_model / one trim")
    for name, r in ph.items():
        print(f"  {name}: {r['import'] * 1e3:.0f} / {r['load'] * 1e3:.1f} / "
              f"{r['trim'] * 1e3:.1f} ms")
    for name, r in single.items():
        print(f"single trim of {name}, in process: Newton in the CasADi VM "
              f"{r['vm'] * 1e3:.2f} ms; through compile_cached: loading the library "
              f"{r['load'] * 1e3:.1f} ms (hit {r['hit']}) + native Newton "
              f"{r['native'] * 1e3:.2f} ms (same iterates: {r['same']})")
    print(f"18-point table / three c172x trims {med['table c172x 18'] / (3 * trim_c):.2f} "
          f"(CPU {cpu['table c172x 18'] / (3 * cpu['trim c172x']):.2f}; target <= 1)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

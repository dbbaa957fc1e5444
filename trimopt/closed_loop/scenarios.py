"""Closed-loop scenarios: a ``closed_loop`` problem file (or plain options) to runs.

One function, :func:`run_scenario`, used by ``trimopt simulate`` and the report: it reads
the problem file (:mod:`trimopt.io.closed_loop_problem`), lays explicit options over it,
builds the optimal schedule when a case flies one, and runs every case.
"""

from __future__ import annotations

from typing import Any

from trimopt.results import DEG_TO_RAD
from trimopt.errors import InputError

__all__ = ["DEFAULTS", "run_scenario"]

#: defaults of the scenario keys (the CLI contract's defaults)
DEFAULTS = {"duration_s": 300.0, "flap_law": "eq41", "flap_on_at_s": 0.0,
            "flap_period_s": 1.0, "coupling": True, "speed_commands": [],
            "altitude_commands": [], "turbulence": None, "seed": 0, "speed_loop": True,
            "altitude_loop": True, "schedule_objective": "fuel", "schedule_variable": "CL",
            "dt_s": 0.01, "substeps": 1, "method": "rk4"}


def run_scenario(problem: Any = None, *, model: str | None = None, speed: float | None = None,
                 altitude: float | None = None, mass: float | None = None,
                 case: str | None = None, overrides: dict | None = None,
                 jit: bool = False, record_dt: float = 0.1) -> list:
    """Run a scenario: every case of a problem file, or one run from options.

    Parameters
    ----------
    problem : str or Path, optional
        Problem file of kind ``closed_loop`` (embedded name or path).
    model : str, optional
        Model name (default the problem's, else ``aerosonde-adaptive``).
    speed, altitude, mass : float, optional
        Initial condition (default the problem's, else 30 m/s, 200 m, the model's mass).
    case : str, optional
        Run only the case with this label.
    overrides : dict, optional
        Scenario keys (:data:`DEFAULTS`) that win over the problem file's.
    jit : bool
        JIT-compile the run Functions.
    record_dt : float
        Time between recorded rows (s).

    Returns
    -------
    list of (str, Simulation)
        ``(label, result)`` per case.
    """
    from trimopt.closed_loop.simulation import LoopSettings, optimal_schedule, simulate
    from trimopt.io.catalog import load_model

    base = {"model": "aerosonde-adaptive", "speed": 30.0, "altitude": 200.0, "mass": None,
            "flap_deg": 0.0}
    cases = [{}]
    if problem is not None:
        from trimopt.io.closed_loop_problem import read_closed_loop_problem

        pr = read_closed_loop_problem(problem)
        base["model"] = pr.model.get("name", base["model"])
        c = pr.condition
        for k1, k2 in (("speed_m_s", "speed"), ("altitude_m", "altitude"),
                       ("mass_kg", "mass"), ("flap_deg", "flap_deg")):
            if k1 in c:
                base[k2] = float(c[k1])
        cases = pr.cases
        if case is not None:
            cases = [c for c in pr.cases if c.get("label") == case]
            if not cases:
                raise InputError(f"case {case!r} is not in {pr.path.name}; its cases are "
                                 + ", ".join(repr(c.get("label")) for c in pr.cases))
    elif case is not None:
        raise InputError("a case label needs a problem file")
    for k, v in (("model", model), ("speed", speed), ("altitude", altitude), ("mass", mass)):
        if v is not None:
            base[k] = v
    m = load_model(base["model"], propulsion="engine")
    if base["mass"] is None:
        base["mass"] = m.nominal["mass"]
    out = []
    schedules: dict = {}
    for c in cases:
        o = dict(DEFAULTS)
        o.update({k: v for k, v in c.items() if k != "label"})
        o.update({k: v for k, v in (overrides or {}).items() if v is not None})
        if not (isinstance(o["duration_s"], (int, float)) and o["duration_s"] > 0):
            raise InputError(f"duration {o['duration_s']!r} s must be > 0")
        sched = None
        if o["flap_law"] == "schedule":
            key = (o["schedule_objective"], o["schedule_variable"])
            if key not in schedules:
                schedules[key] = optimal_schedule(m, base["altitude"], base["mass"],
                                                  objective=key[0], variable=key[1])
            sched = schedules[key]
        dt = float(o["dt_s"])
        st = LoopSettings(dt=dt, substeps=int(o["substeps"]), method=o["method"],
                          flap_law=o["flap_law"],
                          flap_on_at=float(o["flap_on_at_s"]),
                          flap_period=float(o["flap_period_s"]), coupling=bool(o["coupling"]),
                          speed_loop=bool(o["speed_loop"]),
                          altitude_loop=bool(o["altitude_loop"]), schedule=sched,
                          schedule_variable=o["schedule_variable"],
                          turbulence=o["turbulence"], jit=bool(jit),
                          record_every=max(1, int(round(record_dt / dt))))
        res = simulate(m, float(base["speed"]), float(base["altitude"]),
                       mass=float(base["mass"]), duration=float(o["duration_s"]),
                       flap0=float(base["flap_deg"]) * DEG_TO_RAD, settings=st,
                       speed_commands=[tuple(x) for x in o["speed_commands"]],
                       altitude_commands=[tuple(x) for x in o["altitude_commands"]],
                       seed=o["seed"])
        out.append((c.get("label", ""), res))
    return out

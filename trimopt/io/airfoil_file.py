"""Airfoil-with-flap model files (``kind = "airfoil_flap"``) and unsteady-load problem files.

A model file holds the geometry of a two-dimensional airfoil with a plain trailing-edge flap
(chord, pitch axis, hinge) and the speed of sound of its test section; a problem file
(``kind = "unsteady_loads"``) holds one study: the flow condition, the harmonic pitch and
flap motion (paper Eq. 32) with one or several phase shifts, the output sampling and an
optional scan over the phase shift.

Positions along the chord are fractions of the chord from the leading edge in the files and
Theodorsen's coordinates inside: pitch axis at ``a b`` and hinge at ``c b`` from midchord,
``a = 2 x_axis/c - 1``, ``c = 2 x_hinge/c - 1``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

from trimopt.errors import InputError, ModelFileError, ProblemFileError
from trimopt.io.schema import Param, check_keys, positive, read_toml, resolve_file, take_param, take_value

__all__ = [
    "MACH_LIMIT",
    "SCHEMA",
    "AirfoilFlapData",
    "LoadsProblem",
    "build_model",
    "check_mach",
    "load_loads_problem",
    "read_airfoil",
    "read_loads_problem",
]

# Above this free-stream Mach number the incompressible theory, even with the Prandtl-Glauert
# factor, is no longer defensible for a 12 %-thick section: NACA 0012's critical Mach number
# at zero lift is about 0.72-0.75, so shocks appear on the airfoil (see docs/unsteady.md).
MACH_LIMIT = 0.7


def _open_interval(v):
    return None if 0.0 < v < 1.0 else "must lie strictly inside the chord, 0 < x/c < 1"


def _finite(v):
    return None if math.isfinite(v) else "must be finite"


SCHEMA: dict[str, dict[str, Param]] = {
    "geometry": {
        "chord": Param("m", check=positive, doc="airfoil chord with the flap"),
        "pitch_axis_x_c": Param("-", check=_finite,
                                doc="pitch axis, fraction of the chord from the leading edge"),
        "hinge_x_c": Param("-", check=_open_interval,
                           doc="flap hinge, fraction of the chord from the leading edge"),
        "flap_length": Param("m", check=positive, required=False,
                             doc="flap length with its leading-edge radius (not used)"),
        "span": Param("m", check=positive, required=False, doc="model span (not used)"),
    },
    "flow": {
        "speed_of_sound": Param("m/s", check=positive, doc="speed of sound in the test section"),
    },
}


@dataclass(frozen=True)
class AirfoilFlapData:
    """Validated data of an ``airfoil_flap`` model file.

    Attributes
    ----------
    name, description : str
        From ``[model]``.
    chord : float
        Chord c in m.
    pitch_axis_x_c, hinge_x_c : float
        Pitch axis and hinge as fractions of the chord from the leading edge.
    speed_of_sound : float
        m/s; converts Mach numbers into speeds.
    source : str
        The file read.
    """

    name: str
    chord: float
    pitch_axis_x_c: float
    hinge_x_c: float
    speed_of_sound: float
    description: str = ""
    source: str = ""
    extra: dict = field(default_factory=dict)

    def __post_init__(self):
        if not (self.chord > 0 and math.isfinite(self.chord)):
            raise InputError(f"chord = {self.chord!r} m: must be > 0")
        if not 0.0 < self.hinge_x_c < 1.0:
            raise InputError(
                f"hinge_x_c = {self.hinge_x_c!r}: the hinge must lie strictly inside the chord "
                "(0 < x/c < 1)"
            )
        if not math.isfinite(self.pitch_axis_x_c):
            raise InputError(f"pitch_axis_x_c = {self.pitch_axis_x_c!r}: must be finite")
        if not (self.speed_of_sound > 0 and math.isfinite(self.speed_of_sound)):
            raise InputError(f"speed_of_sound = {self.speed_of_sound!r} m/s: must be > 0")

    @property
    def b(self) -> float:
        """Half chord in m."""
        return self.chord / 2

    @property
    def a(self) -> float:
        """Theodorsen's pitch-axis position (from midchord, in half chords)."""
        return 2 * self.pitch_axis_x_c - 1

    @property
    def c(self) -> float:
        """Theodorsen's hinge position (from midchord, in half chords)."""
        return 2 * self.hinge_x_c - 1


def read_airfoil(table: dict, path: str | Path, **_options) -> AirfoilFlapData:
    """Validate the table of an ``airfoil_flap`` model file.

    Raises
    ------
    ModelFileError
        Naming the file, the key, the value and the rule for any missing, misspelt,
        mis-united or out-of-range entry.
    """
    check_keys(table, ("model", "geometry", "flow"), file=path, where="")
    meta = table["model"]
    check_keys(meta, ("name", "kind", "description", "sources"), file=path, where="model")
    name = take_value(meta, "name", file=path, where="model")
    desc = take_value(meta, "description", file=path, where="model", required=False, default="")
    values = {}
    for sec, params in SCHEMA.items():
        tab = table.get(sec)
        if not isinstance(tab, dict):
            raise ModelFileError(f"{path}: missing section [{sec}] ({', '.join(params)})")
        check_keys(tab, tuple(params), file=path, where=sec)
        for key, spec in params.items():
            values[key] = take_param(tab, key, spec, file=path, where=sec)
    return AirfoilFlapData(
        name=name,
        chord=values["chord"],
        pitch_axis_x_c=values["pitch_axis_x_c"],
        hinge_x_c=values["hinge_x_c"],
        speed_of_sound=values["speed_of_sound"],
        description=desc,
        source=str(path),
        extra={k: values[k] for k in ("flap_length", "span") if values.get(k) is not None},
    )


def build_model(table: dict, path: str | Path, approximation: str = "table1", **_options):
    """Builder of the model registry (``trimopt.io.catalog.MODEL_KINDS["airfoil_flap"]``):
    the :class:`~trimopt.airfoil.unsteady.UnsteadyAirfoil` of the file."""
    from trimopt.airfoil.unsteady import build_unsteady_model

    return build_unsteady_model(read_airfoil(table, path), approximation)


def check_mach(mach: float, *, what: str = "Mach number") -> float:
    """Return ``mach`` if ``0 < mach <= MACH_LIMIT``, else raise :class:`InputError`."""
    if not (isinstance(mach, (int, float)) and math.isfinite(mach)) or mach <= 0:
        raise InputError(f"{what} = {mach!r}: must be > 0 (the flow speed is M times the "
                         "speed of sound)")
    if mach > MACH_LIMIT:
        raise InputError(
            f"{what} = {mach!r}: above M = {MACH_LIMIT} the incompressible theory with the "
            "Prandtl-Glauert factor is not defensible (NACA 0012 reaches its critical Mach "
            "number near 0.72); allowed 0 < M <= 0.7"
        )
    return float(mach)


# ----------------------------------------------------------------------------------------
# problem files
# ----------------------------------------------------------------------------------------


@dataclass
class LoadsProblem:
    """An unsteady-load study read from a problem file.

    Attributes
    ----------
    name, description, model : str
        Problem name, what it reproduces and the model file (name or path).
    mach : float
        Free-stream Mach number.
    prandtl_glauert : bool
        Whether loads are scaled by ``1/sqrt(1 - M^2)``.
    approximation : str
        ``"table1"``, ``"jones"`` or ``"exact"``.
    alpha0_deg, dalpha_deg, delta0_deg, ddelta_deg : float
        Mean and amplitude of pitch and flap angle (paper Eq. 32), deg.
    f_alpha, f_delta : float
        Frequencies of pitch and flap motion, Hz.
    phases_deg : list of float
        Phase shifts phi (paper Eq. 31) of the flap motion, one dual loop each.
    periods, samples_per_period : int
        Simulated periods of the pitch motion and samples per period written.
    figures : list of str
        The paper's figure numbers the loops correspond to (one per phase), may be empty.
    scan_phase_deg : tuple or None
        ``(start, stop, step)`` of a scan of CL max and min over the phase shift.
    """

    name: str
    model: str
    mach: float
    alpha0_deg: float
    dalpha_deg: float
    f_alpha: float
    delta0_deg: float
    ddelta_deg: float
    f_delta: float
    phases_deg: list[float]
    prandtl_glauert: bool = False
    approximation: str = "table1"
    periods: int = 6
    samples_per_period: int = 72
    figures: list[str] = field(default_factory=list)
    scan_phase_deg: tuple[float, float, float] | None = None
    description: str = ""
    source: str = ""


def _int(table, key, file, where, default, minimum=1):
    v = take_value(table, key, file=file, where=where, kind=int, required=False, default=default,
                   error=ProblemFileError)
    if v < minimum:
        raise ProblemFileError(f"{file}: {where}.{key} = {v!r} must be >= {minimum}")
    return v


def read_loads_problem(table: dict, path: str | Path) -> LoadsProblem:
    """Validate the table of a ``kind = "unsteady_loads"`` problem file.

    Raises
    ------
    ProblemFileError
        Naming the file, the key, the value and what is allowed.
    """
    E = ProblemFileError
    check_keys(table, ("problem", "conditions", "motion", "output", "scan"), file=path,
               where="", error=E)
    meta = table.get("problem")
    if not isinstance(meta, dict):
        raise E(f"{path}: missing section [problem] (name, kind, model, description)")
    check_keys(meta, ("name", "kind", "model", "description", "figures"), file=path,
               where="problem", error=E)
    take_value(meta, "kind", file=path, where="problem", choices=("unsteady_loads",), error=E)
    name = take_value(meta, "name", file=path, where="problem", error=E)
    model = take_value(meta, "model", file=path, where="problem", required=False,
                       default="naca0012_flap", error=E)
    desc = take_value(meta, "description", file=path, where="problem", required=False,
                      default="", error=E)

    def sec(key):
        tab = table.get(key, {})
        if not isinstance(tab, dict):
            raise E(f"{path}: [{key}] must be a table")
        return tab

    cond = sec("conditions")
    check_keys(cond, ("mach", "prandtl_glauert", "approximation"), file=path,
               where="conditions", error=E)
    mach = take_param(cond, "mach", Param("-"), file=path, where="conditions", error=E)
    try:
        check_mach(mach, what=f"{path}: conditions.mach")
    except InputError as exc:
        raise E(str(exc)) from None
    pg = take_value(cond, "prandtl_glauert", file=path, where="conditions", kind=bool,
                    required=False, default=False, error=E)
    approx = take_value(cond, "approximation", file=path, where="conditions",
                        choices=("table1", "jones", "exact"), required=False,
                        default="table1", error=E)

    mot = sec("motion")
    keys = ("alpha0_deg", "dalpha_deg", "f_alpha", "delta0_deg", "ddelta_deg", "f_delta",
            "phase_deg")
    check_keys(mot, keys, file=path, where="motion", error=E)
    deg = {k: take_value(mot, k, file=path, where="motion", kind=float, error=E)
           for k in ("alpha0_deg", "dalpha_deg", "delta0_deg", "ddelta_deg")}
    hz = Param("Hz", check=positive, doc="frequency")
    f_alpha = take_param(mot, "f_alpha", hz, file=path, where="motion", error=E)
    f_delta = take_param(mot, "f_delta", hz, file=path, where="motion", error=E)
    ph = mot.get("phase_deg")
    phases = ph if isinstance(ph, list) else [ph]
    if ph is None or not phases or not all(
        isinstance(p, (int, float)) and not isinstance(p, bool) and math.isfinite(p)
        for p in phases
    ):
        raise E(f"{path}: motion.phase_deg = {ph!r} must be a number or a non-empty list of "
                "numbers (deg)")
    figures = meta.get("figures", [])
    if not isinstance(figures, list) or not all(isinstance(f, str) for f in figures) or (
        figures and len(figures) != len(phases)
    ):
        raise E(f"{path}: problem.figures = {figures!r} must be a list of strings, one per "
                "phase in motion.phase_deg")

    out = sec("output")
    check_keys(out, ("periods", "samples_per_period"), file=path, where="output", error=E)
    periods = _int(out, "periods", path, "output", 6)
    spp = _int(out, "samples_per_period", path, "output", 72, minimum=2)

    scan = None
    if "scan" in table:
        sc = sec("scan")
        check_keys(sc, ("phase_deg",), file=path, where="scan", error=E)
        v = sc.get("phase_deg")
        if not (isinstance(v, list) and len(v) == 3
                and all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in v)
                and v[2] > 0 and v[1] >= v[0]):
            raise E(f"{path}: scan.phase_deg = {v!r} must be [start, stop, step] with "
                    "stop >= start and step > 0 (deg)")
        scan = (float(v[0]), float(v[1]), float(v[2]))

    return LoadsProblem(
        name=name, model=model, mach=mach, prandtl_glauert=pg, approximation=approx,
        f_alpha=f_alpha, f_delta=f_delta, phases_deg=[float(p) for p in phases],
        periods=periods, samples_per_period=spp, figures=list(figures),
        scan_phase_deg=scan, description=desc, source=str(path), **deg,
    )


def load_loads_problem(name_or_path: str | Path) -> LoadsProblem:
    """Read an embedded (``loads_fig12_14``) or any unsteady-load problem file."""
    path = resolve_file("problems", name_or_path, error=ProblemFileError)
    return read_loads_problem(read_toml(path, error=ProblemFileError), path)

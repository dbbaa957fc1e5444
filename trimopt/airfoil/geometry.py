"""The airfoil-with-flap data the unsteady model needs, and its flow-speed limits.

:class:`AirfoilFlapData` holds the chord, pitch axis and hinge of a two-dimensional airfoil
with a plain trailing-edge flap and the speed of sound of its test section. Positions are
fractions of the chord from the leading edge (as in the model files) and Theodorsen's
coordinates from midchord in half chords: pitch axis ``a = 2 x_axis/c - 1``, hinge
``c = 2 x_hinge/c - 1``. The model-file reader (:mod:`trimopt.io.airfoil_file`) builds this
object; the physics never reads files.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from trimopt.errors import InputError

__all__ = ["MACH_LIMIT", "AirfoilFlapData", "check_mach", "prandtl_glauert_factor"]

MACH_LIMIT = 0.7
"""Largest free-stream Mach number accepted.

Above it the incompressible theory, even with the Prandtl-Glauert factor, is no longer
defensible for a 12 %-thick section: NACA 0012's critical Mach number at zero lift is about
0.72-0.75, so shocks appear on the airfoil (see docs/unsteady.md)."""


@dataclass(frozen=True)
class AirfoilFlapData:
    """Geometry of an airfoil with a trailing-edge flap (an ``airfoil_flap`` model).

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
        The file read ('' when built in code).
    extra : dict
        Optional documentation-only values (``flap_length``, ``span``).
    """

    name: str
    chord: float
    pitch_axis_x_c: float
    hinge_x_c: float
    speed_of_sound: float
    description: str = ""
    source: str = ""
    extra: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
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


def check_mach(mach: float, *, what: str = "Mach number") -> float:
    """Return ``mach`` if ``0 < mach <= MACH_LIMIT``, else raise :class:`InputError`.

    Parameters
    ----------
    mach : float
        Free-stream Mach number.
    what : str
        How the message names the value (for example ``"file.toml: conditions.mach"``).

    Returns
    -------
    float
        ``mach`` as a float.

    Raises
    ------
    InputError
        For a non-finite, non-positive or too high Mach number.
    """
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


def prandtl_glauert_factor(mach: float) -> float:
    """The Prandtl-Glauert compressibility factor ``1/sqrt(1 - M^2)``.

    Parameters
    ----------
    mach : float
        Free-stream Mach number, ``0 < M <= MACH_LIMIT`` (checked).

    Returns
    -------
    float
        The factor multiplying every incompressible coefficient.
    """
    check_mach(mach)
    return 1.0 / math.sqrt(1.0 - mach**2)

"""The records of an imported JSBSim aircraft: what a built Model carries as its ``data``.

They live apart from the reader and the builders so that a Model loaded from the model
cache (:mod:`trimopt.io.jsbsim.model_cache`) needs only these classes, not the importer.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from xml.etree.ElementTree import Element

__all__ = ["JSBSimAircraft", "JSBSimData", "Thruster", "LB"]

LB = 0.45359237  # kg


@dataclass
class Thruster:
    """One engine's thruster: acting point (structural, in) and unit direction (body)."""

    engine: str
    kind: str
    location_in: tuple
    direction: tuple


@dataclass
class JSBSimAircraft:
    """The parsed content of an aircraft file that the longitudinal model needs."""

    name: str
    source: str
    metrics: dict
    aerorp_in: tuple
    mass_lb: float
    empty_lb: float
    cg_in: tuple
    iyy_slugft2: float
    inertia_notes: list
    thrusters: list
    aero: Element
    fcs: dict
    retractable_gear: bool
    augmented: bool
    notes: list = field(default_factory=list)
    root: Element | None = None
    fuel_lb: float = 0.0
    fuel_capacity_lb: float = 0.0
    ixx_slugft2: float = 0.0
    izz_slugft2: float = 0.0
    jxz_slugft2: float = 0.0
    lateral_notes: list = field(default_factory=list)


@dataclass
class JSBSimData:
    """What the model was built from, in the shape the solvers' guesses read.

    ``sections`` holds ``environment.g``, ``mass.mass_empty`` and a linear fit of the lift
    and a parabolic fit of the drag (``aero.CL0, CLa, CDmin, CLmind, osw``, ``geometry.S``)
    used only for starting guesses; ``aircraft`` is the parsed file; ``surface_maps`` holds
    the ``fcs/...-pos-norm`` the file uses as CasADi Functions of the inputs ``u``.
    """

    name: str
    source: str
    sections: dict
    AR: float
    aircraft: JSBSimAircraft
    used_properties: tuple = ()
    surface_maps: dict = field(default_factory=dict)
    notes: list = field(default_factory=list)
    options: dict = field(default_factory=dict)

    @property
    def fuel_contents(self) -> float:
        """kg of fuel in the tanks by default (part of the default mass)."""
        return self.aircraft.fuel_lb * LB

    @property
    def fuel_capacity(self) -> float:
        """kg of fuel the tanks hold."""
        return self.aircraft.fuel_capacity_lb * LB

    def has(self, section: str) -> bool:
        """Whether a model-file section exists (JSBSim models have no engine tables).

        Parameters
        ----------
        section : str
            Section name.

        Returns
        -------
        bool
        """
        return section in self.sections

    def bound(self, name: str) -> tuple[float, float]:
        """Not defined for imported models: their bounds live on the Model.

        Parameters
        ----------
        name : str
            Variable name.

        Returns
        -------
        tuple
            Never: raises KeyError.
        """
        raise KeyError(name)

"""The lateral-directional analysis of one trim point of a 6-DOF model.

:func:`analyse_lateral` linearises the lateral model ``[beta, p, r, phi]`` (``psi`` on
request) with the aileron and rudder, or the full 12-state model with every input, in
wind/body axes (body rates) or stability axes (``p, r`` rotated by the trim angle of
attack), identifies the lateral modes (:mod:`trimopt.linear.lateral_modes`; with the
full model also the short period and phugoid), judges them against MIL-F-8785C
(:mod:`trimopt.linear.lateral_handling`) and measures scaled controllability and
observability (:mod:`trimopt.linear.ctrb_obsv`). ``to_dict()`` is the JSON of
``trimopt linearize --lateral`` / ``--full``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from trimopt.errors import InputError
from trimopt.linear.ctrb_obsv import (ControllabilityReport, ObservabilityReport,
                                      controllability, observability, resolve_sensors)
from trimopt.linear.lateral_handling import LateralHandlingQualities, lateral_handling_qualities
from trimopt.linear.analysis import PointAnalysis
from trimopt.linear.lateral_modes import LATERAL_STATES, LateralModes, lateral_modes
from trimopt.linear.linearization import linearize
from trimopt.linear.linearization_result import Linearization
from trimopt.linear.modal import modal_analysis
from trimopt.model import Model
from trimopt.results import Summary, format_number

__all__ = ["LateralAnalysis", "analyse_lateral", "lateral_states", "linearize_lateral"]

_FULL = ("V", "alpha", "beta", "p", "q", "r", "phi", "theta", "psi", "h", "x", "y")


def lateral_states(psi: bool = False) -> tuple[str, ...]:
    """The states of the lateral model.

    Parameters
    ----------
    psi : bool
        Add the heading ``psi``.

    Returns
    -------
    tuple of str
        ``("beta", "p", "r", "phi")`` (+ ``"psi"``).
    """
    return ("beta", "p", "r", "phi") + (("psi",) if psi else ())


def _check_six_dof(model: Model) -> None:
    if not (isinstance(model, Model) and {"beta", "p", "r", "phi"} <= set(model.states)):
        name = getattr(model, "name", model)
        raise InputError(f"model {name!r} has no lateral states: load a 6-DOF model, e.g. "
                         f"load_model({name!r}, dynamics=\"six_dof\")")


def linearize_lateral(model: Model, point: Any, *, axes: str = "body", psi: bool = False,
                      full: bool = False, inputs: Sequence[str] | str | None = None,
                      outputs: Sequence[str] | str | None = None) -> Linearization:
    """The lateral (or full 12-state) linear model at a trim point, exact Jacobians.

    Parameters
    ----------
    model : Model
        A 6-DOF model.
    point : TrimResult
        A converged trim.
    axes : {"wind", "body", "stability"}
        ``wind`` and ``body`` give body-axis ``p, r`` (and ``u, w`` for the full model in
        body axes); ``stability`` the stability-axis ``p, r``.
    psi : bool
        Keep the heading ``psi`` in the lateral model.
    full : bool
        All 12 rigid-body states and every input instead.
    inputs, outputs : sequence of str or comma string, optional
        Default ``aileron, rudder`` (lateral) or every input (full); outputs the states.

    Returns
    -------
    Linearization
        A ``control.StateSpace`` with signal names.

    Examples
    --------
    >>> from trimopt import load_model, trim
    >>> m6 = load_model("aerosonde", dynamics="six_dof")
    >>> lin = linearize_lateral(m6, trim(m6, 25.0, 200.0, mass=11.0))
    >>> lin.states, lin.inputs
    (('beta', 'p', 'r', 'phi'), ('aileron', 'rudder'))
    """
    _check_six_dof(model)
    if full:
        states = [s for s in _FULL if s in model.states]
        if axes in ("body", "stability"):
            states = [{"V": "u", "alpha": "w"}.get(s, s) for s in states]
        ins = inputs
    else:
        states = list(lateral_states(psi))
        ins = inputs if inputs is not None else ("aileron", "rudder")
    return linearize(model, point, states=states, inputs=ins, outputs=outputs, axes=axes)


@dataclass
class LateralAnalysis(PointAnalysis):
    """Lateral linearisation, modes, MIL-F-8785C levels, controllability, observability.

    Attributes
    ----------
    linearization : Linearization
        The lateral (or full) linear model.
    modes : LateralModes
        The lateral modes.
    longitudinal_modes : list
        Short period and phugoid of the full model (empty for the lateral model).
    handling_qualities : LateralHandlingQualities
        MIL-F-8785C 3.3.1 levels.
    controllability : ControllabilityReport
        Scaled controllability.
    observability : ObservabilityReport
        Scaled observability from the sensor set.
    """

    linearization: Linearization
    modes: LateralModes
    longitudinal_modes: list
    handling_qualities: LateralHandlingQualities
    controllability: ControllabilityReport
    observability: ObservabilityReport

    def _title(self, point: dict) -> str:
        lin = self.linearization
        return (f"LateralAnalysis: {lin.model} at V = {format_number(point.get('V', 0.0))} "
                f"m/s, {lin.axes} axes")

    def _add_modes(self, s: Summary) -> None:
        self.modes.add_to(s)
        for m in self.longitudinal_modes:
            s.add(m.name, f"wn {format_number(m.wn)} rad/s, zeta {format_number(m.zeta)}")

    def _modes_payload(self) -> dict:
        return {"stable": bool(all(e.real < 0 for e in self.modes.eigenvalues)),
                "modes": self.modes.to_list() + [m.to_dict() for m in self.longitudinal_modes],
                "roll_spiral_coupled": self.modes.roll_spiral_coupled}


def analyse_lateral(model: Model, point: Any, *, axes: str = "body", psi: bool = False,
                    full: bool = False, inputs: Sequence[str] | str | None = None,
                    sensors: Sequence[str] | str | None = None,
                    category: str = "B") -> LateralAnalysis:
    """Linearise and analyse the lateral-directional dynamics at one trim point.

    Parameters
    ----------
    model : Model
        A 6-DOF model.
    point : TrimResult
        A converged trim.
    axes : {"wind", "body", "stability"}
        State coordinates (:func:`linearize_lateral`).
    psi : bool
        Keep the heading in the lateral model.
    full : bool
        Analyse the full 12-state model.
    inputs : sequence of str or comma string, optional
        Inputs (default aileron and rudder; every input for the full model).
    sensors : str or sequence of str, optional
        Sensor set for observability (default every state).
    category : {"A", "B", "C"}
        MIL-F-8785C flight-phase category.

    Returns
    -------
    LateralAnalysis
        Every part; ``to_dict()`` is the JSON of ``trimopt linearize --lateral``.

    Examples
    --------
    >>> from trimopt import load_model, trim
    >>> m = load_model("aerosonde", dynamics="six_dof")
    >>> res = analyse_lateral(m, trim(m, 25.0, 200.0, mass=11.0))
    >>> res.modes.names()
    ['dutch_roll', 'roll', 'spiral']
    """
    lin0 = linearize_lateral(model, point, axes=axes, psi=psi, full=full, inputs=inputs)
    label, sens = resolve_sensors(sensors, lin0.outputs, lin0.states)
    lin = lin0 if set(sens) <= set(lin0.outputs) else lin0
    V0 = float(lin.point["V"])
    modes = lateral_modes(lin.A, lin.states, V0)
    lon = []
    if full:
        ms = modal_analysis(lin)
        lon = [m for m in ms.modes if m.name in ("short_period", "phugoid")
               and sum(v**2 for k, v in m.shape.items() if k in LATERAL_STATES)
               < 0.5 * sum(v**2 for v in m.shape.values())]
    hq = lateral_handling_qualities(modes, category, getattr(model, "aircraft_class", "I"))
    ctrb = controllability(lin)
    obsv = observability(lin, list(sens))
    obsv.sensor_set = label
    return LateralAnalysis(linearization=lin, modes=modes, longitudinal_modes=lon,
                           handling_qualities=hq, controllability=ctrb, observability=obsv)

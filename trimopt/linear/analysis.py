"""The analysis pipeline: linearise -> modes -> handling qualities -> controllability.

:func:`analyse` linearises one trim point as asked (states, inputs, outputs, axes), then
analyses a second linearisation at the same point with the same states whose outputs add
what the sensors and the load factor per angle of attack (``n/alpha``) need: modes
(:func:`~trimopt.linear.modal.modal_analysis`), MIL-F-8785C levels
(:func:`~trimopt.linear.handling.handling_qualities`), scaled controllability and
observability (:mod:`trimopt.linear.ctrb_obsv`). The result keeps every piece as an
object and gives the JSON of ``trimopt linearize --json`` by ``to_dict()``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from trimopt.linear.ctrb_obsv import (ControllabilityReport, ObservabilityReport,
                                      controllability, observability, resolve_sensors)
from trimopt.linear.handling import HandlingQualities, handling_qualities, n_alpha_from
from trimopt.linear.coordinates import output_names
from trimopt.linear.linearization import linearize
from trimopt.linear.linearization_result import Linearization
from trimopt.linear.modal import ModeSet, modal_analysis
from trimopt.model import Model
from trimopt.results import RAD_TO_DEG, Result, Summary, combine_status, format_number

__all__ = ["LinearAnalysis", "PointAnalysis", "analyse"]


class PointAnalysis(Result):
    """What the analyses of one trim point share: a linearisation and the parts computed
    on it (modes, MIL-F-8785C levels, controllability, observability), one status, one
    message, one summary and the JSON of ``trimopt linearize`` around them.

    A subclass holds the fields ``linearization``, ``modes``, ``handling_qualities``,
    ``controllability`` and ``observability`` (:class:`LinearAnalysis`,
    :class:`~trimopt.linear.lateral_analysis.LateralAnalysis`).
    """

    def _parts(self) -> tuple:
        return (self.linearization, self.modes, self.handling_qualities,
                self.controllability, self.observability)

    @property
    def status(self) -> str:
        """The first part's status that is not ``"converged"`` (else ``"converged"``)."""
        return combine_status([p.status for p in self._parts()])

    @property
    def message(self) -> str:
        """The parts' messages, joined ('' when none has anything to say)."""
        return "; ".join(p.message for p in self._parts() if p.message)

    def _title(self, point: dict) -> str:
        raise NotImplementedError

    def _add_modes(self, s: Summary) -> None:
        self.modes.add_to(s)

    def _add_trim(self, s: Summary, point: dict) -> None:
        """Rows after the verdicts (the trim's angle of attack)."""

    def summary_table(self) -> Summary:
        """The point, the modes, the handling-quality levels, controllability, observability.

        Returns
        -------
        Summary
            What ``print(analysis)`` and ``trimopt linearize`` (text; ``--lateral``) show.
        """
        lin = self.linearization
        pt = getattr(lin, "point", {}) or {}
        s = Summary(self._title(pt))
        s.add("status", self.status)
        s.add("signals", f"states {', '.join(lin.states)}; inputs {', '.join(lin.inputs)}")
        self._add_modes(s)
        hq = self.handling_qualities
        lv = ", ".join(f"{r.name} {r.level}" for r in getattr(hq, "requirements", ()))
        s.add("handling (MIL-F-8785C)", f"Level {hq.level}" + (f" ({lv})" if lv else ""))
        c, o = self.controllability, self.observability
        s.add("controllable", f"{'yes' if c.controllable else 'no'} (rank {c.rank} of {c.n})")
        s.add("observable", f"{'yes' if o.observable else 'no'} from {o.sensor_set} "
                            f"(rank {o.rank} of {o.n})")
        self._add_trim(s, pt)
        return s.note(self.message)

    def _modes_payload(self) -> dict:
        return {"stable": self.modes.stable, "modes": self.modes.to_list()}

    def _payload(self) -> dict:
        # the keys of ``trimopt linearize --json``: the linearisation's, then the analyses
        d = self.linearization._payload()
        d.update(self._modes_payload())
        d.update({
            "handling_qualities": self.handling_qualities._payload(),
            "controllability": self.controllability._payload(),
            "observability": self.observability._payload(),
            "eigenvalues": [complex(e) for e in self.modes.eigenvalues],
            "status": self.status,
        })
        return d


@dataclass
class LinearAnalysis(PointAnalysis):
    """Linearisation, modes, handling qualities, controllability and observability of
    one trim point.

    ``status`` is the linearisation's (``"converged"`` at a converged trim), or the first
    part that is not converged; ``message`` joins the parts' messages (an uncontrollable
    system or an unidentified mode is said there, not in the status).

    Attributes
    ----------
    linearization : Linearization
        The linear model as asked for (a ``control.StateSpace``).
    analysis_model : Linearization
        Same point and states, outputs extended by the sensors and ``load_factor``: the
        model the other parts were computed on.
    modes : ModeSet
        Eigenvalues and identified modes.
    handling_qualities : HandlingQualities
        MIL-F-8785C Class I levels.
    controllability : ControllabilityReport
        Scaled controllability measures.
    observability : ObservabilityReport
        Scaled observability from the sensor set.
    """

    linearization: Linearization
    analysis_model: Linearization
    modes: ModeSet
    handling_qualities: HandlingQualities
    controllability: ControllabilityReport
    observability: ObservabilityReport

    @property
    def stable(self) -> bool:
        """Whether every eigenvalue has a negative real part."""
        return self.modes.stable

    def _title(self, point: dict) -> str:
        cond = (f" at V = {format_number(point['V'])} m/s, h = "
                f"{format_number(point.get('h', 0.0))} m" if "V" in point else "")
        return f"LinearAnalysis: {self.linearization.model}{cond}, {self.linearization.axes} axes"

    def _add_trim(self, s: Summary, point: dict) -> None:
        if "alpha" in point:
            s.add("alpha (trim)", point["alpha"] * RAD_TO_DEG, "deg")


def analyse(model: Model, point: Any, *, states: Sequence[str] | str | None = None,
            inputs: Sequence[str] | str | None = None,
            outputs: Sequence[str] | str | None = None,
            sensors: Sequence[str] | str | None = None, axes: str = "wind",
            category: str = "B") -> LinearAnalysis:
    """Linearise and analyse one trim point.

    Parameters
    ----------
    model : Model
        The aircraft model.
    point : TrimResult
        A converged trim point (see :func:`~trimopt.linear.linearization.linearize`).
    states, inputs, outputs : sequence of str or comma string, optional
        As for :func:`~trimopt.linear.linearization.linearize`.
    sensors : str or sequence of str, optional
        Sensor set for observability: a preset of
        :data:`~trimopt.linear.ctrb_obsv.SENSOR_SETS` or output names (default
        ``"all_states"``).
    axes : {"wind", "body", "stability"}
        State coordinates.
    category : {"A", "B", "C"}
        MIL-F-8785C flight-phase category.

    Returns
    -------
    LinearAnalysis
        Every part as an object; ``to_dict()`` is the JSON of ``trimopt linearize``.

    Raises
    ------
    InputError
        Unknown names, sensors or category.
    TrimError
        ``point`` is not a converged trim.

    Examples
    --------
    >>> from trimopt import load_model, trim
    >>> m = load_model("aerosonde")
    >>> res = analyse(m, trim(m, 30.0, 200.0, mass=11.0))
    >>> res.ok, res.modes.names()[:2], res.handling_qualities.category
    (True, ['short_period', 'phugoid'], 'B')
    """
    lin = linearize(model, point, states=states, inputs=inputs, outputs=outputs, axes=axes)
    # the analysis model also outputs what the sensors and n/alpha need
    available = output_names(model, axes)
    label, sens = resolve_sensors(sensors, available, lin.states)
    outs = list(lin.states) + [s for s in (*sens, "load_factor") if s not in lin.states]
    an = linearize(model, point, states=list(lin.states), inputs=inputs, axes=axes,
                   outputs=outs, residualize=lin.residualized)
    ms = modal_analysis(an)
    hq = handling_qualities(ms, n_alpha_from(an), category,
                            getattr(model, "aircraft_class", "I"))
    ctrb = controllability(an)
    obsv = observability(an, list(sens))
    obsv.sensor_set = label
    return LinearAnalysis(linearization=lin, analysis_model=an, modes=ms,
                          handling_qualities=hq, controllability=ctrb, observability=obsv)

"""What the report's section modules share: the :class:`Section` each returns.

A module of its own, below the section modules and :mod:`trimopt.report` alike, so that a
section imports it without importing the package that runs the sections (no cycle).
"""

from __future__ import annotations

from dataclasses import dataclass, field

__all__ = ["Section", "active_bounds_cell", "bound_caption"]


@dataclass
class Section:
    """One report section: a title, Markdown body and the figure files it wrote."""

    title: str
    markdown: str
    figures: list[str] = field(default_factory=list)
    seconds: float = 0.0


def bound_caption(on_bound: dict) -> str:
    """A figure caption naming the optima that sit on a bound (empty when none does).

    An optimum on a bound (the flap or elevator travel, an angle-of-attack limit) is set by
    that bound, not by the objective's minimum: its saving is bound relief, and a wider
    travel would change it. The caption says so next to the figure.

    Parameters
    ----------
    on_bound : dict
        Where (``"22 m/s"``, ``"flap free"``) -> the bounds active there: a list of
        ``"name:lower"``/``"name:upper"`` or a dict of them with the share of the time
        on each (:func:`trimopt.optimal.flap_benefit.active_bounds`).

    Returns
    -------
    str
        ``"*On a bound: 22 m/s: flap:upper; ... There the bound, not the objective's
        minimum, sets the result ...*"`` in Markdown, or ``""``.
    """
    from trimopt.results import format_number

    parts = []
    for where, act in on_bound.items():
        if isinstance(act, dict):
            names = [f"{n} ({format_number(100 * f)} % of the time)" for n, f in act.items()
                     if n.endswith((":upper", ":lower"))]
        else:
            names = [n for n in act if n.endswith((":upper", ":lower"))]
        if names:
            parts.append(f"{where}: {', '.join(names)}")
    if not parts:
        return ""
    return ("*On a bound: " + "; ".join(parts) + ". There the bound, not the objective's "
            "minimum, sets the result (a saving there is bound relief).*")


def active_bounds_cell(breakdown: dict) -> str:
    """A table cell naming the bounds each flap mode rides, and any bound relief.

    Parameters
    ----------
    breakdown : dict
        One saving breakdown with ``"active_bounds"`` (mode -> bound -> share of the time
        on it) and ``"bound_relief"`` (sentences), as the schedules, OCPs and closed-loop
        cases give (:func:`trimopt.optimal.flap_benefit.active_bounds`).

    Returns
    -------
    str
        For example ``"free: flap:upper 40 %; zero: none (bound relief: ...)"``.
    """
    from trimopt.results import format_number

    cell = "; ".join(f"{m}: " + (", ".join(f"{n} {format_number(100 * f)} %"
                                           for n, f in a.items()) or "none")
                     for m, a in breakdown["active_bounds"].items())
    if breakdown["bound_relief"]:
        cell += " (bound relief: " + "; ".join(breakdown["bound_relief"]) + ")"
    return cell

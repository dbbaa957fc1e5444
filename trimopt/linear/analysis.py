"""The analysis pipeline: linearise -> modes -> handling qualities -> controllability."""

from __future__ import annotations

__all__ = ["analyse"]


def analyse(model, point, *, states=None, inputs=None, outputs=None, sensors=None,
            axes="wind", category="B") -> dict:
    """Linearise and analyse one trim point; the JSON-ready result of the command."""
    from trimopt.linear.ctrb_obsv import controllability, observability, resolve_sensors
    from trimopt.linear.handling import handling_qualities, n_alpha_from
    from trimopt.linear.linearization import linearize, output_names
    from trimopt.linear.modal import modal_analysis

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
    d = lin.to_dict()
    d.update({
        "stable": ms.stable,
        "modes": ms.to_list(),
        "handling_qualities": hq.to_dict(),
        "controllability": ctrb.to_dict(),
        "observability": obsv.to_dict(),
    })
    d["eigenvalues"] = [{"re": float(e.real), "im": float(e.imag)} for e in ms.eigenvalues]
    return d

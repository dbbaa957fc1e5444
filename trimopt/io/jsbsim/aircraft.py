"""Reading a JSBSim aircraft file: metrics, mass balance, thrusters, FCS limits, aerodynamics.

Everything is kept in JSBSim's internal English units (ft, in, lb, slug ft^2, rad), converted
with JSBSim's own factors, so the equations repeat JSBSim's arithmetic; the model converts
to SI at its boundary. Locations are in the structural frame (x aft, y right, z up, inches).

Mass balance as ``FGMassBalance`` computes it: the empty weight at the empty CG, every point
mass, and every tank with its default contents (at its location, shifted toward the drain
location as JSBSim does, plus the tank's own ``0.4 m r^2`` inertia); the pitch inertia is the
file's ``iyy`` plus the parallel-axis terms about the resulting CG.

The 6-DOF model flies the aircraft's mirror-symmetric twin: every mass off the centre line
is taken as two halves at +-y (same weight, CG x and z, Ixx, Iyy, Izz and Ixz), so the
lateral CG offset and the products Ixy, Iyz vanish; ``ixx_slugft2``, ``izz_slugft2`` and
``jxz_slugft2`` are that twin's, as FGMassBalance sums them (the file's base tensor with
its ``negated_crossproduct_inertia`` convention, the parallel-axis terms
``m [y^2 + z^2, x^2 + z^2, x^2 + y^2]`` and ``-m x z`` of every mass in body axes, the
tanks' own inertia on the diagonal). ``jxz_slugft2`` is ``Jxz = -J[0, 2]`` of the body
tensor ``[[Ixx, 0, -Jxz], [0, Iyy, 0], [-Jxz, 0, Izz]]`` (Stevens & Lewis Eq. 1.7-21);
JSBSim's property ``inertia/ixz-slugs_ft2`` is ``J[0, 2]`` itself, so ``-Jxz``.
"""

from __future__ import annotations

import math
from pathlib import Path
from xml.etree.ElementTree import Element

from trimopt.errors import ModelFileError
from trimopt.io.jsbsim.functions import UnsupportedFeature
from trimopt.io.jsbsim.records import JSBSimAircraft, Thruster
from trimopt.io.jsbsim.safe_xml import number, parse_xml, probe_file, triplet

__all__ = ["JSBSimAircraft", "Thruster", "read_jsbsim_aircraft", "LB_TO_SLUG"]

LB_TO_SLUG = 1.0 / 32.174049  # JSBSim's lbtoslug
FCS_TAGS = ("summer", "pure_gain", "aerosurface_scale", "actuator", "kinematic", "switch",
            "fcs_function", "lag_filter", "lead_lag_filter", "washout_filter",
            "second_order_filter", "integrator", "scheduled_gain", "deadband", "pid",
            "linear_actuator", "distributor", "sensor")


def _loc(parent: Element, where: str, name: str | None = None) -> tuple:
    for el in parent.findall("location"):
        if name is None or el.get("name") == name:
            return triplet(el, f"{where}/location", "IN") if el.get("unit") else \
                _loc_default(el, where)
    raise ModelFileError(f"{where}: no location{' ' + name if name else ''}")


def _loc_default(el, where):
    # JSBSim requires a unit on locations; a missing one is taken as inches
    return tuple(number(el.find(n), f"{where}/{n}", default=0.0) if el.find(n) is not None
                 else 0.0 for n in "xyz")


def _struct_to_body(r_in, cg_in):
    """JSBSim's StructuralToBody: (r - cg) in ft with x and z negated."""
    d = [(a - b) / 12.0 for a, b in zip(r_in, cg_in)]
    return (-d[0], d[1], -d[2])


def _fcs_components(root: Element) -> dict:
    """``property written -> component element`` of every FCS/system component."""
    out = {}
    for sec in ("flight_control", "autopilot", "system"):
        for s in root.findall(sec):
            for el in s.iter():
                if el.tag not in FCS_TAGS:
                    continue
                name = (el.get("name") or "").strip()
                props = [o.text.strip() for o in el.findall("output") if o.text]
                if name:
                    pn = name if "/" in name else "fcs/" + name.lower().replace(" ", "-")
                    props.append(pn)
                for p in props:
                    out.setdefault(p, el)
    return out


def read_jsbsim_aircraft(path: str | Path) -> JSBSimAircraft:
    """Read an aircraft file.

    Parameters
    ----------
    path : str or Path
        The aircraft XML file (``<fdm_config>``).

    Returns
    -------
    JSBSimAircraft

    Raises
    ------
    ModelFileError
        If the file is unsafe, malformed, or lacks what a longitudinal model needs;
        :class:`~trimopt.io.jsbsim.functions.UnsupportedFeature` for JSBSim features the
        importer does not translate.
    """
    p = Path(path)
    root = parse_xml(p)
    src = str(p)
    if root.tag != "fdm_config":
        raise ModelFileError(f"{src}: root element is <{root.tag}>, not <fdm_config>")
    name = root.get("name") or p.stem
    met = root.find("metrics")
    if met is None:
        raise ModelFileError(f"{src}: no <metrics>")
    metrics = {
        "Sw": number(met.find("wingarea"), f"{src}: metrics/wingarea", "FT2"),
        "bw": number(met.find("wingspan"), f"{src}: metrics/wingspan", "FT"),
        "cbar": number(met.find("chord"), f"{src}: metrics/chord", "FT", default=0.0),
        "Sh": number(met.find("htailarea"), "metrics/htailarea", "FT2", default=0.0),
        "lh": number(met.find("htailarm"), "metrics/htailarm", "FT", default=0.0),
        "Sv": number(met.find("vtailarea"), "metrics/vtailarea", "FT2", default=0.0),
        "lv": number(met.find("vtailarm"), "metrics/vtailarm", "FT", default=0.0),
        "iw": number(met.find("wing_incidence"), "metrics/wing_incidence", "RAD",
                     default=0.0),
    }
    aerorp = _loc(met, f"{src}: metrics", "AERORP")

    # ---- mass balance (FGMassBalance) ------------------------------------------------
    mb = root.find("mass_balance")
    if mb is None:
        raise ModelFileError(f"{src}: no <mass_balance>")
    w = f"{src}: mass_balance"
    empty = number(mb.find("emptywt"), f"{w}/emptywt", "LBS")
    cg_e = _loc(mb, w, "CG")
    iyy = number(mb.find("iyy"), f"{w}/iyy", "SLUG*FT2", default=0.0)
    ixx = number(mb.find("ixx"), f"{w}/ixx", "SLUG*FT2", default=0.0)
    izz = number(mb.find("izz"), f"{w}/izz", "SLUG*FT2", default=0.0)
    notes = []
    lat_notes = []
    base = {}
    for k in ("ixy", "iyz", "ixz"):
        v = number(mb.find(k), f"{w}/{k}", "SLUG*FT2", default=0.0)
        base[k] = v
        if v != 0.0:
            notes.append(f"product of inertia {k} = {v:g} slug ft^2 dropped")
            if k != "ixz":
                lat_notes.append(f"product of inertia {k} = {v:g} slug ft^2 dropped (the "
                                 "mirror-symmetric twin)")
    # FGMassBalance's ReadInertiaMatrix: the body tensor's [0, 2] entry is ixz when the
    # file gives negated cross products (the default), -ixz when it says it does not
    negated = (mb.get("negated_crossproduct_inertia") or "true").strip() != "false"
    j13 = base["ixz"] if negated else -base["ixz"]
    items = [(empty, cg_e, 0.0)]  # (weight lb, location in, own Iyy slug ft^2)
    for pm in mb.findall("pointmass"):
        pw = f"{w}/pointmass {pm.get('name', '')}"
        if pm.find("form") is not None:
            raise UnsupportedFeature(f"{src}: pointmass {pm.get('name', '')}: <form> "
                                     "(shaped point masses) is not supported",
                                     feature="pointmass form")
        items.append((number(pm.find("weight"), f"{pw}/weight", "LBS"), _loc(pm, pw), 0.0))
    prop = root.find("propulsion")
    thrusters = []
    augmented = False
    fuel_lb = fuel_cap_lb = 0.0
    if prop is not None:
        for i, tk in enumerate(prop.findall("tank")):
            tw = f"{src}: propulsion/tank {i}"
            cap = number(tk.find("capacity"), f"{tw}/capacity", "LBS", default=0.0)
            cont = number(tk.find("contents"), f"{tw}/contents", "LBS", default=0.0)
            for what, val in (("capacity", cap), ("contents", cont)):
                if not (math.isfinite(val) and val >= 0.0):
                    raise ModelFileError(f"{tw}/{what} = {val!r} lb: must be a finite "
                                         "mass >= 0")
            if (tk.get("type") or "FUEL").upper() == "FUEL":
                fuel_lb += cont
                fuel_cap_lb += cap
            if cont <= 0.0:
                continue
            if tk.find("grain_config") is not None:
                raise UnsupportedFeature(f"{src}: tank {i}: solid-propellant grain is not "
                                         "supported", feature="grain_config")
            loc = _loc(tk, tw)
            drain = tk.find("drain_location")
            if drain is not None and cap > 0:
                d = triplet(drain, f"{tw}/drain_location", "IN")
                loc = tuple(dd + cont / cap * (ll - dd) for ll, dd in zip(loc, d))
            radius_in = number(tk.find("radius"), f"{tw}/radius", "IN", default=0.0)
            factor = number(tk.find("inertia_factor"), f"{tw}/inertia_factor", default=1.0)
            own = cont * LB_TO_SLUG * factor * 0.4 * radius_in ** 2 / 144.0
            items.append((cont, loc, own))
        for i, eng in enumerate(prop.findall("engine")):
            th = eng.find("thruster")
            ew = f"{src}: propulsion/engine {i} ({eng.get('file', '')})"
            if th is None:
                raise ModelFileError(f"{ew}: no <thruster>")
            tloc = _loc(th, ew) if th.find("location") is not None else None
            if tloc is None:
                raise ModelFileError(f"{ew}: thruster without a location")
            pt = th.find("pointing")
            if pt is not None:
                d = triplet(pt, f"{ew}/pointing", "RAD")
                direction = (d[0], d[1], d[2])
            else:
                o = th.find("orient")
                _, p_, y_ = triplet(o, f"{ew}/orient", "RAD", ("roll", "pitch", "yaw")) \
                    if o is not None else (0.0, 0.0, 0.0)
                direction = (math.cos(p_) * math.cos(y_), math.cos(p_) * math.sin(y_),
                             -math.sin(p_))
            thrusters.append(Thruster(engine=eng.get("file", f"engine {i}"),
                                      kind=th.get("file", ""), location_in=tloc,
                                      direction=direction))
            augmented = augmented or _engine_augmented(p, eng.get("file", ""))
    total = sum(it[0] for it in items)
    cg = tuple(sum(it[0] * it[1][k] for it in items) / total for k in range(3))
    # Iyy about the CG: base + parallel-axis terms (x and z offsets, body ft)
    Iyy = iyy
    Ixx, Izz = ixx, izz
    for wt, loc, own in items:
        bx, _, bz = _struct_to_body(loc, cg)
        by = loc[1] / 12.0  # from the centre line: the mirror-symmetric twin
        m_sl = wt * LB_TO_SLUG
        Iyy += m_sl * (bx * bx + bz * bz) + own
        Ixx += m_sl * (by * by + bz * bz) + own
        Izz += m_sl * (bx * bx + by * by) + own
        j13 -= m_sl * bx * bz  # GetPointmassInertia: xz = -m x z
    if abs(cg[1]) > 1e-9:
        notes.append(f"lateral CG offset y = {cg[1]:g} in dropped")
        lat_notes.append(f"lateral CG offset y = {cg[1]:g} in dropped (the "
                         "mirror-symmetric twin: every off-centre mass split into halves "
                         "at +-y)")
    for _, loc, _ in items[1:]:
        if loc[1] != 0.0:
            notes.append("point masses / tanks off the centre line: their products of "
                         "inertia Ixy, Iyz are dropped")
            lat_notes.append("point masses / tanks off the centre line: their products "
                             "of inertia Ixy, Iyz are dropped (the mirror-symmetric twin "
                             "keeps their Ixx, Izz)")
            break
    gr = root.find("ground_reactions")
    retract = False
    if gr is not None:
        for c in gr.findall("contact"):
            r = c.find("retractable")
            if r is not None and (r.text or "").strip() not in ("0", "", "false"):
                retract = True
    aero = root.find("aerodynamics")
    if aero is None:
        raise ModelFileError(f"{src}: no <aerodynamics> section")
    if aero.get("file"):
        raise UnsupportedFeature(f"{src}: aerodynamics in a separate file "
                                 f"({aero.get('file')}) is not supported",
                                 feature="aerodynamics file=")
    return JSBSimAircraft(name=name, source=src, metrics=metrics, aerorp_in=aerorp,
                          mass_lb=total, empty_lb=empty, cg_in=cg, iyy_slugft2=Iyy,
                          inertia_notes=notes, thrusters=thrusters, aero=aero,
                          fcs=_fcs_components(root), retractable_gear=retract,
                          augmented=augmented, root=root, fuel_lb=fuel_lb,
                          fuel_capacity_lb=max(fuel_cap_lb, fuel_lb),
                          ixx_slugft2=Ixx, izz_slugft2=Izz, jxz_slugft2=-j13,
                          lateral_notes=lat_notes)


def _engine_augmented(aircraft_file: Path, engine: str) -> bool:
    """Whether the engine file declares an afterburner (``<augmented>1``)."""
    if not engine:
        return False
    for cand in (aircraft_file.parent / "Engines" / f"{engine}.xml",
                 aircraft_file.parent.parent.parent / "engine" / f"{engine}.xml"):
        if probe_file(cand):
            try:
                root = parse_xml(cand)
            except ModelFileError:
                return False
            a = root.find("augmented")
            return a is not None and (a.text or "").strip() == "1"
    return False

"""The longitudinal :class:`~trimopt.model.Model` of a JSBSim aircraft file.

States ``V, alpha, q, theta, h, x`` (SI), inputs ``elevator`` (= ``fcs/elevator-pos-rad``),
``flap`` (rad; ``fcs/flap-pos-deg`` = flap in degrees) and ``thrust`` (N, total, shared
equally by the engines, each along its thruster's axis at its location), parameters
``mass`` (kg; CG and Iyy held when it is changed) and ``gear`` (``gear/gear-pos-norm``).

Inside ``f`` the arithmetic is JSBSim's, in its English units: the aerodynamic functions in
lbf and lbf ft, the US 1976 atmosphere indexed by geopotential altitude, qbar from the true
airspeed, forces transferred from the aerodynamic reference point to the CG, and the body
equations on a flat non-rotating Earth with constant g = 9.80665 m/s^2::

    du/dt = (X_aero + X_T)/m - q w - g sin(theta)
    dw/dt = (Z_aero + Z_T)/m + q u + g cos(theta)
    dq/dt = (M_aero + (r_rp x F_aero)_y + sum (r_i x T_i)_y) / Iyy
    dV/dt = (u du/dt + w dw/dt)/V,   dalpha/dt = (u dw/dt - w du/dt)/V^2

in symmetric flight (beta, p, r, ailerons, rudder zero, so side force, roll and yaw drop
out). ``aero/alphadot-rad_sec`` enters the aerodynamic functions; the equation for
``dalpha/dt`` is solved for it exactly (in closed form when it is affine in alpha-dot, which
it is whenever the lift is linear in alpha-dot, else by Newton steps to round-off).
``aero/cl-squared`` is the square of the current lift coefficient (JSBSim takes it from the
previous frame; at steady states the two agree).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import casadi as ca
import numpy as np

from trimopt.results import DEG_TO_RAD
from trimopt.errors import InputError, ModelFileError
from trimopt.io.jsbsim.aircraft import LB_TO_SLUG, JSBSimAircraft, read_jsbsim_aircraft
from trimopt.io.jsbsim.functions import FunctionCompiler, UnsupportedFeature
from trimopt.io.jsbsim.records import LB, JSBSimData
from trimopt.model import Model
from trimopt.physics.us1976 import us1976_english

__all__ = ["jsbsim_model", "JSBSimData", "aircraft_class_of", "FT", "LBF", "LB"]

FT = 0.3048  # m
LBF = 4.4482216152605  # N
PSF = LBF / FT**2  # Pa
G_SI = 9.80665
G_FPS2 = G_SI / FT
SLUGFT2 = 1.3558179483314004  # kg m^2 per slug ft^2

_ZERO_SURFACES = ("aileron", "rudder", "speedbrake", "spoiler")


def aircraft_class_of(mass_kg: float, augmented: bool) -> str:
    """MIL-F-8785C class from the default mass and an afterburner.

    Class IV (high manoeuvrability) if an engine has an afterburner; else Class I up to
    5,670 kg (12,500 lb), Class III from 45,000 kg, Class II between.

    Parameters
    ----------
    mass_kg : float
        Default mass.
    augmented : bool
        Whether an engine has an afterburner.

    Returns
    -------
    str
        ``"I"``, ``"II"``, ``"III"`` or ``"IV"``.
    """
    if augmented:
        return "IV"
    if mass_kg <= 5670.0:
        return "I"
    if mass_kg >= 45000.0:
        return "III"
    return "II"


def _axes(aero, src):
    """``(force system, moment frame, {axis: [function elements]})``."""
    axes = {}
    force = None
    mframe = "BODY"
    for ax in aero.findall("axis"):
        n = (ax.get("name") or "").strip().upper()
        frame = (ax.get("frame") or "").strip().upper()
        axes.setdefault(n, []).extend(ax.findall("function"))
        if n in ("LIFT", "DRAG"):
            sys_ = "wind"
        elif n in ("X", "Z"):
            sys_ = {"": "body", "BODY": "body", "STABILITY": "wind", "WIND": "wind"}.get(frame)
            if sys_ is None:
                raise ModelFileError(f"{src}: axis {n}: unknown frame {frame!r}")
        elif n in ("AXIAL", "NORMAL"):
            sys_ = "axial"
        elif n == "PITCH":
            mframe = frame or "BODY"
            continue
        elif n in ("SIDE", "Y", "ROLL", "YAW"):
            continue
        else:
            raise ModelFileError(f"{src}: unknown aerodynamic axis {n!r}")
        if force is None:
            force = sys_
        elif force != sys_:
            raise UnsupportedFeature(f"{src}: mixed aerodynamic axis systems ({n}) are not "
                                     "supported", feature=f"axis {n}")
    return force or "wind", mframe, axes


def _writes(ac: JSBSimAircraft, prop: str) -> bool:
    """Whether a component of the file's FCS (or systems) writes ``prop``."""
    return ac.fcs.get(prop) is not None


def _component_limits(ac: JSBSimAircraft, prop: str):
    """Limits on ``prop`` from the FCS chain writing it (clipto, aerosurface ranges)."""
    lo, hi = -math.inf, math.inf
    seen = set()
    el = ac.fcs.get(prop)
    while el is not None and id(el) not in seen:
        seen.add(id(el))
        clip = el.find("clipto")
        if clip is not None:
            try:
                lo = max(lo, float(clip.find("min").text))
                hi = min(hi, float(clip.find("max").text))
            except (AttributeError, TypeError, ValueError):
                pass
        if el.tag == "aerosurface_scale":
            rng = el.find("range")
            g = el.find("gain")
            try:
                gain = float(g.text) if g is not None else 1.0
                a, b = float(rng.find("min").text) * gain, float(rng.find("max").text) * gain
                lo, hi = max(lo, min(a, b)), min(hi, max(a, b))
            except (AttributeError, TypeError, ValueError):
                pass
        if el.tag == "kinematic":
            pos = [float(s.find("position").text) for s in el.iter("setting")
                   if s.find("position") is not None]
            if pos:
                lo, hi = max(lo, min(pos)), min(hi, max(pos))
        inp = el.find("input")
        nxt = (inp.text or "").strip().lstrip("-") if inp is not None else ""
        el = ac.fcs.get(nxt)
    return lo, hi


def _norm_map(ac: JSBSimAircraft, norm_prop: str, pos_props: tuple[str, ...], pos_expr,
              src: str):
    """Expression of a ``...-pos-norm`` property from the FCS component that writes it from
    a position property (aerosurface_scale, zero-centred or not; pure_gain)."""
    el = ac.fcs.get(norm_prop)
    if el is None:
        return None
    inp = el.find("input")
    name = (inp.text or "").strip() if inp is not None else ""
    sign = -1.0 if name.startswith("-") else 1.0
    name = name.lstrip("-").strip()
    if name not in pos_props:
        return None
    x = sign * pos_expr[name]
    gain_el = el.find("gain")
    gain = float(gain_el.text) if gain_el is not None else 1.0
    if el.tag == "pure_gain":
        return gain * x
    if el.tag == "aerosurface_scale":
        dom, rng = el.find("domain"), el.find("range")
        in_min, in_max = -1.0, 1.0
        if dom is not None and dom.find("min") is not None and dom.find("max") is not None:
            in_min, in_max = float(dom.find("min").text), float(dom.find("max").text)
        out_min, out_max = float(rng.find("min").text), float(rng.find("max").text)
        zc = el.find("zero_centered")
        if zc is not None and (zc.text or "").strip() in ("0", "false"):
            out = out_min + (x - in_min) / (in_max - in_min) * (out_max - out_min)
        else:
            out = ca.if_else(x > 0, x / in_max * out_max, ca.if_else(x < 0, x / in_min *
                                                                        out_min, 0.0))
        clip = el.find("clipto")
        if clip is not None:
            out = ca.fmin(ca.fmax(out, float(clip.find("min").text)),
                          float(clip.find("max").text))
        return gain * out
    return None


@dataclass
class _Flight:
    """The symbols of the model and the flight quantities JSBSim's functions read (English
    units inside: ft, lbf, slug), in the wind-axes state of the Model."""

    X: ca.SX
    U: ca.SX
    P: ca.SX
    ad: ca.SX  # alpha-dot, solved for at the end (_solve_alphadot)
    clsq: ca.SX  # aero/cl-squared, replaced by the lift coefficient squared
    elevator_norm_input: bool
    Vf: ca.SX = field(init=False)
    hf: ca.SX = field(init=False)
    u_: ca.SX = field(init=False)
    w_: ca.SX = field(init=False)
    qbar: ca.SX = field(init=False)
    flap_deg: ca.SX = field(init=False)
    de_rad: ca.SX | float = field(init=False)

    def __post_init__(self):
        X, U = self.X, self.U
        self.V, self.alpha, self.q, self.theta, self.h = X[0], X[1], X[2], X[3], X[4]
        self.de, self.df, self.thrust = U[0], U[1], U[2]
        self.mass, self.gear_p = self.P[0], self.P[1]
        self.Vf, self.hf = self.V / FT, self.h / FT
        self.Tr, self.pr, self.rho, self.asound, self.nu = us1976_english(self.hf)
        self.u_, self.w_ = self.Vf * ca.cos(self.alpha), self.Vf * ca.sin(self.alpha)
        self.qbar = 0.5 * self.rho * self.Vf**2
        self.flap_deg = self.df / DEG_TO_RAD
        self.de_rad = 0.0 if self.elevator_norm_input else self.de


def _elevator_norm_input(ac: JSBSimAircraft) -> bool:
    """Whether the input ``elevator`` is ``fcs/elevator-pos-norm`` (see below)."""
    # JSBSim's FCS sets each of fcs/elevator-pos-rad and fcs/elevator-pos-norm only where a
    # component writes it; an unwritten one stays 0 (FGFCS::SetDePos sets one form only).
    # A file whose FCS writes the elevator only as the normalised position (T38) is flown
    # by that position: the input `elevator` is then fcs/elevator-pos-norm (unit "-") and
    # the radian properties are JSBSim's 0.
    return (_writes(ac, "fcs/elevator-pos-norm")
            and not _writes(ac, "fcs/elevator-pos-rad")
            and not _writes(ac, "fcs/elevator-pos-deg"))


def _reference_point(ac: JSBSimAircraft) -> tuple[float, float, float]:
    """The aerodynamic reference point from the CG in body axes (ft, x forward, z down)."""
    cg_in = ac.cg_in
    return (-(ac.aerorp_in[0] - cg_in[0]) / 12.0, 0.0, -(ac.aerorp_in[2] - cg_in[2]) / 12.0)


def _properties(ac: JSBSimAircraft, fl: _Flight, rp_b: tuple) -> tuple[dict, dict]:
    """The JSBSim properties the model defines, and the surface positions the
    normalised-position maps are written in."""
    met = ac.metrics
    Sw, bw, cbar = met["Sw"], met["bw"], met["cbar"]
    alpha, q, theta, de, df, de_rad = fl.alpha, fl.q, fl.theta, fl.de, fl.df, fl.de_rad
    Vf, hf, qbar, flap_deg, u_, w_ = fl.Vf, fl.hf, fl.qbar, fl.flap_deg, fl.u_, fl.w_
    ad, rho, asound = fl.ad, fl.rho, fl.asound
    # h_b-mac: (CG height - down component of the RP offset in the local frame) / span
    rp_down = -rp_b[0] * ca.sin(theta) + rp_b[2] * ca.cos(theta)
    props = {
        "aero/qbar-psf": qbar, "aero/qbar-area": qbar * Sw,
        "metrics/Sw-sqft": Sw, "metrics/cbarw-ft": cbar, "metrics/bw-ft": bw,
        "metrics/Sh-sqft": met["Sh"], "metrics/lh-ft": met["lh"], "metrics/Sv-sqft": met["Sv"],
        "metrics/lv-ft": met["lv"], "metrics/iw-rad": met["iw"],
        "metrics/iw-deg": met["iw"] / DEG_TO_RAD,
        "aero/alpha-rad": alpha, "aero/alpha-deg": alpha / DEG_TO_RAD,
        "aero/alpha-wing-rad": alpha + met["iw"],
        "aero/mag-alpha-rad": ca.fabs(alpha), "aero/mag-alpha-deg": ca.fabs(alpha) / DEG_TO_RAD,
        "aero/beta-rad": 0.0, "aero/beta-deg": 0.0, "aero/mag-beta-rad": 0.0,
        "aero/mag-beta-deg": 0.0, "aero/betadot-rad_sec": 0.0, "aero/betadot-deg_sec": 0.0,
        "aero/ci2vel": cbar / (2 * Vf), "aero/bi2vel": bw / (2 * Vf),
        "velocities/p-aero-rad_sec": 0.0, "velocities/r-aero-rad_sec": 0.0,
        "velocities/p-rad_sec": 0.0, "velocities/r-rad_sec": 0.0,
        "velocities/q-aero-rad_sec": q, "velocities/q-rad_sec": q,
        "velocities/u-aero-fps": u_, "velocities/w-aero-fps": w_, "velocities/v-aero-fps": 0.0,
        "velocities/u-fps": u_, "velocities/w-fps": w_, "velocities/v-fps": 0.0,
        "velocities/vt-fps": Vf, "velocities/mach": Vf / asound,
        "velocities/ve-kts": ca.sqrt(2 * qbar / 0.0023768907688269184) / 1.6878098571,
        "aero/alphadot-rad_sec": ad, "aero/alphadot-deg_sec": ad / DEG_TO_RAD,
        "fcs/elevator-pos-rad": de_rad, "fcs/elevator-pos-deg": de_rad / DEG_TO_RAD,
        "fcs/mag-elevator-pos-rad": ca.fabs(de_rad),
        "fcs/flap-pos-deg": flap_deg, "fcs/flap-pos-rad": df,
        "gear/gear-pos-norm": fl.gear_p,
        "atmosphere/rho-slugs_ft3": rho, "atmosphere/T-R": fl.Tr, "atmosphere/P-psf": fl.pr,
        "atmosphere/a-fps": asound,
        "aero/cl-squared": fl.clsq,
        "aero/h_b-mac-ft": (hf - rp_down) / bw, "aero/h_b-cg-ft": hf / bw,
        "aero/Re": Vf * cbar / fl.nu,
        "aero/stall-hyst-norm": 0.0,
        "position/h-sl-ft": hf, "position/h-agl-ft": hf,
        "attitude/pitch-rad": theta, "attitude/theta-rad": theta, "attitude/roll-rad": 0.0,
        "attitude/phi-rad": 0.0,
        "flight-path/gamma-rad": theta - alpha,
        "inertia/weight-lbs": fl.mass / LB,
    }
    pos = {"fcs/elevator-pos-rad": de, "fcs/elevator-pos-deg": de / DEG_TO_RAD,
           "fcs/flap-pos-deg": flap_deg, "fcs/flap-pos-rad": df}
    if fl.elevator_norm_input:
        props["fcs/elevator-pos-norm"] = de
    return props, pos


def _resolver(ac: JSBSimAircraft, fl: _Flight, props: dict, pos: dict, bind: dict,
              notes: list, flap_full_deg: float):
    """``resolve(property)``: a bound constant, a defined property, a normalised surface
    position (mapped from the FCS, or stated), a zero lateral surface, else KeyError."""
    src = ac.source

    def resolve(prop: str):
        if prop in bind:
            return bind[prop]
        if prop in props:
            return props[prop]
        if prop == "fcs/elevator-pos-norm":
            e = _norm_map(ac, prop, ("fcs/elevator-pos-rad", "fcs/elevator-pos-deg"), pos, src)
            if e is None and not _writes(ac, prop):
                # nothing writes it: JSBSim reads 0 there, and so does the model (stated)
                note = ("fcs/elevator-pos-norm = 0: no FCS component of the file writes it "
                        "(JSBSim leaves it at 0)")
                if note not in notes:
                    notes.append(note)
                return 0.0
            if e is None:
                raise UnsupportedFeature(
                    f"{src}: property fcs/elevator-pos-norm: the FCS writes it from a "
                    "command, not from fcs/elevator-pos-rad", feature=prop)
            return e
        if prop == "fcs/flap-pos-norm":
            e = _norm_map(ac, prop, ("fcs/flap-pos-deg", "fcs/flap-pos-rad"), pos, src)
            if e is None:
                note = (f"fcs/flap-pos-norm = flap / {flap_full_deg:g} deg (the file gives "
                        "no degree map)")
                if note not in notes:
                    notes.append(note)
                return fl.flap_deg / flap_full_deg
            return e
        if prop.startswith("fcs/") and "pos" in prop and any(s in prop for s in _ZERO_SURFACES):
            return 0.0
        raise KeyError(prop)

    return resolve


def _function_compiler(ac: JSBSimAircraft, axes: dict, resolve, table_smoothing: float):
    """The compiler of the file's ``<function>`` trees (named functions resolvable)."""
    defined = {f.get("name"): f for f in ac.aero.findall("function") if f.get("name")}
    for fl in axes.values():
        for f in fl:
            if f.get("name"):
                defined.setdefault(f.get("name"), f)
    if not (math.isfinite(table_smoothing) and 0.0 <= table_smoothing <= 0.5):
        raise InputError(f"table_smoothing = {table_smoothing!r}: must lie in [0, 0.5] "
                         "(a fraction of the table segments; 0 keeps JSBSim's tables)")
    return FunctionCompiler(ac.source, resolve, defined, smoothing=table_smoothing)


def _axis_summer(axes: dict, comp) -> Callable[[list, bool], ca.SX]:
    """``axis_sum(names, at_cg)``: the sum of the functions of the named axes that act at
    the CG (``at_cg``) or at the aerodynamic reference point (the longitudinal and the
    6-DOF importer's)."""

    def axis_sum(names, at_cg: bool):
        tot = ca.SX(0.0)
        for n in names:
            for f in axes.get(n, []):
                if (f.get("apply_at_cg") == "true") == at_cg:
                    tot = tot + comp.function(f)
        return tot

    return axis_sum


def _reference_point_shift(ac: JSBSimAircraft, comp):
    """The aft shift (ft) of the aerodynamic reference point (``aero_ref_pt_shift_x``
    times the chord), 0 when the file has none."""
    shift = ac.aero.find("aero_ref_pt_shift_x")
    if shift is not None and shift.find("function") is not None:
        return comp.function(shift.find("function")) * ac.metrics["cbar"]
    return 0.0


def _refuse_clsq_lift(src: str, L_tot: ca.SX, clsq: ca.SX) -> None:
    """Refuse a lift that reads ``aero/cl-squared`` (an implicit loop)."""
    if ca.depends_on(L_tot, clsq):
        raise UnsupportedFeature(f"{src}: the lift depends on aero/cl-squared (an "
                                 "implicit loop) which is not supported",
                                 feature="aero/cl-squared")


def _require_elevator(src: str, comp) -> None:
    """Refuse an aircraft whose functions read no elevator (not an airplane with pitch
    control)."""
    if not any(k.startswith("fcs/elevator") or k == "fcs/mag-elevator-pos-rad"
               for k in comp.used):
        raise UnsupportedFeature(f"{src}: no elevator (fcs/elevator-pos-rad) in the pitch "
                                 "or force functions: not a fixed-wing airplane with pitch "
                                 "control", feature="no elevator")


def _model_functions(src: str, X: ca.SX, U: ca.SX, P: ca.SX, xdot: ca.SX,
                     outs: dict) -> tuple[ca.Function, ca.Function]:
    """The Model's ``f`` and ``g``, refused when a symbol was left free."""
    f = ca.Function("f", [X, U, P], [xdot], ["x", "u", "p"], ["xdot"])
    g = ca.Function("g", [X, U, P], [ca.vertcat(*outs.values())], ["x", "u", "p"], ["y"])
    for fn in (f, g):
        if fn.has_free():
            raise ModelFileError(f"{src}: internal error: free symbols "
                                 f"{fn.get_free()} in the equations")
    return f, g


def _input_notes(notes: list, elevator_norm_input: bool, table_smoothing: float) -> None:
    """Append the notes on a normalised elevator input and on smoothed tables."""
    if elevator_norm_input:
        notes.append("the FCS writes the elevator only as fcs/elevator-pos-norm (nothing "
                     "writes fcs/elevator-pos-rad, which JSBSim leaves at 0): the input "
                     "elevator is that normalised position (unit -)")
    if table_smoothing > 0:
        notes.append(f"alpha-table kinks rounded over {table_smoothing:g} of their segments "
                     "(table_smoothing): equal to JSBSim only away from the breakpoints")


def _in_model_order(values: dict, names) -> dict:
    """``values`` with the keys ``names`` (states, inputs, parameters) first, in that
    order, and the others after them in their own order."""
    return {k: values[k] for k in dict.fromkeys([*names, *values]) if k in values}


def _constants(ac: JSBSimAircraft, comp, inertia: dict | None = None) -> dict:
    """The Model's constants (SI): masses, ``Iyy`` (and ``inertia``, kg m^2), the
    structural CG, the engines, the span and whether ground effect is read."""
    cg_in = ac.cg_in
    return {"g": G_SI, "mass_empty": ac.empty_lb * LB, "mass_default": ac.mass_lb * LB,
            "Iyy": ac.iyy_slugft2 * SLUGFT2, **(inertia or {}),
            "x_cg_structural_m": cg_in[0] * 0.0254,
            "z_cg_structural_m": cg_in[2] * 0.0254, "n_engines": float(len(ac.thrusters)),
            "CLdf": 0.0, "Cmdf": 0.0, "span_m": ac.metrics["bw"] * FT,
            # 1 when the aerodynamics read the height above ground (ground effect)
            "ground_effect": float(any(p in comp.used for p in (
                "aero/h_b-mac-ft", "aero/h_b-cg-ft", "position/h-agl-ft")))}


def _aerodynamics(ac: JSBSimAircraft, fl: _Flight, comp, force_sys: str, axes: dict,
                  rp_b: tuple) -> tuple:
    """Aerodynamic forces on the body (lbf; x forward, z down), the pitching moment about
    the CG (lbf ft; transferred from the reference point), the lift and drag (lbf), and
    ``cos(alpha), sin(alpha)``."""
    alpha = fl.alpha
    axis_sum = _axis_summer(axes, comp)
    ca_, sa_ = ca.cos(alpha), ca.sin(alpha)

    def body(at_cg):
        """Body forces (x forward, z down) and the wind-axes lift and drag, lbf."""
        if force_sys == "wind":
            L = axis_sum(["LIFT"], at_cg) if "LIFT" in axes else -axis_sum(["Z"], at_cg)
            D = axis_sum(["DRAG"], at_cg) if "DRAG" in axes else -axis_sum(["X"], at_cg)
            return -D * ca_ + L * sa_, -D * sa_ - L * ca_, L, D
        if force_sys == "body":
            fx, fz = axis_sum(["X"], at_cg), axis_sum(["Z"], at_cg)
        else:
            fx, fz = -axis_sum(["AXIAL"], at_cg), -axis_sum(["NORMAL"], at_cg)
        return fx, fz, fx * sa_ - fz * ca_, -fx * ca_ - fz * sa_

    Fx, Fz, L1, D1 = body(False)
    Fx0, Fz0, L0, D0 = body(True)
    M_mrc = axis_sum(["PITCH"], False)
    dx_rp = _reference_point_shift(ac, comp)
    rx, rz = rp_b[0] - dx_rp, rp_b[2]
    M_aero = M_mrc + rz * Fx - rx * Fz
    FxA, FzA = Fx + Fx0, Fz + Fz0
    L_tot, D_tot = L1 + L0, D1 + D0
    _refuse_clsq_lift(ac.source, L_tot, fl.clsq)
    return FxA, FzA, M_aero, L_tot, D_tot, ca_, sa_


def _thrust(ac: JSBSimAircraft, fl: _Flight) -> tuple:
    """Thrust forces (lbf) and moment about the CG (lbf ft), the total shared equally by
    the engines, each along its thruster's axis at its location."""
    n_eng = len(ac.thrusters)
    cg_in = ac.cg_in
    T_lbf = fl.thrust / LBF
    FxT = FzT = MT = ca.SX(0.0)
    for t in ac.thrusters:
        r = (-(t.location_in[0] - cg_in[0]) / 12.0, 0.0, -(t.location_in[2] - cg_in[2]) / 12.0)
        fx, fz = T_lbf / n_eng * t.direction[0], T_lbf / n_eng * t.direction[2]
        FxT, FzT = FxT + fx, FzT + fz
        MT = MT + r[2] * fx - r[0] * fz
    return FxT, FzT, MT


def _solve_alphadot(G: ca.SX, ad: ca.SX) -> tuple:
    """``alpha_dot = G(alpha_dot)`` solved exactly: in closed form when G is affine in
    alpha-dot, else by Newton steps from the affine solution (to round-off)."""
    method = "none"
    if ca.depends_on(G, ad):
        G1 = ca.jacobian(G, ad)
        G0 = ca.substitute(G, ad, 0.0)
        if not ca.depends_on(G1, ad):
            ad_sol = G0 / (1 - ca.substitute(G1, ad, 0.0))
            method = "closed form"
        else:
            ad_sol = G0 / (1 - ca.substitute(G1, ad, 0.0))
            for _ in range(5):
                ad_sol = ad_sol - (ad_sol - ca.substitute(G, ad, ad_sol)) / \
                    (1 - ca.substitute(G1, ad, ad_sol))
            method = "newton"
    else:
        ad_sol = G
    return ad_sol, method


def _surface_limits(ac: JSBSimAircraft, elevator_norm_input: bool, flap_full_deg: float,
                    notes: list) -> tuple:
    """Elevator, flap (rad, or the normalised elevator) and alpha bounds from the FCS and
    ``<alphalimits>``; a limit the file does not give is assumed and noted."""
    src = ac.source
    if elevator_norm_input:
        e_lo, e_hi = _component_limits(ac, "fcs/elevator-pos-norm")
        if not (math.isfinite(e_lo) and math.isfinite(e_hi)):
            e_lo, e_hi = -1.0, 1.0
            notes.append("elevator-pos-norm limits not found in the FCS: -1..1 assumed")
    else:
        e_lo, e_hi = _component_limits(ac, "fcs/elevator-pos-rad")
    if not (math.isfinite(e_lo) and math.isfinite(e_hi)):
        e_lo, e_hi = -30 * DEG_TO_RAD, 30 * DEG_TO_RAD
        notes.append("elevator limits not found in the FCS: +-30 deg assumed")
    f_lo, f_hi = _component_limits(ac, "fcs/flap-pos-deg")
    if math.isfinite(f_hi):
        flap_b = (max(f_lo, 0.0) * DEG_TO_RAD if math.isfinite(f_lo) else 0.0, f_hi * DEG_TO_RAD)
    else:
        n_lo, n_hi = _component_limits(ac, "fcs/flap-pos-norm")
        flap_b = (0.0, (n_hi if math.isfinite(n_hi) else 1.0) * flap_full_deg * DEG_TO_RAD)
    al = ac.aero.find("alphalimits")
    a_b = (-30 * DEG_TO_RAD, 30 * DEG_TO_RAD)
    if al is not None:
        from trimopt.io.jsbsim.safe_xml import number
        unit = al.get("unit") or "RAD"
        k = DEG_TO_RAD if unit.upper() == "DEG_TO_RAD" else 1.0
        a_b = (number(al.find("min"), f"{src}: alphalimits/min") * k,
               number(al.find("max"), f"{src}: alphalimits/max") * k)
    return (e_lo, e_hi), flap_b, a_b


def _units(elevator_norm_input: bool) -> dict:
    """Units of the states, inputs, parameters and outputs."""
    return {"V": "m/s", "alpha": "rad", "q": "rad/s", "theta": "rad", "h": "m", "x": "m",
            "elevator": "-" if elevator_norm_input else "rad", "flap": "rad",
            "thrust": "N", "mass": "kg", "gear": "-",
            "CL": "-", "CD": "-", "Cm": "-", "Cm_cg": "-", "L_D": "-", "lift": "N",
            "drag": "N",
            "fuel_flow": "kg/s", "load_factor": "-", "gamma": "rad", "mach": "-",
            "qbar": "Pa", "rho": "kg/m^3", "alpha_dot": "rad/s"}


def _surface_maps(comp, resolve, U: ca.SX, names) -> dict:
    """Functions of the inputs giving the normalised surface positions ``names`` that the
    file uses."""
    maps = {}
    for k in names:
        if k in comp.used:
            e = resolve(k)
            maps[k] = ca.Function(k.replace("/", "_").replace("-", "_"), [U],
                                  [ca.SX(e)] if isinstance(e, float) else [e])
    return maps


@dataclass
class _Dynamics:
    """The body equations of :func:`_body_equations`: ``xdot`` and the forces and moment
    the outputs read, before ``final`` substitutes ``aero/cl-squared`` and alpha-dot."""

    xdot: ca.SX
    final: Callable[[ca.SX], ca.SX]
    ad_sol: ca.SX
    method: str
    L_tot: ca.SX
    D_tot: ca.SX
    M_total: ca.SX  # aerodynamic + thrust pitching moment about the CG, lbf ft
    FxT: ca.SX
    FzT: ca.SX
    ca_: ca.SX
    sa_: ca.SX


def _body_equations(ac: JSBSimAircraft, fl: _Flight, comp, force_sys: str, axes: dict,
                    rp_b: tuple) -> _Dynamics:
    """The aerodynamic forces and moment, the thrust, and the body equations in the
    Model's states, with ``aero/cl-squared`` and alpha-dot solved for."""
    src = ac.source
    FxA, FzA, M_aero, L_tot, D_tot, ca_, sa_ = _aerodynamics(ac, fl, comp, force_sys, axes,
                                                             rp_b)
    clsq_e = (L_tot / (fl.qbar * ac.metrics["Sw"])) ** 2
    FxT, FzT, MT = _thrust(ac, fl)
    q, theta, u_, w_, Vf = fl.q, fl.theta, fl.u_, fl.w_, fl.Vf
    m_slug = fl.mass / LB * LB_TO_SLUG
    udot = (FxA + FxT) / m_slug - q * w_ - G_FPS2 * ca.sin(theta)
    wdot = (FzA + FzT) / m_slug + q * u_ + G_FPS2 * ca.cos(theta)
    qdot = (M_aero + MT) / ac.iyy_slugft2
    adot_e = (u_ * wdot - w_ * udot) / Vf**2

    def sub_clsq(e):
        return ca.substitute(e, fl.clsq, clsq_e)

    ad_sol, method = _solve_alphadot(sub_clsq(adot_e), fl.ad)

    def final(e):
        return ca.substitute(sub_clsq(e), fl.ad, ad_sol)

    _require_elevator(src, comp)
    udot_f, wdot_f, qdot_f = final(udot), final(wdot), final(qdot)
    Vdot = (u_ * udot_f + w_ * wdot_f) / Vf * FT
    gamma = theta - fl.alpha
    xdot = ca.vertcat(Vdot, ad_sol, qdot_f, q, fl.V * ca.sin(gamma), fl.V * ca.cos(gamma))
    return _Dynamics(xdot=xdot, final=final, ad_sol=ad_sol, method=method, L_tot=L_tot,
                     D_tot=D_tot, M_total=M_aero + MT, FxT=FxT, FzT=FzT, ca_=ca_, sa_=sa_)


def _outputs(ac: JSBSimAircraft, fl: _Flight, dyn: _Dynamics) -> dict:
    """The Model's outputs (SI; the coefficients from JSBSim's forces and moment)."""
    Sw, cbar = ac.metrics["Sw"], ac.metrics["cbar"]
    final, mass = dyn.final, fl.mass
    qS = fl.qbar * Sw
    L_N, D_N = final(dyn.L_tot) * LBF, final(dyn.D_tot) * LBF
    Tperp = (dyn.FxT * dyn.sa_ - dyn.FzT * dyn.ca_) * LBF
    M = final(dyn.M_total)
    outs = {
        "CL": final(dyn.L_tot) / qS, "CD": final(dyn.D_tot) / qS,
        "Cm": M / (qS * cbar) if cbar > 0 else M / qS,
        "L_D": final(dyn.L_tot) / final(dyn.D_tot), "lift": L_N, "drag": D_N,
        "thrust": fl.thrust, "fuel_flow": ca.SX(0.0),
        "load_factor": (L_N + Tperp) / (mass * G_SI), "gamma": fl.theta - fl.alpha,
        "mach": fl.Vf / fl.asound, "qbar": fl.qbar * PSF,
        "rho": fl.rho * 515.3788183931961, "alpha_dot": dyn.ad_sol, "mass": mass,
    }
    # the pitching moment about the CG with the thrust moment, as the AeroSim models'
    # Cm_cg (here Cm is that moment already)
    outs["Cm_cg"] = outs["Cm"]
    return outs


def _bounds_and_nominal(ac: JSBSimAircraft, fl: _Flight, flap_full_deg: float,
                        gear: float | None, notes: list) -> tuple[dict, dict, float]:
    """The Model's bounds and nominal values, and the nominal (sea-level, CL = 0.5) speed."""
    m_kg = ac.mass_lb * LB
    elevator_b, flap_b, a_b = _surface_limits(ac, fl.elevator_norm_input, flap_full_deg,
                                              notes)
    gear_default = (0.0 if ac.retractable_gear else 1.0) if gear is None else float(gear)
    bounds = {"elevator": elevator_b, "flap": flap_b,
              "thrust": (0.0, math.inf) if ac.thrusters else (0.0, 0.0),
              "alpha": a_b, "V": (1.0, 1500.0), "mass": (ac.empty_lb * LB, 1.5 * m_kg),
              "gear": (0.0, 1.0)}
    rho0 = 0.0023768907688269184 * 515.3788183931961
    S_m2 = ac.metrics["Sw"] * FT**2
    V_nom = math.sqrt(2 * m_kg * G_SI / (rho0 * S_m2 * 0.5))
    nominal = {"V": V_nom, "alpha": 0.05, "q": 0.1, "theta": 0.05, "h": 1000.0, "x": 1000.0,
               "elevator": 0.05, "flap": 0.1, "thrust": 0.1 * m_kg * G_SI, "mass": m_kg,
               "gear": gear_default}
    return bounds, nominal, V_nom


def jsbsim_model(path: str | Path, *, bind: dict | None = None, gear: float | None = None,
                 flap_full_deg: float = 40.0, aircraft_class: str | None = None,
                 name: str | None = None, table_smoothing: float = 0.0) -> Model:
    """Build the longitudinal Model of a JSBSim aircraft file.

    The steps: read the file (:func:`_axes`); the symbols and flight quantities
    (:class:`_Flight`); the properties JSBSim's functions read (:func:`_properties`) and
    their resolver (:func:`_resolver`, :func:`_function_compiler`); the body equations
    (:func:`_body_equations`: the aerodynamic forces and moment, :func:`_aerodynamics`,
    the thrust, :func:`_thrust`, alpha-dot solved for, :func:`_solve_alphadot`); the
    outputs (:func:`_outputs`); the bounds and nominal values
    (:func:`_bounds_and_nominal`); the Model.

    Parameters
    ----------
    path : str or Path
        The aircraft XML file.
    bind : dict, optional
        ``property -> constant`` for properties the importer does not model (otherwise such
        a property is refused, naming the file, the function and the property).
    gear : float, optional
        Default of the ``gear`` parameter (``gear/gear-pos-norm``): 1 for fixed gear, 0
        (retracted) when the file has retractable gear.
    flap_full_deg : float
        Flap angle (deg) taken for ``fcs/flap-pos-norm`` = 1 when the file gives the flap
        only as a normalised position (no ``fcs/flap-pos-deg`` map).
    aircraft_class : str, optional
        MIL-F-8785C class (``"I"`` ... ``"IV"``); default from :func:`aircraft_class_of`.
    name : str, optional
        Model name (default ``jsbsim:<file stem>``).
    table_smoothing : float
        0 (default): the tables are JSBSim's, piecewise linear. ``> 0``: every interior
        kink along the angle of attack (``aero/alpha-rad``, ``-deg``) is rounded over
        that fraction of its adjacent segments
        (:func:`~trimopt.io.jsbsim.functions.interp1_clamped`), for optimisers that stall
        on kinks; the model then equals JSBSim's only away from the breakpoints (stated
        in ``model.data.notes``).

    Returns
    -------
    Model
        ``options["aircraft_class"]`` holds the class, ``options["table_smoothing"]``
        the smoothing it was built with.

    Raises
    ------
    ModelFileError
        If the file is unsafe or malformed; ``UnsupportedFeature`` (a ModelFileError) for
        the first JSBSim feature that is not translated.
    """
    # ---- the file ----------------------------------------------------------------------
    ac = read_jsbsim_aircraft(path)
    src = ac.source
    bind = {k: float(v) for k, v in (bind or {}).items()}
    Sw, bw = ac.metrics["Sw"], ac.metrics["bw"]
    force_sys, mframe, axes = _axes(ac.aero, src)
    if "PITCH" not in axes:
        raise UnsupportedFeature(f"{src}: no PITCH axis in the aerodynamics",
                                 feature="axis PITCH")

    # ---- symbols, flight quantities, properties ------------------------------------------
    elevator_norm_input = _elevator_norm_input(ac)
    fl = _Flight(X=ca.SX.sym("x", 6), U=ca.SX.sym("u", 3), P=ca.SX.sym("p", 2),
                 ad=ca.SX.sym("alphadot"), clsq=ca.SX.sym("clsq"),
                 elevator_norm_input=elevator_norm_input)
    X, U, P = fl.X, fl.U, fl.P
    rp_b = _reference_point(ac)
    props, pos = _properties(ac, fl, rp_b)
    notes = list(ac.inertia_notes)
    _input_notes(notes, elevator_norm_input, table_smoothing)
    resolve = _resolver(ac, fl, props, pos, bind, notes, flap_full_deg)
    comp = _function_compiler(ac, axes, resolve, table_smoothing)

    # ---- forces, moments and the body equations, alpha-dot solved for ---------------------
    dyn = _body_equations(ac, fl, comp, force_sys, axes, rp_b)

    # ---- outputs and the Functions -----------------------------------------------------------
    outs = _outputs(ac, fl, dyn)
    f, g = _model_functions(src, X, U, P, dyn.xdot, outs)

    # ---- bounds, nominal values, the Model -------------------------------------------------
    bounds, nominal, V_nom = _bounds_and_nominal(ac, fl, flap_full_deg, gear, notes)
    m_kg, S_m2 = ac.mass_lb * LB, Sw * FT**2
    cls = aircraft_class or aircraft_class_of(m_kg, ac.augmented)
    model_name = name or f"jsbsim:{ac.name}"
    data = JSBSimData(name=model_name, source=src, sections={}, AR=bw**2 / Sw, aircraft=ac,
                      surface_maps=_surface_maps(comp, resolve, U, (
                          "fcs/elevator-pos-norm", "fcs/flap-pos-norm")),
                      used_properties=tuple(sorted(comp.used)), notes=notes,
                      options={"propulsion": "thrust", "drag": "jsbsim"})
    constants = _constants(ac, comp)
    kinks = ("elevator",) if "fcs/mag-elevator-pos-rad" in comp.used else ()
    model = Model(name=model_name, states=("V", "alpha", "q", "theta", "h", "x"),
                  inputs=("elevator", "flap", "thrust"), params=("mass", "gear"),
                  outputs=tuple(outs), f=f, g=g, units=_units(elevator_norm_input),
                  bounds=bounds, nominal=nominal, data=data,
                  options={"propulsion": "thrust", "drag": "jsbsim", "format": "jsbsim",
                           "aircraft_class": cls, "alphadot_solution": dyn.method,
                           "table_smoothing": float(table_smoothing)},
                  constants=constants, kinks=kinks, source=src)
    data.sections = _guess_sections(model, m_kg, S_m2, V_nom)
    return model


def _guess_sections(model: Model, m_kg: float, S_m2: float, V_nom: float) -> dict:
    """Linear lift and parabolic drag fits at sea level, for the trim solvers' guesses
    (in symmetric flight, level at alpha = theta, for the longitudinal and the 6-DOF
    model alike)."""
    pv = np.array([model.nominal[n] for n in model.params], dtype=float)
    pv[model.params.index("mass")] = m_kg
    iV, ia, ith = (model.states.index(n) for n in ("V", "alpha", "theta"))
    CL, CD = [], []
    for a in (0.0, 0.04, 0.08):
        x = np.zeros(len(model.states))
        x[iV], x[ia], x[ith] = V_nom, a, a
        y = model.y(x, np.zeros(len(model.inputs)), pv)
        CL.append(y[model.outputs.index("CL")])
        CD.append(y[model.outputs.index("CD")])
    CLa = (CL[1] - CL[0]) / 0.04
    if not (np.isfinite(CLa) and CLa > 0.5):
        CLa = 5.0
    CL0 = CL[0] if np.isfinite(CL[0]) else 0.2
    k = (CD[2] - CD[0]) / max(CL[2] ** 2 - CL[0] ** 2, 1e-6)
    k = k if np.isfinite(k) and k > 0 else 0.05
    AR = model.data.AR
    return {"environment": {"g": G_SI}, "mass": {"mass_empty": model.constants["mass_empty"]},
            "aero": {"CL0": float(CL0), "CLa": float(CLa),
                     "CDmin": float(max(CD[0] - k * CL[0] ** 2, 0.005)) if np.isfinite(CD[0])
                     else 0.03, "CLmind": 0.0, "osw": float(1.0 / (math.pi * AR * k))},
            "geometry": {"S": S_m2}}

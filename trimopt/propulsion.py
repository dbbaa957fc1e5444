"""AeroSim's propeller and two-stroke piston engine as smooth CasADi interpolants.

- propeller: J = V/(n D), T = rho n^2 D^4 CT(J), P = rho n^3 D^5 CP(J), n in rev/s;
- engine: MAP = MAP_min + throttle (p_static - MAP_min); shaft power
  P = Power(rpm, MAP) sqrt(T_sl/T_static); fuel flow FuelFlow(rpm, MAP);
- shaft: (J_eng + J_prop) d(omega)/dt = (P_engine - P_prop)/omega.

Tables are interpolated with cubic B-splines (CasADi ``interpolant(..., "bspline")``), so
trim and optimal control see continuous derivatives. Sources: AeroSim ``aerosondecfg.m``
(S1) and the structure of its engine block as re-implemented in S1b; see
``../shared/data/aerosonde.md`` and ``docs/model.md``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import casadi as ca
import numpy as np

__all__ = ["PropulsionTables", "propulsion_tables", "propeller", "piston_engine", "shaft_accel"]


@dataclass(frozen=True)
class PropulsionTables:
    """CasADi interpolants of the propeller and engine tables (SI outputs)."""

    CT: ca.Function  # CT(J)
    CP: ca.Function  # CP(J)
    power: ca.Function  # W at (rpm, MAP kPa), sea-level table conditions
    fuel_flow: ca.Function  # kg/s at (rpm, MAP kPa)
    D: float
    J_total: float
    p_sl: float
    T_sl: float
    map_min_kPa: float
    rpm_range: tuple[float, float]
    map_range: tuple[float, float]


def propulsion_tables(prop: dict, eng: dict) -> PropulsionTables:
    """Build the interpolants from the ``[propeller]`` and ``[engine]`` sections."""
    J = np.asarray(prop["J"], float)
    ct = ca.interpolant("CT", "bspline", [J], np.asarray(prop["CT"], float))
    cp = ca.interpolant("CP", "bspline", [J], np.asarray(prop["CP"], float))
    rpm = np.asarray(eng["rpm"], float)
    mp = np.asarray(eng["map"], float)
    # CasADi grids take the first axis fastest: flatten column-major (rows rpm, cols MAP).
    power = ca.interpolant("power", "bspline", [rpm, mp],
                           np.asarray(eng["power"], float).ravel(order="F"))
    fuel = ca.interpolant("fuel_flow", "bspline", [rpm, mp],
                          np.asarray(eng["fuel_flow"], float).ravel(order="F") / 3.6e6)
    return PropulsionTables(ct, cp, power, fuel, prop["D"], prop["J_prop"] + eng["J_eng"],
                            eng["p_sl"], eng["T_sl"], eng["map_min"],
                            (float(rpm[0]), float(rpm[-1])), (float(mp[0]), float(mp[-1])))


def propeller(tab: PropulsionTables, V, omega, rho):
    """Thrust (N) and absorbed power (W) at airspeed V, shaft speed omega (rad/s)."""
    n = omega / (2 * math.pi)
    J = V / (n * tab.D)
    T = rho * n**2 * tab.D**4 * tab.CT(J)
    P = rho * n**3 * tab.D**5 * tab.CP(J)
    return T, P


def piston_engine(tab: PropulsionTables, omega, throttle, p_static, T_static):
    """Shaft power (W), fuel flow (kg/s), rpm and manifold pressure (kPa)."""
    rpm = omega * 60 / (2 * math.pi)
    map_kPa = tab.map_min_kPa + throttle * (p_static / 1000 - tab.map_min_kPa)
    P = tab.power(ca.vertcat(rpm, map_kPa)) * (tab.T_sl / T_static) ** 0.5
    fuel = tab.fuel_flow(ca.vertcat(rpm, map_kPa))
    return P, fuel, rpm, map_kPa


def shaft_accel(tab: PropulsionTables, omega, P_engine, P_prop):
    """d(omega)/dt from the power balance on the engine-propeller shaft."""
    return (P_engine - P_prop) / (omega * tab.J_total)

"""AeroSim's propeller and two-stroke piston engine as smooth CasADi interpolants.

- propeller: J = V/(n D), T = rho n^2 D^4 CT(J), P = rho n^3 D^5 CP(J), n in rev/s;
- engine: MAP = MAP_min + throttle (p_static - MAP_min); shaft power
  P = Power(rpm, MAP) sqrt(T_sl/T_static); fuel flow FuelFlow(rpm, MAP);
- shaft: (J_eng + J_prop) d(omega)/dt = (P_engine - P_prop)/omega.

Tables are interpolated with cubic splines written as plain expressions
(:mod:`trimopt.physics.interpolation`), so trim and optimal control see continuous first
and second derivatives, and the whole model stays one expandable, compilable SX graph. Sources:
AeroSim ``aerosondecfg.m`` (S1) and the structure of its engine block as re-implemented
in S1b; see the Sources section of ``docs/model.md``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from trimopt.physics.interpolation import Spline1D, Spline2D
from trimopt.physics.numeric import Scalar

__all__ = ["PropulsionTables", "piston_engine", "propeller", "propulsion_tables", "shaft_accel"]


@dataclass(frozen=True)
class PropulsionTables:
    """CasADi interpolants of the propeller and engine tables (SI outputs)."""

    CT: Spline1D  # CT(J)
    CP: Spline1D  # CP(J)
    power: Spline2D  # W at (rpm, MAP kPa), sea-level table conditions
    fuel_flow: Spline2D  # kg/s at (rpm, MAP kPa)
    D: float
    J_total: float
    p_sl: float
    T_sl: float
    map_min_kPa: float
    rpm_range: tuple[float, float]
    map_range: tuple[float, float]


def propulsion_tables(prop: dict, eng: dict) -> PropulsionTables:
    """Build the interpolants from the ``[propeller]`` and ``[engine]`` sections.

    Parameters
    ----------
    prop : dict
        The model file's ``[propeller]`` section (``J``, ``CT``, ``CP``, ``D``, ``J_prop``).
    eng : dict
        The ``[engine]`` section (``rpm``, ``map``, ``power``, ``fuel_flow`` in g/h).

    Returns
    -------
    PropulsionTables
        Spline interpolants and constants, SI outputs.
    """
    J = np.asarray(prop["J"], float)
    ct = Spline1D(J, prop["CT"])
    cp = Spline1D(J, prop["CP"])
    rpm = np.asarray(eng["rpm"], float)
    mp = np.asarray(eng["map"], float)
    power = Spline2D(rpm, mp, eng["power"])  # rows rpm, columns MAP
    fuel = Spline2D(rpm, mp, np.asarray(eng["fuel_flow"], float) / 3.6e6)
    return PropulsionTables(ct, cp, power, fuel, prop["D"], prop["J_prop"] + eng["J_eng"],
                            eng["p_sl"], eng["T_sl"], eng["map_min"],
                            (float(rpm[0]), float(rpm[-1])), (float(mp[0]), float(mp[-1])))


def propeller(tab: PropulsionTables, V: Scalar, omega: Scalar,
              rho: Scalar) -> tuple[Scalar, Scalar]:
    """Thrust and absorbed power of the propeller.

    Parameters
    ----------
    tab : PropulsionTables
        The interpolants (:func:`propulsion_tables`).
    V, omega, rho : float or casadi.SX/MX
        Airspeed (m/s), shaft speed (rad/s), air density (kg/m^3).

    Returns
    -------
    T : float or casadi.SX/MX
        Thrust, N.
    P : float or casadi.SX/MX
        Absorbed shaft power, W.
    """
    n = omega / (2 * math.pi)
    J = V / (n * tab.D)
    T = rho * n**2 * tab.D**4 * tab.CT(J)
    P = rho * n**3 * tab.D**5 * tab.CP(J)
    return T, P


def piston_engine(tab: PropulsionTables, omega: Scalar, throttle: Scalar, p_static: Scalar,
                  T_static: Scalar) -> tuple[Scalar, Scalar, Scalar, Scalar]:
    """The piston engine's operating point.

    Parameters
    ----------
    tab : PropulsionTables
        The interpolants (:func:`propulsion_tables`).
    omega, throttle : float or casadi.SX/MX
        Shaft speed (rad/s) and throttle (0..1).
    p_static, T_static : float or casadi.SX/MX
        Static pressure (Pa) and temperature (K).

    Returns
    -------
    P, fuel, rpm, map_kPa : float or casadi.SX/MX
        Shaft power (W), fuel flow (kg/s), rpm and manifold pressure (kPa).
    """
    rpm = omega * 60 / (2 * math.pi)
    map_kPa = tab.map_min_kPa + throttle * (p_static / 1000 - tab.map_min_kPa)
    P = tab.power(rpm, map_kPa) * (tab.T_sl / T_static) ** 0.5
    fuel = tab.fuel_flow(rpm, map_kPa)
    return P, fuel, rpm, map_kPa


def shaft_accel(tab: PropulsionTables, omega: Scalar, P_engine: Scalar,
                P_prop: Scalar) -> Scalar:
    """d(omega)/dt from the power balance on the engine-propeller shaft.

    Parameters
    ----------
    tab : PropulsionTables
        The interpolants (its total shaft inertia ``J_total``).
    omega, P_engine, P_prop : float or casadi.SX/MX
        Shaft speed (rad/s), engine and propeller power (W).

    Returns
    -------
    float or casadi.SX/MX
        Shaft acceleration, rad/s^2.
    """
    return (P_engine - P_prop) / (omega * tab.J_total)

"""A plain-numpy implementation of the Aerosonde longitudinal trim equations (thrust input).

Written independently of trimopt's CasADi code from the same equations (docs/model.md), it
is both the baseline of ``benchmarks/trim_table.py`` (solved point by point with
``scipy.optimize.root``) and a second implementation the tests compare against.
"""

from __future__ import annotations

import math

__all__ = ["Params", "params_from_data", "rates", "trim_residual", "isa_rho"]


class Params(dict):
    """Plain dict of the scalar parameters the equations need."""


def params_from_data(data) -> Params:
    s = data.sections
    a, geo, m, env = s["aero"], s["geometry"], s["mass"], s["environment"]
    p = Params(a)
    p.update(S=geo["S"], c=geo["c"], AR=geo["b"] ** 2 / geo["S"], xac=geo["r_ac"][0],
             zac=geo["r_ac"][2], xhub=geo["r_hub"][0], zhub=geo["r_hub"][2], g=env["g"],
             me=m["mass_empty"], mg=m["mass_gross"], cge=m["cg_empty"], cgg=m["cg_gross"],
             Jye=m["Jy_empty"], Jyg=m["Jy_gross"])
    return p


def isa_rho(h: float) -> float:
    T = 288.15 - 0.0065 * h
    p = 101325.0 * (T / 288.15) ** (9.80665 / (287.05287 * 0.0065))
    return p / (287.05287 * T)


def rates(P: Params, V, alpha, q, theta, h, de, df, T, mass, xp=math, fabs=abs):
    """dV/dt, dalpha/dt, dq/dt of the longitudinal model (AeroSim aero, Eq. 2.7 drag).

    ``xp`` gives sin/cos/pi (``math`` for floats, ``numpy`` for arrays) and ``fabs`` the
    absolute value (a complex-step-safe one for the vectorised baseline).
    """
    rho = isa_rho(h)
    qS = 0.5 * rho * V * V * P["S"]
    c = P["c"]
    gam = theta - alpha
    fr = (mass - P["me"]) / (P["mg"] - P["me"])
    xcg = P["cge"][0] + fr * (P["cgg"][0] - P["cge"][0])
    zcg = P["cge"][2] + fr * (P["cgg"][2] - P["cge"][2])
    Jy = P["Jye"] + fr * (P["Jyg"] - P["Jye"])
    CLs = P["CL0"] + P["CLa"] * alpha + P["CLdf"] * df + P["CLde"] * de + P["CLq"] * q * c / (2 * V)
    ad = (mass * V * q - qS * CLs - T * xp.sin(alpha) + mass * P["g"] * xp.cos(gam)) / (
        mass * V + qS * c * P["CLalphadot"] / (2 * V))
    CL = CLs + P["CLalphadot"] * ad * c / (2 * V)
    CD = (P["CDmin"] + (CL - P["CLmind"]) ** 2 / (xp.pi * P["osw"] * P["AR"])
          + P["CDdf"] * fabs(df) + P["CDde"] * fabs(de))
    Cm = (P["Cm0"] + P["Cma"] * alpha + P["Cmdf"] * df + P["Cmde"] * de
          + (P["Cmalphadot"] * ad + P["Cmq"] * q) * c / (2 * V))
    L, D = qS * CL, qS * CD
    Fx = -D * xp.cos(alpha) + L * xp.sin(alpha)
    Fz = -D * xp.sin(alpha) - L * xp.cos(alpha)
    M = qS * c * Cm + (P["zac"] - zcg) * Fx - (P["xac"] - xcg) * Fz + (P["zhub"] - zcg) * T
    Vd = (T * xp.cos(alpha) - D - mass * P["g"] * xp.sin(gam)) / mass
    return Vd, ad, M / Jy


def trim_residual(z, P: Params, V, h, df, mass, gamma=0.0):
    """Residual of straight-flight trim in unknowns z = (alpha, elevator, thrust), with
    theta = alpha + gamma and q = 0 (the same reduced form trimopt solves)."""
    alpha, de, T = z
    return list(rates(P, V, alpha, 0.0, alpha + gamma, h, de, df, T, mass))

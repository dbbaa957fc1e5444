"""The plain-numpy Aerosonde trim equations of aerosonde_numpy.py, vectorised over points
and safe for complex-step differentiation (``abs`` as ``x sign(Re x)``).

The baseline "vectorised numpy Newton" of benchmarks/sweep_scale.py evaluates these on
all points at once.
"""

from __future__ import annotations

import numpy as np

__all__ = ["rates", "trim_residual", "isa_rho"]


def _abs(x):
    return np.where(np.real(x) >= 0, x, -x)


def isa_rho(h):
    T = 288.15 - 0.0065 * h
    p = 101325.0 * (T / 288.15) ** (9.80665 / (287.05287 * 0.0065))
    return p / (287.05287 * T)


def rates(P, V, alpha, q, theta, h, de, df, T, mass):
    """dV/dt, dalpha/dt, dq/dt (same equations as aerosonde_numpy.rates), arrays in."""
    rho = isa_rho(h)
    qS = 0.5 * rho * V * V * P["S"]
    c = P["c"]
    gam = theta - alpha
    fr = (mass - P["me"]) / (P["mg"] - P["me"])
    xcg = P["cge"][0] + fr * (P["cgg"][0] - P["cge"][0])
    zcg = P["cge"][2] + fr * (P["cgg"][2] - P["cge"][2])
    Jy = P["Jye"] + fr * (P["Jyg"] - P["Jye"])
    CLs = P["CL0"] + P["CLa"] * alpha + P["CLdf"] * df + P["CLde"] * de + P["CLq"] * q * c / (2 * V)
    ad = (mass * V * q - qS * CLs - T * np.sin(alpha) + mass * P["g"] * np.cos(gam)) / (
        mass * V + qS * c * P["CLalphadot"] / (2 * V))
    CL = CLs + P["CLalphadot"] * ad * c / (2 * V)
    CD = (P["CDmin"] + (CL - P["CLmind"]) ** 2 / (np.pi * P["osw"] * P["AR"])
          + P["CDdf"] * _abs(df) + P["CDde"] * _abs(de))
    Cm = (P["Cm0"] + P["Cma"] * alpha + P["Cmdf"] * df + P["Cmde"] * de
          + (P["Cmalphadot"] * ad + P["Cmq"] * q) * c / (2 * V))
    L, D = qS * CL, qS * CD
    Fx = -D * np.cos(alpha) + L * np.sin(alpha)
    Fz = -D * np.sin(alpha) - L * np.cos(alpha)
    M = qS * c * Cm + (P["zac"] - zcg) * Fx - (P["xac"] - xcg) * Fz + (P["zhub"] - zcg) * T
    Vd = (T * np.cos(alpha) - D - mass * P["g"] * np.sin(gam)) / mass
    return Vd, ad, M / Jy


def trim_residual(z, P, V, h, df, mass, gamma=0.0):
    """Straight-flight trim residual for z = (alpha, elevator, thrust), each (N,)."""
    alpha, de, T = z
    return rates(P, V, alpha, 0.0, alpha + gamma, h, de, df, T, mass)

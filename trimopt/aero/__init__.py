"""Aerodynamics as small pure functions of floats or CasADi expressions."""

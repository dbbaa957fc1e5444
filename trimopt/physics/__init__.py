"""Physics as small pure functions of floats or CasADi expressions: atmosphere, propulsion,
interpolation, the aircraft aerodynamic build-up and the longitudinal equations.

Nothing here imports a solver or a file reader.
"""

__all__: list[str] = []

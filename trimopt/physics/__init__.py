"""Physics as small pure functions of floats or CasADi expressions: atmosphere, propulsion,
interpolation, the aircraft aerodynamic build-up and the longitudinal equations.

:mod:`~trimopt.physics.numeric` holds the float-or-CasADi elementary functions every
module here (and :mod:`trimopt.airfoil`) uses. Nothing here imports a solver or a file
reader.
"""

__all__: list[str] = []

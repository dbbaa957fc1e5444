"""Steady flight: the trim problem, Newton's method, trim, trim tables and static stability.

In data-flow order: :mod:`~trimopt.steady.newton` (the one Newton of trimopt, on exact
CasADi Jacobians), :mod:`~trimopt.steady.problem` (``TrimProblem``),
:mod:`~trimopt.steady.evidence` (the one status logic of a trimmed point),
:mod:`~trimopt.steady.point` (``TrimResult``), :mod:`~trimopt.steady.optimum` (Ipopt when
a variable is free), :mod:`~trimopt.steady.trimming` (``trim``),
:mod:`~trimopt.steady.tables` (``trim_table``), :mod:`~trimopt.steady.statics`
(``static_stability``).
"""

__all__: list[str] = []

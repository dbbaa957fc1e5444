"""Closed-loop flight: discrete control blocks, the thesis's controllers and cruise flap,
fixed-step simulation unrolled in one CasADi Function, Dryden turbulence, gain design."""

__all__: list[str] = []

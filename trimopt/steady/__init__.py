"""Steady flight: the trim problem, Newton's method, trim, trim tables and static stability.
"""

__all__: list[str] = []

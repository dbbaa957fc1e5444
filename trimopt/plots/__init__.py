"""Figure functions: each takes a result and a path, draws with the Agg backend and saves
atomically.
"""

__all__: list[str] = []

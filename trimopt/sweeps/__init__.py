"""Sweeps at scale: compiled and cached batch evaluation, executors, durable stores,
scheduled linear models (see docs/scaling.md)."""

__all__: list[str] = []

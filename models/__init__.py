"""Embedded model files (data only; this file makes the folder an importable resource)."""

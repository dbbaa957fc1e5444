"""Embedded problem files (data only; this file makes the folder an importable resource)."""

"""Equations of motion assembled from aerodynamics, propulsion and atmosphere."""

from .longitudinal import longitudinal_model

__all__ = ["longitudinal_model"]

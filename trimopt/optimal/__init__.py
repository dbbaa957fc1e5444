"""Optimal control: minimum-drag flap schedules, handling-quality constraints and
optimal trajectories (OCP problem, transcriptions and results).
"""

__all__: list[str] = []

"""The two-dimensional unsteady airfoil with a trailing-edge flap: Theodorsen's function and
its approximations, the state-space model, motions, responses and the paper's study.
"""

__all__: list[str] = []

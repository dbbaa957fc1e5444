"""The two-dimensional unsteady airfoil with a trailing-edge flap (Krzysiak & Narkiewicz).

Modules in data-flow order: ``theodorsen`` (C(k) and its rational approximations),
``geometry`` (:class:`AirfoilFlapData`, Mach limits), ``velocities`` (normal velocity and
its Fourier coefficients), ``section_loads`` (lift, moments, hinge moment), ``state_space``
(:class:`UnsteadyAirfoil`, :func:`build_unsteady_model`), ``motions``, ``responses``
(simulation, frequency and periodic responses, :class:`LoadsResult`) and ``study`` (the
paper's study: :func:`unsteady_loads`, :func:`phase_scan`, :func:`run_problem`). Nothing
here reads files: model files are read by :mod:`trimopt.io`.
"""

__all__: list[str] = []

"""Linear analysis: linearisation into python-control systems, modes, handling qualities,
controllability and observability, classical derivatives, responses and the ``analyse``
pipeline.
"""

__all__: list[str] = []

"""File formats and the catalog: model-file schema and validation, embedded models,
problem-file readers and atomic writers.
"""

__all__: list[str] = []

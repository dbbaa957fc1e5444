"""The package version, in one place (read by ``trimopt --version`` and the packaging)."""

__all__ = ["__version__"]

__version__ = "0.1.0"

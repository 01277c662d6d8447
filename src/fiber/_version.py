"""The package's version: the one place it is kept (pyproject.toml reads it from here)."""

__version__ = "0.2.0"

"""Named parameter sets, one module per source paper (values keyed with their units)."""

from fiber.model.parameter_sets import meyer2010

__all__ = ["meyer2010"]

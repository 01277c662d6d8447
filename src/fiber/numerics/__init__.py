"""The numerics: compiled per-element kernels, linear solvers, integrators and step control.

Imports nothing on its own, so that :mod:`fiber.numerics.jit_cache` is registered before any
kernel is compiled (``fiber/__init__.py``).
"""

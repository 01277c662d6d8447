"""Integrators of the nodal equations of motion, by name."""

from __future__ import annotations

from fiber.numerics.solvers.base import Integrator
from fiber.numerics.solvers.explicit import PaperIntegrator
from fiber.numerics.solvers.implicit import ImplicitIntegrator
from fiber.numerics.solvers.partitioned import PartitionedIntegrator, row_groups

INTEGRATORS: dict[str, type[Integrator]] = {
    ImplicitIntegrator.name: ImplicitIntegrator,
    PaperIntegrator.name: PaperIntegrator,
}


def make_integrator(name: str, mesh, **options) -> Integrator:
    """The integrator ``name`` for ``mesh``; an adaptive one gets one instance per group of rows
    that exchange no force (:mod:`fiber.numerics.solvers.partitioned`)."""
    try:
        cls = INTEGRATORS[name]
    except KeyError:
        from fiber.errors import ParameterError
        raise ParameterError(
            f"integrator: unknown name {name!r}; allowed: {', '.join(INTEGRATORS)}") from None
    groups = row_groups(mesh) if cls.adaptive else []
    if len(groups) > 1:
        return PartitionedIntegrator(mesh, lambda part: cls(part, **options), groups)
    return cls(mesh, **options)


__all__ = ["INTEGRATORS", "Integrator", "ImplicitIntegrator", "PaperIntegrator", "PartitionedIntegrator", "make_integrator"]

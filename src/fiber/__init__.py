"""fiber: the finite-element muscle-fiber model of Meyer et al. (2010), Biophys J 98:258.

>>> import fiber
>>> result = fiber.simulate(fiber.FixedEnd(), fiber.Params(), fiber.Desmin(fraction=0.0), seed=1)
>>> result.summary["fixed_end_stress_kPa"]            # doctest: +SKIP
"""

# First: the kernels' numba cache must be stamped with the package fingerprint from their
# very first decoration on (fiber.numerics.jit_cache).
from fiber.numerics import jit_cache

jit_cache.register()

import importlib  # noqa: E402

# The public names, imported on first use: a process that only compiles or runs the kernels
# (fiber.numerics.warmup) then never loads pandas and pyarrow (~80 MB, ~0.3 s).
_EXPORTS = {
    "Desmin": "model.desmin", "ParameterError": "errors", "SimulationError": "errors",
    "Params": "model.params", "Eccentric": "model.protocols", "FixedEnd": "model.protocols",
    "PassiveStretch": "model.protocols", "Result": "run.result", "read_metadata": "run.result",
    "read_result": "run.result", "__version__": "_version", "simulate": "run.simulation",
}
__all__ = sorted(_EXPORTS)


def __getattr__(name: str):
    module = _EXPORTS.get(name)
    if module is None:  # a submodule, e.g. fiber.studies.specs after a bare `import fiber`
        try:
            return importlib.import_module(f".{name}", __name__)
        except ModuleNotFoundError as exc:
            if exc.name != f"{__name__}.{name}":
                raise
            raise AttributeError(f"module 'fiber' has no attribute {name!r}") from None
    value = getattr(importlib.import_module(f".{module}", __name__), name)
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(_EXPORTS))

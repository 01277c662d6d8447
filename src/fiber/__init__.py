"""fiber: the 2D finite-element muscle-fiber model of Meyer et al. (2010), Biophys J 98:258.

>>> import fiber
>>> result = fiber.simulate(fiber.FixedEnd(), fiber.Params(), fiber.Desmin(fraction=0.0), seed=1)
>>> result.summary["fixed_end_stress_kPa"]            # doctest: +SKIP
"""

# First: the kernels' numba cache must be stamped with the package fingerprint from their
# very first decoration on (fiber.jit_cache).
from . import jit_cache

jit_cache.register()

from .desmin import Desmin  # noqa: E402
from .errors import ParameterError, SimulationError  # noqa: E402
from .params import Params  # noqa: E402
from .protocols import Eccentric, FixedEnd, PassiveStretch  # noqa: E402
from .result import Result, read_metadata, read_result  # noqa: E402
from .simulation import __version__, simulate  # noqa: E402

__all__ = [
    "Desmin", "Eccentric", "FixedEnd", "ParameterError", "Params", "PassiveStretch", "Result",
    "SimulationError", "__version__", "read_metadata", "read_result", "simulate",
]

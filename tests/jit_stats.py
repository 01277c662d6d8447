"""Numba cache statistics of a subprocess, for the tests of fiber.numerics.jit_cache and fiber.numerics.warmup."""

# Appended to a script that has run simulations: prints, as JSON, where fiber was imported from,
# how many package kernels were loaded from the cache, and which ones were compiled instead.
CACHE_STATS = """
import json as _json, sys as _sys
import fiber as _fiber
from numba.core.registry import CPUDispatcher as _Dispatcher
_hits, _misses = 0, {}
for _name, _module in list(_sys.modules.items()):
    for _attr, _obj in (vars(_module).items() if _name.startswith("fiber") else ()):
        if isinstance(_obj, _Dispatcher) and _obj.__module__ == _name:
            _hits += sum(_obj.stats.cache_hits.values())
            if sum(_obj.stats.cache_misses.values()):
                _misses[_name + "." + _attr] = sum(_obj.stats.cache_misses.values())
print(_json.dumps({"file": _fiber.__file__, "hits": _hits, "misses": _misses}))
"""

"""Numba's on-disk cache for the package's kernels, invalidated by any source change.

Numba stamps a cached function with *its own* file only, yet compiles the functions
it calls from other modules into it: after an edit of a law in ``constitutive.py`` the
integrators in ``kernels.py``/``solvers`` would load their old machine code, with the old law,
while the Python side used the new one. :class:`PackageCacheLocator` stamps every kernel of
the package with a content fingerprint of the sources it can call instead
(:func:`fiber.provenance.jit_fingerprint`), so any such edit recompiles them all. Where the
cache lives is unchanged (numba's own locators decide), and functions of other packages are
left alone.

:func:`register` must run before the first ``@njit(cache=True)`` of the package is decorated,
which is why ``fiber/__init__.py`` calls it first. ``NUMBA_CACHE_LOCATOR_CLASSES`` replaces
numba's locator list and so bypasses this; :func:`register` warns when it is set without it.
"""

from __future__ import annotations

import os
import warnings

# The same in numba 0.59 (the oldest supported) to 0.68; should they go, importing fiber
# fails rather than silently running stale kernels.
from numba.core import config
from numba.core.caching import CacheImpl, _CacheLocator

from . import provenance


class PackageCacheLocator(_CacheLocator):
    """Numba's usual locator for a package function, with the package fingerprint as stamp."""

    def __init__(self, inner: _CacheLocator, stamp: str) -> None:
        self._inner = inner
        self._stamp = stamp

    def ensure_cache_path(self) -> None:
        self._inner.ensure_cache_path()

    def get_cache_path(self) -> str:
        return self._inner.get_cache_path()

    def get_source_stamp(self) -> tuple[str, str]:
        return ("fiber", self._stamp)

    def get_disambiguator(self) -> str:
        return self._inner.get_disambiguator()

    @classmethod
    def from_function(cls, py_func, py_file):
        try:
            rel = os.path.relpath(os.path.realpath(py_file), provenance.PACKAGE_DIR)
        except ValueError:  # another drive (Windows)
            return None
        if rel == os.pardir or rel.startswith(os.pardir + os.sep) or not os.path.exists(py_file):
            return None
        for other in CacheImpl._locator_classes:
            if other is cls:
                continue
            inner = other.from_function(py_func, py_file)
            if inner is not None:
                return cls(inner, provenance.jit_fingerprint(rel.replace(os.sep, "/")))
        return None


def register() -> None:
    """Put :class:`PackageCacheLocator` first in numba's locator list (idempotent)."""
    if PackageCacheLocator not in CacheImpl._locator_classes:
        CacheImpl._locator_classes.insert(0, PackageCacheLocator)
    override = getattr(config, "CACHE_LOCATOR_CLASSES", "")
    if override and f"{__name__}.PackageCacheLocator" not in override:
        warnings.warn(f"NUMBA_CACHE_LOCATOR_CLASSES={override!r} bypasses "
                      f"{__name__}.PackageCacheLocator: cached fiber kernels may keep the code "
                      "of edited modules they call", stacklevel=2)

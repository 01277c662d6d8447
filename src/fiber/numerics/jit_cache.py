"""Numba's on-disk cache for the package's kernels, invalidated by any source change.

Numba stamps a cached function with *its own* file only, yet compiles the functions
it calls from other modules into it: after an edit of a law in ``constitutive.py`` the
integrators in ``kernels.py``/``solvers`` would load their old machine code, with the old law,
while the Python side used the new one. :class:`PackageCacheLocator` stamps every kernel of
the package with a content fingerprint of the sources it can call instead
(:func:`fiber.provenance.jit_fingerprint`), so any such edit recompiles them all. Functions of
other packages are left alone.

The cache lives by that fingerprint, not by where the source is: ``<root>/<fingerprint>/`` with
the package's folders below it, ``<root>`` being ``$NUMBA_CACHE_DIR/fiber`` if numba's cache
directory is set, else ``$XDG_CACHE_HOME/fiber/numba`` (``~/.cache/fiber/numba``). Two installs
or copies of the same code (a second clone, a fresh venv, the workflow tests' copies) then
compile once between them, where numba's own locators key the cache by the source file's path.
Different code never shares a folder, so checkouts of two versions used side by side do not
evict each other. Where the root is not writable, numba's own locator decides, as before.
A fingerprint's folder no process has used for :data:`PRUNE_AFTER_DAYS` is removed when a new
one is made.

:func:`register` must run before the first ``@njit(cache=True)`` of the package is decorated,
which is why ``fiber/__init__.py`` calls it first. ``NUMBA_CACHE_LOCATOR_CLASSES`` replaces
numba's locator list and so bypasses this; :func:`register` warns when it is set without it.
"""

from __future__ import annotations

import os
import shutil
import time
import warnings

# The same in numba 0.59 (the oldest supported) to 0.68; should they go, importing fiber
# fails rather than silently running stale kernels.
from numba.core import config
from numba.core.caching import CacheImpl, _CacheLocator

from fiber import provenance

PRUNE_AFTER_DAYS = 30


def cache_root() -> str:
    """The folder holding one cache folder per fingerprint (see the module docstring)."""
    if config.CACHE_DIR:
        return os.path.join(config.CACHE_DIR, "fiber")
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return os.path.join(base, "fiber", "numba")


def _prune(root: str, keep: str) -> None:
    """Remove the fingerprint folders of ``root`` other than ``keep`` unused for
    :data:`PRUNE_AFTER_DAYS` (a process that imports their code touches them)."""
    cutoff = time.time() - PRUNE_AFTER_DAYS * 86400.0
    try:
        entries = list(os.scandir(root))
    except OSError:
        return
    for entry in entries:
        try:
            if entry.name != keep and entry.is_dir() and entry.stat().st_mtime < cutoff:
                shutil.rmtree(entry.path, ignore_errors=True)
        except OSError:
            pass


class PackageCacheLocator(_CacheLocator):
    """A package function's cache, in ``path`` (``<shared_root>/<stamp>/<its folder in the
    package>``, or numba's own choice where that cannot be written, ``shared_root`` None),
    stamped with the package fingerprint ``stamp``; ``lineno`` tells apart functions of one name
    in one file, as numba's own locators do."""

    def __init__(self, path: str, stamp: str, lineno: int, shared_root: str | None) -> None:
        self._path = path
        self._stamp = stamp
        self._lineno = lineno
        self._root = shared_root  # None: numba's own place, nothing to touch or prune

    def ensure_cache_path(self) -> None:
        if self._root is None:
            super().ensure_cache_path()
            return
        folder = os.path.join(self._root, self._stamp)
        fresh = not os.path.isdir(folder)
        super().ensure_cache_path()
        os.utime(folder)  # in use: not pruned
        if fresh:
            _prune(self._root, self._stamp)

    def get_cache_path(self) -> str:
        return self._path

    def get_source_stamp(self) -> tuple[str, str]:
        return ("fiber", self._stamp)

    def get_disambiguator(self) -> str:
        return str(self._lineno)

    @classmethod
    def from_function(cls, py_func, py_file):
        try:
            rel = os.path.relpath(os.path.realpath(py_file), provenance.PACKAGE_DIR)
        except ValueError:  # another drive (Windows)
            return None
        if rel == os.pardir or rel.startswith(os.pardir + os.sep) or not os.path.exists(py_file):
            return None
        stamp = provenance.jit_fingerprint(rel.replace(os.sep, "/"))
        lineno = py_func.__code__.co_firstlineno
        root = cache_root()
        locator = cls(os.path.join(root, stamp, os.path.dirname(rel)), stamp, lineno, root)
        try:
            locator.ensure_cache_path()
            return locator
        except OSError:  # not writable: where numba would cache it
            pass
        for other in CacheImpl._locator_classes:
            if other is not cls:
                inner = other.from_function(py_func, py_file)
                if inner is not None:
                    return cls(inner.get_cache_path(), stamp, lineno, None)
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

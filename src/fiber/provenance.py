"""Which code made a result: content fingerprints of the package's own sources.

The version string stays the same across edits, pulls and editable installs, so it cannot tell
two builds apart. A fingerprint is a hash of the names and *contents* of the package's sources
that a piece of code can run: the module (or workflow script) itself and every ``fiber``
module it imports, directly or through others, at module level or inside a function. The
sets are read from the import statements themselves, so no list of files is kept by hand and a
new module counts wherever it is imported.

- :func:`source_fingerprint` of :data:`RESULT_MAKER` is recorded in every result file
  (``summary.source_fingerprint``): the simulation code that made it.
- :func:`script_fingerprint` of a workflow script is that job's ``code`` param, so an edit
  reruns exactly the jobs whose code it touches: editing a figure function reruns no
  simulation, editing a constitutive law redraws Fig 2 and reruns every simulation.
- Numba's cache of the compiled kernels is stamped with :func:`jit_fingerprint`
  (:mod:`fiber.numerics.jit_cache`).

The layers that keep these sets small (the core never imports a study) are import-linter
contracts in ``pyproject.toml``.
"""

from __future__ import annotations

import ast
import hashlib
from functools import cache
from pathlib import Path

PACKAGE_DIR = Path(__file__).resolve().parent
PACKAGE = PACKAGE_DIR.name
# the module whose code makes a result: fiber.simulate and all it imports
RESULT_MAKER = f"{PACKAGE}.run.simulation"


@cache
def _sources() -> tuple[str, ...]:
    return tuple(sorted(p.relative_to(PACKAGE_DIR).as_posix() for p in PACKAGE_DIR.rglob("*.py")))


@cache
def _modules() -> dict[str, str]:
    """Dotted module name -> source path relative to the package."""
    out = {}
    for rel in _sources():
        parts = [PACKAGE, *rel[:-3].split("/")]
        if parts[-1] == "__init__":
            parts.pop()
        out[".".join(parts)] = rel
    return out


def _with_parents(name: str) -> list[str]:
    """Importing a.b.c runs a/__init__, a/b/__init__ and a/b/c."""
    parts = name.split(".")
    return [".".join(parts[:i]) for i in range(1, len(parts) + 1)]


def _imported(tree: ast.AST, module: str, is_package: bool) -> set[str]:
    """The package's modules that the statements of one parsed file import."""
    known = _modules()
    found: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = module.split(".") if is_package else module.split(".")[:-1]
                base = base[: len(base) - node.level + 1]
                source = ".".join(base + ([node.module] if node.module else []))
            else:
                source = node.module or ""
            # `from fiber.x import y` imports fiber.x and, where y is a submodule, fiber.x.y
            names = [source] + [f"{source}.{alias.name}" for alias in node.names]
        else:
            continue
        for name in names:
            found.update(n for n in _with_parents(name) if n in known)
    return found


@cache
def _imports_of(name: str) -> frozenset[str]:
    rel = _modules()[name]
    tree = ast.parse((PACKAGE_DIR / rel).read_bytes())
    return frozenset(_imported(tree, name, rel.endswith("__init__.py")))


def closure(*modules: str, script: str | Path | None = None) -> list[str]:
    """Source files (relative to the package) that ``modules`` and ``script`` can run."""
    known = _modules()
    todo: list[str] = []
    for name in modules:
        if name not in known:
            raise ValueError(f"provenance: {name!r} is not a module of {PACKAGE}")
        todo += _with_parents(name)
    if script is not None:
        todo += sorted(_imported(ast.parse(Path(script).read_bytes()), "__main__", False))
    seen: set[str] = set()
    while todo:
        name = todo.pop()
        if name not in seen:
            seen.add(name)
            todo.extend(_imports_of(name) - seen)
    return sorted(known[n] for n in seen)


def _fingerprint(rels: list[str], extra: bytes = b"") -> str:
    h = hashlib.sha256(extra)
    for rel in rels:
        h.update(rel.encode() + b"\0" + (PACKAGE_DIR / rel).read_bytes() + b"\0")
    return h.hexdigest()[:16]


@cache
def source_fingerprint(module: str = RESULT_MAKER) -> str:
    """16 hex digits of SHA-256 over the sources ``module`` can run (:func:`closure`)."""
    return _fingerprint(closure(module))


def script_fingerprint(path: str | Path) -> str:
    """The fingerprint of a workflow script: its own text and the package code it imports."""
    path = Path(path)
    return _fingerprint(closure(script=path), extra=path.read_bytes())


@cache
def package_fingerprint() -> str:
    """Like :func:`source_fingerprint` over every source file of the package."""
    return _fingerprint(list(_sources()))


def jit_fingerprint(rel: str) -> str:
    """The stamp of the compiled functions of module ``rel`` (a path relative to the package).

    A kernel the simulation runs calls only code the simulation imports (compiled callees are
    inlined into the caller's machine code, so they count): it gets the simulation's
    fingerprint. A compiled function elsewhere gets the whole package's. One stamp for all
    the simulation's kernels keeps them in one cache folder.
    """
    if rel in closure(RESULT_MAKER):
        return source_fingerprint()
    return package_fingerprint()

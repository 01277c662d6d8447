"""Which code made a result: content fingerprints of the package's own sources.

The version string stays 0.1.0 across edits, pulls and editable installs, so it cannot tell
two builds apart. A fingerprint is a hash of the *content* of the package's Python sources;
each part of the pipeline has its own, so that a change reruns only what it can affect:

- ``simulation``: every module except the post-processing ones below (a new module counts
  here, the conservative choice: it reruns every simulation);
- ``aggregate``: the reduction of runs to tables and the Table 1 sensitivity;
- ``figures``: the figure functions;
- ``validation``: the findings report (it also reads aggregate's statistics).

Each post-processing part also covers the simulation sources, which it imports (Fig 2 and the
report evaluate the constitutive laws): editing a law redraws Fig 2, editing a figure
function reruns no simulation.

The simulation fingerprint is recorded in every result file (``summary.source_fingerprint``);
the workflow passes each rule's fingerprint as a job ``params`` value (docs/pipeline.md).
Numba's cache of the compiled kernels is stamped with :func:`jit_fingerprint`
(:mod:`fiber.jit_cache`).

All of this relies on one layering rule, checked by tests/test_provenance.py: no simulation
module imports a post-processing one (``study.run_many`` imports ``aggregate`` when called, to
reduce runs it has made; that makes no result depend on it).
"""

from __future__ import annotations

import hashlib
from functools import cache
from pathlib import Path

PACKAGE_DIR = Path(__file__).resolve().parent

_GLOBAL_POINT = ("global_sensitivity/__init__.py", "global_sensitivity/evaluate.py",
                 "global_sensitivity/factors.py", "global_sensitivity/study.py", "aggregate.py",
                 "sensitivity.py", "validation.py", "design.py")
# Modules (relative paths) that only post-process results; everything else is simulation.
POSTPROCESSING: dict[str, tuple[str, ...]] = {
    "aggregate": ("aggregate.py", "sensitivity.py"),
    "figures": ("figures.py",),
    "validation": ("validation.py", "aggregate.py"),
    # a point's outputs and verdicts are computed by the aggregates and the validation; the
    # design's helpers (fiber.design) set its conditions
    "global": _GLOBAL_POINT,
    # the analysis and the report only read the points: editing them reruns no point
    "global_analysis": (*_GLOBAL_POINT, "global_sensitivity/analysis.py"),
    # the calibration proposes a set and simulates it
    "global_calibration": (*_GLOBAL_POINT, "global_sensitivity/analysis.py",
                           "global_sensitivity/calibration.py"),
    "global_report": (*_GLOBAL_POINT, "global_sensitivity/analysis.py", "global_sensitivity/calibration.py",
                      "global_sensitivity/report.py"),
    # the scale study's tables, verdicts and page (its runs are plain simulations)
    "scale": ("scale/__init__.py", "scale/study.py", "scale/analysis.py", "scale/report.py",
              "aggregate.py", "sensitivity.py", "figures.py"),
    "scale_animation": ("animation.py",),
    # the eccentric study's tables, verdicts and page (its runs are plain simulations)
    "eccentric": ("eccentric/__init__.py", "eccentric/study.py", "eccentric/analysis.py",
                  "eccentric/report.py", "figures.py"),
}
# Never imported by the workflow's jobs. The CLI and the calibration study are not used by the
# workflow at all; the design and the config checks are read when Snakemake builds the DAG,
# and what they decide for a job (its RunSpecs) is that job's params, which the params trigger
# already compares (the global study's jobs use the design's helpers, so the "global"
# fingerprint includes it).
NOT_IN_WORKFLOW = ("cli.py", "calibration.py", "design.py", "workflow_config.py")
PARTS = ("simulation", *POSTPROCESSING)


@cache
def _sources() -> tuple[str, ...]:
    return tuple(sorted(p.relative_to(PACKAGE_DIR).as_posix() for p in PACKAGE_DIR.rglob("*.py")))


def modules(part: str) -> list[str]:
    """The source files (relative to the package) whose content defines ``part``."""
    if part == "simulation":
        post = {m for mods in POSTPROCESSING.values() for m in mods} | set(NOT_IN_WORKFLOW)
        return [m for m in _sources() if m not in post]
    if part not in POSTPROCESSING:
        raise ValueError(f"fingerprint part: unknown {part!r}; allowed: {', '.join(PARTS)}")
    return sorted(set(POSTPROCESSING[part]) | set(modules("simulation")))


def _fingerprint(rels: list[str]) -> str:
    h = hashlib.sha256()
    for rel in rels:
        h.update(rel.encode() + b"\0" + (PACKAGE_DIR / rel).read_bytes() + b"\0")
    return h.hexdigest()[:16]


@cache
def source_fingerprint(part: str = "simulation") -> str:
    """16 hex digits of SHA-256 over the names and contents of ``modules(part)``."""
    return _fingerprint(modules(part))


@cache
def package_fingerprint() -> str:
    """Like :func:`source_fingerprint` over every source file of the package."""
    return _fingerprint(_sources())


def jit_fingerprint(rel: str) -> str:
    """The fingerprint of all code a compiled function in module ``rel`` can call.

    A simulation module only calls simulation modules (compiled callees are inlined into the
    caller's machine code, so they count); a function elsewhere gets the whole package's.
    """
    if rel in modules("simulation"):
        return source_fingerprint("simulation")
    return package_fingerprint()

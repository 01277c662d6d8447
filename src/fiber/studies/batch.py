"""Batches of runs in parallel, reduced to the paper's tidy tables inside the workers.

Kept apart from :mod:`fiber.studies.specs`, which is all a simulation job runs: the reduction
imports the paper's aggregates, and a simulation's code fingerprint (:mod:`fiber.provenance`)
must not change when they do.
"""

from __future__ import annotations

from joblib import Parallel, delayed
from tqdm.auto import tqdm

from fiber.studies.paper import aggregate
from fiber.studies.specs import RunSpec, run_one


def _run_reduced(spec: RunSpec) -> dict:
    return aggregate.reduce_run(spec.labels, run_one(spec))


def run_many(specs: list[RunSpec], n_jobs: int = -1, progress: bool = True,
             return_results: bool = False) -> dict | list:
    """Run ``specs`` in parallel (joblib processes) and return the tidy tables.

    The tables are those of :func:`fiber.studies.paper.aggregate.tables` (``fixed_end_stress``,
    ``passive_stagger``, ...). Each run is reduced to its small per-run tables inside the
    worker, so memory stays bounded. With ``return_results`` the full
    :class:`~fiber.Result` objects are returned instead, in the order of ``specs``.
    """
    specs = [s if isinstance(s, RunSpec) else RunSpec.from_dict(s) for s in specs]
    func = run_one if return_results else _run_reduced
    parallel = Parallel(n_jobs=n_jobs, return_as="generator")
    out = parallel(delayed(func)(s) for s in specs)
    if progress:
        out = tqdm(out, total=len(specs), desc="runs", unit="run")
    out = list(out)
    if return_results:
        return out
    # workers import the package when they start: an edit during a long batch would mix models
    aggregate.check_same_code(out)
    return aggregate.tables(out)

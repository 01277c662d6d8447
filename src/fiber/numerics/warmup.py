"""Compile (or load from numba's cache) every kernel a simulation runs, without pandas.

The first simulation after an install or a source edit compiles the kernels (20-55 s here). Done by
the workflow's first jobs, that compile ran once per concurrent job and, with pandas and
pyarrow already imported, took a job's peak memory to ~450 MB. :func:`compile_kernels` drives
the same integrators through the same phase loop (:func:`fiber.numerics.stepping.step_phases`) on tiny
fibers, in a process that never imports pandas: the workflow runs it once, before any
simulation (rule ``compile_kernels``), and every later job loads the cached machine code.

    python -m fiber.numerics.warmup                      # every path
    python -m fiber.numerics.warmup --no-sparse          # not the sparse linear solvers (pcg, mg)
    python -m fiber.numerics.warmup --integrator default # only the default integrator's paths

The default integrator's Newton loop is compiled once for the banded Cholesky and once for each
sparse solver (pcg, mg), which only cross-sections beyond the band's rows use (``auto``,
:func:`fiber.numerics.linalg.choose`): a design without them skips their compile
(:func:`needs_sparse`). Likewise the paper scheme's step loop is compiled only for a design
that runs it: the workflow names its config's ``integrator`` (the default integrator alone
compiles in three quarters of the time both take).
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Iterable

from fiber.mesh import build_fiber, lattice_of
from fiber.model.desmin import Desmin
from fiber.model.params import Params
from fiber.model.protocols import Eccentric, FixedEnd, PassiveStretch, phases
from fiber.numerics.linalg import choose
from fiber.numerics.solvers import make_integrator
from fiber.numerics.stepping import step_phases

# (integrator, options): each compiled path of the step loops. pcg and mg each have their own
# specialization of the Newton loop (the preconditioner of its CG solve).
CASES = (("default", {"linear_solver": "banded"}), ("paper", {}))
SPARSE_CASES = (("default", {"linear_solver": "pcg"}), ("default", {"linear_solver": "mg"}))
INTEGRATOR_NAMES = tuple(dict.fromkeys(name for name, _ in CASES))  # what --integrator accepts
TINY = dict(n_myofibrils=2, n_sarcomeres=4)


def _protocols():
    return (PassiveStretch(sl_end_um=2.4),
            FixedEnd(sl_activation_um=2.4, activation_duration_s=0.01),
            Eccentric(n_contractions=1, isometric_s=0.01, hold_s=0.0, relax_s=0.01, rest_s=0.0,
                      speed_L_per_s=10.0))


def needs_sparse(params: Iterable[Params]) -> bool:
    """Whether a run with any of ``params`` solves with a sparse solver (``auto`` by its rows)."""
    return any(choose("auto", lattice_of(p).nrow) != "banded" for p in params)


def compile_kernels(sparse: bool = True, integrators: Iterable[str] | None = None) -> float:
    """Run every case of :data:`CASES` (and of :data:`SPARSE_CASES` with ``sparse``) whose
    integrator is in ``integrators`` (None: all) on every protocol kind, wild type and desmin
    null (one group of rows, and rows stepped apart), on 2 x 4 fibers; returns the seconds it
    took."""
    chosen = set(INTEGRATOR_NAMES if integrators is None else integrators)
    unknown = sorted(chosen - set(INTEGRATOR_NAMES))
    if not chosen or unknown:
        raise ValueError(f"integrators: {unknown or 'none given'}; allowed: "
                         f"{', '.join(INTEGRATOR_NAMES)}")
    t0 = time.perf_counter()
    cases = [case for case in CASES + (SPARSE_CASES if sparse else ()) if case[0] in chosen]
    for geometry in ("planar", "hexagonal"):
        params = Params(geometry=geometry, **({"n_myofibrils": 7, "n_sarcomeres": 4}
                                              if geometry == "hexagonal" else TINY))
        lattice = lattice_of(params)
        for integrator, options in cases:
            for fraction in (1.0, 0.0):
                for protocol in _protocols():
                    mesh, init, _ = build_fiber(params, Desmin(fraction=fraction), 0,
                                                protocol.sl_start_um, lattice)
                    solver = make_integrator(integrator, mesh, **options)
                    plan = phases(protocol, params.n_sarcomeres, float(init.sl.mean()))
                    for _ in step_phases(plan, solver, *init.state(lattice.n_myofibrils)):
                        pass
    return time.perf_counter() - t0


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(prog="python -m fiber.numerics.warmup", description=__doc__.split("\n")[0])
    parser.add_argument("--no-sparse", action="store_true",
                        help="skip the sparse linear solvers (pcg, mg): for designs whose "
                             "cross-sections all fit the band")
    parser.add_argument("--integrator", action="append", choices=INTEGRATOR_NAMES,
                        help="compile only this integrator's paths (repeatable; default: all)")
    args = parser.parse_args(argv)
    seconds = compile_kernels(sparse=not args.no_sparse, integrators=args.integrator)
    print(f"kernels ready in {seconds:.1f} s")


if __name__ == "__main__":
    main()

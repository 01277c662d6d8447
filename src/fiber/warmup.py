"""Compile (or load from numba's cache) every kernel a simulation runs, without pandas.

The first simulation after an install or a source edit compiles the kernels, ~25 s. Done by
the workflow's first jobs, that compile ran once per concurrent job and, with pandas and
pyarrow already imported, took a job's peak memory to ~450 MB. :func:`compile_kernels` drives
the same integrators through the same phase loop (:func:`fiber.stepping.step_phases`) on tiny
fibers, in a process that never imports pandas: the workflow runs it once, before any
simulation (rule ``compile_kernels``), and every later job loads the cached machine code.

    python -m fiber.warmup
"""

from __future__ import annotations

import time

from .desmin import Desmin
from .mesh import build_fiber, lattice_of
from .params import Params
from .protocols import Eccentric, FixedEnd, PassiveStretch, phases
from .solvers import make_integrator
from .stepping import step_phases

# (integrator, options): each compiled path of the step loops. The linear solvers are branches
# of one compiled Newton loop, but mg and pcg have their own setup kernels.
CASES = (("default", {}), ("default", {"linear_solver": "pcg"}),
         ("default", {"linear_solver": "mg"}), ("paper", {}))
TINY = dict(n_myofibrils=2, n_sarcomeres=4)


def _protocols():
    return (PassiveStretch(sl_end_um=2.4),
            FixedEnd(sl_activation_um=2.4, activation_duration_s=0.01),
            Eccentric(n_contractions=1, isometric_s=0.01, hold_s=0.0, relax_s=0.01, rest_s=0.0,
                      speed_L_per_s=10.0))


def compile_kernels() -> float:
    """Run every case of :data:`CASES` on every protocol kind, wild type and desmin null (one
    group of rows, and rows stepped apart), on 2 x 4 fibers; returns the seconds it took."""
    t0 = time.perf_counter()
    for geometry in ("planar", "hexagonal"):
        params = Params(geometry=geometry, **({"n_myofibrils": 7, "n_sarcomeres": 4}
                                              if geometry == "hexagonal" else TINY))
        lattice = lattice_of(params)
        for integrator, options in CASES:
            for fraction in (1.0, 0.0):
                for protocol in _protocols():
                    mesh, init, _ = build_fiber(params, Desmin(fraction=fraction), 0,
                                                protocol.sl_start_um, lattice)
                    solver = make_integrator(integrator, mesh, **options)
                    plan = phases(protocol, params.n_sarcomeres, float(init.sl.mean()))
                    for _ in step_phases(plan, solver, *init.state(lattice.n_myofibrils)):
                        pass
    return time.perf_counter() - t0


if __name__ == "__main__":
    print(f"kernels ready in {compile_kernels():.1f} s")

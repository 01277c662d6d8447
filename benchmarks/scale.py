"""Cost of a fixed-end run against fiber size, per geometry and linear solver.

    python benchmarks/scale.py --case hexagonal:61x200:pcg --case hexagonal:61x200:banded
    python benchmarks/scale.py --case planar:100x1000:pcg --desmin wt null
    python benchmarks/scale.py --case hexagonal:1027x1000:pcg --desmin wt [--out FILE.json]

A case is ``geometry:MYOFIBRILSxSARCOMERES:SOLVER`` (solver ``auto``, ``banded`` or
``pcg``). Each (case, desmin) runs the default fixed-end protocol (2.2 -> 3.0 um, 2.5 s
activation, seed 1) in a subprocess of its own, after a warm-up on a tiny fiber so that no
compilation is timed, and reports: unknowns (nodes), rows of the cross-section, steps,
Newton and PCG iterations, wall time, CPU time of the process (the fairer figure on a
shared machine), time per step, the peak resident memory of the process
and the memory :mod:`fiber.numerics.memory` estimated. One JSON line per run on stdout (and in
``--out``), so a long sweep can be followed and resumed.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import time
from pathlib import Path

os.environ.setdefault("NUMBA_NUM_THREADS", "1")
sys.path.insert(0, str(Path(__file__).resolve().parent))  # records.py, beside this script
from records import add_record_option, write_record  # noqa: E402


def _one(case: str, desmin: str) -> dict:
    import fiber
    from fiber.mesh import lattice_of
    from fiber.numerics.memory import estimate_bytes
    from fiber.numerics.solvers import implicit

    geometry, size, solver = case.split(":")
    R, N = (int(v) for v in size.split("x"))
    params = fiber.Params(geometry=geometry, n_myofibrils=R, n_sarcomeres=N)
    warm = params.replace(n_myofibrils=7 if geometry == "hexagonal" else 2, n_sarcomeres=10)
    fiber.simulate(fiber.FixedEnd(activation_duration_s=0.05), warm, fiber.Desmin.parse(desmin),
                   seed=1, linear_solver=solver)
    made = []
    init = implicit.ImplicitIntegrator.__init__

    def record(self, *a, **k):
        init(self, *a, **k)
        made.append(self)

    implicit.ImplicitIntegrator.__init__ = record
    t0, c0 = time.perf_counter(), time.process_time()
    r = fiber.simulate(fiber.FixedEnd(), params, fiber.Desmin.parse(desmin), seed=1,
                       linear_solver=solver, progress=sys.stderr.isatty())
    wall = time.perf_counter() - t0
    cpu = time.process_time() - c0
    lat = lattice_of(params)
    s = r.summary
    return dict(
        case=case, desmin=desmin, geometry=geometry, n_myofibrils=R, n_sarcomeres=N,
        nrow=lat.nrow, unknowns=lat.nrow * (N + 1), solver=made[0].linear_solver,
        steps=s["n_steps"], rejected=s["n_rejected"],
        newton=sum(m.n_iterations for m in made), pcg=sum(m.n_linear_iterations for m in made),
        wall_s=round(wall, 3), cpu_s=round(cpu, 3), ms_per_step=round(1e3 * wall / max(1, s["n_steps"]), 3),
        peak_rss_mb=round(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024, 1),
        estimate_mb=round(estimate_bytes(params, "default", solver, lat) / 2**20, 1),
        fixed_end_stress_kPa=s["fixed_end_stress_kPa"],
        final_mean_stagger_um=s["final_mean_stagger_um"])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--case", action="append", required=True, help="geometry:RxN:solver")
    ap.add_argument("--desmin", nargs="+", default=["wt"], help="wt | null | fraction")
    ap.add_argument("--out", help="append the JSON lines to this file")
    ap.add_argument("--one", nargs=2, help=argparse.SUPPRESS)  # the subprocess
    add_record_option(ap)
    args = ap.parse_args()
    if args.one:
        print(json.dumps(_one(*args.one)))
        return
    rows = []
    for case in args.case:
        for desmin in args.desmin:
            proc = subprocess.run([sys.executable, __file__, "--case", case, "--one", case, desmin],
                                  capture_output=True, text=True)
            if proc.returncode:
                line = json.dumps(dict(case=case, desmin=desmin, error=proc.stderr.strip()[-500:]))
            else:
                line = proc.stdout.strip().splitlines()[-1]
            print(line, flush=True)
            rows.append(json.loads(line))
            if args.out:
                with open(args.out, "a") as f:
                    f.write(line + "\n")
    if args.record:
        write_record("scale", args, rows)


if __name__ == "__main__":
    main()

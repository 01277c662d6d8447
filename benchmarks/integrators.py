"""Speed and agreement of the default integrator against the paper's scheme, 10 x 200 fiber.

    python benchmarks/integrators.py [--repeats 5] [--skip-paper] [--out benchmarks/out/integrators.json]

For each desmin condition (wild type, null) it times the default fixed-end run (stretch
2.2 -> 3.0 um, 2.5 s activation) as the median of ``--repeats`` runs after a warm-up (JIT
caches loaded, one core), runs the paper scheme (dt = 0.01 ms) once, and reports the speed
ratio and the relative differences in fixed-end stress and final mean stagger. Acceptance:
default < 1 s, ratio >= 50, stress within 0.5 %, stagger within 2 %.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import time
from pathlib import Path

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

import fiber  # noqa: E402


def _timed(desmin: float, integrator: str) -> tuple[float, dict]:
    t0 = time.perf_counter()
    result = fiber.simulate(fiber.FixedEnd(), fiber.Params(), fiber.Desmin(fraction=desmin),
                            seed=1, integrator=integrator)
    return time.perf_counter() - t0, result.summary


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--skip-paper", action="store_true", help="time the default only")
    ap.add_argument("--out", default="benchmarks/out/integrators.json")
    args = ap.parse_args()

    _timed(1.0, "default")  # warm-up: load compiled kernels
    report = []
    for label, desmin in (("wild type", 1.0), ("null", 0.0)):
        walls, summary = [], None
        for _ in range(args.repeats):
            wall, summary = _timed(desmin, "default")
            walls.append(wall)
        row = dict(condition=label, default_wall_s=statistics.median(walls),
                   default_wall_min_s=min(walls), default_steps=summary["n_steps"],
                   default_stress_kPa=summary["fixed_end_stress_kPa"],
                   default_stagger_um=summary["final_mean_stagger_um"])
        if not args.skip_paper:
            wall, ref = _timed(desmin, "paper")
            row.update(paper_wall_s=wall, paper_steps=ref["n_steps"],
                       paper_stress_kPa=ref["fixed_end_stress_kPa"],
                       paper_stagger_um=ref["final_mean_stagger_um"],
                       speedup=wall / row["default_wall_s"],
                       stress_diff_percent=100 * (row["default_stress_kPa"] / ref["fixed_end_stress_kPa"] - 1),
                       stagger_diff_percent=100 * (row["default_stagger_um"] / ref["final_mean_stagger_um"] - 1))
        report.append(row)
        print(json.dumps(row), flush=True)

    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text(json.dumps(report, indent=2))
    print("\n| condition | default [s] | paper [s] | speed-up | stress diff [%] | stagger diff [%] |")
    print("|---|---|---|---|---|---|")
    for r in report:
        print(f"| {r['condition']} | {r['default_wall_s']:.3f} | {r.get('paper_wall_s', float('nan')):.1f} | "
              f"{r.get('speedup', float('nan')):.0f}x | {r.get('stress_diff_percent', float('nan')):+.4f} | "
              f"{r.get('stagger_diff_percent', float('nan')):+.3f} |")


if __name__ == "__main__":
    main()

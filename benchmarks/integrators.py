"""Speed and agreement of the default integrator against the paper's scheme, 10 x 200 fiber.

    python benchmarks/integrators.py [--repeats 5] [--skip-paper] [--out benchmarks/out/integrators.json]
    python benchmarks/integrators.py --sl-activation-um 3.4 [--repeats 1]
    python benchmarks/integrators.py --sl-activation-um 3.4 --seeds 10 [--desmin wt] [--reference FILE]
    python benchmarks/integrators.py --peer BDF [--peer-mesh 4x20] [--peer-activation-s 0.1]

For each desmin condition (wild type, null) it times the default fixed-end run (stretch
2.2 -> 3.0 um, or to ``--sl-activation-um``, then 2.5 s activation) as the median of
``--repeats`` runs after a warm-up (JIT caches loaded, one core), runs the paper scheme
(dt = 0.01 ms) once, and reports the speed ratio and the relative differences in fixed-end
stress and final mean stagger. Acceptance: default < 1 s (3 s on the descending limb),
ratio >= 50, stress within 0.5 %, stagger within 2 %.

``--seeds N`` runs seeds 1..N once each with both integrators and compares the seed means
(Welch's SE of the difference) and the per-seed differences (paired: the same seed is the same
fiber, so their SE shows a bias the seed-to-seed spread hides): on the descending limb a wild-type run's
stress depends on the order of a cascade of pops that round-off can change (N-3),
so one seed cannot show agreement there, N seeds can. ``--reference FILE`` reuses the paper
scheme's runs from an earlier ``--seeds`` output of the same case (refused if its parameters,
package version or SL differ) to judge a changed default integrator without rerunning them.

``--peer BDF|Radau`` instead times what a Python user would write without fiber's
integrators: ``scipy.integrate.solve_ivp`` with the Jacobian's sparsity pattern on the same
model and protocol (benchmarks/peer_solve_ivp.py), against the default integrator and the
paper scheme on that protocol. It is far slower than either, so it runs on a smaller mesh and
a shorter activation by default.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time
from pathlib import Path

os.environ.setdefault("NUMBA_NUM_THREADS", "1")
sys.path.insert(0, str(Path(__file__).resolve().parent))  # records.py, beside this script
from records import add_record_option, write_record  # noqa: E402

import fiber  # noqa: E402


def _timed(desmin: float, integrator: str, sl_um: float = 3.0, seed: int = 1) -> tuple[float, dict]:
    t0 = time.perf_counter()
    result = fiber.simulate(fiber.FixedEnd(sl_activation_um=sl_um), fiber.Params(),
                            fiber.Desmin(fraction=desmin), seed=seed, integrator=integrator)
    return time.perf_counter() - t0, result.summary


def _case() -> dict:
    """What the paper-scheme runs of a ``--seeds`` output depend on, to check a reference."""
    return dict(params=fiber.Params().model_dump(mode="json"), version=fiber.__version__)


def _mean_sd(values: list[float]) -> tuple[float, float]:
    return statistics.fmean(values), (statistics.stdev(values) if len(values) > 1 else 0.0)


def seeds(n: int, sl: float, conditions: list[str], out: str, reference: str | None) -> None:
    """Both integrators over seeds 1..n; the seed means compared (see the module docstring)."""
    fractions = {"wt": 1.0, "null": 0.0}
    known = {}
    if reference:
        ref = json.loads(Path(reference).read_text())
        if ref["case"] != _case() or ref["sl_activation_um"] != sl:
            raise SystemExit(f"{reference}: its paper-scheme runs are of other parameters, "
                             "version or SL; rerun without --reference")
        known = {(r["condition"], r["seed"]): r for r in ref["runs"]}
    fiber.simulate(fiber.FixedEnd(activation_duration_s=0.05), fiber.Params(), fiber.Desmin(),
                   seed=1)  # warm-up: load compiled kernels
    runs, summary = [], []
    for condition in conditions:
        for seed in range(1, n + 1):
            wall, ours = _timed(fractions[condition], "default", sl, seed)
            row = dict(condition=condition, seed=seed, default_wall_s=wall,
                       default_steps=ours["n_steps"], default_stress_kPa=ours["fixed_end_stress_kPa"],
                       default_stagger_um=ours["final_mean_stagger_um"])
            if (condition, seed) in known:
                old = known[(condition, seed)]
                row.update({k: old[k] for k in ("paper_wall_s", "paper_stress_kPa", "paper_stagger_um")})
            else:
                wall, ref = _timed(fractions[condition], "paper", sl, seed)
                row.update(paper_wall_s=wall, paper_stress_kPa=ref["fixed_end_stress_kPa"],
                           paper_stagger_um=ref["final_mean_stagger_um"])
            row["stress_diff_percent"] = 100 * (row["default_stress_kPa"] / row["paper_stress_kPa"] - 1)
            runs.append(row)
            print(json.dumps(row), flush=True)
        mine = [r for r in runs if r["condition"] == condition]
        line = dict(condition=condition, n=len(mine))
        for what in ("default_stress_kPa", "paper_stress_kPa", "default_stagger_um",
                     "paper_stagger_um", "default_wall_s", "stress_diff_percent"):
            line[what], line[what + "_sd"] = _mean_sd([r[what] for r in mine])
        se = (line["default_stress_kPa_sd"] ** 2 + line["paper_stress_kPa_sd"] ** 2) ** 0.5 / len(mine) ** 0.5
        line["mean_stress_diff_percent"] = 100 * (line["default_stress_kPa"] / line["paper_stress_kPa"] - 1)
        line["mean_stress_diff_se_percent"] = 100 * se / line["paper_stress_kPa"]
        # the same seed is the same fiber under both integrators: the paired differences
        # show a bias the spread over seeds would hide
        line["stress_diff_se_percent"] = line["stress_diff_percent_sd"] / len(mine) ** 0.5
        line["default_wall_max_s"] = max(r["default_wall_s"] for r in mine)
        summary.append(line)
    Path(out).parent.mkdir(parents=True, exist_ok=True)
    Path(out).write_text(json.dumps(dict(case=_case(), sl_activation_um=sl, runs=runs,
                                         summary=summary), indent=2))
    print("\n| condition | seeds | default stress [kPa] | paper stress [kPa] | mean diff [%] | "
          "per-seed diff [%] | default [s], max |")
    print("|---|---|---|---|---|---|---|")
    for r in summary:
        print(f"| {r['condition']} | {r['n']} | {r['default_stress_kPa']:.1f} ± {r['default_stress_kPa_sd']:.1f} | "
              f"{r['paper_stress_kPa']:.1f} ± {r['paper_stress_kPa_sd']:.1f} | "
              f"{r['mean_stress_diff_percent']:+.2f} ± {r['mean_stress_diff_se_percent']:.2f} (SE) | "
              f"{r['stress_diff_percent']:+.2f} ± {r['stress_diff_percent_sd']:.2f} (SD), "
              f"± {r['stress_diff_se_percent']:.2f} (SE) | "
              f"{r['default_wall_s']:.1f}, {r['default_wall_max_s']:.1f} |")


def peer(method: str, mesh: str, activation_s: float, out: str) -> None:
    from peer_solve_ivp import simulate_peer

    rows, n_sar = (int(v) for v in mesh.lower().split("x"))
    params = fiber.Params(n_myofibrils=rows, n_sarcomeres=n_sar)
    protocol = fiber.FixedEnd(activation_duration_s=activation_s)
    fiber.simulate(protocol, params, seed=1)  # warm-up: load compiled kernels
    report = []
    for label, desmin in (("wild type", 1.0), ("null", 0.0)):
        d = fiber.Desmin(fraction=desmin)
        ours = {k: fiber.simulate(protocol, params, d, seed=1, integrator=k).summary
                for k in ("default", "paper")}
        p = simulate_peer(protocol, params, d, seed=1, method=method)
        ref = ours["paper"]
        row = dict(condition=label, mesh=mesh, activation_s=activation_s, peer=method,
                   peer_wall_s=p["wall_s"], peer_rhs=p["n_rhs"], peer_jacobians=p["n_jacobians"],
                   peer_lu=p["n_lu"], default_wall_s=ours["default"]["wall_s"],
                   paper_wall_s=ref["wall_s"],
                   peer_over_default=p["wall_s"] / ours["default"]["wall_s"],
                   peer_stress_diff_percent=100 * (p["fixed_end_stress_kPa"] / ref["fixed_end_stress_kPa"] - 1),
                   default_stress_diff_percent=100 * (ours["default"]["fixed_end_stress_kPa"]
                                                      / ref["fixed_end_stress_kPa"] - 1),
                   peer_stagger_diff_percent=100 * (p["final_mean_stagger_um"] / ref["final_mean_stagger_um"] - 1))
        report.append(row)
        print(json.dumps(row), flush=True)
    Path(out).parent.mkdir(parents=True, exist_ok=True)
    Path(out).write_text(json.dumps(report, indent=2))
    print(f"\n| condition | solve_ivp {method} [s] | default [s] | paper [s] | solve_ivp / default | "
          "stress diff vs paper: solve_ivp, default [%] |")
    print("|---|---|---|---|---|---|")
    for r in report:
        print(f"| {r['condition']} | {r['peer_wall_s']:.1f} | {r['default_wall_s']:.3f} | {r['paper_wall_s']:.1f} | "
              f"{r['peer_over_default']:.0f}x | {r['peer_stress_diff_percent']:+.4f}, "
              f"{r['default_stress_diff_percent']:+.4f} |")


def _record(args: argparse.Namespace, out: str) -> None:
    """The JSON the run wrote to ``out``, kept as a benchmark record (``--record``)."""
    if args.record:
        write_record("integrators", args, json.loads(Path(out).read_text()))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--skip-paper", action="store_true", help="time the default only")
    ap.add_argument("--out", default="benchmarks/out/integrators.json")
    ap.add_argument("--sl-activation-um", type=float, default=3.0,
                    help="mean SL at activation (3.4: a length-tension point on the descending limb)")
    ap.add_argument("--peer", choices=("BDF", "Radau"), help="time solve_ivp instead (see above)")
    ap.add_argument("--peer-mesh", default="4x20", help="myofibrils x sarcomeres for --peer")
    ap.add_argument("--peer-activation-s", type=float, default=0.1)
    ap.add_argument("--seeds", type=int, help="compare seed means over seeds 1..N (see above)")
    ap.add_argument("--desmin", nargs="+", choices=("wt", "null"), default=["wt", "null"],
                    help="conditions for --seeds")
    ap.add_argument("--reference", help="a --seeds output whose paper-scheme runs to reuse")
    add_record_option(ap)
    args = ap.parse_args()
    if args.peer:
        out = args.out.replace("integrators.json", f"peer_{args.peer}.json")
        peer(args.peer, args.peer_mesh, args.peer_activation_s, out)
        return _record(args, out)
    if args.seeds:
        out = args.out.replace("integrators.json",
                               f"integrators_sl{args.sl_activation_um:g}_seeds{args.seeds}.json")
        seeds(args.seeds, args.sl_activation_um, args.desmin, out, args.reference)
        return _record(args, out)

    sl = args.sl_activation_um
    if sl != 3.0:
        args.out = args.out.replace("integrators.json", f"integrators_sl{sl:g}.json")
    fiber.simulate(fiber.FixedEnd(activation_duration_s=0.05), fiber.Params(), fiber.Desmin(),
                   seed=1)  # warm-up: load compiled kernels
    report = []
    for label, desmin in (("wild type", 1.0), ("null", 0.0)):
        walls, summary = [], None
        for _ in range(args.repeats):
            wall, summary = _timed(desmin, "default", sl)
            walls.append(wall)
        row = dict(condition=label, sl_activation_um=sl, default_wall_s=statistics.median(walls),
                   default_wall_min_s=min(walls), default_steps=summary["n_steps"],
                   default_stress_kPa=summary["fixed_end_stress_kPa"],
                   default_stagger_um=summary["final_mean_stagger_um"])
        if not args.skip_paper:
            wall, ref = _timed(desmin, "paper", sl)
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
    _record(args, args.out)
    print("\n| condition | default [s] | paper [s] | speed-up | stress diff [%] | stagger diff [%] |")
    print("|---|---|---|---|---|---|")
    for r in report:
        print(f"| {r['condition']} | {r['default_wall_s']:.3f} | {r.get('paper_wall_s', float('nan')):.1f} | "
              f"{r.get('speedup', float('nan')):.0f}x | {r.get('stress_diff_percent', float('nan')):+.4f} | "
              f"{r.get('stagger_diff_percent', float('nan')):+.3f} |")


if __name__ == "__main__":
    main()

"""How much faster could multirate stepping make a popping run? An upper bound from its own steps.

    python benchmarks/multirate_bound.py                      # wild type, 10 x 200, 3.4 um, seed 1
    python benchmarks/multirate_bound.py --sl-activation-um 3.6 [--seed 2] [--out FILE.json]
    python benchmarks/multirate_bound.py --morris-point 66    # a point of the 10 x 200 screening
    python benchmarks/multirate_bound.py --morris-point 66 --desmin 0.5 --placement ecm
    python benchmarks/multirate_bound.py --mesh 4x20          # a small fiber, for a quick look

On the descending limb the default integrator spends its steps on popping sarcomeres
(N-3). A multirate scheme would step the few fast components with the small
steps and the rest with larger ones. This script bounds what that could gain, from the
single-rate run's own accepted steps, with no multirate code.

At every accepted step of the activation (with four points of history in the phase), it forms
the local error estimate the step control tests, ``h_eff h (h + h_prev)`` times the third
divided difference, for every component. It divides that by the tolerance the step was accepted
at (x ``pop_factor`` while a sarcomere pops), which gives ``r_i <= 1``. Since BDF2's error grows
as h^3, component i alone could take a step ``m_i = r_i^(-1/3)`` times larger, up to h_max.

- *ideal per-component*: every component takes its own step. Cost per unit time is
  ``sum_i 1/m_i``, against ``n`` for one step size.
- *two-level*: the ``f`` components with the largest ``r`` keep the small step; the rest take the
  macro step that the (f+1)-th allows, ratio ``m``. Per unit of the single-rate cost that is
  ``1/m + alpha f / n``, minimised over ``f`` at every step (m at most 64). With ``alpha = 1``
  the fast steps cost their share of a full step. With ``alpha = 4`` they cost four times that,
  for solving the fast subsystem against the rest, which each row's force and the desmin links
  couple it to.

Both are bounds. They count accepted steps only (no rejections, no predictor or interpolation
error, no cost of choosing the fast set), so a working scheme gains less.

It does this in two sets of coordinates:
- **nodes**: node positions and CE lengths, which is what the error test and the outputs (stress,
  Z-disk stagger) measure;
- **elements**: element lengths (adjacent nodes of a row) and CE lengths. A pop there is local,
  because the rest of the row moves 1/N as fast.

For the elements, the script also reports the node error that the two-level partition implies:
the slow elements' errors grow by ``m^3`` and add up along each row into the node positions.

The recorded run is checked against an unrecorded one: same stress and the same steps. The
recording runs the step loop one accepted step per call, which does not change the steps.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from collections import deque
from pathlib import Path

os.environ.setdefault("NUMBA_NUM_THREADS", "1")
sys.path.insert(0, str(Path(__file__).resolve().parent))  # records.py, beside this script
import numpy as np  # noqa: E402
from records import add_record_option, write_record  # noqa: E402

import fiber  # noqa: E402
from fiber.numerics.solvers import implicit  # noqa: E402

ALPHAS = (1.0, 4.0)
MAX_RATIO = 64.0
MAX_FAST = 400  # the fast sets searched per step (the optimum stays below ~100)


class Bound:
    """Streams the accepted steps of one run and accumulates the cost models above."""

    def __init__(self, integrator):
        m = integrator.mesh
        self.nrow, self.n_elem, self.vmax = m.nrow, m.n_elem, m.vmax
        tol = integrator.tolerances
        self.atol, self.pop, self.h_max = tol.atol_um, tol.pop_factor, tol.h_max_s
        self.integrator = integrator  # its stimulation is known once a phase starts
        self.hist = deque(maxlen=4)
        self.rows = {"nodes": [], "elements": []}
        self.node_error = []

    def add(self, t, x, lce):
        self.hist.append((t, x, lce))
        if len(self.hist) < 4:
            return
        ts = np.array([p[0] for p in self.hist])
        if not ts[0] > self.integrator.stimulation()[0] or not np.all(np.diff(ts) > 0):
            return  # the step history of the activation phase only
        X = np.array([p[1] for p in self.hist])
        L = np.array([p[2] for p in self.hist])
        w = np.array([1.0 / np.prod([ts[a] - ts[b] for b in range(4) if b != a]) for a in range(4)])
        h, hp = ts[3] - ts[2], ts[2] - ts[1]
        r = h / hp
        scale = h * (1 + r) / (1 + 2 * r) * h * (h + hp)  # h_eff h (h + h_prev), as the step control
        # the tolerance the step was taken at (a group of ECM rows has no CE)
        popping = L.shape[1] > 0 and np.max(L[2] - L[1]) > self.vmax * hp
        tol = self.atol * (self.pop if popping else 1.0)
        e_nodes = scale * (w @ X) / tol
        e_ce = scale * (w @ L) / tol
        e_elem = np.diff(e_nodes.reshape(self.n_elem + 1, self.nrow), axis=0).ravel()
        for name, comp in (("nodes", np.concatenate([e_nodes, e_ce])),
                           ("elements", np.concatenate([e_elem, e_ce]))):
            a = np.abs(comp)
            n = a.size
            inv_m = np.maximum(np.cbrt(a), h / self.h_max)  # 1 / the step ratio a component allows
            largest = np.sort(inv_m)[::-1][:MAX_FAST]
            f = np.arange(largest.size)
            ratio = np.maximum(1.0 / np.maximum(largest, 1.0 / MAX_RATIO), 1.0)
            row = {"ideal": float(inv_m.mean()), "fail2": int((a > 1 / 8).sum()),
                   "fail4": int((a > 1 / 64).sum()), "n": n}
            for alpha in ALPHAS:
                cost = 1.0 / ratio + alpha * f / n
                j = int(np.argmin(cost))
                row[alpha] = (float(cost[j]), int(f[j]), float(ratio[j]))
            self.rows[name].append(row)
            if name == "elements":
                _, f_fast, ratio_fast = row[ALPHAS[-1]]
                slow = np.ones(comp.size, bool)
                slow[np.argsort(-a)[:f_fast]] = False
                grown = np.where(slow[:e_elem.size], e_elem * ratio_fast ** 3, e_elem)
                cum = np.cumsum(grown.reshape(self.n_elem, self.nrow), axis=0)
                self.node_error.append(float(np.abs(cum).max()))

    def summary(self) -> dict:
        out = {}
        for name, rows in self.rows.items():
            col = {key: np.array([r[key] for r in rows]) for key in ("ideal", "fail2", "fail4", *ALPHAS)}
            fast, ratio = col[ALPHAS[-1]][:, 1], col[ALPHAS[-1]][:, 2]  # the dearer fast part's optimum
            fail2, fail4 = col["fail2"], col["fail4"]
            out[name] = {
                "components": rows[0]["n"],
                "ideal_per_component_x": float(1 / col["ideal"].mean()),
                **{f"two_level_alpha{a:g}_x": float(1 / col[a][:, 0].mean()) for a in ALPHAS},
                "fast_set_median": float(np.median(fast)),
                "macro_ratio_median": float(np.median(ratio)),
                "failing_at_2x_median": float(np.median(fail2)),
                "failing_at_4x_median": float(np.median(fail4)),
                "failing_at_4x_quartiles": [float(np.percentile(fail4, 25)), float(np.percentile(fail4, 75))],
            }
        ne = np.array(self.node_error)
        out["elements"]["node_error_over_tol"] = {
            "median": float(np.median(ne)), "p90": float(np.percentile(ne, 90)),
            "share_above_1": float((ne > 1).mean())}
        out["steps_analysed"] = len(self.rows["nodes"])
        return out


def _case(args):
    if args.morris_point is None:
        rows, cols = args.mesh
        return (fiber.FixedEnd(sl_activation_um=args.sl_activation_um),
                fiber.Params.create(n_myofibrils=rows, n_sarcomeres=cols))
    from fiber.studies.global_sensitivity.study import GlobalStudy
    study = GlobalStudy.from_yaml("config/config.yaml", "config/global.yaml",
                                  "config/global_paper_mesh.yaml")
    point = study.points("morris")[args.morris_point]
    return study.fixed_end, fiber.Params.create(**point.overrides)


def _mesh(text: str) -> tuple[int, int]:
    try:
        rows, cols = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected RxN, e.g. 10x200 (got {text!r})") from None
    return rows, cols


def main(argv: list[str] | None = None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--sl-activation-um", type=float, default=3.4)
    ap.add_argument("--morris-point", type=int, default=None,
                    help="a Morris point of config/global.yaml on the 10 x 200 mesh instead of the default set")
    ap.add_argument("--mesh", type=_mesh, default=(10, 200), metavar="RxN",
                    help="myofibrils x sarcomeres of the default set (default 10x200)")
    ap.add_argument("--desmin", default="wt", help="wt, or a fraction of the links (as `fiber run`)")
    ap.add_argument("--placement", default="random", help="of a fraction: random | ecm | central")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--out", type=Path, default=None)
    add_record_option(ap)
    args = ap.parse_args(argv)
    protocol, params = _case(args)
    try:
        desmin = fiber.Desmin.parse(args.desmin, args.placement)
    except (ValueError, fiber.ParameterError) as exc:
        ap.error(f"--desmin/--placement: {exc}")

    t0 = time.perf_counter()
    plain = fiber.simulate(protocol, params, desmin, seed=args.seed)
    wall = time.perf_counter() - t0

    bounds = []
    run, init = implicit.ImplicitIntegrator._run, implicit.ImplicitIntegrator.__init__

    def recording_init(self, *a, **k):
        init(self, *a, **k)
        self.multirate_bound = Bound(self)  # one per row group when the rows are stepped apart
        bounds.append(self.multirate_bound)

    def recording_run(self, t_stop, exact):
        if exact:  # a phase end: its steps are clipped to it, as in the unrecorded run
            run(self, t_stop, True)
            self.multirate_bound.add(self.t, self.x, self.lce)
            return
        while self.t < t_stop - 1e-12:  # one accepted step per call
            run(self, self.t + 2e-12, False)
            self.multirate_bound.add(self.t, self.x, self.lce)

    implicit.ImplicitIntegrator.__init__ = recording_init
    implicit.ImplicitIntegrator._run = recording_run
    try:
        recorded = fiber.simulate(protocol, params, desmin, seed=args.seed)
    finally:
        implicit.ImplicitIntegrator.__init__, implicit.ImplicitIntegrator._run = init, run
    same = (recorded.summary["fixed_end_stress_kPa"] == plain.summary["fixed_end_stress_kPa"]
            and recorded.summary["n_steps"] == plain.summary["n_steps"])
    if not same or len(bounds) != 1:
        raise SystemExit("the recorded run differs from the unrecorded one, or its rows were stepped "
                         "apart in groups (N-6; too few links): no bound")
    result = {"case": (f"Morris point {args.morris_point}" if args.morris_point is not None
                       else f"default set, {args.mesh[0]} x {args.mesh[1]}, {args.sl_activation_um} um"),
              "desmin": args.desmin, "placement": args.placement, "seed": args.seed, "steps": plain.summary["n_steps"],
              "rejected": plain.summary["n_rejected"], "wall_s": round(wall, 2),
              "stress_kPa": plain.summary["fixed_end_stress_kPa"], **bounds[0].summary()}

    print(f"{result['case']}, desmin {args.desmin} {args.placement}, seed {args.seed}: {result['steps']} steps "
          f"({result['rejected']} rejected), {wall:.2f} s; {result['steps_analysed']} steps analysed")
    for name in ("nodes", "elements"):
        r = result[name]
        q = r["failing_at_4x_quartiles"]
        print(f"  {name:8s} ({r['components']} components): ideal per-component "
              f"{r['ideal_per_component_x']:.2f}x, two-level {r['two_level_alpha1_x']:.2f}x "
              f"(alpha 1), {r['two_level_alpha4_x']:.2f}x (alpha 4; fast set {r['fast_set_median']:.0f}, "
              f"macro ratio {r['macro_ratio_median']:.2f}); failing at 2x / 4x the step: "
              f"{r['failing_at_2x_median']:.0f} / {r['failing_at_4x_median']:.0f} ({q[0]:.0f}-{q[1]:.0f})")
    ne = result["elements"]["node_error_over_tol"]
    print(f"  node error implied by the elements' two-level partition: median {ne['median']:.1f}x, "
          f"90th percentile {ne['p90']:.1f}x the tolerance, above it at {100 * ne['share_above_1']:.0f} % "
          "of the steps")
    if args.out:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(json.dumps(result, indent=1))
    if args.record:
        write_record("multirate_bound", args, result)
    return result


if __name__ == "__main__":
    main()

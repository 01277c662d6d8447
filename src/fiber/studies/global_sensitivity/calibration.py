"""Joint calibration on top of the global study: where in the plausible space do most findings pass?

Three steps, all inside the plausible ranges (every factor's range is plausible by
construction, and the readings of ``fiber.studies.paper.validation.CHOICES`` are factors; a point is
``plausible`` when the constants they set are in range too, :func:`.factors.plausible`):

1. **Sampled**: over every simulated point (screening and Sobol stage), each finding's pass
   rate (also over the plausible points), the best value of its metric reachable
   alone, and the point that passes the most findings together (:func:`sampled`).
2. **Surrogate**: a smooth radial-basis surrogate (scipy's ``RBFInterpolator``) of every
   continuous metric over the Sobol factors, fitted to all points (the other factors vary in
   the Morris points and act as noise, hence the smoothing); scipy's differential evolution
   then minimises the summed violation of the findings' target intervals over those factors,
   the others at their defaults, with a steep penalty outside the plausible ranges
   (:func:`.factors.implausibility`; :func:`propose`).
3. **Check**: the proposed set and the plausible sampled points that pass the most
   findings (:func:`candidates`) are simulated like any point, with more seeds, and compared
   with the default set at the same seeds (the workflow's ``global_calibration`` rule).

Findings judged only by a significance test or a shape (4, 5a, 5b, 6a, 6b, 7a, 7b, 8) enter
through their verdicts; the others through the metrics of :data:`TARGETS`.
"""

from __future__ import annotations

import json
import logging
import math
from collections.abc import Sequence
from typing import Any

import numpy as np
import pandas as pd

from fiber.model.params import Params
from fiber.studies.global_sensitivity.evaluate import FINDINGS, evaluate_point, verdict_columns
from fiber.studies.global_sensitivity.factors import implausibility, point_overrides, select
from fiber.studies.global_sensitivity.study import GlobalStudy

# finding -> (output, low, high) intervals it needs, as fiber.studies.paper.validation judges them
TARGETS: dict[str, tuple[tuple[str, float, float], ...]] = {
    "1": (("deficit_percent", 10.0, 30.0),),
    "2": (("att_ecm_1", 25.0, 55.0), ("att_random_1", 0.0, 25.0), ("att_central_1", -math.inf, 10.0)),
    "3": (("att_ecm_50", 90.0, math.inf), ("att_random_50", 75.0, 97.0), ("att_central_90", 75.0, math.inf)),
    "12": (("att_interfaces", 75.0, math.inf),),
    "5c": (("passive_sl_cv_percent", 0.5, 2.0),),
}
SCALE = {"passive_sl_cv_percent": 1.0}  # violations in units of this (default 10 %-points)
STRUCTURAL = ("ecm_model", "myofibril_section", "placement_columns")


def violation(values: pd.DataFrame | dict[str, Any], findings: Sequence[str] = tuple(TARGETS)) -> np.ndarray:
    """Summed distance of the metrics outside their target intervals (0 where all are met)."""
    total = 0.0
    for fid in findings:
        for out, lo, hi in TARGETS[fid]:
            y = np.asarray(values[out], float)
            s = SCALE.get(out, 10.0)
            total = total + (np.clip(lo - y, 0, None) + np.clip(y - hi, 0, None)) / s
    return np.asarray(total, float)


def sampled(points: pd.DataFrame) -> dict[str, Any]:
    """Per finding over the simulated points (every constant in range): pass rate, pass rate
    over the plausible points, best metric alone, and the point passing the
    most findings together."""
    ok = points[points["error"] == ""]
    plausible = ok["plausible"] == 1.0
    rows = []
    for fid in FINDINGS:
        v = ok[f"pass_{fid}"].dropna()
        vp = ok.loc[plausible, f"pass_{fid}"].dropna()
        row = {"finding": fid, "judged": len(v), "passes": int(v.sum()),
               "rate": float(v.mean()) if len(v) else math.nan,
               "judged_plausible": len(vp), "passes_plausible": int(vp.sum())}
        if fid in TARGETS and len(ok):
            # the point nearest the finding's target intervals, and its metrics
            dist = violation(ok, [fid])
            best = ok.iloc[int(np.nanargmin(dist))]
            row["best_violation"] = float(np.nanmin(dist))
            row["best_point"] = f"{best.get('stage', '')} {best['point']}".strip()
            row["best_plausible"] = bool(best["plausible"] == 1.0)
            row.update({f"best_{out}": float(best[out]) for out, _, _ in TARGETS[fid]})
        rows.append(row)
    joint = ok.sort_values(["n_pass", "deficit_percent"], ascending=False).head(1)
    return {"findings": pd.DataFrame(rows), "joint": joint, "n": len(ok), "failed": len(points) - len(ok),
            "n_plausible": int(plausible.sum())}


def candidates(points: pd.DataFrame, n: int = 3) -> list[dict[str, Any]]:
    """The plausible sampled points that pass the most findings (ties: the
    smaller violation of the target intervals), as Params overrides to check with more seeds."""
    ok = points[(points["error"] == "") & (points["plausible"] == 1.0)].copy()
    ok["violation"] = violation(ok)
    top = ok.sort_values(["n_pass", "violation"], ascending=[False, True]).head(n)
    out = []
    for _, r in top.iterrows():
        over = {k[4:]: _plain(v) for k, v in r.items() if k.startswith("set_") and pd.notna(v)}
        out.append({"name": f"{r.get('stage', 'point')} {int(r['point'])}", "overrides": over,
                    "n_pass": float(r["n_pass"])})
    return out


def n_candidates(study: GlobalStudy) -> int:
    """``global_sensitivity.calibration.candidates`` (default 3): sampled sets checked beside the proposal."""
    return study.block.calibration.candidates


def _plain(v: Any) -> Any:
    return v.item() if hasattr(v, "item") else v


def structural_effects(points: pd.DataFrame) -> pd.DataFrame:
    """Pass rate of every finding at each level of each structural factor."""
    ok = points[points["error"] == ""]
    rows = []
    for name in STRUCTURAL:
        col = f"set_{name}"
        default = getattr(Params(), name)
        levels = ok[col].fillna(default) if col in ok else pd.Series(default, index=ok.index)
        for level, g in ok.groupby(levels):
            row = {"factor": name, "level": level, "points": len(g)}
            for fid in FINDINGS:
                row[f"rate_{fid}"] = float(g[f"pass_{fid}"].mean())
            rows.append(row)
    return pd.DataFrame(rows)


def propose(study: GlobalStudy, points: pd.DataFrame, factors: Sequence[str], seed: int = 1,
            smoothing: float = 1.0) -> dict[str, Any]:
    """The Params overrides the surrogate predicts to meet the most target intervals.

    Returns the unit row over ``factors``, the overrides, the surrogate's predicted metrics and
    its leave-one-out error per metric (how far to trust it)."""
    from scipy.interpolate import RBFInterpolator
    from scipy.optimize import differential_evolution

    fs = select(list(factors))
    names = [f.name for f in fs]
    ok = points[points["error"] == ""]  # every simulated point informs the surrogate
    X = _unit(ok, fs, study)
    outs = sorted({out for t in TARGETS.values() for out, _, _ in t})
    Y = ok[outs].to_numpy(float)
    keep = np.isfinite(Y).all(axis=1)
    X, Y = X[keep], Y[keep]
    mu, sd = Y.mean(axis=0), Y.std(axis=0) + 1e-12
    model = RBFInterpolator(X, (Y - mu) / sd, kernel="thin_plate_spline", smoothing=smoothing)

    def predict(u: np.ndarray) -> dict[str, float]:
        y = model(np.atleast_2d(u))[0] * sd + mu
        return {o: float(v) for o, v in zip(outs, y)}

    base = study.base

    def params_at(u: np.ndarray) -> Params:
        return base.replace(**point_overrides(fs, np.clip(u, 0.0, 1.0), base))

    def objective(u: np.ndarray) -> float:
        u = _snap(u, fs)
        # the set must stay plausible as a whole: a steep penalty outside the ranges
        return float(violation(predict(u))) + 100.0 * implausibility(params_at(u))

    res = differential_evolution(objective, [(0.0, 1.0)] * len(fs), seed=seed, tol=1e-6, maxiter=200,
                                 polish=False)
    u = _snap(res.x, fs)
    default = Params().model_dump()
    over = {k: v for k, v in params_at(u).model_dump().items() if v != default[k]}
    # leave-one-out error of the surrogate (a cheap honesty check)
    loo = {}
    if len(X) > 10:
        errs = np.zeros_like(Y)
        for i in range(len(X)):
            m = np.ones(len(X), bool)
            m[i] = False
            r = RBFInterpolator(X[m], (Y[m] - mu) / sd, kernel="thin_plate_spline", smoothing=smoothing)
            errs[i] = r(X[i:i + 1])[0] * sd + mu - Y[i]
        loo = {o: float(np.sqrt(np.mean(errs[:, j] ** 2))) for j, o in enumerate(outs)}
    return {"factors": names, "unit": [float(x) for x in u], "overrides": over, "predicted": predict(u),
            "predicted_violation": float(violation(predict(u))),
            "implausibility": implausibility(params_at(u)), "loo_rmse": loo,
            "training_points": int(len(X))}


def _unit(points: pd.DataFrame, fs, study: GlobalStudy) -> np.ndarray:
    """Unit coordinates of every point over ``fs``; a point that did not vary a factor (a Sobol
    point, the default point) sits at the base set's value of it."""
    cols = []
    for f in fs:
        col = points.get(f"u_{f.name}")
        fill = f.unit_of(study.base)
        cols.append(col.fillna(fill).to_numpy(float) if col is not None else np.full(len(points), fill))
    return np.column_stack(cols)


def _snap(u: np.ndarray, fs) -> np.ndarray:
    """Choice factors at the centre of their level's interval (a surrogate is smooth in them)."""
    u = np.array(u, float)
    for i, f in enumerate(fs):
        if f.scale == "choice":
            k = len(f.levels)
            u[i] = (min(int(u[i] * k), k - 1) + 0.5) / k
    return u


def calibrate(study: GlobalStudy, points: pd.DataFrame, factors: Sequence[str],
              n_jobs: int = 1) -> tuple[pd.DataFrame, dict[str, Any]]:
    """Propose a set (:func:`propose`) and simulate it beside the default set and the best
    sampled :func:`candidates`, over the calibration's seeds.

    Returns the checked sets (one row each: outputs and verdicts) and the summary: the
    proposal, counts of sampled, failed and plausible points, per-finding and joint pass rates
    (:func:`sampled`) and the effects of the structural factors (:func:`structural_effects`).
    """
    from joblib import Parallel, delayed

    log = logging.getLogger(__name__)
    proposal = propose(study, points, factors, seed=study.calibration["seed"])
    log.info("proposal %s", proposal)
    seeds = list(range(1, study.calibration["seeds"] + 1))
    sets = {"default": study.points("default")[0].overrides, "calibrated": proposal["overrides"]}
    sets.update({c["name"]: c["overrides"] for c in candidates(points, n_candidates(study))})
    results = Parallel(n_jobs=n_jobs)(
        delayed(evaluate_point)(over, seeds, study.fixed_end, study.passive, study.integrator)
        for over in sets.values())
    rows = []
    for (name, over), r in zip(sets.items(), results):
        rows.append({"set": name, "seeds": len(seeds), "error": r.error or "", "wall_s": r.wall_s,
                     "overrides": json.dumps(over, sort_keys=True), **r.outputs,
                     **verdict_columns(r.verdicts)})
        log.info("%s: %s %s", name, r.outputs, r.verdicts)
    summary = sampled(points)
    out = {"proposal": proposal, "sampled_points": summary["n"], "failed_points": summary["failed"],
           "plausible_points": summary["n_plausible"],
           "findings": summary["findings"].to_dict(orient="records"),
           "joint": summary["joint"].to_dict(orient="records"),
           "structural": structural_effects(points).to_dict(orient="records")}
    return pd.DataFrame(rows), out

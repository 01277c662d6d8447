"""Analysis of the global study's points with SALib: collect, Morris and Sobol indices, selection.

These functions read what the points wrote (:meth:`GlobalStudy.write_point`) and never run a
simulation, so editing them reruns the analyses but no point.
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pandas as pd

from fiber.studies.global_sensitivity.evaluate import OUTPUTS, verdict_columns
from fiber.studies.global_sensitivity.factors import select
from fiber.studies.global_sensitivity.study import GlobalStudy

# An attenuation divides by the deficit, so it blows up where the deficit vanishes (part of the
# space has none) and its elementary effects then measure that, not desmin. The stress a
# condition restores, in % of wild type (attenuation x deficit / 100), is well defined
# everywhere: the analyses use it; the attenuations stay in the tables for the verdicts.
RESTORED = {f"restored_{a[4:]}": a for a in OUTPUTS if a.startswith("att_")}
# The ECM modulus at the activation SL is now a factor itself (G-1) and ``plausible`` a flag of
# the set: both describe the inputs, not the fiber, so neither is analysed.
DESCRIPTORS = ("ecm_modulus_at_activation_MPa", "plausible")
ANALYSED: dict[str, str] = {
    **{k: v for k, v in OUTPUTS.items() if not k.startswith("att_") and k not in DESCRIPTORS},
    **{r: OUTPUTS[a].replace("attenuation of the deficit by", "stress restored by")
       .replace("attenuation by", "stress restored by").replace("[%]", "[% of wild type]")
       for r, a in RESTORED.items()},
}


def collect(study: GlobalStudy, stage: str, paths: Sequence[str | os.PathLike] | None = None) -> pd.DataFrame:
    """One row per point: index, unit values (``u_*``), Params set (``set_*``), outputs, verdicts."""
    if paths is None:
        paths = sorted(Path(study.stage_dir(stage), "points").glob("*.parquet"))
    rows = []
    for p in paths:
        m = study.read_point(p)
        row = {"point": m["index"], "error": m["error"] or "", "wall_s": m["wall_s"],
               "source_fingerprint": m["source_fingerprint"] or ""}
        row.update({f"u_{n}": u for n, u in zip(m["factors"], m["unit"])})
        row.update({f"set_{k}": v for k, v in m["overrides"].items()})
        row.update(m["outputs"])
        row.update({r: row[a] * row["deficit_percent"] / 100 for r, a in RESTORED.items()})
        row.update(verdict_columns(m["verdicts"]))
        rows.append(row)
    codes = {r["source_fingerprint"] for r in rows if r["error"] == ""}
    if len(codes) > 1:
        raise ValueError(f"{stage}: points were made by {len(codes)} versions of the code "
                         f"({', '.join(sorted(codes))}); rerun them before analysing")
    return pd.DataFrame(rows).sort_values("point").reset_index(drop=True)


def analyze(study: GlobalStudy, stage: str, table: pd.DataFrame, selected: Sequence[str] | None = None,
            outputs: Sequence[str] | None = None) -> pd.DataFrame:
    """SALib's Morris or Sobol analysis per output (:data:`ANALYSED`); one row per (output, factor).

    Morris: trajectories containing a failed point (NaN output) are left out. Sobol: an
    output with any failed point, or constant over the sample, is not analysed (Saltelli's
    estimator needs every row and some variance).
    """
    from SALib.analyze import morris as morris_analyze
    from SALib.analyze import sobol as sobol_analyze

    fs = study.stage_factors(stage, selected)
    problem = study.problem(stage, selected)
    names = problem["names"]
    X = table[[f"u_{n}" for n in names]].to_numpy(float)
    rows = []
    for out in outputs or list(ANALYSED):
        Y = table[out].to_numpy(float)
        if stage == "morris":
            k1 = len(fs) + 1
            keep = np.isfinite(Y.reshape(-1, k1)).all(axis=1)
            if keep.sum() < 2:
                continue
            mask = np.repeat(keep, k1)
            res = morris_analyze.analyze(problem, X[mask], Y[mask], num_levels=study.morris["levels"],
                                         seed=study.morris["seed"], print_to_console=False)
            top = float(np.nanmax(res["mu_star"])) or 1.0
            for j, n in enumerate(names):
                rows.append(dict(output=out, factor=n, mu=res["mu"][j], mu_star=res["mu_star"][j],
                                 sigma=res["sigma"][j], mu_star_conf=res["mu_star_conf"][j],
                                 mu_star_norm=res["mu_star"][j] / top, trajectories=int(keep.sum())))
        else:
            if not np.isfinite(Y).all() or np.ptp(Y) == 0:
                continue
            res = sobol_analyze.analyze(problem, Y, calc_second_order=False, seed=study.sobol["seed"],
                                        print_to_console=False)
            blind = unresolved(fs, X)
            for j, n in enumerate(names):
                nan = n in blind
                rows.append(dict(output=out, factor=n, S1=math.nan if nan else res["S1"][j],
                                 S1_conf=math.nan if nan else res["S1_conf"][j],
                                 ST=math.nan if nan else res["ST"][j],
                                 ST_conf=math.nan if nan else res["ST_conf"][j]))
    return pd.DataFrame(rows)


def unresolved(fs: Sequence, X: np.ndarray) -> list[str]:
    """Choice factors the Sobol sample never switches: Saltelli's estimator compares each base
    row A with AB_j, A with column j taken from B, and if every such pair falls in the same level
    the factor's effect is never seen, so its indices are 0 by construction, not by evidence (a
    small base sample of a low-discrepancy sequence can do that: 8 rows did, for a two-level
    factor, in the study's run). Rows are SALib's order, (A, AB_1..AB_k, B) per base sample."""
    k = len(fs)
    out = []
    for j, f in enumerate(fs):
        if f.scale != "choice":
            continue
        n = len(f.levels)
        level = np.minimum((X[:, j] * n).astype(int), n - 1)
        a, ab = level[0::k + 2], level[1 + j::k + 2]
        if (a == ab).all():
            out.append(f.name)
    return out


def select_factors(study: GlobalStudy, morris: pd.DataFrame) -> list[str]:
    """The Sobol factors: a configured list, or the ``n_factors`` largest by mean normalised mu*."""
    if study.sobol["factors"] != "auto":
        return [f.name for f in select(study.sobol["factors"])]
    score = morris.groupby("factor")["mu_star_norm"].mean().sort_values(ascending=False)
    top = set(score.index[: study.sobol["n_factors"]])
    return [f.name for f in study.factors if f.name in top]  # catalogue order


SELECTION_RULE = "largest mean normalised mu* over the outputs"


def stage_tables(study: GlobalStudy, stage: str, paths: Sequence[str | os.PathLike],
                 selected: Sequence[str] | None = None) -> dict:
    """Everything a stage yields from its point files: ``points`` (:func:`collect`),
    ``analysis`` (:func:`analyze`; None for the default point) and, after the Morris stage,
    ``selected``: the Sobol factors (:func:`select_factors`) and the rule that chose them."""
    table = collect(study, stage, list(paths))
    indices = None if stage == "default" else analyze(study, stage, table, selected)
    chosen = ({"factors": select_factors(study, indices), "rule": SELECTION_RULE}
              if stage == "morris" else None)
    return dict(points=table, analysis=indices, selected=chosen)

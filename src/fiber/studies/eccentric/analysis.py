"""Outcomes of the eccentric study: per run, per contraction, per condition; Welch tests and the
verdicts E-1 and E-2 (docs/reference/model/).

Two readings of injury are compared (M-22):

- ``popping``: injury is the isometric force lost from the first to the last contraction
  (``force_decline``), caused in the model only by the damage law acting on overstretched
  sarcomeres;
- ``costamere``: injury follows the load the desmin links carry into the ECM, the peak
  ECM-link force of the first contraction (``ecm_link_load_first_nN``, before any damage).
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
from scipy import stats

from fiber.run.result import read_metadata
from fiber.studies.eccentric.study import EccentricStudy
from fiber.studies.paper.aggregate import check_same_code
from fiber.studies.specs import RunSpec
from fiber.studies.stats import ALPHA, mean_sd, verdict, welch

READINGS = {"popping": "force_decline", "costamere": "ecm_link_load_first_nN"}
SUMMARY_FIELDS = ("force_decline", "capacity_lost", "isometric_stress_first_kPa",
                  "isometric_stress_last_kPa", "peak_stress_first_kPa", "max_sl_um",
                  "overstretched_fraction_first", "overstretched_fraction_mean",
                  "peak_stagger_first_um", "desmin_load_first_nN", "ecm_link_load_first_nN",
                  "ecm_link_load_max_first_nN", "wall_s", "n_steps", "n_rejected")
# outcomes compared between wild type and null (Welch) in every strain x speed x damage case
COMPARED = ("force_decline", "largest_decline", "overstretched_fraction_mean",
            "overstretched_fraction_first", "peak_stagger_first_um", "ecm_link_load_first_nN",
            "peak_stress_first_kPa")


def _labels(study: EccentricStudy, batch: str, spec: RunSpec) -> dict:
    cond = study.condition(batch)
    return dict(family=cond.family, case=cond.case, condition=cond.label,
                desmin_fraction=cond.fraction, placement=cond.placement, strain=cond.strain,
                speed_L_per_s=cond.speed_L_per_s, damage_fraction=cond.damage_fraction,
                seed=spec.seed)


def collect(study: EccentricStudy) -> tuple[pd.DataFrame, pd.DataFrame]:
    """(runs, contractions): one row per run with its summary outcomes, and one per run and
    contraction with the per-contraction table of the result file."""
    runs, contractions = [], []
    for batch, members in study.batches().items():
        for path, spec in members:
            labels = _labels(study, batch, spec)
            meta = read_metadata(path)
            s = meta["summary"]
            runs.append(dict(path=path, **labels, **{k: s.get(k, math.nan) for k in SUMMARY_FIELDS},
                             source_fingerprint=s.get("source_fingerprint", "")))
            table = pd.read_parquet(path, filters=[("table", "==", "contractions")])
            table = table.drop(columns="table").dropna(axis=1, how="all")
            for k, v in labels.items():
                table[k] = v
            contractions.append(table)
    check_same_code(runs, [r["path"] for r in runs])  # tables of mixed models would mislead
    runs = pd.DataFrame(runs)
    contractions = pd.concat(contractions, ignore_index=True)
    contractions["contraction"] = contractions["contraction"].astype(int)
    first = contractions.groupby(["case", "condition", "seed"])["isometric_stress_kPa"].transform("first")
    contractions["isometric_relative"] = contractions["isometric_stress_kPa"] / first
    # the deepest isometric loss at any contraction: a fiber can dip and recover (the null does,
    # once its damaged sarcomeres pop at once and hang on their passive force)
    lowest = contractions.groupby(["case", "condition", "seed"])["isometric_relative"].min()
    runs = runs.join((1.0 - lowest).rename("largest_decline"), on=["case", "condition", "seed"])
    return runs, contractions


def stretch_lengths(study: EccentricStudy) -> pd.DataFrame:
    """SLs of the traced myofibril at the end of every stretch, wild type and null at the
    protocol's strain and speed with the study's damage law (the mechanism figure): one row per
    run, contraction and sarcomere."""
    p = study.protocol
    out = []
    for cond in study.conditions:
        if cond.label not in ("wt", "null") or (cond.strain, cond.speed_L_per_s, cond.damage_fraction) != (
                p.strain, p.speed_L_per_s, p.damage_fraction):
            continue
        for path, spec in study.batches()[cond.batch]:
            both = pd.read_parquet(path, columns=["table", "t_s", "phase", "contraction", "sarcomere", "sl_um"],
                                   filters=[("table", "in", ["time_series", "sl_trace"])])
            ts, tr = (both[both.table == name] for name in ("time_series", "sl_trace"))
            ends = ts[ts.phase == "lengthening"].groupby("contraction").t_s.max()
            for k, t_end in ends.items():
                at = tr[np.isclose(tr.t_s, t_end, rtol=0, atol=1e-9)]
                out.append(pd.DataFrame(dict(condition=cond.label, seed=spec.seed, contraction=int(k),
                                             sarcomere=at.sarcomere.to_numpy(int), sl_um=at.sl_um.to_numpy(float))))
    return pd.concat(out, ignore_index=True) if out else pd.DataFrame(
        columns=["condition", "seed", "contraction", "sarcomere", "sl_um"])


def condition_stats(runs: pd.DataFrame) -> pd.DataFrame:
    """Mean and SD over seeds of every outcome, per condition."""
    keys = ["family", "case", "condition", "desmin_fraction", "placement", "strain",
            "speed_L_per_s", "damage_fraction"]
    values = [c for c in SUMMARY_FIELDS if c not in ("n_steps", "n_rejected")] + ["largest_decline"]
    g = runs.groupby(keys, sort=False)[values]
    out = g.mean().add_prefix("mean_").join(g.std(ddof=1).add_prefix("sd_"))
    out.insert(0, "n", g.size())
    return out.reset_index()


def wt_null_tests(runs: pd.DataFrame) -> pd.DataFrame:
    """Welch's test of null vs wild type for every compared outcome and strain x speed x damage."""
    rows = []
    pair = runs[runs.condition.isin(["wt", "null"])]
    for (case, strain, speed, damage), g in pair.groupby(
            ["case", "strain", "speed_L_per_s", "damage_fraction"], sort=True):
        for outcome in COMPARED:
            wt = g.loc[g.condition == "wt", outcome].to_numpy(float)
            null = g.loc[g.condition == "null", outcome].to_numpy(float)
            t, dof, p = welch(null, wt)
            (mean_wt, sd_wt), (mean_null, sd_null) = mean_sd(wt), mean_sd(null)
            rows.append(dict(case=case, strain=strain, speed_L_per_s=speed, damage_fraction=damage,
                             outcome=outcome, n_wt=wt.size, n_null=null.size,
                             mean_wt=mean_wt, sd_wt=sd_wt, mean_null=mean_null, sd_null=sd_null,
                             t=t, dof=dof, p_value=p))
    return pd.DataFrame(rows)


def content_series(runs: pd.DataFrame, study: EccentricStudy, outcome: str) -> pd.DataFrame:
    """Per placement, the outcome's mean (SD, n) against desmin content 0 (null) .. 1 (wild type),
    at the protocol's strain and speed with the study's damage law."""
    p = study.protocol
    case = runs[(runs.strain == p.strain) & (runs.speed_L_per_s == p.speed_L_per_s)
                & (runs.damage_fraction == p.damage_fraction)]
    rows = []
    for placement in study.placements:
        part = case[(case.placement == placement) | case.condition.isin(["wt", "null"])]
        for f, g in part.groupby("desmin_fraction"):
            x = g[outcome].to_numpy(float)
            mean, sd = mean_sd(x)
            rows.append(dict(placement=placement, desmin_fraction=float(f), n=x.size, mean=mean, sd=sd))
    return pd.DataFrame(rows)


def content_curves(runs: pd.DataFrame, study: EccentricStudy) -> tuple[dict[str, pd.DataFrame],
                                                                        dict[str, tuple[float, ...]]]:
    """Per reading, the injury measure against desmin content (:func:`content_series`) and
    (null mean, null SD, wild-type mean, wild-type SD) at the protocol's strain and speed with
    the study's damage law: what the content figure draws."""
    p = study.protocol
    main = runs[(runs.strain == p.strain) & (runs.speed_L_per_s == p.speed_L_per_s)
                & (runs.damage_fraction == p.damage_fraction)]
    series, ends = {}, {}
    for reading, outcome in READINGS.items():
        series[reading] = content_series(runs, study, outcome)
        wt, null = (main.loc[main.condition == c, outcome].to_numpy(float) for c in ("wt", "null"))
        ends[reading] = (*mean_sd(null), *mean_sd(wt))
    return series, ends


def shape(series: pd.DataFrame, wt: np.ndarray, null: np.ndarray) -> dict:
    """Does the outcome rise with content and saturate (E-2)?

    rising: wild type above null (Welch p < ALPHA) and the means increase with content
    (Spearman rho >= 0.8 over all contents); saturating: a logarithmic curve in content
    (over the contents > 0) fits better than a straight line (higher R^2), and half the rise
    from null to wild type is reached by 25 % desmin.
    """
    s = series.sort_values("desmin_fraction")
    p_rise = welch(wt, null)[2]
    rho = (stats.spearmanr(s.desmin_fraction, s["mean"]).statistic
           if len(s) > 2 and np.ptp(s["mean"]) > 0 else math.nan)
    pos = s[s.desmin_fraction > 0]
    f, y = pos.desmin_fraction.to_numpy(float), pos["mean"].to_numpy(float)
    r2_log = _r2(np.log10(f), y)
    r2_lin = _r2(f, y)
    lo, hi = float(null.mean()), float(wt.mean())
    at_quarter = float(np.interp(0.25, s.desmin_fraction, s["mean"]))
    half = (at_quarter - lo) / (hi - lo) if hi > lo else math.nan  # a fall does not saturate
    rising = bool(wt.mean() > null.mean() and p_rise < ALPHA and rho >= 0.8)
    saturating = bool(r2_log > r2_lin and half >= 0.5)  # NaN compares False
    return dict(p_wt_vs_null=p_rise, spearman_rho=float(rho), r2_log=r2_log, r2_linear=r2_lin,
                rise_at_25pct=half, rising=rising, saturating=saturating)


def _r2(x: np.ndarray, y: np.ndarray) -> float:
    if x.size < 3 or np.ptp(y) == 0:
        return math.nan
    fit = np.polyfit(x, y, 1)
    resid = y - np.polyval(fit, x)
    return float(1.0 - (resid ** 2).sum() / ((y - y.mean()) ** 2).sum())


def verdicts(runs: pd.DataFrame, tests: pd.DataFrame, study: EccentricStudy) -> pd.DataFrame:
    """E-1 (Sam et al.: null less injured) and E-2 (Palmisano et al.: injury rises with desmin
    content and saturates), under each reading (E-1, E-2)."""
    p = study.protocol
    rows = []
    main = tests[(tests.damage_fraction == p.damage_fraction)]
    for reading, outcome in READINGS.items():
        t = main[main.outcome == outcome]
        less = (t.mean_null < t.mean_wt) & (t.p_value < ALPHA)
        more = (t.mean_null > t.mean_wt) & (t.p_value < ALPHA)
        default = t[(t.strain == p.strain) & (t.speed_L_per_s == p.speed_L_per_s)]
        d = default.iloc[0] if len(default) else None
        parts = [bool(x) for x in less]
        rows.append(dict(
            finding="E-1", reading=reading, outcome=outcome,
            statement="desmin-null fibers are injured less than wild type (Sam et al. 2000)",
            cases=int(len(t)), cases_null_less=int(less.sum()), cases_null_more=int(more.sum()),
            wt=float(d.mean_wt) if d is not None else math.nan,
            null=float(d.mean_null) if d is not None else math.nan,
            p_value=float(d.p_value) if d is not None else math.nan,
            verdict=verdict(parts),
            note=("null has no desmin, so no ECM-link load: the direction holds by construction"
                  if reading == "costamere" else "")))
    case = runs[(runs.strain == p.strain) & (runs.speed_L_per_s == p.speed_L_per_s)
                & (runs.damage_fraction == p.damage_fraction)]
    wt = case.loc[case.condition == "wt"]
    null = case.loc[case.condition == "null"]
    for reading, outcome in READINGS.items():
        series = content_series(runs, study, outcome)
        for placement in study.placements:
            sh = shape(series[series.placement == placement], wt[outcome].to_numpy(float),
                       null[outcome].to_numpy(float))
            rows.append(dict(
                finding="E-2", reading=reading, outcome=outcome, placement=placement,
                statement="injury rises with desmin content and saturates (Palmisano et al.)",
                wt=float(wt[outcome].mean()), null=float(null[outcome].mean()),
                p_value=sh["p_wt_vs_null"], spearman_rho=sh["spearman_rho"], r2_log=sh["r2_log"],
                r2_linear=sh["r2_linear"], rise_at_25pct=sh["rise_at_25pct"],
                verdict=verdict([sh["rising"], sh["saturating"]])))
    return pd.DataFrame(rows)


def analyse(study: EccentricStudy) -> dict[str, pd.DataFrame]:
    """Every table of the study, keyed by its file stem."""
    runs, contractions = collect(study)
    tests = wt_null_tests(runs)
    return dict(eccentric_runs=runs, eccentric_contractions=contractions,
                eccentric_conditions=condition_stats(runs), eccentric_tests=tests,
                eccentric_verdicts=verdicts(runs, tests, study),
                eccentric_stretch_sl=stretch_lengths(study))

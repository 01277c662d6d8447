"""Tidy tables across runs and the statistics the paper reports (Results, Figs 4-7, Table 1).

Each run is first reduced to a few small frames (:func:`reduce_run`) so that hundreds of runs
fit in memory; :func:`tables` and the per-table functions combine reduced runs. Runs are
identified by their ``labels`` (``study``: passive | fixed-end | desmin | sensitivity |
length_tension | mesh, plus ``parameter``/``direction`` for sensitivity runs and
``mesh_scale`` for the mesh check); without labels the study follows from the protocol.

Every run records which simulation code made it (``summary.source_fingerprint``, see
:mod:`fiber.provenance`); :func:`reduce_paths` refuses runs of different code, whose tables
would silently mix two models.

Statistics: Welch's unequal-variance t-test, wild type against null, per sarcomere length,
per Z-disk and per time point (the paper's "significantly"), and the desmin-study summary
with attenuation = (s - s_null) / (s_wt - s_null) of the mean fixed-end stress.
"""

from __future__ import annotations

import math
import os
from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np
import pandas as pd
import pyarrow.parquet as pq

from fiber.provenance import source_fingerprint
from fiber.run.result import TABLES, Result, read_metadata, result_file_errors
from fiber.studies.stats import ALPHA, condition_label, mean_sd, welch

RUN_COLUMNS = (
    "study", "condition", "protocol", "desmin_fraction", "placement", "seed", "parameter",
    "direction", "mesh_scale", "sl_activation_um", "n_myofibrils", "n_sarcomeres", "n_links",
    "fixed_end_stress_kPa", "fixed_end_stress_myofibril_kPa", "fixed_end_stress_total_kPa",
    "fixed_end_force_nN", "time_of_peak_s", "passive_stress_at_activation_kPa",
    "final_mean_stagger_um", "final_mean_sl_um", "final_sl_cv", "max_contractile_stress_kPa",
    "passive_m_um", "wall_s",
)
TRACE_STUDIES = ("fixed-end",)
UNKNOWN_CODE = "unknown"  # files written before results recorded their code's fingerprint


class MixedCodeError(ValueError):
    """Runs made by different versions of the simulation code."""


def traced_sarcomeres(n_sarcomeres: int) -> list[int]:
    """Sarcomeres shown in Fig 5: 1, 2, 5, 10, 25, 50, 100 of a 200-sarcomere fiber, scaled."""
    picks = np.rint(np.array([1, 2, 5, 10, 25, 50, 100]) * n_sarcomeres / 200.0).astype(int)
    return sorted({int(min(max(p, 1), n_sarcomeres // 2 or 1)) for p in picks})


def _study(labels: dict, meta: dict) -> str:
    if labels.get("study"):
        return str(labels["study"])
    if meta["protocol"]["kind"] == "passive":
        return "passive"
    return "fixed-end" if meta["desmin"]["fraction"] in (0.0, 1.0) else "desmin"


def run_row(labels: dict, meta: dict) -> dict[str, Any]:
    """One row describing a run: its labels, conditions and summary scalars."""
    s, p, d = meta["summary"], meta["params"], meta["desmin"]
    row = {k: s.get(k, math.nan) for k in RUN_COLUMNS}
    row.update(
        study=_study(labels, meta), protocol=meta["protocol"]["kind"],
        condition=condition_label(d["fraction"], d["placement"]),
        desmin_fraction=float(d["fraction"]), placement=d["placement"] if 0 < d["fraction"] < 1 else "",
        seed=int(meta["seed"]), parameter=labels.get("parameter", ""), direction=labels.get("direction", ""),
        mesh_scale=float(labels.get("mesh_scale", 1.0)),
        sl_activation_um=float(meta["protocol"].get("sl_activation_um", math.nan)),
        n_myofibrils=int(p["n_myofibrils"]), n_sarcomeres=int(p["n_sarcomeres"]),
        max_contractile_stress_kPa=float(p["max_contractile_stress_kPa"]),
        passive_m_um=float(p["passive_m_um"]),
    )
    return row


def read_tables(path: str | os.PathLike, tables: Sequence[str]) -> dict[str, pd.DataFrame]:
    """Only the named tables of a result file (cheaper than :func:`fiber.read_result`)."""
    bad = set(tables) - set(TABLES)
    if bad:
        raise ValueError(f"unknown tables {sorted(bad)}; known: {TABLES}")
    with result_file_errors(path, "corrupt table data"):
        df = pq.read_table(path, filters=[("table", "in", list(tables))]).to_pandas()
    out = {}
    for name in tables:
        part = df[df["table"] == name].drop(columns="table").dropna(axis=1, how="all")
        for col in ("zdisk", "myofibril", "sarcomere"):
            if col in part:
                part[col] = part[col].astype("int64")
        out[name] = part.reset_index(drop=True)
    return out


def _needed_tables(study: str) -> tuple[str, ...]:
    if study == "passive":
        return ("time_series", "stagger")
    if study in TRACE_STUDIES:
        return ("time_series", "stagger", "sl_trace", "sarcomeres")
    return ()


def reduce_run(labels: dict, result: Result | str | os.PathLike) -> dict[str, Any]:
    """The small per-run frames the tables need, from a Result or a result file."""
    if isinstance(result, Result):
        meta = result.metadata()
        study = _study(labels, meta)
        frames = {name: getattr(result, name) for name in _needed_tables(study)}
    else:
        meta = read_metadata(result)
        study = _study(labels, meta)
        frames = read_tables(result, _needed_tables(study)) if _needed_tables(study) else {}
    row = run_row(labels, meta)
    keys = {k: row[k] for k in ("study", "condition", "desmin_fraction", "placement", "seed")}
    code = meta["summary"].get("source_fingerprint") or UNKNOWN_CODE
    out: dict[str, Any] = {"run": row, "source_fingerprint": code}
    if study == "passive":
        ts = frames["time_series"].reset_index(drop=True)
        out["passive_stagger"] = pd.DataFrame({
            **keys, "sample": np.arange(len(ts)), "mean_sl_um": ts["mean_sl_um"].to_numpy(),
            "mean_stagger_um": ts["mean_stagger_um"].to_numpy(), "stress_kPa": ts["stress_kPa"].to_numpy()})
        st = frames["stagger"]
        last = st[st["t_s"] == st["t_s"].max()]
        out["passive_zdisk"] = pd.DataFrame({
            **keys, "zdisk": last["zdisk"].to_numpy(), "mean_sl_um": last["mean_sl_um"].to_numpy(),
            "stagger_um": last["stagger_um"].to_numpy()})
    elif study in TRACE_STUDIES:
        st = frames["stagger"]
        pre = st[st["phase"] != "activation"]
        act = st[st["phase"] == "activation"]
        t0 = pre[pre["t_s"] == pre["t_s"].max()].assign(t_activation_s=0.0)
        course = pd.concat([t0, act]).groupby("t_activation_s", as_index=False)["stagger_um"].mean()
        out["fixed_end_stagger"] = pd.DataFrame({
            **keys, "t_activation_s": course["t_activation_s"].round(9).to_numpy(),
            "mean_stagger_um": course["stagger_um"].to_numpy()})
        last = act[act["t_s"] == act["t_s"].max()]
        out["fixed_end_zdisk"] = pd.DataFrame({
            **keys, "zdisk": last["zdisk"].to_numpy(), "t_activation_s": last["t_activation_s"].to_numpy(),
            "stagger_um": last["stagger_um"].to_numpy()})
        ts = frames["time_series"]
        ts = ts[ts["phase"] == "activation"]
        out["fixed_end_force"] = pd.DataFrame({
            **keys, "t_activation_s": ts["t_activation_s"].round(9).to_numpy(),
            "stress_kPa": ts["stress_kPa"].to_numpy(), "force_total_nN": ts["force_total_nN"].to_numpy(),
            "normalized_force": (ts["stress_kPa"] / row["max_contractile_stress_kPa"]).to_numpy()})
        tr = frames["sl_trace"]
        tr = tr[tr["sarcomere"].isin(traced_sarcomeres(row["n_sarcomeres"]))]
        out["fixed_end_sl_trace"] = pd.DataFrame({
            **keys, "t_activation_s": tr["t_activation_s"].round(9).to_numpy(),
            "myofibril": tr["myofibril"].to_numpy(), "sarcomere": tr["sarcomere"].to_numpy(),
            "sl_um": tr["sl_um"].to_numpy()})
        sar = frames["sarcomeres"]
        out["fixed_end_sarcomeres"] = sar.assign(**keys, passive_m_um=row["passive_m_um"])
    return out


def reduce_paths(paths: Iterable[str | os.PathLike], labels: Iterable[dict] | None = None,
                 n_jobs: int = 1, allow_mixed_code: bool = False) -> list[dict[str, Any]]:
    """:func:`reduce_run` over result files (labels aligned with paths; default none).

    Raises :class:`MixedCodeError` if the runs were made by different simulation code
    (:func:`check_same_code`); ``allow_mixed_code=True`` is for deliberately comparing runs of
    several versions, e.g. in a notebook.
    """
    paths = [str(p) for p in paths]
    labels = list(labels) if labels is not None else [{}] * len(paths)
    if len(labels) != len(paths):
        raise ValueError(f"{len(labels)} labels for {len(paths)} paths")
    if n_jobs == 1 or len(paths) < 8:
        reduced = [reduce_run(lab, p) for lab, p in zip(labels, paths)]
    else:
        from joblib import Parallel, delayed
        reduced = Parallel(n_jobs=n_jobs)(delayed(reduce_run)(lab, p) for lab, p in zip(labels, paths))
    if not allow_mixed_code:
        check_same_code(reduced, paths)
    return reduced


def check_same_code(reduced: Sequence[dict], paths: Sequence[str] | None = None,
                    n_examples: int = 3) -> None:
    """Raise :class:`MixedCodeError` unless every reduced run has the same fingerprint.

    The message counts the runs per fingerprint (files without one count as 'unknown'),
    marks the current code's, names a few files of each other and says how to rerun them.
    """
    groups: dict[str, list[str]] = {}
    for i, r in enumerate(reduced):
        name = paths[i] if paths is not None else f"run {i}"
        groups.setdefault(r.get("source_fingerprint", UNKNOWN_CODE), []).append(name)
    if len(groups) < 2:
        return
    current = source_fingerprint()
    lines = [f"{len(reduced)} runs were made by {len(groups)} different versions of the "
             "simulation code (summary.source_fingerprint); tables of them would mix models:"]
    # the current code's group first, then the largest
    for code, names in sorted(groups.items(), key=lambda kv: (kv[0] != current, -len(kv[1]))):
        note = (" (the current code)" if code == current else
                " (older files that predate the fingerprint)" if code == UNKNOWN_CODE else "")
        lines.append(f"  {len(names)} run(s) with {code}{note}, e.g. " + ", ".join(names[:n_examples]))
    lines.append(
        "Rerun the runs not made by the current code: in the workflow `snakemake -j2 --forcerun "
        "<rule>` for the rules that write them (e.g. simulate_fixed_end), or delete those files "
        "and run snakemake again. (`--rerun-triggers mtime` skips the code check that reruns "
        "them.) To compare versions on purpose, call reduce_paths(..., allow_mixed_code=True).")
    raise MixedCodeError("\n".join(lines))


def _concat(reduced: Sequence[dict], key: str) -> pd.DataFrame:
    parts = [r[key] for r in reduced if key in r]
    return pd.concat(parts, ignore_index=True) if parts else pd.DataFrame()


def runs_table(reduced: Sequence[dict]) -> pd.DataFrame:
    return pd.DataFrame([r["run"] for r in reduced], columns=list(RUN_COLUMNS))


# ------------------------------------------------------------------------- statistics

def compare(df: pd.DataFrame, by: str | Sequence[str], value: str, a: str = "null", b: str = "wt",
            group: str = "condition", alpha: float = ALPHA) -> pd.DataFrame:
    """Mean, SD and n of ``value`` for groups ``a`` and ``b`` per ``by``, with Welch's test of a vs b."""
    by = [by] if isinstance(by, str) else list(by)
    rows = []
    for key, g in df.groupby(by, sort=True):
        key = key if isinstance(key, tuple) else (key,)
        xa = g.loc[g[group] == a, value].to_numpy(float)
        xb = g.loc[g[group] == b, value].to_numpy(float)
        t, dof, p = welch(xa, xb)
        row = dict(zip(by, key))
        for name, x in ((a, xa), (b, xb)):
            row[f"n_{name}"] = int(x.size)
            row[f"mean_{name}"], row[f"sd_{name}"] = mean_sd(x)
        row.update(t=t, dof=dof, p_value=p, significant=bool(p < alpha) if not math.isnan(p) else False)
        rows.append(row)
    return pd.DataFrame(rows)


# ------------------------------------------------------------------------- tables

def fixed_end_stress(reduced: Sequence[dict]) -> pd.DataFrame:
    """One row per fixed-end run."""
    runs = runs_table(reduced)
    return runs[runs["protocol"] == "fixed-end"].reset_index(drop=True)


def passive_stagger(reduced: Sequence[dict]) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Mean stagger vs mean SL per run and sample, and WT-vs-null statistics per sample (Fig 4A)."""
    df = _concat(reduced, "passive_stagger")
    st = compare(df, "sample", "mean_stagger_um")
    sl = df.groupby("sample")["mean_sl_um"].mean()
    st.insert(1, "mean_sl_um", st["sample"].map(sl))
    return df, st


def passive_zdisk(reduced: Sequence[dict]) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Stagger per Z-disk at the end of the stretch per run, and statistics per Z-disk (Fig 4B)."""
    df = _concat(reduced, "passive_zdisk")
    return df, compare(df, "zdisk", "stagger_um")


def fixed_end_stagger(reduced: Sequence[dict]) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Mean stagger over the activation per run, and statistics per time point (Fig 6A)."""
    df = _concat(reduced, "fixed_end_stagger")
    return df, compare(df, "t_activation_s", "mean_stagger_um")


def fixed_end_zdisk(reduced: Sequence[dict]) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Stagger per Z-disk at the end of the activation, and statistics per Z-disk (Fig 6B)."""
    df = _concat(reduced, "fixed_end_zdisk")
    return df, compare(df, "zdisk", "stagger_um")


def fixed_end_force(reduced: Sequence[dict]) -> pd.DataFrame:
    return _concat(reduced, "fixed_end_force")


def fixed_end_sl_trace(reduced: Sequence[dict]) -> pd.DataFrame:
    return _concat(reduced, "fixed_end_sl_trace")


def fixed_end_sarcomeres(reduced: Sequence[dict]) -> pd.DataFrame:
    return _concat(reduced, "fixed_end_sarcomeres")


def attenuation(s: float | np.ndarray, s_null: float, s_wt: float) -> float | np.ndarray:
    """Fraction of the null deficit a condition restores: (s - s_null) / (s_wt - s_null)."""
    gap = s_wt - s_null
    if gap == 0:
        return np.full_like(np.asarray(s, float), np.nan) if np.ndim(s) else math.nan
    return (np.asarray(s, float) - s_null) / gap if np.ndim(s) else (s - s_null) / gap


def desmin_summary(stress: pd.DataFrame, value: str = "fixed_end_stress_kPa") -> pd.DataFrame:
    """Mean and SD of fixed-end stress per desmin fraction and placement (Fig 7).

    Wild type and null are the 100 % and 0 % ends of every placement. Columns include the
    attenuation of the null deficit and Welch's p-values against wild type and against null.
    """
    df = stress[stress["study"].isin(["fixed-end", "desmin"])]
    wt = df.loc[df["condition"] == "wt", value].to_numpy(float)
    null = df.loc[df["condition"] == "null", value].to_numpy(float)
    if wt.size == 0 or null.size == 0:
        raise ValueError("desmin_summary needs wild-type and null fixed-end runs")
    m_wt, m_null = wt.mean(), null.mean()
    placements = sorted(df.loc[df["desmin_fraction"].between(0, 1, inclusive="neither"), "placement"].unique())
    rows = []
    for pl in placements:
        part = df[df["placement"] == pl]
        groups = [(0.0, null), *((f, g[value].to_numpy(float)) for f, g in part.groupby("desmin_fraction")),
                  (1.0, wt)]
        for f, x in groups:
            _, _, p_wt = welch(x, wt)
            _, _, p_null = welch(x, null)
            m, sd = mean_sd(x)
            rows.append(dict(
                placement=pl, desmin_fraction=float(f), desmin_percent=100.0 * float(f), n=int(x.size),
                mean_kPa=m, sd_kPa=sd,
                attenuation=attenuation(m, m_null, m_wt), p_vs_wt=p_wt, p_vs_null=p_null))
    return pd.DataFrame(rows)


def length_tension(reduced: Sequence[dict], value: str = "fixed_end_stress_kPa") -> tuple[pd.DataFrame, pd.DataFrame]:
    """Fixed-end stress vs mean SL at activation per run, and WT-vs-null statistics per SL."""
    runs = runs_table(reduced)
    runs = runs[runs["protocol"] == "fixed-end"].copy()
    runs["sl_activation_um"] = runs["sl_activation_um"].round(6)
    st = compare(runs, "sl_activation_um", value)
    st["deficit_percent"] = 100.0 * (1.0 - st["mean_null"] / st["mean_wt"])
    return runs.reset_index(drop=True), st


def mesh_check(reduced: Sequence[dict]) -> pd.DataFrame:
    """Fixed-end stress and final stagger per mesh size and condition (mean, SD, null deficit)."""
    runs = runs_table(reduced)
    g = runs.groupby(["mesh_scale", "n_myofibrils", "n_sarcomeres", "condition"])
    out = g.agg(n=("seed", "size"), stress_mean_kPa=("fixed_end_stress_kPa", "mean"),
                stress_sd_kPa=("fixed_end_stress_kPa", "std"),
                stagger_mean_um=("final_mean_stagger_um", "mean"),
                wall_mean_s=("wall_s", "mean")).reset_index()
    return out


def sensitivity_table(reduced: Sequence[dict], value: str = "fixed_end_force_nN") -> pd.DataFrame:
    """Table 1 with this model's sensitivity: perturbed runs against wild type of the same seeds."""
    from fiber.studies.paper import sensitivity
    runs = runs_table(reduced)
    base = runs[(runs["study"] == "fixed-end") & (runs["condition"] == "wt")].assign(
        parameter="baseline", direction="")
    pert = runs[runs["study"] == "sensitivity"]
    base = base[base["seed"].isin(pert["seed"])]
    return sensitivity.table1(sensitivity.analyze(pd.concat([base, pert]), value=value))


def tables(reduced: Sequence[dict]) -> dict[str, pd.DataFrame]:
    """Every table the runs allow (keys as under results/tables/)."""
    runs = runs_table(reduced)
    present = set(runs["study"])
    by = {s: [r for r in reduced if r["run"]["study"] == s] for s in present}
    out: dict[str, pd.DataFrame] = {"runs": runs}
    if "passive" in present:
        out["passive_stagger"], out["passive_stagger_stats"] = passive_stagger(by["passive"])
        out["passive_zdisk"], out["passive_zdisk_stats"] = passive_zdisk(by["passive"])
    if "fixed-end" in present:
        fe = by["fixed-end"]
        out["fixed_end_stagger"], out["fixed_end_stagger_stats"] = fixed_end_stagger(fe)
        out["fixed_end_zdisk"], out["fixed_end_zdisk_stats"] = fixed_end_zdisk(fe)
        out["fixed_end_force"] = fixed_end_force(fe)
        out["fixed_end_sl_trace"] = fixed_end_sl_trace(fe)
        out["fixed_end_sarcomeres"] = fixed_end_sarcomeres(fe)
    stress = fixed_end_stress(reduced)
    if len(stress):
        out["fixed_end_stress"] = stress
        conds = set(stress.loc[stress["study"].isin(["fixed-end", "desmin"]), "condition"])
        if {"wt", "null"} <= conds and "desmin" in present:
            out["desmin_summary"] = desmin_summary(stress)
    if "sensitivity" in present and "fixed-end" in present:
        out["sensitivity"] = sensitivity_table(by["sensitivity"] + by["fixed-end"])
    if "length_tension" in present:
        lt = by["length_tension"] + [r for r in by.get("fixed-end", [])]
        out["length_tension"], out["length_tension_stats"] = length_tension(lt)
    if "mesh" in present:
        out["mesh_check"] = mesh_check(by["mesh"] + by.get("fixed-end", []))
    return out

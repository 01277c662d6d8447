"""Figures and the results page of the global study (``results/global_sensitivity.md``).

:func:`morris_figure` draws mu* against sigma per output (one panel each, the leading factors
named); :func:`sobol_figure` draws total-order indices with their confidence intervals and
the first-order ones beside them; :func:`to_markdown` writes the page from the tables the
workflow produces (point tables and SALib analyses of both stages); :func:`build` all of them.
"""

from __future__ import annotations

import json
import math
import re
import textwrap
from collections.abc import Sequence
from typing import Any

import numpy as np
import pandas as pd

from fiber.studies.global_sensitivity.analysis import ANALYSED
from fiber.studies.global_sensitivity.evaluate import FINDINGS
from fiber.studies.global_sensitivity.factors import FACTORS, GROUPS

FINDING_TEXT = {
    "1": "null fixed-end stress 10-30 % below wild type",
    "2": "1 % desmin: ECM 25-55 %, random 0-25 %, central < 10 %",
    "3": "50 %: ECM >= 90 %, random 75-97 %; central >= 75 % only at 90 %",
    "4": "90 % ECM and random not different from wild type",
    "12": "the ECM-interface links alone restore >= 75 %",
    "5a": "passive null stagger significantly above wild type at every SL > 3 um",
    "5b": "passive staggers rise monotonically and convexly, <= 0.5 um",
    "5c": "passive SL variation at 5 um 0.5-2 %",
    "6a": "passive stagger ~0 at the ends, largest mid-fiber",
    "6b": "fixed-end stagger ~0 at the ends, largest mid-fiber",
    "7a": "end sarcomeres shorten, centre lengthens",
    "7b": "null end sarcomeres end shorter than wild type",
    "8": "fixed-end null stagger significantly above wild type at all times",
}


def _short(name: str) -> str:
    """A factor name without its unit suffix, for crowded axes."""
    return re.sub(r"_(percent|kPa|kPa_s|MPa|um|nm|s|links|L_per_s)$", "", name)


def _title(output: str) -> str:
    return textwrap.fill(ANALYSED[output], 42)


def morris_figure(morris: pd.DataFrame, outputs: Sequence[str] | None = None, n_labels: int = 3):
    """mu* (mean absolute elementary effect) vs sigma per output, in the output's units."""
    import matplotlib.pyplot as plt

    # outputs no factor moves (e.g. null staggers when only desmin constants vary) say nothing
    moved = set(morris.loc[morris["mu_star"] > 0, "output"])
    outputs = [o for o in (outputs or ANALYSED) if o in moved]
    ncols = 4
    nrows = max(1, math.ceil(len(outputs) / ncols))
    fig, axes = plt.subplots(nrows, ncols, figsize=(13, 3.2 * nrows), squeeze=False)
    groups = {f.name: f.group for f in FACTORS}
    palette = ("#1f4fd1", "#ff7f0e", "#d62728", "#2ca02c", "#9467bd")
    colors = {g: palette[i % len(palette)] for i, g in enumerate(GROUPS)}  # every group is drawn
    for ax, out in zip(axes.flat, outputs):
        g = morris[morris["output"] == out]
        for grp, col in colors.items():
            part = g[g["factor"].map(groups) == grp]
            ax.errorbar(part["mu_star"], part["sigma"], xerr=part["mu_star_conf"], fmt="o", ms=3,
                        color=col, ecolor="0.75", elinewidth=0.6, label=grp)
        for r in g.nlargest(n_labels, "mu_star").itertuples():
            ax.annotate(_short(r.factor), (r.mu_star, r.sigma), fontsize=6, xytext=(3, 2),
                        textcoords="offset points")
        lim = max(g["mu_star"].max(), g["sigma"].max(), 1e-12) * 1.15
        ax.plot([0, lim], [0, lim], color="0.85", lw=0.6, zorder=0)  # sigma = mu*: strong interaction
        ax.set_xlim(0, lim)
        ax.set_ylim(0, lim)
        ax.set_title(_title(out), fontsize=7)
        ax.set_xlabel("mu* (output units)", fontsize=7)
        ax.set_ylabel("sigma (output units)", fontsize=7)
        ax.tick_params(labelsize=6)
    for ax in axes.flat[len(outputs):]:
        ax.set_visible(False)
    handles, labels = axes.flat[0].get_legend_handles_labels()
    fig.legend(handles, [f"{lab} factors" for lab in labels], loc="lower center", ncol=len(colors), fontsize=8,
               frameon=False)
    fig.suptitle("Morris screening: mean absolute elementary effect (mu*) vs its SD (sigma); "
                 "error bars: 95 % bootstrap CI of mu*", fontsize=9)
    fig.tight_layout(rect=(0, 0.03, 1, 0.97))
    return fig


def sobol_figure(sobol: pd.DataFrame, outputs: Sequence[str] | None = None):
    """Total-order (bars, 95 % CI) and first-order (dots) Sobol indices per output."""
    import matplotlib.pyplot as plt

    outputs = [o for o in (outputs or ANALYSED) if o in set(sobol["output"])]
    ncols = 4
    nrows = max(1, math.ceil(len(outputs) / ncols))
    fig, axes = plt.subplots(nrows, ncols, figsize=(13, (1.2 + 0.25 * sobol['factor'].nunique()) * nrows), squeeze=False)
    for ax, out in zip(axes.flat, outputs):
        g = sobol[sobol["output"] == out]
        y = np.arange(len(g))
        ax.barh(y, g["ST"], xerr=g["ST_conf"], color="#1f4fd1", alpha=0.7, ecolor="0.3", capsize=2,
                label="total order ST")
        ax.plot(g["S1"], y, "o", color="#d62728", ms=3, label="first order S1")
        ax.set_yticks(y, [_short(f) for f in g["factor"]], fontsize=6)
        ax.axvline(0, color="0.5", lw=0.5)
        ax.set_xlim(-0.1, 1.2)
        ax.set_title(_title(out), fontsize=7)
        ax.set_xlabel("Sobol index (fraction of variance)", fontsize=7)
        ax.tick_params(axis="x", labelsize=6)
    for ax in axes.flat[len(outputs):]:
        ax.set_visible(False)
    handles, labels = axes.flat[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=2, fontsize=8, frameon=False)
    fig.suptitle("Sobol indices of the screened factors (Saltelli estimator; bars: 95 % CI of ST)",
                 fontsize=9)
    fig.tight_layout(rect=(0, 0.03, 1, 0.97))
    return fig


# ----------------------------------------------------------------------- page
def _fmt(v: float, digits: int = 3) -> str:
    return "n/a" if v is None or (isinstance(v, float) and not math.isfinite(v)) else f"{v:.{digits}g}"


def _factor_table(names: Sequence[str]) -> list[str]:
    lines = ["| factor | group | range (scale) | basis |", "|---|---|---|---|"]
    for f in FACTORS:
        if f.name in set(names):
            lines.append(f"| `{f.name}` | {f.group} | {f.describe()} | {f.basis} |")
    return lines


def _ranking(morris: pd.DataFrame) -> pd.DataFrame:
    score = morris.groupby("factor").agg(mean_norm=("mu_star_norm", "mean"), max_norm=("mu_star_norm", "max"))
    top = morris.loc[morris.groupby("factor")["mu_star_norm"].idxmax(), ["factor", "output"]]
    score["most_on"] = top.set_index("factor")["output"]
    return score.sort_values("mean_norm", ascending=False)


def _verdict_rates(points: pd.DataFrame) -> list[str]:
    lines = ["| finding | what it needs | points judged | pass rate | passes at points |",
             "|---|---|---|---|---|"]
    for fid in FINDINGS:
        col = f"pass_{fid}"
        if col not in points:
            continue
        v = points[col].dropna()
        rate = f"{100 * v.mean():.0f} %" if len(v) else "n/a"
        lines.append(f"| {fid} | {FINDING_TEXT[fid]} | {len(v)} | {rate} | {int(v.sum())} |")
    return lines


def best_points(points: pd.DataFrame, n: int = 5) -> pd.DataFrame:
    """The points passing the most findings (ties: the larger deficit first)."""
    ok = points[points["error"] == ""]
    return ok.sort_values(["n_pass", "deficit_percent"], ascending=False).head(n)


def _set_label(name: str) -> str:
    return {"default": "default", "calibrated": "surrogate's set"}.get(name, f"sampled {name}")


def _calibration(cal: dict, checked: pd.DataFrame | None, default_point: dict | None) -> list[str]:
    from fiber.studies.global_sensitivity.calibration import TARGETS

    prop = cal["proposal"]
    by = {r["finding"]: r for r in cal["findings"]}
    sets = checked.set_index("set") if checked is not None else None
    n_seeds = int(sets["seeds"].iloc[0]) if sets is not None else 0
    names = list(sets.index) if sets is not None else []
    lines = ["## Joint calibration", "",
             f"Sampled: {cal['sampled_points']} simulated points, every factor inside its plausible range "
             f"({cal['failed_points']} more failed); {cal['plausible_points']} of them are plausible as a "
             "whole: every reading of `fiber.studies.paper.validation.CHOICES` (factors themselves) and every constant "
             "they set in range, bar the two whose ranges are those readings' (G-6). "
             f"Surrogate: thin-plate radial basis functions over the Sobol factors "
             f"({', '.join(f'`{f}`' for f in prop['factors'])}), fitted to all {prop['training_points']} "
             "simulated points; differential evolution minimises the summed distance of the target "
             "metrics from their intervals (in 10 %-points; SL variation in %-points), with a steep penalty "
             f"outside the plausible ranges (predicted {prop['predicted_violation']:.2f}, implausibility "
             f"{prop['implausibility']:.2g}). The proposed set and the default were then simulated with "
             f"{n_seeds} seeds.", "",
             "| finding | needs | pass rate over the points (plausible points) | "
             "best sampled alone (its metrics) | default, screening seeds | "
             + " | ".join(f"{_set_label(k)}, {n_seeds} seeds" for k in names) + " |",
             "|---|---|---|---|---|" + "---|" * len(names)]

    def verdict(v: float) -> str:
        return "n/a" if v is None or not math.isfinite(v) else ("pass" if v == 1.0 else "fail")

    for fid in FINDINGS:
        r = by.get(fid, {})
        metrics = ", ".join(f"`{o}` {r.get(f'best_{o}', math.nan):.3g}" for o, _, _ in TARGETS.get(fid, ()))
        rate = (f"{100 * r['rate']:.0f} % ({r['passes']}; {r['passes_plausible']} of {r['judged_plausible']})"
                if r.get("judged") else "n/a")
        if fid in TARGETS and r.get("judged"):
            metrics += "" if r.get("best_plausible") else " (implausible)"
        d2 = verdict(default_point.get(f"pass_{fid}")) if default_point else "n/a"
        cells = [verdict(sets.loc[k, f"pass_{fid}"]) for k in names]
        lines.append(f"| {fid} | {FINDING_TEXT[fid]} | {rate} | {metrics or '-'} | {d2} | " + " | ".join(cells) + " |")
    if sets is not None:
        lines += ["", f"Findings passed with {n_seeds} seeds: "
                  + ", ".join(f"{_set_label(k)} {int(sets.loc[k, 'n_pass'])}" for k in names) + ".", "",
                  "| metric | default | surrogate's set: predicted | surrogate's set: simulated | surrogate LOO error |",
                  "|---|---|---|---|---|"]
        for out, pred in prop["predicted"].items():
            lines.append(f"| `{out}` | {_fmt(sets.loc['default', out])} | {_fmt(pred)} | "
                         f"{_fmt(sets.loc['calibrated', out])} | {_fmt(prop['loo_rmse'].get(out, math.nan), 2)} |")
        lines += ["", "The sets (fields that differ from the default parameter set):", ""]
        for k in names[1:]:
            changed = json.loads(sets.loc[k, "overrides"])
            lines.append(f"- {_set_label(k)}: " + ", ".join(
                f"`{f}` = {v:.4g}" if isinstance(v, float) else f"`{f}` = {v}" for f, v in sorted(changed.items())))
    struct = pd.DataFrame(cal["structural"])
    if len(struct):
        lines += ["", "Pass rate of each finding at each level of the structural factors (all points):", "",
                  "| factor | level | points | " + " | ".join(FINDINGS) + " |",
                  "|---|---|---|" + "---|" * len(FINDINGS)]
        for r in struct.to_dict(orient="records"):
            rates = " | ".join("n/a" if not math.isfinite(r[f"rate_{f}"]) else f"{100 * r[f'rate_{f}']:.0f}"
                               for f in FINDINGS)
            lines.append(f"| `{r['factor']}` | {r['level']} | {r['points']} | {rates} |")
    return lines


def to_markdown(morris_points: pd.DataFrame, morris: pd.DataFrame, selected: Sequence[str],
                sobol_points: pd.DataFrame | None = None, sobol: pd.DataFrame | None = None,
                setup: dict | None = None, default_point: dict | None = None,
                calibration: dict | None = None, checked: pd.DataFrame | None = None) -> str:
    setup = setup or {}
    lines = ["# Global sensitivity of the findings (Morris screening, Sobol indices)", ""]
    n_m = len(morris_points)
    failed = morris_points[morris_points["error"] != ""]
    lines += [
        f"Mesh {setup.get('mesh', '?')}, seeds {setup.get('seeds', '?')} per point, "
        f"{setup.get('runs_per_point', '?')} runs per point (passive and fixed-end of wild type and null, "
        "1/50/90 % desmin at the ECM, random and central, and exactly the ECM-interface links). "
        "Each point's verdicts are computed by `fiber.studies.paper.validation.findings`, as in `results/validation.md`, "
        "from that point's runs; findings 9-11 need other designs (Table 1, length-tension, mesh) and "
        "are not judged here. Stress is the myofibril force (M-13).", "",
        "Regenerate with `snakemake -j2 --configfile config/global.yaml`; factors and their reasons: "
        "G-1.", "",
        "## Factors", "", *_factor_table(morris["factor"].unique()), "",
        f"## Screening (Morris): {n_m} points, {setup.get('trajectories', '?')} trajectories, "
        f"{setup.get('levels', '?')} levels", "",
        f"Failed points: {len(failed)}" + ("." if failed.empty else
                                         ": " + "; ".join(f"{r.point}: {r.error[:160]}" for r in failed.itertuples())),
        f"Point wall time: median {morris_points['wall_s'].median():.1f} s, max {morris_points['wall_s'].max():.1f} s "
        f"(sum {morris_points['wall_s'].sum() / 60:.1f} min).", "",
        "Factor ranking: mu* normalised by the largest mu* of each output, averaged over the outputs "
        "(the Sobol stage takes the leading ones).", "",
        "| rank | factor | mean normalised mu* | largest | on output |", "|---|---|---|---|---|"]
    for i, (name, r) in enumerate(_ranking(morris).iterrows(), 1):
        mark = " (Sobol)" if name in selected else ""
        lines.append(f"| {i} | `{name}`{mark} | {r.mean_norm:.2f} | {r.max_norm:.2f} | `{r.most_on}` |")
    lines += ["", "Top three factors per output (mu* +- 95 % CI, sigma, in the output's units):", "",
              "| output | 1st | 2nd | 3rd |", "|---|---|---|---|"]
    for out in ANALYSED:
        g = morris[morris["output"] == out].nlargest(3, "mu_star")
        if g.empty:
            continue
        cells = [f"`{r.factor}` {_fmt(r.mu_star)} +- {_fmt(r.mu_star_conf, 2)} (sigma {_fmt(r.sigma)})"
                 for r in g.itertuples()]
        lines.append(f"| {ANALYSED[out]} | " + " | ".join(cells) + " |")
    lines += ["", "![Morris screening](figures/global_morris.png)", ""]

    if sobol is not None and sobol_points is not None and len(sobol):
        lines += [f"## Sobol indices: {len(sobol_points)} points on {len(selected)} factors", "",
                  "First-order S1 and total ST (+- 95 % bootstrap CI). Factors outside this set are at "
                  "their default values.", "",
                  "| output | " + " | ".join(f"`{f}` S1 / ST" for f in selected) + " |",
                  "|---|" + "---|" * len(selected)]
        for out in ANALYSED:
            g = sobol[sobol["output"] == out].set_index("factor")
            if g.empty:
                continue
            cells = [f"{_fmt(g.loc[f, 'S1'], 2)} / {_fmt(g.loc[f, 'ST'], 2)} +- {_fmt(g.loc[f, 'ST_conf'], 2)}"
                     if f in g.index else "n/a" for f in selected]
            lines.append(f"| {ANALYSED[out]} | " + " | ".join(cells) + " |")
        blind = sorted(f for f, g in sobol.groupby("factor") if g["ST"].isna().all())
        if blind:
            lines += ["", f"n/a: {', '.join(f'`{f}`' for f in blind)} never changes level between a base "
                      "row and the row that takes this factor from the second matrix, at this base-sample "
                      "count, so Saltelli's estimator cannot see it (`analysis.unresolved`); its effect "
                      "is in the Morris screening above."]
        lines += ["", "![Sobol indices](figures/global_sobol.png)", ""]

    allpts = pd.concat([morris_points] + ([sobol_points] if sobol_points is not None else []), ignore_index=True)
    lines += ["## Findings over the sampled space", "",
              f"Over all {len(allpts)} points (both stages). With 2 seeds a Welch test has little power: "
              "5a and 8 (significance at every SL or time) then fail almost everywhere and 4 "
              "(no difference from wild type) passes wherever the deficit itself is significant; the counts "
              "below are read with that in mind.", "",
              *_verdict_rates(allpts), "",
              "Points passing the most findings:", "",
              "| stage point | passes | failed findings | deficit [%] | 1 % ECM [%] | 50 % random [%] | interfaces [%] |",
              "|---|---|---|---|---|---|---|"]
    allpts = allpts.assign(stage=["morris"] * n_m + ["sobol"] * (len(allpts) - n_m))
    for r in best_points(allpts).itertuples():
        fails = [fid for fid in FINDINGS if getattr(r, f"pass_{fid}", math.nan) == 0.0]
        lines.append(f"| {r.stage} {r.point} | {int(r.n_pass)} | {', '.join(fails)} | {_fmt(r.deficit_percent)} "
                     f"| {_fmt(r.att_ecm_1)} | {_fmt(r.att_random_50)} | {_fmt(r.att_interfaces)} |")
    if default_point:
        lines += ["", f"The default parameter set at the same seeds passes {int(default_point['n_pass'])} of these."]
    if calibration:
        lines += ["", *_calibration(calibration, checked, default_point)]
    return "\n".join(lines) + "\n"


def build(morris_points: pd.DataFrame, morris: pd.DataFrame, selected: Sequence[str],
          sobol_points: pd.DataFrame | None = None, sobol: pd.DataFrame | None = None,
          setup: dict | None = None, default_point: dict | None = None,
          calibration: dict | None = None, checked: pd.DataFrame | None = None,
          ) -> tuple[dict[str, Any], str]:
    """The figures (by name: ``morris``, and ``sobol`` when the Sobol stage has indices) and
    the page (:func:`to_markdown`, same arguments)."""
    figures = {"morris": morris_figure(morris)}
    if sobol is not None and len(sobol):
        figures["sobol"] = sobol_figure(sobol)
    page = to_markdown(morris_points, morris, selected, sobol_points, sobol, setup=setup,
                       default_point=default_point, calibration=calibration, checked=checked)
    return figures, page

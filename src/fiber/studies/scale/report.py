"""Figures and the results page of the scale study (``results/scale.md``).

:func:`size_figure` draws the null deficit and the ECM links' restoration against myofibril
count and against the centre's distance from the ECM, planar beside hexagonal;
:func:`attenuation_figure` the Fig 7 attenuations against myofibril count per fraction;
:func:`section_figure` a cross-section map of one hexagonal fiber (per-myofibril end-sarcomere
length, wild type beside null); :func:`to_markdown` the page; :func:`build` all of them from
the study's tables (and the largest bundle's wild-type and null runs), as the workflow writes them.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np
import pandas as pd

from fiber.run.result import Result
from fiber.studies.scale.study import ECM_LINKS

GEOMETRY_STYLE = {"planar": dict(marker="s", ls="--", color="0.35"),
                  "hexagonal": dict(marker="h", ls="-", color="tab:blue")}
PLACEMENT_COLOR = {"ecm": "tab:red", "random": "tab:green", "central": "tab:purple",
                   "ecm_links": "black"}
CLAIMS = {
    "C1": "3D raises the desmin-mediated influence of the ECM (2D is the conservative case)",
    "C2": "with a larger array, random desmin approaches desmin placed away from the ECM",
    "C3": "at larger dimensions the same result: the null staggers more and loses stress, "
          "with the same dependence on desmin location",
}


def _count_axis(ax, counts) -> None:
    """Log axis of myofibril counts labelled with the counts themselves."""
    from matplotlib.ticker import NullFormatter, NullLocator
    ax.set_xscale("log")
    ticks = []
    for c in sorted(set(int(c) for c in counts)):
        if not ticks or c / ticks[-1] > 1.2:  # 19 and 20 would print on top of each other
            ticks.append(c)
    ax.set_xticks(ticks)
    ax.set_xticklabels([str(c) for c in ticks])
    ax.xaxis.set_minor_locator(NullLocator())
    ax.xaxis.set_minor_formatter(NullFormatter())


def size_figure(fibers: pd.DataFrame, atts: pd.DataFrame):
    """(A) null deficit vs myofibril count; (B) vs the centre's distance from the ECM;
    (C) share of the deficit the ECM links alone restore."""
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 3, figsize=(12, 3.8), constrained_layout=True)
    for geo, g in fibers.groupby("geometry", sort=False):
        st = GEOMETRY_STYLE.get(geo, {})
        g = g.sort_values("n_myofibrils")
        for ax, x in ((axes[0], "n_myofibrils"), (axes[1], "max_ecm_distance")):
            ax.errorbar(g[x], g.deficit_myofibril_pct, yerr=g.deficit_myofibril_se_pct, capsize=3,
                        label=geo, **st)
        a = atts[(atts.geometry == geo) & (atts.condition == ECM_LINKS)].sort_values("n_myofibrils")
        if len(a):
            axes[2].errorbar(a.n_myofibrils, 100 * a.attenuation, yerr=100 * a.attenuation_se,
                             capsize=3, label=geo, **st)
    axes[0].set(xlabel="myofibrils", ylabel="null deficit of fixed-end stress (%)")
    axes[1].set(xlabel="centre's distance from the ECM (myofibrils)", ylabel="null deficit (%)")
    axes[2].set(xlabel="myofibrils", ylabel="deficit restored by the ECM links alone (%)")
    _count_axis(axes[0], fibers.n_myofibrils)
    _count_axis(axes[2], fibers.n_myofibrils)
    for ax, letter in zip(axes, "ABC"):
        ax.set_title(letter, loc="left", fontweight="bold")
        ax.legend(frameon=False, loc="best")
    return fig


def attenuation_figure(atts: pd.DataFrame):
    """Attenuation of the null deficit vs myofibril count, one panel per desmin fraction."""
    import matplotlib.pyplot as plt

    partial = atts[atts.condition != ECM_LINKS]
    fractions = sorted(partial.desmin_fraction.unique())
    fig, axes = plt.subplots(1, max(1, len(fractions)), figsize=(4 * max(1, len(fractions)), 3.8),
                             sharey=True, constrained_layout=True, squeeze=False)
    for ax, f in zip(axes[0], fractions):
        sub = partial[np.isclose(partial.desmin_fraction, f)]
        for (geo, pl), g in sub.groupby(["geometry", "placement"], sort=False):
            g = g.sort_values("n_myofibrils")
            st = dict(GEOMETRY_STYLE.get(geo, {}), color=PLACEMENT_COLOR.get(pl, "0.5"))
            dodge = 1.0 + 0.03 * (list(PLACEMENT_COLOR).index(pl) - 1)  # error bars side by side
            ax.errorbar(g.n_myofibrils * dodge, 100 * g.attenuation, yerr=100 * g.attenuation_se,
                        capsize=3, label=f"{pl}, {geo}", **st)
        ax.set(xlabel="myofibrils", title=f"{100 * f:g} % desmin")
        _count_axis(ax, atts.n_myofibrils)
    axes[0][0].set_ylabel("attenuation of the null deficit (%)")
    handles, labels = axes[0][0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside right center", frameon=False)
    return fig


def section_figure(myofibrils: dict[str, pd.DataFrame], title: str = ""):
    """Per-myofibril end-sarcomere length on the cross-section, one panel per condition."""
    import matplotlib.pyplot as plt
    from matplotlib.patches import RegularPolygon

    names = list(myofibrils)
    fig, axes = plt.subplots(1, len(names), figsize=(4.6 * len(names), 4.4), constrained_layout=True,
                             squeeze=False)
    values = np.concatenate([m.end_sl_final_um.to_numpy() for m in myofibrils.values()])
    norm = plt.Normalize(values.min(), values.max())
    cmap = plt.get_cmap("viridis")
    for ax, name in zip(axes[0], names):
        m = myofibrils[name]
        pitch = _pitch(m)
        for _, r in m.iterrows():
            # neighbours lie along y: pointy-top cells of inradius pitch / 2 tile the plane
            ax.add_patch(RegularPolygon((r.y_um, r.z_um), 6, radius=pitch / math.sqrt(3), orientation=0.0,
                                        facecolor=cmap(norm(r.end_sl_final_um)), edgecolor="white", lw=0.3))
        pad = pitch
        ax.set(xlim=(m.y_um.min() - pad, m.y_um.max() + pad), ylim=(m.z_um.min() - pad, m.z_um.max() + pad),
               aspect="equal", xlabel="y (um)", ylabel="z (um)", title=name)
    sm = plt.cm.ScalarMappable(norm=norm, cmap=cmap)
    fig.colorbar(sm, ax=axes[0].tolist(), label="end-sarcomere length at the end of activation (um)",
                 shrink=0.85)
    if title:
        fig.suptitle(title)
    return fig


def _pitch(m: pd.DataFrame) -> float:
    """Distance between neighbouring myofibril centres [um]."""
    pts = m[["y_um", "z_um"]].to_numpy()
    if len(pts) < 2:
        return 1.0
    d = np.hypot(*(pts[:, None, :] - pts[None, :, :]).transpose(2, 0, 1))
    return float(d[d > 0].min())


def _fmt(x: float, nd: int = 1) -> str:
    return "-" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x:.{nd}f}"


def to_markdown(fibers: pd.DataFrame, atts: pd.DataFrame, verdicts: pd.DataFrame,
                figures: dict[str, str], large: pd.DataFrame | None = None,
                seeds: int | None = None) -> str:
    lines = ["# The scale study: the Discussion's conjectures on larger and 3D fibers", "",
             "Generated by the workflow (`snakemake -j2 --configfile config/scale.yaml`) from the runs "
             "under `results/scale/runs`; how to run it: docs/how-to/run-a-study.md, the verdict rules: "
             "S-1..S-3. Stress is the paper's (myofibril force over myofibril area, M-13).",
             "", "## Verdicts", "", "| claim | the Discussion says | verdict | evidence |", "|---|---|---|---|"]
    for _, v in verdicts.iterrows():
        lines.append(f"| {v.claim} | {CLAIMS[v.claim]} | **{v.verdict}** | {v.evidence} |")
    lines += ["", "## Fibers", "",
              f"Mean over {seeds or int(fibers.n_seeds.max())} seeds per condition; deficit = (wt - null) / wt "
              "of the fixed-end stress with its standard error over the per-seed deficits (the same seed "
              "is the same fiber in every condition); p from Welch's test.", "",
              "| geometry | myofibrils x sarcomeres | rows | centre to ECM | myofibrils at ECM | wt stress (kPa) | "
              "null stress (kPa) | deficit (%) | p | fixed-end stagger wt / null (um) | passive stagger wt / null (um) |",
              "|---|---|---|---|---|---|---|---|---|---|---|"]
    for _, r in fibers.iterrows():
        lines.append(
            f"| {r.geometry} | {r.n_myofibrils} x {r.n_sarcomeres} | {r.n_rows} | {r.max_ecm_distance} | "
            f"{100 * r.myofibrils_at_ecm:.0f} % | {_fmt(r.wt_myofibril_kPa)} +- {_fmt(r.wt_myofibril_sd_kPa)} | "
            f"{_fmt(r.null_myofibril_kPa)} +- {_fmt(r.null_myofibril_sd_kPa)} | "
            f"{_fmt(r.deficit_myofibril_pct)} +- {_fmt(r.deficit_myofibril_se_pct)} | {r.p_stress_myofibril:.2g} | "
            f"{_fmt(r.fixed_end_stagger_wt_um, 3)} / {_fmt(r.fixed_end_stagger_null_um, 3)} | "
            f"{_fmt(r.passive_stagger_wt_um, 3)} / {_fmt(r.passive_stagger_null_um, 3)} |")
    lines += ["", "## Attenuation of the null deficit", "",
              "Share of the null deficit a partial content restores (Fig 7), +- its standard error; "
              "`ecm_links` is exactly the fiber's ECM links (finding 12).", ""]
    conds = sorted(atts.condition.unique(), key=lambda c: (c == ECM_LINKS, c))
    fib = [f"{g} {n}" for g, n in fibers[["geometry", "n_myofibrils"]].itertuples(index=False)]
    lines += ["| condition | " + " | ".join(fib) + " |", "|---|" + "---|" * len(fib)]
    for c in conds:
        cells = []
        for g, n in fibers[["geometry", "n_myofibrils"]].itertuples(index=False):
            a = atts[(atts.geometry == g) & (atts.n_myofibrils == n) & (atts.condition == c)]
            cells.append("-" if not len(a) else f"{100 * a.attenuation.iloc[0]:.0f} +- {100 * a.attenuation_se.iloc[0]:.0f}")
        lines.append(f"| {c} | " + " | ".join(cells) + " |")
    if large is not None and len(large):
        r = large.iloc[0]
        lines += ["", "## The large fiber", "",
                  f"{r.geometry} {r.n_myofibrils} x {r.n_sarcomeres} ({r.n_rows} rows, "
                  f"{r.n_rows * (r.n_sarcomeres + 1):,} nodes), {r.n_seeds} seed(s): wild type "
                  f"{_fmt(r.wt_myofibril_kPa)} kPa, null {_fmt(r.null_myofibril_kPa)} kPa, deficit "
                  f"{_fmt(r.deficit_myofibril_pct)} %; fixed-end stagger {_fmt(r.fixed_end_stagger_wt_um, 3)} "
                  f"vs {_fmt(r.fixed_end_stagger_null_um, 3)} um."]
    lines += ["", "## Figures", ""]
    for caption, path in figures.items():
        lines.append(f"![{caption}]({path})")
        lines.append("")
    return "\n".join(lines) + "\n"


def animation_zoom(n_sarcomeres: int) -> int:
    """Sarcomeres the animation shows at each end: the end sarcomeres collapse, so the last
    ~5 % (at least 1, at most half the fiber)."""
    return min(max(1, n_sarcomeres // 20), n_sarcomeres // 2)


def sections(wt: Result, null: Result) -> tuple[dict[str, pd.DataFrame], str]:
    """What :func:`section_figure` draws of one bundle's wild-type and null runs, and its title."""
    title = (f"hexagonal {wt.params.n_myofibrils} x {wt.params.n_sarcomeres}, seed {wt.seed}: "
             "end sarcomeres after activation")
    return {"wild type": wt.myofibrils, "desmin null": null.myofibrils}, title


def build(fibers: pd.DataFrame, atts: pd.DataFrame, verdicts: pd.DataFrame,
          figure_files: Mapping[str, str], section: tuple[Result, Result] | None = None,
          large: pd.DataFrame | None = None, seeds: int | None = None) -> tuple[dict[str, Any], str]:
    """The figures (by name: ``scale_size``, ``scale_attenuation``, with ``section`` (wild-type
    and null runs of one bundle) also ``scale_section``) and the page that shows the figures
    named in ``figure_files`` (paths relative to the page)."""
    figures = dict(scale_size=size_figure(fibers, atts), scale_attenuation=attenuation_figure(atts))
    if section is not None:
        figures["scale_section"] = section_figure(*sections(*section))
    page = to_markdown(fibers, atts, verdicts, dict(figure_files), large=large, seeds=seeds)
    return figures, page

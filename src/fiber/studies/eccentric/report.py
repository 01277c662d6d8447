"""Figures and the results page of the eccentric study (``results/eccentric.md``).

:func:`contractions_figure` draws, per contraction, the isometric stress, the overstretched
fraction, the longest sarcomere and the peak ECM-link force of wild type and null;
:func:`content_figure` the injury of either reading against desmin content per placement;
:func:`grid_figure` the force decline over strain and speed; :func:`mechanism_figure` where
the overstretch goes from contraction to contraction; :func:`to_markdown` the page;
:func:`build` all of them from the study's tables, as the workflow writes them.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import pandas as pd

from fiber.studies.eccentric.analysis import content_curves
from fiber.studies.eccentric.study import EccentricStudy

WT_NULL = {"wt": dict(color="black", ls="-", marker="o", label="wild type"),
           "null": dict(color="tab:orange", ls="--", marker="s", label="desmin null")}
PLACEMENT_COLOR = {"ecm": "tab:red", "random": "tab:green", "central": "tab:purple"}
# the figures of the page, each written as PNG and PDF
FIGURES = ("eccentric_contractions", "eccentric_content", "eccentric_grid", "eccentric_mechanism")
# the tables the page is built from (fiber.studies.eccentric.analysis.analyse)
TABLES = ("eccentric_runs", "eccentric_contractions", "eccentric_conditions", "eccentric_tests",
          "eccentric_verdicts", "eccentric_stretch_sl")
READING_TEXT = {"popping": "force decline after the protocol (popping reading)",
                "costamere": "peak ECM-link force, 1st contraction (costamere reading)"}


def _default_case(runs: pd.DataFrame, protocol) -> pd.DataFrame:
    return runs[(runs.strain == protocol.strain) & (runs.speed_L_per_s == protocol.speed_L_per_s)]


def contractions_figure(contractions: pd.DataFrame, protocol):
    """Per contraction (mean +- SD over seeds) of wild type and null at the protocol's strain and
    speed: (A) isometric stress before the stretch relative to the first contraction, (B)
    fraction of sarcomeres overstretched, (C) longest sarcomere, (D) peak ECM-link force.
    Solid: the study's damage law; thin dotted: the law off (if run)."""
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 2, figsize=(10, 7), constrained_layout=True)
    panels = [("isometric_relative", "isometric stress before stretch\n(relative to contraction 1)", 1.0),
              ("overstretched_fraction", "sarcomeres overstretched\n(beyond filament overlap) [%]", 100.0),
              ("max_sl_um", "longest sarcomere [um]", 1.0),
              ("peak_ecm_link_force_nN", "peak force of the links\ninto the ECM [nN]", 1.0)]
    base = _default_case(contractions, protocol)
    for damage, lw, alpha, suffix in ((protocol.damage_fraction, 1.6, 1.0, ""), (0.0, 1.0, 0.6, ", law off")):
        if damage == protocol.damage_fraction and suffix and damage == 0.0:
            continue
        part = base[base.damage_fraction == damage]
        for cond, style in WT_NULL.items():
            g = part[part.condition == cond]
            if g.empty:
                continue
            for ax, (col, _, scale) in zip(axes.flat, panels):
                st = g.groupby("contraction")[col].agg(["mean", "std"])
                kw = dict(style, label=style["label"] + (suffix or f", damage {damage:g}"), lw=lw, alpha=alpha)
                if suffix:
                    kw.update(ls=":", marker=None)
                ax.errorbar(st.index, scale * st["mean"], yerr=scale * st["std"].fillna(0), capsize=2,
                            ms=4, **kw)
    for ax, (letter, (_, label, _)) in zip(axes.flat, zip("ABCD", panels)):
        ax.set_xlabel("contraction")
        ax.set_ylabel(label)
        ax.set_xticks(range(1, int(contractions.contraction.max()) + 1))
        ax.text(-0.15, 1.02, letter, transform=ax.transAxes, fontweight="bold", fontsize=12)
    handles, labels = axes[0, 0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncol=4, frameon=False, fontsize=8)
    fig.suptitle(f"{protocol.n_contractions} lengthening contractions, {100 * protocol.strain:g} % strain at "
                 f"{protocol.speed_L_per_s:g} L/s from {protocol.sl_activation_um:g} um (mean +- SD over seeds)",
                 fontsize=10)
    return fig


def content_figure(series: dict[str, pd.DataFrame], wt_null: dict[str, tuple[float, float, float, float]]):
    """Injury against desmin content per placement, one panel per reading (mean +- SD over
    seeds); null (content 0) drawn at the left edge as a band, wild type (100 %) as the last point."""
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(series), figsize=(5.2 * len(series), 4), constrained_layout=True,
                             squeeze=False)
    for ax, (reading, s) in zip(axes[0], series.items()):
        scale = 100.0 if reading == "popping" else 1.0
        null_mean, null_sd, wt_mean, wt_sd = wt_null[reading]
        ax.axhspan(scale * (null_mean - null_sd), scale * (null_mean + null_sd), color="tab:orange", alpha=0.15,
                   lw=0, label="desmin null (+- SD)")
        ax.axhline(scale * null_mean, color="tab:orange", ls="--", lw=1)
        for placement, g in s.groupby("placement", sort=False):
            g = g[g.desmin_fraction > 0].sort_values("desmin_fraction")
            ax.errorbar(100 * g.desmin_fraction, scale * g["mean"], yerr=scale * g["sd"], capsize=3, marker="o",
                        ms=4, color=PLACEMENT_COLOR.get(placement, "0.3"), label=f"{placement} placement")
        ax.set_xscale("log")
        ax.set_xlabel("desmin content [% of wild-type links] (log)")
        ax.set_ylabel("force decline [%]" if reading == "popping" else "peak ECM-link force [nN]")
        ax.set_title(READING_TEXT[reading], fontsize=10)
        # the rise is steep at low content: the popping curve leaves its right middle empty
        ax.legend(frameon=False, fontsize=8, loc="center right" if reading == "popping" else "upper left")
    return fig


def grid_figure(stats: pd.DataFrame, damage: float):
    """Force decline (top) and sarcomeres overstretched per contraction (bottom) of wild type
    and null against strain, one column per lengthening speed (mean +- SD over seeds)."""
    import matplotlib.pyplot as plt

    part = stats[stats.condition.isin(["wt", "null"]) & (stats.damage_fraction == damage)]
    speeds = sorted(part.speed_L_per_s.unique())
    fig, axes = plt.subplots(2, len(speeds), figsize=(3.6 * len(speeds) + 0.6, 6.2), sharex=True,
                             sharey="row", constrained_layout=True, squeeze=False)
    rows = (("force_decline", "force decline after\nthe protocol [%]"),
            ("overstretched_fraction_mean", "sarcomeres overstretched\nper contraction [%]"))
    for j, v in enumerate(speeds):
        for i, (col, label) in enumerate(rows):
            ax = axes[i, j]
            for cond, style in WT_NULL.items():
                g = part[(part.condition == cond) & (part.speed_L_per_s == v)].sort_values("strain")
                ax.errorbar(100 * g.strain, 100 * g[f"mean_{col}"], yerr=100 * g[f"sd_{col}"], capsize=3,
                            ms=4, **style)
            if j == 0:
                ax.set_ylabel(label)
            if i == 0:
                ax.set_title(f"lengthening at {v:g} L/s", fontsize=10)
            else:
                ax.set_xlabel("strain per contraction [%]")
    axes[0, 0].legend(frameon=False, fontsize=8, loc="upper left")
    return fig


def mechanism_figure(sl: pd.DataFrame, overlap_end_um: float, seed: int | None = None):
    """Where the overstretch goes, contraction after contraction: the traced myofibril's SL at
    the end of every stretch (one seed, wild type above null), and the share of its sarcomeres
    beyond overlap then that were not beyond it at the end of the first stretch (all seeds)."""
    import matplotlib.pyplot as plt
    from matplotlib.colors import TwoSlopeNorm

    seed = int(sl.seed.min()) if seed is None else seed
    fig = plt.figure(figsize=(11, 5.2), constrained_layout=True)
    grid = fig.add_gridspec(2, 2, width_ratios=[2.2, 1])
    norm = TwoSlopeNorm(vmin=2.0, vcenter=overlap_end_um, vmax=6.0)
    image = None
    for i, cond in enumerate(("wt", "null")):
        ax = fig.add_subplot(grid[i, 0])
        one = sl[(sl.condition == cond) & (sl.seed == seed)]
        if one.empty:
            continue
        m = one.pivot(index="contraction", columns="sarcomere", values="sl_um")
        image = ax.pcolormesh(m.columns, m.index, m.to_numpy(), cmap="RdBu_r", norm=norm, shading="nearest")
        ax.set_ylabel("contraction")
        ax.set_title(f"{WT_NULL[cond]['label']}, seed {seed}: SL at the end of each stretch", fontsize=9)
        ax.set_xlabel("sarcomere (traced myofibril)" if i == 1 else "")
    if image is not None:
        fig.colorbar(image, ax=fig.axes, location="left", shrink=0.8, pad=0.02,
                     label=f"sarcomere length [um] (white: end of overlap, {overlap_end_um:g})")
    ax = fig.add_subplot(grid[:, 1])
    for cond, style in WT_NULL.items():
        part = sl[sl.condition == cond]
        if part.empty:
            continue
        over = part.assign(over=part.sl_um > overlap_end_um)
        first = over[over.contraction == 1].set_index(["seed", "sarcomere"]).over
        over = over.join(first.rename("first"), on=["seed", "sarcomere"])
        new = over.assign(new=over.over & ~over["first"]).groupby(["contraction", "seed"]).new.mean()
        st = new.groupby("contraction").agg(["mean", "std"])
        ax.errorbar(st.index, 100 * st["mean"], yerr=100 * st["std"].fillna(0), capsize=2, ms=4, **style)
    ax.set_xlabel("contraction")
    ax.set_ylabel("beyond overlap at the end of the stretch,\nbut not in contraction 1 [% of sarcomeres]")
    ax.legend(frameon=False, fontsize=8, loc="upper left")
    return fig


# ---------------------------------------------------------------------------- the page
def _fmt(x: float, digits: int = 3) -> str:
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "-"
    return f"{x:.{digits}g}"


def _p(p: float) -> str:
    return "-" if p is None or math.isnan(p) else (f"{p:.1e}" if p < 1e-3 else f"{p:.3f}")


def to_markdown(runs: pd.DataFrame, stats: pd.DataFrame, tests: pd.DataFrame, verdicts: pd.DataFrame,
                figures: dict[str, str], protocol, mesh: str, seeds: int) -> str:
    """The results page: verdicts first, then the numbers behind them."""
    p = protocol
    lines = ["# Lengthening contractions: is desmin-null muscle injured less?", "",
             f"Generated by the workflow (`snakemake -j2 --configfile config/eccentric.yaml`) from "
             f"{len(runs)} runs on a {mesh} fiber, {seeds} seeds per condition. Protocol "
             f"(M-20): {p.n_contractions} contractions from a mean SL of {p.sl_activation_um:g} um, "
             f"{p.isometric_s:g} s isometric, then {100 * p.strain:g} % strain at {p.speed_L_per_s:g} L/s "
             f"(the grid varies both), {p.hold_s:g} s hold, {p.relax_s:g} s relaxation, return and {p.rest_s:g} s rest. "
             f"Damage law (M-22): a sarcomere beyond filament overlap during a contraction keeps "
             f"{1 - p.damage_fraction:g} of its active capacity. Readings and verdict rules: E-1, E-2.",
             "", "## Verdicts", "",
             "| finding | reading | placement | wild type | null | p (Welch) | detail | verdict |",
             "|---|---|---|---|---|---|---|---|"]
    for _, v in verdicts.iterrows():
        scale, unit = (100.0, " %") if v.reading == "popping" else (1.0, " nN")
        if v.finding == "E-1":
            detail = (f"null lower in {int(v.cases_null_less)} of {int(v.cases)} strain x speed cases, "
                      f"higher in {int(v.cases_null_more)}" + (f"; {v.note}" if v.note else ""))
            place = "-"
        else:
            detail = (f"Spearman {v.spearman_rho:.2f}; R^2 log {v.r2_log:.2f} vs linear {v.r2_linear:.2f}; "
                      f"{100 * v.rise_at_25pct:.0f} % of the rise at 25 % desmin")
            place = v.placement
        lines.append(f"| {v.finding} | {v.reading} | {place} | {_fmt(scale * v.wt)}{unit} | "
                     f"{_fmt(scale * v.null)}{unit} | {_p(v.p_value)} | {detail} | **{v.verdict}** |")
    lines += ["", "E-1 compares null with wild type at the default strain and speed (columns) and counts "
              "the strain x speed cases where the difference is significant (p < 0.05). E-2 is judged per "
              "placement at the default strain and speed.", ""]
    main = tests[(tests.strain == p.strain) & (tests.speed_L_per_s == p.speed_L_per_s)
                 & (tests.damage_fraction == p.damage_fraction)].set_index("outcome")
    if {"overstretched_fraction_first", "overstretched_fraction_mean"} <= set(main.index):
        a, b = main.loc["overstretched_fraction_first"], main.loc["overstretched_fraction_mean"]
        lines += ["**Where the difference comes from.** Sarcomeres beyond filament overlap in the first "
                  f"contraction: wild type {100 * a.mean_wt:.1f} %, null {100 * a.mean_null:.1f} % (p = {_p(a.p_value)}); "
                  f"over all {p.n_contractions} contractions, with the damage law acting: wild type "
                  f"{100 * b.mean_wt:.1f} %, null {100 * b.mean_null:.1f} % (p = {_p(b.p_value)}). "
                  "The mechanism figure shows which sarcomeres they are, contraction after contraction.", ""]
    if "largest_decline" in main.index:
        d = main.loc["largest_decline"]
        lines += [f"The experiments' measure is the loss at the last contraction. The deepest loss at any "
                  f"contraction is wild type {100 * d.mean_wt:.1f} %, null {100 * d.mean_null:.1f} % "
                  f"(p = {_p(d.p_value)}): panel A of the first figure shows when it happens.", ""]
    for name, caption in (("eccentric_contractions", "Per contraction, wild type vs null"),
                          ("eccentric_content", "Injury against desmin content, per placement"),
                          ("eccentric_mechanism", "Why: where the overstretch goes, contraction after contraction"),
                          ("eccentric_grid", "Strain and speed")):
        if name in figures:
            lines += [f"### {caption}", "", f"![{caption}]({figures[name]})", ""]
    lines += ["## Wild type vs null in every case", "",
              "| strain | speed [L/s] | damage | outcome | wild type | null | p (Welch) |", "|---|---|---|---|---|---|---|"]
    for _, t in tests.sort_values(["damage_fraction", "strain", "speed_L_per_s", "outcome"]).iterrows():
        lines.append(f"| {100 * t.strain:g} % | {t.speed_L_per_s:g} | {t.damage_fraction:g} | {t.outcome} | "
                     f"{_fmt(t.mean_wt)} +- {_fmt(t.sd_wt, 2)} | {_fmt(t.mean_null)} +- {_fmt(t.sd_null, 2)} | "
                     f"{_p(t.p_value)} |")
    content = stats[(stats.strain == p.strain) & (stats.speed_L_per_s == p.speed_L_per_s)
                    & (stats.damage_fraction == p.damage_fraction)].sort_values(["placement", "desmin_fraction"])
    lines += ["", "## Desmin content (default strain and speed)", "",
              "| condition | force decline [%] | overstretched [%] | ECM-link force [nN] | stagger [um] | wall [s] |",
              "|---|---|---|---|---|---|"]
    for _, c in content.iterrows():
        lines.append(f"| {c.condition} | {100 * c.mean_force_decline:.1f} +- {100 * c.sd_force_decline:.1f} | "
                     f"{100 * c.mean_overstretched_fraction_mean:.1f} | {c.mean_ecm_link_load_first_nN:.0f} | "
                     f"{c.mean_peak_stagger_first_um:.3f} | {c.mean_wall_s:.1f} |")
    lines += ["", f"Total simulation time {runs.wall_s.sum() / 60:.1f} CPU minutes "
              f"({runs.wall_s.median():.1f} s median per run).", ""]
    return "\n".join(lines)


def build(tables: Mapping[str, pd.DataFrame], study: EccentricStudy, figure_files: Mapping[str, str],
          seeds: int) -> tuple[dict[str, Any], str]:
    """The figures (by name, see :data:`FIGURES`) and the page that shows them at
    ``figure_files`` (paths relative to the page), from the study's :data:`TABLES`."""
    p = study.protocol
    runs, stats = tables["eccentric_runs"], tables["eccentric_conditions"]
    series, ends = content_curves(runs, study)
    figures = dict(
        eccentric_contractions=contractions_figure(tables["eccentric_contractions"], p),
        eccentric_content=content_figure(series, ends),
        eccentric_grid=grid_figure(stats, p.damage_fraction),
        eccentric_mechanism=mechanism_figure(tables["eccentric_stretch_sl"],
                                             p.overstretch_sl_um(study.params.lt_zero_long_um)))
    page = to_markdown(runs, stats, tables["eccentric_tests"], tables["eccentric_verdicts"],
                       dict(figure_files), p, mesh=study.tag, seeds=seeds)
    return figures, page

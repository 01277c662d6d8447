"""The paper's figures (Figs 2-7) and a length-tension figure, drawn from the tidy tables.

One function per figure; each takes the tables of :mod:`fiber.studies.paper.aggregate` (or, for Fig 2,
model parameters) and a ``style`` dict, and returns a matplotlib Figure;
:func:`fiber.io.save_figure` writes it. Wild type is drawn black and solid, desmin null grey (dotted where the
paper uses dotted lines); points are means over seeds and error bars standard deviations;
an asterisk marks a significant difference (Welch's t-test, p < 0.05).
"""

from __future__ import annotations

from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from fiber.model import constitutive  # noqa: E402
from fiber.model.params import Params  # noqa: E402

DEFAULT_STYLE: dict[str, Any] = {
    "dpi": 200, "font_size": 9, "width_in": 3.5, "height_in": 2.8, "wt_color": "#000000",
    "null_color": "#7f7f7f", "marker_size": 4.0, "line_width": 1.2, "capsize": 2.0,
    "seed": 1, "zdisk_step": 10, "log_x": False,
    "colors": {"random": "#1f4fd1", "ecm": "#d62728", "central": "#000000"},
}

PLACEMENT_LABELS = {"random": "Random", "ecm": "Near ECM", "central": "Away from ECM",
                    "nearest_ecm": "ECM-interface links only"}


def _style(style: dict | None) -> dict[str, Any]:
    s = {**DEFAULT_STYLE, **(style or {})}
    s["colors"] = {**DEFAULT_STYLE["colors"], **((style or {}).get("colors") or {})}
    return s


def _figure(s: dict, ncols: int = 1, nrows: int = 1, **kw):
    plt.rcParams.update({"font.size": s["font_size"], "axes.spines.top": False,
                         "axes.spines.right": False, "legend.frameon": False})
    fig, axes = plt.subplots(nrows, ncols, figsize=(s["width_in"] * ncols, s["height_in"] * nrows),
                             squeeze=False, constrained_layout=True, **kw)
    return fig, axes.ravel()


def _panel(ax, letter: str) -> None:
    ax.text(-0.14, 1.04, letter, transform=ax.transAxes, fontweight="bold", va="bottom")


def _wt_null(ax, stats: pd.DataFrame, x: str, s: dict, null_dotted: bool = False,
             from_zero: bool = False) -> None:
    """Mean +- SD of wild type and null against ``x``, asterisks where p < 0.05; the y axis
    starts at 0 with ``from_zero``."""
    for cond, label, marker in (("wt", "Wild type", "o"), ("null", "Desmin null", "s")):
        ax.errorbar(stats[x], stats[f"mean_{cond}"], yerr=stats[f"sd_{cond}"], label=label,
                    color=s[f"{cond}_color"], marker=marker, ms=s["marker_size"],
                    lw=s["line_width"], capsize=s["capsize"],
                    ls=":" if (null_dotted and cond == "null") else "-",
                    mfc="white" if cond == "null" else s["wt_color"])
    if "significant" in stats:
        sig = stats[stats["significant"].astype(bool)]
        top = np.fmax(sig["mean_null"] + sig["sd_null"].fillna(0), sig["mean_wt"] + sig["sd_wt"].fillna(0))
        span = np.nanmax(stats[["mean_wt", "mean_null"]].to_numpy()) or 1.0
        ax.plot(sig[x], top + 0.04 * span, ls="none", marker="*", ms=s["marker_size"] + 1,
                color="#444444", label="p < 0.05 (Welch)")
    handles, names = ax.get_legend_handles_labels()
    order = sorted(range(len(names)), key=lambda i: names[i].startswith("p <"))
    # headroom above the data so the legend never covers a profile (Figs 4B, 6B peak mid-fiber)
    bottom, top = ax.get_ylim()
    bottom = 0.0 if from_zero else bottom  # before the headroom, which is relative to it
    ax.set_ylim(bottom, bottom + 1.6 * (top - bottom))
    ax.legend([handles[i] for i in order], [names[i] for i in order], loc="upper left",
              fontsize=s["font_size"] - 1, handlelength=1.5, borderaxespad=0.2)


# ----------------------------------------------------------------------- Fig 2
def fig2(model: dict | Params | None = None, style: dict | None = None):
    """Passive stress of myofibril, ECM and fiber average on the length-tension curve."""
    s = _style(style)
    p = model if isinstance(model, Params) else Params.create(**(model or {}))
    d = p.derived()
    sl = np.linspace(1.0, max(5.0, p.ecm_sl_max_um), 801)
    myo = constitutive.passive_tension(sl, d.p_myofibril_nN, p.passive_m_um, p.passive_lambda_um)[0]
    ecm_kPa = constitutive.ecm_stress_curve(sl, p)
    ecm = ecm_kPa * d.area_ecm_um2
    myo_kPa = myo / d.area_myofibril_um2
    area = p.n_myofibrils * d.area_myofibril_um2 + 2 * d.area_ecm_um2
    fiber_kPa = (p.n_myofibrils * myo + 2 * ecm) / area
    lt = constitutive.length_tension_curve(sl, d.lt_points_um, d.lt_values)

    fig, (ax,) = _figure(s)
    ax2 = ax.twinx()
    ax2.spines["right"].set_visible(True)
    ax2.fill_between(sl, 0, lt * p.max_contractile_stress_kPa, color="#dddddd", lw=0, zorder=0)
    ax2.plot(sl, lt * p.max_contractile_stress_kPa, color="#999999", lw=s["line_width"],
             label="Active (length-tension)")
    ax2.set_ylabel("Active stress (kPa)")
    ax2.set_ylim(0, 1.15 * p.max_contractile_stress_kPa)
    ax.set_zorder(ax2.get_zorder() + 1)
    ax.patch.set_visible(False)
    ax.plot(sl, myo_kPa, color="#1f4fd1", lw=s["line_width"], label="Myofibril passive")
    ax.plot(sl, ecm_kPa, color="#d62728", lw=s["line_width"], label="ECM passive")
    ax.plot(sl, fiber_kPa, color="black", lw=s["line_width"] * 1.5, ls="--", label="Fiber average passive")
    ax.set_xlabel("Sarcomere length (µm)")
    ax.set_ylabel("Passive stress (kPa)")
    ax.set_xlim(sl[0], sl[-1])
    # a stiff ECM leaves the axes early; the fiber average sets the scale so all curves read
    ax.set_ylim(0, 1.05 * max(fiber_kPa.max(), myo_kPa.max()))
    h1, l1 = ax.get_legend_handles_labels()
    h2, l2 = ax2.get_legend_handles_labels()
    ax.legend(h1 + h2, l1 + l2, loc="lower center", bbox_to_anchor=(0.5, 1.0), ncol=2,
              fontsize=s["font_size"] - 1)
    return fig


# ----------------------------------------------------------------------- Fig 3
def fig3(fixed_end_sarcomeres: pd.DataFrame, style: dict | None = None):
    """Initial SL distribution (Eq 8 + lambda variation) and after stretch to the activation SL."""
    s = _style(style)
    df = fixed_end_sarcomeres
    df = df[(df["condition"] == "wt") & (df["seed"] == _pick_seed(df, s["seed"]))]
    row = int(df["myofibril"].median())
    df = df[df["myofibril"] == row].sort_values("sarcomere")
    fig, (ax,) = _figure(s)
    ax.plot(df["sarcomere"], df["sl_initial_um"], color="black", lw=s["line_width"], label="Initial")
    mean_act = df["sl_activation_um"].mean()
    ax.plot(df["sarcomere"], df["sl_activation_um"], color="#8c8c8c", lw=s["line_width"],
            label=f"After stretch to {mean_act:.1f} µm")
    ax.set_xlabel("Sarcomere number")
    ax.set_ylabel("Sarcomere length (µm)")
    ax.set_xlim(0, df["sarcomere"].max() + 1)
    lo_sl, hi_sl = df["sl_initial_um"].min(), df["sl_activation_um"].max()
    ax.set_ylim(lo_sl - 0.05 * (hi_sl - lo_sl), hi_sl + 1.1 * (hi_sl - lo_sl))
    ax.legend(loc="center", bbox_to_anchor=(0.4, 0.27))
    n = int(df["sarcomere"].max())
    pick = [1, max(1, n // 2)]
    inset = ax.inset_axes([0.63, 0.66, 0.35, 0.27])
    m = float(df["passive_m_um"].iloc[0])
    lo = df["sl_initial_um"].min()
    sl = np.linspace(lo - 0.1, df["sl_activation_um"].max() + 0.2, 200)
    for k, color in zip(pick, ("black", "#8c8c8c")):
        r = df[df["sarcomere"] == k].iloc[0]
        pt = constitutive.passive_tension(sl, r["p_nN"], m, r["lambda_um"])[0]
        inset.plot(sl, pt, color=color, lw=1, label=f"Sarcomere {k}")
        pt0 = constitutive.passive_tension(r["sl_initial_um"], r["p_nN"], m, r["lambda_um"])[0]
        inset.plot([r["sl_initial_um"]], [pt0], "o", color=color, ms=3)
    inset.set_xlabel("SL (µm)", fontsize=s["font_size"] - 2, labelpad=1)
    inset.set_ylabel("Passive tension (nN)", fontsize=s["font_size"] - 2, labelpad=1)
    inset.tick_params(labelsize=s["font_size"] - 2)
    inset.legend(fontsize=s["font_size"] - 2, loc="upper left")
    ax.set_title(f"Myofibril {row}, wild type, seed {_pick_seed(fixed_end_sarcomeres, s['seed'])}",
                 fontsize=s["font_size"])
    return fig


def _pick_seed(df: pd.DataFrame, seed: int) -> int:
    seeds = sorted(df["seed"].unique())
    return int(seed) if seed in seeds else int(seeds[0])


# ----------------------------------------------------------------------- Fig 4
def _every(stats: pd.DataFrame, step: int) -> pd.DataFrame:
    return stats[stats["zdisk"] % step == 0]


def _stagger_figure(course: pd.DataFrame, x: str, xlabel: str, zdisk: pd.DataFrame,
                    zlabel: str, s: dict):
    """(A) mean Z-disk stagger against ``x``; (B) stagger per Z-disk at the end (Figs 4, 6)."""
    fig, (a, b) = _figure(s, ncols=2)
    _wt_null(a, course, x, s, from_zero=True)
    a.set_xlabel(xlabel)
    a.set_ylabel("Mean Z-disk stagger (µm)")
    _panel(a, "A")
    _wt_null(b, _every(zdisk, s["zdisk_step"]), "zdisk", s, from_zero=True)
    b.set_xlabel(zlabel)
    b.set_ylabel("Z-disk stagger (µm)")
    _panel(b, "B")
    return fig


def fig4(passive_stagger_stats: pd.DataFrame, passive_zdisk_stats: pd.DataFrame,
         style: dict | None = None):
    """(A) Mean Z-disk stagger vs mean SL in passive stretch; (B) stagger per Z-disk at the end."""
    sl_end = passive_stagger_stats["mean_sl_um"].iloc[-1]
    return _stagger_figure(passive_stagger_stats, "mean_sl_um", "Mean sarcomere length (µm)",
                           passive_zdisk_stats, f"Z-disk number (at mean SL {sl_end:.1f} µm)",
                           _style(style))


# ----------------------------------------------------------------------- Fig 5
def fig5(fixed_end_sl_trace: pd.DataFrame, fixed_end_force: pd.DataFrame, style: dict | None = None):
    """SL traces of selected sarcomeres, (A) wild type, (B) null; (C) normalized force."""
    s = _style(style)
    seed = _pick_seed(fixed_end_sl_trace, s["seed"])
    fig, axes = _figure(s, ncols=3)
    tr = fixed_end_sl_trace[fixed_end_sl_trace["seed"] == seed]
    lo, hi = tr["sl_um"].min(), tr["sl_um"].max()
    for ax, cond, letter, ls in ((axes[0], "wt", "A", "-"), (axes[1], "null", "B", ":")):
        part = tr[tr["condition"] == cond]
        ends = []
        for k, g in part.groupby("sarcomere"):
            g = g.sort_values("t_activation_s")
            ax.plot(g["t_activation_s"], g["sl_um"], color=s[f"{cond}_color"], ls=ls, lw=s["line_width"])
            ends.append((g["sl_um"].iloc[-1], k, g["t_activation_s"].iloc[-1]))
        for y, k, x in _spread_labels(ends, 0.045 * (hi - lo)):
            ax.annotate(str(k), (x, y), xytext=(3, 0), textcoords="offset points", va="center",
                        fontsize=s["font_size"] - 2)
        ax.set_ylim(lo - 0.05 * (hi - lo), hi + 0.05 * (hi - lo))
        ax.set_xlabel("Time (s)")
        ax.set_ylabel("Sarcomere length (µm)")
        ax.set_title("Wild type" if cond == "wt" else "Desmin null", fontsize=s["font_size"])
        _panel(ax, letter)
    c = axes[2]
    fo = fixed_end_force[fixed_end_force["seed"] == seed]
    for cond, label, ls in (("wt", "Wild type", "-"), ("null", "Desmin null", ":")):
        g = fo[fo["condition"] == cond].sort_values("t_activation_s")
        c.plot(g["t_activation_s"], g["normalized_force"], color=s[f"{cond}_color"], ls=ls,
               lw=s["line_width"] * 1.3, label=label)
    c.set_xlabel("Time (s)")
    c.set_ylabel("Normalized force (F/P₀)")
    c.set_ylim(0, 1.05 * max(1e-9, fo["normalized_force"].max()))
    c.legend(loc="lower right")
    _panel(c, "C")
    fig.suptitle(f"Representative run (seed {seed}), myofibril {int(tr['myofibril'].iloc[0])}",
                 fontsize=s["font_size"])
    return fig


def _spread_labels(ends: list[tuple[float, int, float]], gap: float) -> list[tuple[float, int, float]]:
    """Label positions (y, text, x) moved apart to at least ``gap``, keeping their order."""
    ends = sorted(ends)
    ys = [e[0] for e in ends]
    for i in range(1, len(ys)):
        ys[i] = max(ys[i], ys[i - 1] + gap)
    return [(y, k, x) for y, (_, k, x) in zip(ys, ends)]


# ----------------------------------------------------------------------- Fig 6
def fig6(fixed_end_stagger_stats: pd.DataFrame, fixed_end_zdisk_stats: pd.DataFrame,
         style: dict | None = None):
    """(A) Mean Z-disk stagger over the fixed-end contraction; (B) stagger per Z-disk at the end."""
    t_end = fixed_end_stagger_stats["t_activation_s"].max()
    return _stagger_figure(fixed_end_stagger_stats, "t_activation_s", "Time (s)",
                           fixed_end_zdisk_stats, f"Z-disk number (at {t_end:g} s)", _style(style))


# ----------------------------------------------------------------------- Fig 7
def fig7(desmin_summary: pd.DataFrame, style: dict | None = None):
    """Fixed-end stress (mean +- SD over seeds) vs desmin content for each placement."""
    s = _style(style)
    fig, (ax,) = _figure(s)
    # small horizontal offsets keep overlapping error bars apart (not at the shared ends)
    offsets = {pl: (i - 1) * 0.8 for i, pl in enumerate(("ecm", "random", "central"))}
    for pl, g in desmin_summary.groupby("placement"):
        g = g.sort_values("desmin_percent")
        inner = g["desmin_fraction"].between(0, 1, inclusive="neither")
        if pl == "nearest_ecm":  # one exact condition, not a curve: a marker at its content
            g = g[inner]
            ax.errorbar(g["desmin_percent"], g["mean_kPa"], yerr=g["sd_kPa"], color=s["colors"].get(pl, "C3"),
                        marker="*", ms=2 * s["marker_size"], ls="none", capsize=s["capsize"],
                        label=PLACEMENT_LABELS[pl])
            continue
        x = g["desmin_percent"] + np.where(inner & (not s["log_x"]), offsets.get(pl, 0.0), 0.0)
        ax.errorbar(x, g["mean_kPa"], yerr=g["sd_kPa"], color=s["colors"].get(pl, None),
                    marker="o", ms=s["marker_size"], lw=s["line_width"], capsize=s["capsize"],
                    label=PLACEMENT_LABELS.get(pl, pl))
    if s["log_x"]:
        ax.set_xscale("symlog", linthresh=1.0)
    ax.set_xlabel("Desmin content (% of links)")
    ax.set_ylabel("Fixed-end stress (kPa)")
    ax.legend(loc="best")
    return fig


# ----------------------------------------------------------------------- length-tension
def fig_length_tension(length_tension_stats: pd.DataFrame, style: dict | None = None):
    """Fixed-end stress vs mean SL at activation, wild type and null (Discussion)."""
    s = _style(style)
    fig, (ax, bx) = _figure(s, ncols=2)
    st = length_tension_stats.sort_values("sl_activation_um")
    _wt_null(ax, st, "sl_activation_um", s, from_zero=True)
    ax.set_xlabel("Mean sarcomere length at activation (µm)")
    ax.set_ylabel("Fixed-end stress (kPa)")
    _panel(ax, "A")
    bx.plot(st["sl_activation_um"], st["deficit_percent"], color="black", marker="o",
            ms=s["marker_size"], lw=s["line_width"])
    bx.axhline(0, color="#999999", lw=0.8)
    bx.set_xlabel("Mean sarcomere length at activation (µm)")
    bx.set_ylabel("Null stress deficit (%)")
    _panel(bx, "B")
    return fig


FIGURES = {"fig2": fig2, "fig3": fig3, "fig4": fig4, "fig5": fig5, "fig6": fig6, "fig7": fig7,
           "length_tension": fig_length_tension}


"""Animations of the Z-disks through a run: the fiber seen from the side, one panel per run.

Reads the ``positions`` and ``cross_section`` tables that ``simulate(..., record_positions=True)``
(``fiber run ... --positions``) stores at every stagger sample. Each frame is one sample; each
myofibril row is a horizontal line at its cross-section ``y`` made of its sarcomeres, coloured by
length (one colour scale for every run and frame), with a tick at every Z-disk, so the stagger
of neighbouring rows and the collapse of the end sarcomeres are visible; ECM rows are thin and
grey. Runs are drawn side by side on shared axes (wild type beside null). A hexagonal bundle is
shown as its slice through the axis (the myofibrils with ``|z|`` under half a lattice pitch and
their ECM rows), or with ``rows="all"`` every row stacked in the order of its ``y``.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
from matplotlib import animation as mpl_animation
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.cm import ScalarMappable
from matplotlib.collections import LineCollection
from matplotlib.colors import Normalize
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from fiber.io import atomic_path
from fiber.run.result import Result, read_result

SUFFIXES = (".gif", ".mp4")
_LABELS = {"wt": "wild type", "null": "desmin null"}


class NoPositionsError(ValueError):
    """A run recorded without node positions: nothing to animate."""

    def __init__(self, name: str):
        super().__init__(
            f"{name}: no node positions in this run; record them with "
            "`fiber run ... --positions` (or fiber.simulate(..., record_positions=True))")


def check_suffix(out_path: str | os.PathLike) -> str:
    """The writer for ``out_path``'s suffix (``pillow`` for .gif, ``ffmpeg`` for .mp4);
    ValueError naming the suffix if it is not supported here."""
    suffix = Path(out_path).suffix.lower()
    if suffix == ".gif":
        return "pillow"
    if suffix == ".mp4":
        if not mpl_animation.FFMpegWriter.isAvailable():
            raise ValueError(f"{out_path}: writing '.mp4' needs ffmpeg on PATH, which is not "
                             "installed; write a .gif instead")
        return "ffmpeg"
    raise ValueError(f"{out_path}: unsupported animation suffix {suffix!r}; use "
                     f"{' or '.join(SUFFIXES)}")


def load(run: Result | str | os.PathLike) -> Result:
    """A run with positions: a Result, or the path of a result file (NoPositionsError if the
    run has none, naming the file)."""
    result = run if isinstance(run, Result) else read_result(run)
    if result.positions.empty or result.cross_section.empty:
        raise NoPositionsError(str(run) if not isinstance(run, Result) else
                               f"run '{default_label(result)}'")
    return result


def default_label(result: Result) -> str:
    """The desmin condition and seed, e.g. 'desmin null, seed 1'."""
    desmin = _LABELS.get(result.desmin.label, f"{result.desmin.fraction:.0%} desmin "
                         f"({result.desmin.placement})")
    return f"{desmin}, seed {result.seed}"


@dataclass
class _Run:
    """One run's positions as arrays, restricted to the rows drawn."""

    t_s: np.ndarray          # (T,) sample times [s]
    t_activation_s: np.ndarray  # (T,) time since activation [s], NaN before it
    phase: np.ndarray        # (T,) initial | stretch | activation
    x_um: np.ndarray         # (T, rows drawn, N+1) Z-disk positions [um]
    y: np.ndarray            # (rows drawn,) vertical place of each row in the panel
    myofibril: np.ndarray    # (rows drawn,) True for a myofibril row, False for ECM


def _select_rows(cross: pd.DataFrame, rows: str) -> tuple[np.ndarray, np.ndarray, str]:
    """Mesh rows to draw, their vertical coordinate, and its axis label."""
    row, y, z = (cross[c].to_numpy() for c in ("row", "y_um", "z_um"))
    if rows == "all" or np.allclose(z, 0.0):
        if np.allclose(z, 0.0):  # planar: every row at its own y
            return row, y, "y (um)"
        order = np.lexsort((z, y))  # stacked in the order of y, ties by z
        return row[order], np.arange(order.size, dtype=float), "row (ordered by y)"
    if rows != "axis":
        raise ValueError(f"rows: expected 'axis' or 'all' (got {rows!r})")
    myo = (cross["kind"] == "myofibril").to_numpy()
    centres = np.stack([y[myo], z[myo]], axis=1)
    dist = np.hypot(*(centres[:, None, :] - centres[None, :, :]).transpose(2, 0, 1))
    pitch = dist[dist > 0].min() if (dist > 0).any() else np.inf
    # myofibrils of the slice through the axis lie at z = 0; their ECM rows do too
    keep = np.abs(z) < pitch / 2
    order = np.argsort(y[keep], kind="stable")
    return row[keep][order], y[keep][order], "y (um), slice z = 0"


def _arrays(result: Result, rows: str) -> tuple[_Run, str]:
    cross = result.cross_section.sort_values("row")
    drawn, y, ylabel = _select_rows(cross, rows)
    pos = result.positions.sort_values(["t_s", "row", "zdisk"], kind="stable")
    nrow, n_z = len(cross), int(pos["zdisk"].max()) + 1
    t_s = pos["t_s"].to_numpy()[:: nrow * n_z]
    x = pos["x_um"].to_numpy(np.float64).reshape(t_s.size, nrow, n_z)[:, drawn]
    t_act = (pos["t_activation_s"].to_numpy()[:: nrow * n_z] if "t_activation_s" in pos
             else np.full(t_s.size, np.nan))  # a passive run has no activation
    phase = pos["phase"].to_numpy()[:: nrow * n_z]
    kind = cross.set_index("row").loc[drawn, "kind"].to_numpy()
    return _Run(t_s, t_act, phase, x, y, kind == "myofibril"), ylabel


def _segments(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """(rows x N, 2, 2) sarcomere segments from (rows, N+1) positions at heights y."""
    n = x.shape[1] - 1
    start = np.stack([x[:, :-1], np.repeat(y[:, None], n, 1)], axis=-1)
    end = np.stack([x[:, 1:], np.repeat(y[:, None], n, 1)], axis=-1)
    return np.stack([start, end], axis=2).reshape(-1, 2, 2)


def _title(t_s: float, t_activation_s: float, phase: str) -> str:
    if phase == "initial":
        return "initial state, t = 0 s"
    if np.isnan(t_activation_s):
        return f"passive stretch, t = {t_s:.2f} s"
    return f"activated, t = {t_activation_s:.2f} s since activation"


def animate(runs: Sequence[Result | str | os.PathLike], out_path: str | os.PathLike,
            labels: Sequence[str] | None = None, fps: float = 5.0,
            xlim_um: tuple[float, float] | None = None, zoom_ends: int | None = None,
            rows: str = "axis", dpi: int = 100, cmap: str = "viridis",
            panel_width_in: float = 4.5) -> Path:
    """Write an animation of the runs' Z-disks to ``out_path`` (.gif, or .mp4 with ffmpeg).

    ``runs`` are Results or result files recorded with positions, drawn side by side;
    ``labels`` titles their panels (default: desmin condition and seed). One frame per sample
    of the first run (the others show their sample nearest in time). ``xlim_um`` limits the
    position axis [um] (default: the whole fiber over all frames); ``zoom_ends = n`` instead
    shows the first and last ``n`` sarcomeres of every row, one above the other. ``rows``
    ('axis' | 'all') chooses the rows of a hexagonal bundle (module docstring). The file is
    written to a temporary name and renamed, so no partial animation is left. Returns the path.
    """
    out_path = Path(out_path)
    writer_name = check_suffix(out_path)
    if not fps > 0:
        raise ValueError(f"fps: must be > 0 (got {fps})")
    if xlim_um is not None and zoom_ends is not None:
        raise ValueError("xlim_um and zoom_ends: give one of them")
    results = [load(r) for r in runs]  # every file checked before any drawing
    if not results:
        raise ValueError("runs: give at least one run")
    labels = list(labels) if labels is not None else [default_label(r) for r in results]
    if len(labels) != len(results):
        raise ValueError(f"labels: one per run ({len(results)}), got {len(labels)}")
    data, ylabels = zip(*(_arrays(r, rows) for r in results))
    if len(set(ylabels)) > 1:  # shared axes mean the same kind of cross-section
        raise ValueError("runs: animate runs of one geometry together (planar or hexagonal)")
    n_sarc = data[0].x_um.shape[2] - 1
    if zoom_ends is not None and not 1 <= zoom_ends <= n_sarc // 2:
        raise ValueError(f"zoom_ends: must be in 1..{n_sarc // 2} sarcomeres (got {zoom_ends})")

    # one colour scale for every run and frame: the stagger and collapse are compared by eye
    sl = np.concatenate([np.diff(d.x_um[:, d.myofibril], axis=2).ravel() for d in data])
    norm = Normalize(vmin=float(sl.min()), vmax=float(sl.max()))
    windows = _windows(data, xlim_um, zoom_ends)

    n_panel_rows = len(windows)
    # sizes in points from the panel size, so many rows or sarcomeres do not run into each other
    n_tracks = max(np.unique(d.y).size for d in data)
    panel_height_in = float(np.clip(0.2 * n_tracks, 2.0, 6.0))
    track_pt = panel_height_in * 72 * 0.75 / (n_tracks + 0.2)
    bar_pt, tick_pt = min(5.0, 0.45 * track_pt), min(9.5, 0.8 * track_pt)
    show_ticks = [_sarcomere_width_pt(data[0], w, panel_width_in) >= 3.5 for w in windows]
    fig = Figure(figsize=(panel_width_in * len(results) + 1.2,
                          1.0 + panel_height_in * n_panel_rows), layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(n_panel_rows, len(results), sharey=True, squeeze=False,
                        sharex="row")
    artists = []
    for i, window in enumerate(windows):
        for k, (d, label) in enumerate(zip(data, labels)):
            ax = axes[i, k]
            artists.append((k, _panel(ax, norm, cmap, bar_pt, tick_pt if show_ticks[i] else 0)))
            ax.set_xlim(*window)
            pad = 0.6 * np.diff(np.unique(d.y)).min() if np.unique(d.y).size > 1 else 1.0
            ax.set_ylim(d.y.min() - pad, d.y.max() + pad)
            if zoom_ends is not None:
                ax.set_title(f"{label}: {('first', 'last')[i]} {zoom_ends} sarcomeres", fontsize=10)
            elif i == 0:
                ax.set_title(label, fontsize=10)
            if i == n_panel_rows - 1:
                ax.set_xlabel("position along the fiber (um)")
            if k == 0:
                ax.set_ylabel(ylabels[0], fontsize=9)
    fig.colorbar(ScalarMappable(norm=norm, cmap=cmap), ax=axes, label="sarcomere length (um)",
                 fraction=0.04 if n_panel_rows == 1 else 0.03, pad=0.01)
    handles = [Line2D([], [], color="0.6", lw=1, label="ECM row")]
    if any(show_ticks):
        handles.insert(0, Line2D([], [], color="k", lw=0, marker="|", ms=8, label="Z-disk"))
    fig.legend(handles=handles, loc="outside lower right", ncols=2, fontsize=8, frameon=False)
    suptitle = fig.suptitle(" ")

    times = data[0].t_s
    nearest = [np.abs(d.t_s[None, :] - times[:, None]).argmin(axis=1) for d in data]

    def draw(frame: int):
        for k, (myo, myo_ticks, ecm) in artists:
            d, j = data[k], nearest[k][frame]
            x = d.x_um[j]
            myo.set_segments(_segments(x[d.myofibril], d.y[d.myofibril]))
            myo.set_array(np.diff(x[d.myofibril], axis=1).ravel())
            myo_ticks.set_offsets(_nodes(x[d.myofibril], d.y[d.myofibril]))
            ecm.set_segments(_segments(x[~d.myofibril], d.y[~d.myofibril]))
        suptitle.set_text(_title(times[frame], data[0].t_activation_s[frame], data[0].phase[frame]))
        return []

    draw(0)
    fig.canvas.draw()
    fig.set_layout_engine("none")  # freeze the layout: a changing title must not move the axes
    anim = mpl_animation.FuncAnimation(fig, draw, frames=times.size, blit=False, repeat=False)
    writer = (mpl_animation.PillowWriter(fps=fps) if writer_name == "pillow"
              else mpl_animation.FFMpegWriter(fps=fps))
    # the temporary name ends in the target's suffix: the writers pick the format from it
    with atomic_path(out_path, keep_suffix=True) as tmp:
        anim.save(tmp, writer=writer, dpi=dpi)
    return out_path


def _nodes(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    return np.stack([x.ravel(), np.repeat(y, x.shape[1])], axis=1)


def _sarcomere_width_pt(d: _Run, window: tuple[float, float], panel_width_in: float) -> float:
    """Width of one sarcomere on the page [pt] in the last frame, roughly."""
    x = d.x_um[-1, 0]
    shown = max(int(((x >= window[0]) & (x <= window[1])).sum()) - 1, 1)
    return panel_width_in * 72 * 0.8 / shown


def _panel(ax, norm: Normalize, cmap: str, bar_pt: float, tick_pt: float):
    """The artists of one panel: sarcomeres (coloured), Z-disk ticks (none if ``tick_pt`` is
    0: too dense to tell apart), ECM rows (thin, grey)."""
    ecm = LineCollection([], colors="0.6", linewidths=min(1.0, bar_pt / 3), zorder=1)
    myo = LineCollection([], cmap=cmap, norm=norm, linewidths=bar_pt, capstyle="butt", zorder=2)
    ticks = ax.scatter([], [], marker="|", s=tick_pt ** 2, c="k", linewidths=0.7, zorder=3,
                       visible=tick_pt > 0)
    ax.add_collection(ecm)
    ax.add_collection(myo)
    ax.tick_params(labelsize=8)
    return myo, ticks, ecm


def _windows(data: Sequence[_Run], xlim_um, zoom_ends) -> list[tuple[float, float]]:
    """Position-axis limits [um] of each row of panels, shared by every run."""
    if xlim_um is not None:
        lo, hi = map(float, xlim_um)
        if not hi > lo:
            raise ValueError(f"xlim_um: expected MIN < MAX (got {lo:g}, {hi:g})")
        return [(lo, hi)]
    first = np.concatenate([d.x_um.min(axis=1) for d in data])  # (T x runs, N+1) row minimum
    last = np.concatenate([d.x_um.max(axis=1) for d in data])
    if zoom_ends is None:
        lo, hi = first.min(), last.max()
        pad = 0.01 * (hi - lo)
        return [(lo - pad, hi + pad)]
    n = zoom_ends
    left = (first[:, 0].min(), last[:, n].max())
    right = (first[:, -1 - n].min(), last[:, -1].max())
    pads = [0.03 * (w[1] - w[0]) for w in (left, right)]
    return [(left[0] - pads[0], left[1] + pads[0]), (right[0] - pads[1], right[1] + pads[1])]

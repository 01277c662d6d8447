"""Figures are for people: the legend of a wild-type/null panel never covers its data."""

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
import pytest  # noqa: E402

from fiber.studies.paper import figures  # noqa: E402


def _lt_stats(sl):
    """A length-tension table shaped like the full run's: flat plateau, falling limb."""
    wt = np.interp(sl, [2.2, 2.45, 3.6], [367.0, 368.0, 200.0])
    null = wt * (1 - np.clip((np.asarray(sl) - 2.45) * 0.25, 0, None))
    return pd.DataFrame(dict(sl_activation_um=sl, mean_wt=wt, sd_wt=0.2, mean_null=null, sd_null=0.2,
                             n_wt=10, n_null=10, p_value=1e-8, significant=True,
                             deficit_percent=100 * (1 - null / wt)))


def _points_in_legend(ax) -> int:
    """Data points (lines' markers and vertices) drawn inside the legend's box."""
    fig = ax.figure
    fig.canvas.draw()
    box = ax.get_legend().get_window_extent(fig.canvas.get_renderer())
    inside = 0
    for line in ax.get_lines():
        xy = ax.transData.transform(np.column_stack(line.get_data()).astype(float))
        inside += int(np.sum((xy[:, 0] >= box.x0) & (xy[:, 0] <= box.x1)
                             & (xy[:, 1] >= box.y0) & (xy[:, 1] <= box.y1)))
    return inside


@pytest.mark.parametrize("sl", [[2.2, 2.4, 2.6, 2.8, 3.0], list(np.round(np.arange(2.2, 3.61, 0.2), 1))])
def test_length_tension_legend_is_clear_of_the_data(sl):
    fig = figures.fig_length_tension(_lt_stats(sl), style={"dpi": 100})
    ax = fig.axes[0]
    assert ax.get_ylim()[0] == 0.0  # stress from zero
    assert _points_in_legend(ax) == 0

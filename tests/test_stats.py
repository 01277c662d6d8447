"""fiber.studies.stats: Welch's test and mean/SD against references, condition labels, the verdict rule."""

from __future__ import annotations

import math
import statistics
from pathlib import Path

import numpy as np
import pytest
from scipy import stats as scipy_stats

from fiber.model.desmin import Desmin
from fiber.studies import stats
from fiber.studies.scale.study import ECM_LINKS, ScaleStudy

REPO = Path(__file__).resolve().parents[1]


@pytest.mark.parametrize("na, nb, shift", [(10, 10, 0.5), (5, 12, -1.0), (3, 3, 0.0)])
def test_welch_matches_scipy(na, nb, shift):
    rng = np.random.default_rng(na * 100 + nb)
    a, b = rng.normal(shift, 1.0, na), rng.normal(0.0, 2.0, nb)
    t, dof, p = stats.welch(a, b)
    ref = scipy_stats.ttest_ind(a, b, equal_var=False)
    assert t == pytest.approx(ref.statistic, rel=1e-12)
    assert p == pytest.approx(ref.pvalue, rel=1e-10)
    assert dof == pytest.approx(ref.df, rel=1e-12)


def test_welch_undefined_cases():
    assert all(math.isnan(x) for x in stats.welch([1.0], [1.0, 2.0]))
    assert all(math.isnan(x) for x in stats.welch([1.0, 1.0], [2.0, 2.0]))


@pytest.mark.parametrize("n", [2, 3, 17])
def test_mean_sd_matches_references(n):
    x = np.random.default_rng(n).normal(3.0, 0.7, n)
    mean, sd = stats.mean_sd(x)
    assert mean == pytest.approx(statistics.fmean(x), rel=1e-14)
    assert sd == pytest.approx(statistics.stdev(x), rel=1e-12)  # the sample SD (n - 1)
    assert sd == pytest.approx(scipy_stats.tstd(x), rel=1e-12)


def test_mean_sd_is_nan_where_undefined():
    assert all(math.isnan(v) for v in stats.mean_sd([]))
    mean, sd = stats.mean_sd([2.5])
    assert mean == 2.5 and math.isnan(sd)


def test_condition_label():
    assert stats.condition_label(1.0, "ecm") == "wt"
    assert stats.condition_label(0.0, "central") == "null"
    assert stats.condition_label(0.1, "ecm") == "0.1-ecm"
    assert stats.condition_label(0.5, "random") == "0.5-random"


def test_every_condition_name_is_the_one_label():
    # run folders (the scale study), Desmin objects and tables must name a condition alike
    for f, p in ((1.0, "random"), (0.0, "random"), (0.01, "central"), (0.5, "ecm")):
        assert Desmin.create(fraction=f, placement=p).label == stats.condition_label(f, p)
    study = ScaleStudy.from_yaml(REPO / "config" / "config.yaml", REPO / "config" / "scale_smoke.yaml")
    for cond in study.conditions():
        if cond.label != ECM_LINKS:
            assert cond.label == stats.condition_label(cond.fraction, cond.placement)


@pytest.mark.parametrize("checks, expected", [
    ([True], "supported"), ([True, True, True], "supported"),
    ([True, False], "mixed"), ([False, True, False], "mixed"),
    ([False], "not supported"), ([False, False], "not supported"),
    ([], "not judged"),
])
def test_verdict_rule(checks, expected):
    assert stats.verdict(checks) == expected
    assert stats.verdict(iter(checks)) == expected  # any iterable, read once
    assert stats.verdict(np.array(checks, dtype=bool)) == expected


def test_an_empty_list_of_checks_is_never_supported():
    for empty in ([], (), iter([]), np.array([], dtype=bool)):
        assert stats.verdict(empty) == stats.NOT_JUDGED
    assert stats.NOT_JUDGED in stats.VERDICTS

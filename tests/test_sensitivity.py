"""fiber.studies.paper.sensitivity: Table 1 problem, perturbations and the percent-change analysis."""

from __future__ import annotations

import math

import pandas as pd
import pytest

import fiber
from fiber.model.parameter_sets.meyer2010 import TABLE1
from fiber.studies.paper import sensitivity as S


def test_problem_covers_table1_once():
    assert len(S.PROBLEM) == 17 and len(set(S.NAMES)) == 17
    fields = [f for e in S.PROBLEM for f in e.fields]
    assert sorted(fields) == sorted(TABLE1)  # every Table 1 field, each exactly once
    assert all(f in fiber.Params.model_fields for f in fields)
    assert all(1 <= e.confidence <= 4 for e in S.PROBLEM)
    assert S.problem()["num_vars"] == 17


@pytest.mark.parametrize("name, value, plus, minus", [
    ("n_myofibrils", 10, 11, 9),
    ("n_sarcomeres", 200, 220, 180),
    ("n_myofibrils", 4, 5, 3),      # 4.4 and 3.6 round back to 4: nearest distinct
    ("n_sarcomeres", 20, 22, 18),
])
def test_integers_round_to_nearest_distinct(name, value, plus, minus):
    p = fiber.Params().replace(**{name: value})
    assert getattr(S.perturb(p, name, "plus"), name) == plus
    assert getattr(S.perturb(p, name, "minus"), name) == minus


def test_widths_scale_about_the_midpoint():
    p = fiber.Params()
    for name, (lo, hi) in (("lt_base_width", ("lt_zero_short_um", "lt_zero_long_um")),
                           ("lt_peak_width", ("lt_plateau_start_um", "lt_plateau_end_um"))):
        for d, factor in (("plus", 1.1), ("minus", 0.9)):
            q = S.perturb(p, name, d)
            a, b = getattr(q, lo), getattr(q, hi)
            assert (a + b) / 2 == pytest.approx((getattr(p, lo) + getattr(p, hi)) / 2)
            assert b - a == pytest.approx(factor * (getattr(p, hi) - getattr(p, lo)))


def test_scaled_parameter_and_bad_input():
    p = fiber.Params()
    assert S.perturb(p, "desmin_modulus_MPa", "+").desmin_modulus_MPa == pytest.approx(1.1 * p.desmin_modulus_MPa)
    assert S.perturb(p, "vmax_L_per_s", "minus", 0.2).vmax_L_per_s == pytest.approx(0.8 * p.vmax_L_per_s)
    with pytest.raises(KeyError, match="unknown sensitivity parameter"):
        S.perturb(p, "spring", "plus")
    with pytest.raises(ValueError, match="direction"):
        S.perturb(p, "vmax_L_per_s", "up")


def _table(base, changes):
    rows = [{"parameter": "baseline", "direction": "", "seed": s, "fixed_end_force_nN": f}
            for s, f in base.items()]
    for (name, d), pct in changes.items():
        rows += [{"parameter": name, "direction": d, "seed": s,
                  "fixed_end_force_nN": f * (1 + pct[i] / 100)} for i, (s, f) in enumerate(base.items())]
    return pd.DataFrame(rows)


def test_analyze_pairs_by_seed():
    base = {1: 100.0, 2: 200.0}
    t = _table(base, {("n_myofibrils", "plus"): [10, 10], ("n_myofibrils", "minus"): [-10, -10],
                      ("vmax_L_per_s", "plus"): [1, 3], ("vmax_L_per_s", "minus"): [0, -2]})
    out = S.analyze(t).set_index("parameter")
    assert out.loc["n_myofibrils", "sensitivity_percent"] == pytest.approx(10)
    assert out.loc["vmax_L_per_s", "change_plus_percent"] == pytest.approx(2)
    assert out.loc["vmax_L_per_s", "change_minus_percent"] == pytest.approx(-1)
    assert out.loc["vmax_L_per_s", "sensitivity_percent"] == pytest.approx(1.5)
    assert list(out.index) == ["n_myofibrils", "vmax_L_per_s"]  # Table 1 order
    table = S.table1(out.reset_index())
    assert list(table["paper_sensitivity_percent"]) == [7.7, 1.0]
    md = S.to_markdown(table)
    assert "Number of myofibrils in parallel" in md and "**10.0**" in md  # confidence 2, > 4 %


def test_analyze_requires_baselines_of_every_seed():
    t = _table({1: 100.0}, {("n_myofibrils", "plus"): [10]})
    t.loc[t["parameter"] != "baseline", "seed"] = 7
    with pytest.raises(ValueError, match="no baseline for seeds"):
        S.analyze(t)
    assert math.isnan(S.analyze(_table({1: 1.0}, {("n_myofibrils", "plus"): [5]}))
                      .loc[0, "change_minus_percent"])

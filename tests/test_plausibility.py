"""Plausibility checks: implausible but legal inputs and results are warned about, never silent."""

import warnings

import numpy as np
import pandas as pd
import pytest

import fiber
from fiber.model import plausibility
from fiber.model.parameter_sets.meyer2010 import PLAUSIBLE_RANGES
from fiber.studies.paper import sensitivity

SMALL = dict(n_myofibrils=4, n_sarcomeres=20)


def test_every_range_names_a_field_and_holds_the_default_and_its_table1_perturbations():
    defaults = fiber.Params()
    for name, (low, high, basis) in PLAUSIBLE_RANGES.items():
        assert name in fiber.Params.model_fields, name
        assert low < high and basis.startswith("P-"), name
        assert low <= getattr(defaults, name) <= high, name
    assert plausibility.parameter_warnings(defaults) == []
    for name in sensitivity.NAMES:
        for direction in sensitivity.DIRECTIONS:
            perturbed = sensitivity.perturb(defaults, name, direction)
            assert plausibility.parameter_warnings(perturbed) == [], (name, direction)


def test_an_ordinary_run_has_no_warnings():
    with warnings.catch_warnings():
        warnings.simplefilter("error", plausibility.PlausibilityWarning)
        r = fiber.simulate(fiber.FixedEnd(activation_duration_s=0.3), fiber.Params(**SMALL),
                           fiber.Desmin(fraction=0.0), seed=1)
    assert r.summary["warnings"] == []


def test_a_collapsing_fiber_is_flagged():
    params = fiber.Params(**SMALL, max_contractile_stress_kPa=1e6, tendon_modulus_MPa=5.0)
    with pytest.warns(plausibility.PlausibilityWarning) as caught:
        r = fiber.simulate(fiber.FixedEnd(activation_duration_s=0.5), params, seed=1)
    text = [str(w.message) for w in caught]
    assert r.summary["warnings"] == text
    assert any("max_contractile_stress_kPa" in t for t in text)
    collapse = [t for t in text if "length-tension bound" in t]
    assert len(collapse) == 1 and "lt_zero_short_um" in collapse[0]
    share = (r.sarcomeres.sl_final_um <= params.lt_zero_short_um + 1e-2).mean()
    assert share >= plausibility.COLLAPSED_SHARE and f"{share:.0%}" in collapse[0]


def test_negative_passive_stress_and_overstretch_are_flagged():
    params = fiber.Params(**SMALL)
    ts = pd.DataFrame(dict(t_s=[0.0, 1.0, 2.0], phase=["initial", "stretch", "activation"],
                           stress_kPa=[0.0, -0.5, 10.0]))
    sl = np.full(80, 4.0)  # every sarcomere beyond overlap
    found = plausibility.result_warnings(ts, sl, params)
    assert len(found) == 2
    assert "negative passive stress -0.5 kPa at t = 1 s" in found[0]
    assert "beyond the length-tension bound lt_zero_long_um = 3.9 um" in found[1]
    ts.loc[1, "stress_kPa"] = 0.3
    assert plausibility.result_warnings(ts, np.full(80, 3.0), params) == []
    # half the fiber popped beyond overlap is the model's descending limb (3.6 um), not a fault
    assert plausibility.result_warnings(ts, np.r_[np.full(40, 4.5), np.full(40, 2.7)], params) == []
    # a stretched passive fiber beyond overlap is the passive protocol, not a fault
    assert plausibility.result_warnings(ts[ts.phase != "activation"], sl, params) == []

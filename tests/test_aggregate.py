"""fiber.studies.paper.aggregate: comparisons, attenuation, desmin summary and run reduction."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

import fiber
from fiber.studies.paper import aggregate as A


def test_compare_groups_and_flags_significance():
    rng = np.random.default_rng(0)
    rows = [{"zdisk": z, "condition": c, "seed": s,
             "v": rng.normal(5.0 if (c == "null" and z == 1) else 1.0, 0.1)}
            for z in (0, 1) for c in ("wt", "null") for s in range(6)]
    out = A.compare(pd.DataFrame(rows), "zdisk", "v").set_index("zdisk")
    assert list(out["n_wt"]) == [6, 6] and list(out["n_null"]) == [6, 6]
    assert out.loc[1, "significant"] and not out.loc[0, "significant"]
    assert out.loc[1, "mean_null"] == pytest.approx(5.0, abs=0.2)


def test_attenuation_formula():
    assert A.attenuation(80.0, 80.0, 100.0) == 0.0
    assert A.attenuation(100.0, 80.0, 100.0) == 1.0
    assert A.attenuation(88.0, 80.0, 100.0) == pytest.approx(0.4)
    assert np.allclose(A.attenuation(np.array([80.0, 90.0]), 80.0, 100.0), [0.0, 0.5])
    assert math.isnan(A.attenuation(1.0, 2.0, 2.0))


def _stress_table():
    rows = []
    for s in range(1, 4):
        rows.append(dict(study="fixed-end", condition="wt", desmin_fraction=1.0, placement="", seed=s,
                         fixed_end_stress_kPa=100.0 + s))
        rows.append(dict(study="fixed-end", condition="null", desmin_fraction=0.0, placement="", seed=s,
                         fixed_end_stress_kPa=80.0 + s))
        for pl, base in (("ecm", 95.0), ("central", 82.0)):
            rows.append(dict(study="desmin", condition=f"0.1-{pl}", desmin_fraction=0.1, placement=pl,
                             seed=s, fixed_end_stress_kPa=base + s))
    return pd.DataFrame(rows)


def test_desmin_summary_shares_the_ends_and_computes_attenuation():
    out = A.desmin_summary(_stress_table())
    assert len(out) == 2 * 3
    for pl, expect in (("ecm", (97 - 82) / 20), ("central", (84 - 82) / 20)):
        part = out[out["placement"] == pl].set_index("desmin_fraction")
        assert part.loc[0.0, "mean_kPa"] == 82.0 and part.loc[1.0, "mean_kPa"] == 102.0
        assert part.loc[0.1, "attenuation"] == pytest.approx(expect)
        assert part.loc[0.1, "sd_kPa"] == pytest.approx(1.0)
        assert part.loc[0.1, "n"] == 3
    ecm = out[(out["placement"] == "ecm") & (out["desmin_fraction"] == 0.1)].iloc[0]
    assert ecm["p_vs_null"] < 0.01


def test_traced_sarcomeres():
    assert A.traced_sarcomeres(200) == [1, 2, 5, 10, 25, 50, 100]
    assert A.traced_sarcomeres(20) == [1, 2, 5, 10]


def test_reduce_from_result_equals_reduce_from_file(tmp_path):
    params = fiber.Params(n_myofibrils=3, n_sarcomeres=12)
    for proto, study in ((fiber.FixedEnd(activation_duration_s=0.1), "fixed-end"),
                         (fiber.PassiveStretch(sl_end_um=3.0), "passive")):
        r = fiber.simulate(proto, params, fiber.Desmin(fraction=0.0), seed=1)
        path = r.to_parquet(tmp_path / f"{study}.parquet")
        a, b = A.reduce_run({}, r), A.reduce_run({}, path)
        assert a["run"]["study"] == study and a["run"] == b["run"]
        assert a["source_fingerprint"] == b["source_fingerprint"] == r.summary["source_fingerprint"]
        assert set(a) == set(b) and len(a) > 1
        for key in a:
            if key not in ("run", "source_fingerprint"):
                pd.testing.assert_frame_equal(a[key].reset_index(drop=True), b[key].reset_index(drop=True),
                                              check_dtype=False)

"""The validation report: every finding checked, verdicts that follow the tolerances."""

import numpy as np
import pandas as pd
import pytest

import fiber
from fiber import validation
from fiber.study import RunSpec, run_many

P = dict(n_myofibrils=3, n_sarcomeres=12)
FE = {"kind": "fixed-end", "activation_duration_s": 0.3}


@pytest.fixture(scope="module")
def tables():
    specs = []
    for s in (1, 2, 3):
        for d in ("wt", "null"):
            specs.append(RunSpec.create(protocol={"kind": "passive", "sl_end_um": 4.0}, desmin=d, seed=s, params=P))
            specs.append(RunSpec.create(protocol=FE, desmin=d, seed=s, params=P))
        for f in (0.01, 0.5, 0.9):
            for pl in ("random", "ecm", "central"):
                specs.append(RunSpec.create(protocol=FE, desmin=f, placement=pl, seed=s, params=P))
    return run_many(specs, n_jobs=1, progress=False)


def test_every_finding_has_a_verdict(tables):
    report = validation.findings(tables)
    ids = set(report["id"])
    for fid in ("1 [myofibril force]", "1 [total force]", "2 [myofibril force]", "4 [total force]",
                "5a", "5b", "5c", "6a", "6b", "7a", "7b", "8", "9", "10", "11"):
        assert fid in ids, fid
    assert set(report["verdict"]) <= {"pass", "fail", "not run"}
    assert report.set_index("id").loc["9", "verdict"] == "not run"  # no sensitivity runs here
    md = validation.to_markdown(report)
    assert md.count("\n| ") == len(report) + 1  # header + one row per finding


def test_deficit_verdict_follows_the_tolerance(tables):
    stress = tables["fixed_end_stress"].copy()
    col = "fixed_end_stress_myofibril_kPa"
    null = stress["condition"] == "null"
    stress.loc[null, col] = stress.loc[stress["condition"] == "wt", col].to_numpy() * 0.8
    row = pd.DataFrame(validation._desmin_findings(stress, "myofibril")).set_index("id").loc["1 [myofibril force]"]
    assert row["verdict"] == "pass" and "20 +- " in row["model"]
    stress.loc[null, col] = stress.loc[stress["condition"] == "wt", col].to_numpy() * 0.99
    row = pd.DataFrame(validation._desmin_findings(stress, "myofibril")).set_index("id").loc["1 [myofibril force]"]
    assert row["verdict"] == "fail"


def test_ends_and_middle():
    z = np.arange(11)
    hump = pd.DataFrame({"zdisk": z, "mean_x": np.sin(np.pi * z / 10)})
    assert validation._ends_and_middle(hump, "mean_x")[0]
    edge = pd.DataFrame({"zdisk": z, "mean_x": np.r_[0.0, 1.0, np.full(8, 0.2), 0.0]})
    assert not validation._ends_and_middle(edge, "mean_x")[0]


def test_parameter_table_flags_values_outside_their_plausible_range(tables):
    report = validation.findings(tables)
    default = validation.parameter_choices(fiber.Params())
    assert default["within"].all()  # the shipped set stays inside every range
    soft = validation.parameter_choices(fiber.Params(ecm_model="exponential", ecm_sl_max_um=5.0))
    ecm = soft.set_index("quantity").filter(like="ECM", axis=0)
    assert not ecm["within"].any() and ecm["value"].iloc[0] < 1.0
    text = validation.to_markdown(report, params=fiber.Params(ecm_model="exponential", ecm_sl_max_um=5.0))
    assert "## Parameter set" in text and "NO: outside the plausible range" in text
    assert "outside" not in validation.to_markdown(report, params=fiber.Params())

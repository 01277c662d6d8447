"""The validation report: every finding checked, verdicts that follow the tolerances."""

import numpy as np
import pandas as pd
import pytest

import fiber
from fiber.studies.batch import run_many
from fiber.studies.paper import sensitivity as fsens
from fiber.studies.paper import validation
from fiber.studies.specs import RunSpec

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
        # exactly the ECM-interface links: 2 of the 4 interfaces of 3 myofibrils (finding 12)
        specs.append(RunSpec.create(protocol=FE, desmin=0.5, placement="nearest_ecm", seed=s, params=P))
    return run_many(specs, n_jobs=1, progress=False)


def test_every_finding_has_a_verdict(tables):
    report = validation.findings(tables)
    ids = set(report["id"])
    for fid in ("1 [myofibril force]", "1 [total force]", "2 [myofibril force]", "4 [total force]",
                "12 [myofibril force]", "5a", "5b", "5c", "6a", "6b", "7a", "7b", "8", "9", "10", "11"):
        assert fid in ids, fid
    verdicts = report.set_index("id")["verdict"]
    # what the runs of this tiny mesh must give: no sensitivity, sweep or mesh runs ...
    assert (verdicts[["9", "10", "11"]] == "not run").all()
    # ... and the findings it can decide are decided (the known answers are below)
    assert set(verdicts.drop(["9", "10", "11"])) <= {"pass", "fail"}
    assert verdicts["6a"] == "pass"  # passive stagger: zero at the tendons, largest mid-fiber
    md = validation.to_markdown(report)
    assert md.count("\n| ") == len(report) + 1  # header + one row per finding


# ---------------------------------------------------------------- known answers
# Tables built by hand so that every finding passes; each case below then breaks exactly one
# finding and must turn exactly that verdict (and only that one) into a fail.
SEEDS = (1, 2, 3)
NOISE = {1: -0.5, 2: 0.0, 3: 0.5}  # the same seed pattern in every group: equal means give p = 1
ATTENUATION = {  # percent of the null deficit restored (paper: Fig 7)
    ("ecm", 0.01): 40, ("random", 0.01): 10, ("central", 0.01): 0,
    ("ecm", 0.5): 97, ("random", 0.5): 88, ("central", 0.5): 60,
    ("ecm", 0.9): 100, ("random", 0.9): 100, ("central", 0.9): 95,
    ("nearest_ecm", 0.2): 90,  # exactly the ECM-interface links (Discussion: nearly all)
}
WT_KPA, NULL_KPA = 100.0, 80.0  # a 20 % deficit
Z = np.arange(21)
HUMP = np.sin(np.pi * Z / 20)


def _stress(att=ATTENUATION, wt=WT_KPA, null=NULL_KPA):
    rows = []
    for s in SEEDS:
        for cond, value in (("wt", wt), ("null", null)):
            rows.append(dict(study="fixed-end", condition=cond, desmin_fraction=float(cond == "wt"),
                             placement="", seed=s, value=value + NOISE[s]))
        for (pl, f), a in att.items():
            rows.append(dict(study="desmin", condition=f"{f:g}-{pl}", desmin_fraction=f, placement=pl,
                             seed=s, value=null + a / 100 * (wt - null) + NOISE[s]))
    df = pd.DataFrame(rows)
    df["fixed_end_stress_myofibril_kPa"] = df["value"]
    df["fixed_end_stress_total_kPa"] = 2.0 * df["value"]  # the ECM doubles it, same deficit
    df["fixed_end_stress_kPa"] = df["value"]
    return df.drop(columns="value")


def _known_tables():
    sl = np.linspace(2.2, 5.0, 15)
    x = (sl - 2.2) / 2.8
    passive = pd.DataFrame({"sample": np.arange(sl.size), "mean_sl_um": sl,
                            "mean_wt": 0.02 * x ** 2, "mean_null": 0.45 * x ** 2,
                            "p_value": np.r_[1.0, np.full(sl.size - 1, 1e-4)]})
    passive["significant"] = passive["p_value"] < 0.05
    t = np.round(np.arange(0.0, 2.51, 0.1), 2)
    stagger = pd.DataFrame({"t_activation_s": t, "mean_wt": 0.01 + 0.01 * t,
                            "mean_null": 0.1 + 0.3 * t, "p_value": 1e-5})
    stagger["significant"] = True
    zdisk = pd.DataFrame({"zdisk": Z, "mean_wt": 0.05 * HUMP, "mean_null": 0.4 * HUMP})
    sar = []
    for cond, end_final in (("wt", 1.85), ("null", 1.70)):
        for s in SEEDS:
            for k in range(1, 21):
                final = end_final if k in (1, 20) else (3.1 if k in (10, 11) else 3.0)
                sar.append(dict(condition=cond, seed=s, sarcomere=k, sl_activation_um=3.0,
                                sl_final_um=final + 0.001 * s))
    sens = {n: 0.5 for n in fsens.NAMES}
    sens.update(myofibril_diameter_um=9.0, max_contractile_stress_kPa=8.9, n_myofibrils=8.7,
                lt_base_width=2.7, ecm_stress_at_slmax_kPa=0.6, endomysium_thickness_um=0.6)
    sensitivity = pd.DataFrame({"parameter": list(sens), "sensitivity_percent": list(sens.values()),
                                "paper_sensitivity_percent": 1.0})
    lt = pd.DataFrame({"sl_activation_um": [2.2, 2.4, 2.6, 3.0], "deficit_percent": [0.2, -0.1, 3.0, 13.0],
                       "p_value": [0.5, 0.7, 0.01, 1e-6]})
    mesh = pd.DataFrame([dict(mesh_scale=sc, condition=c, stress_mean_kPa=v, stagger_mean_um=g)
                         for sc in (0.5, 1.0, 2.0)
                         for c, v, g in (("wt", 100.0, 0.02), ("null", 85.0, 0.3))])
    runs = pd.DataFrame({"study": "passive", "final_sl_cv": [0.012, 0.016, 0.014]})
    return {"fixed_end_stress": _stress(), "passive_stagger_stats": passive, "runs": runs,
            "passive_zdisk_stats": zdisk, "fixed_end_zdisk_stats": zdisk.copy(),
            "fixed_end_sarcomeres": pd.DataFrame(sar), "fixed_end_stagger_stats": stagger,
            "sensitivity": sensitivity, "length_tension_stats": lt, "mesh_check": mesh}


ALL_IDS = [f"{i} [{f} force]" for f in ("myofibril", "total") for i in (1, 2, 3, 4, 12)] + [
    "5a", "5b", "5c", "6a", "6b", "7a", "7b", "8", "9a", "9b", "9c", "9d", "10", "11"]


def _verdicts(tables):
    return validation.findings(tables).set_index("id")["verdict"]


def test_known_tables_pass_every_finding():
    verdicts = _verdicts(_known_tables())
    assert list(verdicts.index) == ALL_IDS
    assert (verdicts == "pass").all(), verdicts[verdicts != "pass"]


def test_restoring_a_deficit_that_is_not_there_fails():
    """Partial-desmin attenuations that would pass, of a 0.1 % wild-type/null gap within the
    seed noise (Welch p ~ 0.9): findings 2-4 and 12 fail under both force definitions, and say
    why; the rest keep their verdicts."""
    tables = _known_tables()
    tables["fixed_end_stress"] = _stress(wt=WT_KPA, null=WT_KPA - 0.1)
    report = validation.findings(tables).set_index("id")
    for force in ("myofibril", "total"):
        for fid in ("1", "2", "3", "4", "12"):
            row = report.loc[f"{fid} [{force} force]"]
            assert row["verdict"] == "fail", (fid, force)
            if fid != "1":
                assert "no deficit to restore" in row["model"]
    assert (report.drop([i for i in ALL_IDS if "force]" in i])["verdict"] == "pass").all()


def _set(table, column, values):
    def edit(t):
        t[table] = t[table].copy()
        t[table][column] = values(t[table]) if callable(values) else values
    return edit


def _stress_with(placement, fraction, attenuation):
    att = {**ATTENUATION, (placement, fraction): attenuation}
    return lambda t: t.update(fixed_end_stress=_stress(att))


def _sar(cond, sarcomeres, final):
    def edit(t):
        sar = t["fixed_end_sarcomeres"].copy()
        sel = (sar["condition"] == cond) & sar["sarcomere"].isin(sarcomeres)
        sar.loc[sel, "sl_final_um"] = final
        t["fixed_end_sarcomeres"] = sar
    return edit


def _sens(name, value):
    return _set("sensitivity", "sensitivity_percent",
                lambda s: np.where(s["parameter"] == name, value, s["sensitivity_percent"]))


def _passive_late_not_significant(t):
    ps = t["passive_stagger_stats"].copy()
    ps.loc[ps.index[-3], ["p_value", "significant"]] = [0.2, False]
    t["passive_stagger_stats"] = ps


BREAKERS = {
    # a 5 % deficit is outside 10-30 % (both stress definitions move with it)
    "deficit too small": (lambda t: t.update(fixed_end_stress=_stress(null=95.0)),
                          {"1 [myofibril force]", "1 [total force]"}),
    "1 % central restores": (_stress_with("central", 0.01, 30),
                             {"2 [myofibril force]", "2 [total force]"}),
    "50 % random restores little": (_stress_with("random", 0.5, 60),
                                    {"3 [myofibril force]", "3 [total force]"}),
    "90 % ECM below wild type": (_stress_with("ecm", 0.9, 80),
                                 {"4 [myofibril force]", "4 [total force]"}),
    "ECM-interface links restore half": (_stress_with("nearest_ecm", 0.2, 50),
                                         {"12 [myofibril force]", "12 [total force]"}),
    "a late passive point not significant": (_passive_late_not_significant, {"5a"}),
    "linear passive stagger": (_set("passive_stagger_stats", "mean_null",
                                    lambda ps: 0.3 * (ps["mean_sl_um"] - 2.2)), {"5b"}),
    "passive SL variation 4 %": (_set("runs", "final_sl_cv", 0.04), {"5c"}),
    "passive stagger peaks at the end": (_set("passive_zdisk_stats", "mean_null",
                                              np.r_[0.0, 1.0, np.full(18, 0.2), 0.0]), {"6a"}),
    "fixed-end stagger peaks at the end": (_set("fixed_end_zdisk_stats", "mean_wt",
                                                np.r_[0.0, 1.0, np.full(18, 0.2), 0.0]), {"6b"}),
    "an end sarcomere lengthens": (_sar("wt", [1], 3.2), {"7a"}),
    "null end sarcomeres end longer": (_sar("null", [1, 20], 1.95), {"7b"}),
    "null fixed-end stagger falls": (_set("fixed_end_stagger_stats", "mean_null",
                                          lambda fs: 1.0 - 0.3 * fs["t_activation_s"]), {"8"}),
    "myofibril number 12 %": (_sens("n_myofibrils", 12.0), {"9a"}),
    "LT base width 1 %": (_sens("lt_base_width", 1.0), {"9b"}),
    "ECM stress 0.3 %": (_sens("ecm_stress_at_slmax_kPa", 0.3), {"9c"}),
    "tendon modulus 2 %": (_sens("tendon_modulus_MPa", 2.0), {"9d"}),
    "deficit on the plateau": (_set("length_tension_stats", "deficit_percent",
                                    [3.0, -0.1, 3.0, 13.0]), {"10"}),
    "no deficit at 2x": (_set("mesh_check", "stress_mean_kPa",
                              lambda m: np.where(m["mesh_scale"] == 2.0, 100.0, m["stress_mean_kPa"])),
                         {"11"}),
}


@pytest.mark.parametrize("case", sorted(BREAKERS))
def test_breaking_one_finding_fails_exactly_that_finding(case):
    edit, broken = BREAKERS[case]
    tables = _known_tables()
    edit(tables)
    verdicts = _verdicts(tables)
    assert set(verdicts[verdicts == "fail"].index) == broken, verdicts[verdicts != "pass"]
    assert (verdicts.drop(list(broken)) == "pass").all()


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


@pytest.mark.parametrize("null_kPa, verdict", [
    (60.0, "fail"),   # a 40 % deficit: twice the paper's, above the tolerance
    (68.0, "fail"),   # 32 %
    (72.0, "pass"),   # 28 %: inside 10-30 %
    (88.0, "pass"),   # 12 %
    (92.0, "fail"),   # 8 %: below it
])
def test_finding_1_holds_the_deficit_between_10_and_30_percent(null_kPa, verdict):
    """Finding 1 (~20 %, tolerance 10-30 %) under both force definitions: a deficit outside
    the band on either side fails, one inside passes; the other findings are unmoved."""
    tables = _known_tables()
    tables["fixed_end_stress"] = _stress(null=null_kPa)
    report = validation.findings(tables).set_index("id")
    for force in ("myofibril", "total"):
        row = report.loc[f"1 [{force} force]"]
        assert row["verdict"] == verdict, (force, row["model"])
        assert row["model"].startswith(f"{100 * (1 - null_kPa / WT_KPA):.0f}")
    assert (report.drop([f"1 [{f} force]" for f in ("myofibril", "total")])["verdict"] == "pass").all()


def test_reading_ranges_come_from_the_parameter_set(monkeypatch):
    from fiber.model.parameter_sets import meyer2010

    # one reading per range of the parameter set, and none without one
    assert {c.name for c in validation.CHOICES} == set(meyer2010.PLAUSIBLE_READINGS)
    name = validation.CHOICES[0].name
    monkeypatch.setitem(meyer2010.PLAUSIBLE_READINGS, name, (0.0, 1e-6, "edited"))
    table = validation.parameter_choices(fiber.Params()).set_index("quantity")
    row = table.loc[validation.CHOICES[0].quantity]
    assert (row["plausible"], row["within"], row["basis"]) == ("0-1e-06", False, "edited")

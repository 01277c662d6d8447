"""The global study (fiber.studies.global_sensitivity): factors, design, points, SALib analysis, workflow."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

import fiber
from fiber.errors import SimulationError
from fiber.model import constitutive
from fiber.model.plausibility import parameter_warnings
from fiber.studies.global_sensitivity import FACTORS, OUTPUTS, GlobalStudy, analysis, evaluate
from fiber.studies.global_sensitivity import factors as ff
from fiber.studies.paper import validation
from fiber.studies.paper.design import DesignError

REPO = Path(__file__).resolve().parents[1]
CONFIG = yaml.safe_load((REPO / "config" / "config.yaml").read_text())


def _config(**block) -> dict:
    c = yaml.safe_load((REPO / "config" / "config.yaml").read_text())
    c["global_sensitivity"] = {"enabled": True, **block}
    return c


# ------------------------------------------------------------------ factors

@pytest.mark.parametrize("f", FACTORS, ids=lambda f: f.name)
def test_every_factor_stays_inside_its_plausible_range(f):
    base = fiber.Params()
    for u in (0.0, 1 / 3, 0.5, 2 / 3, 1.0):
        over = f.overrides(u, base)
        params = base.replace(**over)
        # every constant in range, bar one whose range a reading supersedes (whole points: below)
        assert {w.split(" = ")[0].split()[-1] for w in parameter_warnings(params)} <= ff.SUPERSEDED, over


def test_factor_scales_map_the_unit_interval_as_documented():
    base = fiber.Params()
    log = ff.factor("tendon_length_um")
    assert log.overrides(0.0, base) == {"tendon_length_um": 1.0}
    assert log.overrides(1.0, base) == {"tendon_length_um": 100.0}
    assert log.overrides(0.5, base)["tendon_length_um"] == pytest.approx(10.0, rel=1e-5)
    lin = ff.factor("lambda_variation")
    assert lin.overrides(0.5, base) == {"lambda_variation": 0.05}
    width = ff.factor("lt_peak_width").overrides(1.0, base)
    mid = 0.5 * (base.lt_plateau_start_um + base.lt_plateau_end_um)
    assert 0.5 * (width["lt_plateau_start_um"] + width["lt_plateau_end_um"]) == pytest.approx(mid)
    assert width["lt_plateau_end_um"] - width["lt_plateau_start_um"] == pytest.approx(
        1.5 * (base.lt_plateau_end_um - base.lt_plateau_start_um))
    assert [ff.factor("n_myofibrils").overrides(u, base)["n_myofibrils"] for u in (0, 0.5, 1)] == [9, 10, 11]
    # mesh sizes scale the study's own mesh
    half = base.replace(n_myofibrils=5, n_sarcomeres=100)
    assert [ff.factor("n_sarcomeres").overrides(u, half)["n_sarcomeres"] for u in (0, 0.5, 1)] == [90, 100, 110]
    choice = ff.factor("ecm_model")
    assert [choice.overrides(u, base)["ecm_model"] for u in (0, 1 / 3, 2 / 3, 1)] == \
        ["linear", "linear", "exponential", "exponential"]
    with pytest.raises(ValueError, match="outside"):
        log.overrides(1.5, base)


def test_reading_factors_set_their_constant_to_give_the_sampled_reading():
    """Every point has its readings where the sample puts them, whatever the other factors
    (the reading is proportional to its field, which this checks), and the constants a
    reading replaces are not factors themselves."""
    base = fiber.Params().replace(n_myofibrils=10, n_sarcomeres=200)
    readings = {c.name: c for c in validation.CHOICES}
    rng = np.random.default_rng(3)
    for _ in range(40):
        u = rng.random(len(FACTORS))
        params = base.replace(**ff.point_overrides(FACTORS, u, base))
        for f, x in zip(FACTORS, u):
            if f.field:
                want = f.low * (f.high / f.low) ** x if f.scale == "log" else f.low + x * (f.high - f.low)
                assert readings[f.name].value(params) == pytest.approx(want, rel=1e-5), f.name
        assert all(c.low * (1 - 1e-5) <= c.value(params) <= c.high * (1 + 1e-5) for c in validation.CHOICES)
    assert {f.name for f in FACTORS}.isdisjoint(ff.SET_BY_READINGS)
    assert {f.name for f in FACTORS if f.group == "reading"} == set(readings)
    # Eq 3's m drops out once the passive stress at 3 um is fixed, which is why it is no factor
    stiff = base.replace(passive_m_um=4.0)
    at = {f.name: f for f in FACTORS}["passive_stress_at_3um_kPa"]
    a = base.replace(**at.overrides(0.5, base))
    b = stiff.replace(**at.overrides(0.5, stiff))
    for sl in (2.0, 3.0, 4.0, 5.0):
        pa, pb = (constitutive.passive_tension(sl, q.passive_stress_at_m_kPa, q.passive_m_um,
                                               q.passive_lambda_um)[0] for q in (a, b))
        assert pa == pytest.approx(pb, rel=1e-5)


def test_unknown_factor_names_are_refused_with_the_known_ones():
    with pytest.raises(KeyError, match="known: myofibril_spacing_nm"):
        ff.select(["desmin_spring_nN_per_um", "no_such_constant"])


# ------------------------------------------------------------------ the design object

@pytest.mark.parametrize("block, key", [
    ({"factors": ["desmin_spring_nN_per_um", "bogus"]}, "global_sensitivity.factors"),
    ({"factors": ["desmin_spring_nN_per_um"]}, "global_sensitivity.factors"),
    ({"sobol": {"base_samples": 12}}, "global_sensitivity.sobol.base_samples"),
    ({"sobol": {"factors": ["nope", "desmin_spring_nN_per_um"]}}, "global_sensitivity.sobol.factors"),
    ({"factors": ["desmin_spring_nN_per_um", "ecm_model"], "sobol": {"n_factors": 3}},
     "global_sensitivity.sobol.n_factors"),
])
def test_bad_study_config_names_its_key(block, key):
    with pytest.raises(DesignError) as exc:
        GlobalStudy(_config(**block))
    assert exc.value.key == key


def test_disabled_study_needs_no_block():
    study = GlobalStudy(CONFIG)
    assert not study.enabled


def test_points_are_the_salib_sample_and_deterministic():
    study = GlobalStudy(_config(morris={"trajectories": 3}))
    pts = study.points("morris")
    assert len(pts) == study.n_points("morris") == 3 * (len(FACTORS) + 1)
    assert [p.overrides for p in pts] == [p.overrides for p in GlobalStudy(_config(morris={"trajectories": 3})).points("morris")]
    other = GlobalStudy(_config(morris={"trajectories": 3, "seed": 2})).points("morris")
    assert [p.unit for p in pts] != [p.unit for p in other]
    # a Morris trajectory moves one factor per step
    steps = np.abs(np.diff(np.array([p.unit for p in pts[: len(FACTORS) + 1]]), axis=0))
    assert ((steps > 0).sum(axis=1) == 1).all()
    # every point is a valid parameter set, its readings where the sample puts them; most are
    # plausible as a whole (the desmin modulus, set by the spring and the spacing, can leave 1-20 MPa)
    sets = [fiber.Params.create(**p.overrides) for p in pts]
    assert np.mean([ff.plausible(q) for q in sets]) > 0.75
    assert all({w.split(" = ")[0].split()[-1] for w in parameter_warnings(q)}
               <= ff.SUPERSEDED | {"desmin_modulus_MPa"} for q in sets)
    sobol = study.points("sobol", selected=["desmin_spring_nN_per_um", "ecm_modulus_at_3um_MPa"])
    assert len(sobol) == 16 * 4
    assert {k for p in sobol for k in p.overrides} <= {"desmin_modulus_MPa", "ecm_stress_at_slmax_kPa"}


def test_the_paper_mesh_overlay_screens_around_10_x_200():
    study = GlobalStudy.from_yaml(REPO / "config" / "config.yaml", REPO / "config" / "global.yaml",
                                  REPO / "config" / "global_paper_mesh.yaml")
    (base,) = study.points("default")
    params = fiber.Params.create(**base.overrides)
    assert (params.n_myofibrils, params.n_sarcomeres) == (10, 200)
    # the mesh factors span Table 1's +-10 % of that mesh (G-1)
    sizes = {fiber.Params.create(**p.overrides).n_sarcomeres for p in study.points("morris")}
    assert min(sizes) >= 180 and max(sizes) <= 220 and len(sizes) > 1
    # and the screening mesh without the overlay
    small = GlobalStudy.from_yaml(REPO / "config" / "config.yaml", REPO / "config" / "global.yaml")
    (base,) = small.points("default")
    assert fiber.Params.create(**base.overrides).n_sarcomeres == 100


def test_default_point_is_the_base_parameter_set():
    c = _config()
    c["model"] = {"n_myofibrils": 4}
    (pt,) = GlobalStudy(c).points("default")
    assert pt.overrides == {"n_myofibrils": 4} and pt.unit == ()


# ------------------------------------------------------------------ one point

TINY = {"n_myofibrils": 3, "n_sarcomeres": 8}
FE = fiber.FixedEnd.create(activation_duration_s=0.05)
PS = fiber.PassiveStretch.create(sl_end_um=3.5)


def test_a_point_runs_every_condition_and_judges_it_like_the_validation():
    r = evaluate.evaluate_point(TINY, [1, 2], FE, PS)
    assert r.error is None
    assert len(r.runs) == 2 * 14
    assert set(r.outputs) == set(OUTPUTS)
    finite = {k for k, v in r.outputs.items() if math.isfinite(v)}
    assert {"wt_stress_kPa", "deficit_percent", "att_interfaces", "passive_stagger_null_um"} <= finite
    # the ECM-interface condition holds exactly the links of the two ECM interfaces
    assert r.runs.loc[r.runs["placement"] == "nearest_ecm", "n_links"].eq(2 * (8 - 1)).all()
    assert set(r.verdicts) == set(evaluate.FINDINGS)
    report = r.findings.set_index("id")["verdict"]
    assert r.verdicts["1"] == (report["1 [myofibril force]"] == "pass")
    assert r.outputs["n_pass"] == sum(v is True for v in r.verdicts.values())


def test_the_overstretched_share_reads_the_wild_type_fixed_end_runs(monkeypatch):
    """The share of wild-type sarcomeres beyond overlap, from the fixed-end runs with desmin only:
    moving the overlap end below every final SL must make it 100 %, above them 0 %."""
    seen = []
    real = evaluate.run_one

    def spy(spec):
        result = real(spec)
        if spec.labels["study"] == "fixed-end" and spec.desmin_fraction == 1.0:
            seen.append(result.sarcomeres["sl_final_um"].to_numpy())
        return result

    monkeypatch.setattr(evaluate, "run_one", spy)
    r = evaluate.evaluate_point(TINY, [1], FE, PS)
    (sl,) = seen
    assert r.outputs["wt_overstretched_percent"] == 100.0 * (sl > fiber.Params().lt_zero_long_um).mean()
    assert r.outputs["wt_overstretched_percent"] == 0.0  # a 50 ms activation at 3 um: nothing pops
    seen.clear()
    low = {**TINY, "lt_zero_long_um": float(sl.min()) - 0.05}
    assert evaluate.evaluate_point(low, [1], FE, PS).outputs["wt_overstretched_percent"] == 100.0


def test_a_failed_run_gives_nan_outputs_and_names_the_run(monkeypatch):
    real = evaluate.run_one

    def failing(spec):
        if spec.placement == "central" and spec.desmin_fraction == 0.5:
            raise SimulationError("element length 0.1 um left 0.2-15 um", 0.4, 2, 3)
        return real(spec)

    monkeypatch.setattr(evaluate, "run_one", failing)
    r = evaluate.evaluate_point(TINY, [1], FE, PS)
    assert "fixed-end run, desmin 0.5 central, seed 1" in r.error and "element length" in r.error
    readings = {"ecm_modulus_at_activation_MPa", "plausible"}
    assert all(math.isnan(v) for k, v in r.outputs.items() if k not in readings)
    assert r.outputs["plausible"] == 1.0
    assert all(v is None for v in r.verdicts.values())


def test_point_file_round_trip_and_no_temporary_left(tmp_path):
    c = _config(factors=["desmin_spring_nN_per_um", "placement_sd_links"])
    c["model"] = dict(TINY)
    study = GlobalStudy(c, out_dir=str(tmp_path))
    pt = study.points("morris")[0]
    result = evaluate.PointResult(outputs={k: 1.0 for k in OUTPUTS}, verdicts=dict.fromkeys(evaluate.FINDINGS, True),
                                  runs=pd.DataFrame({"seed": [1]}), findings=pd.DataFrame(), wall_s=0.5,
                                  meta={"code": "abc"})
    path = study.point_path("morris", pt.index)
    study.write_point(pt, result, path)
    assert [p.name for p in Path(path).parent.iterdir()] == [Path(path).name]
    m = study.read_point(path)
    assert m["overrides"] == pt.overrides and m["unit"] == list(pt.unit)
    table = analysis.collect(study, "morris")
    assert table.loc[0, "u_desmin_spring_nN_per_um"] == pt.unit[0]
    # the analyses use the restored stress, attenuation x deficit, in % of wild type
    assert table.loc[0, "restored_ecm_1"] == pytest.approx(table.loc[0, "att_ecm_1"] * table.loc[0, "deficit_percent"] / 100)
    assert table.loc[0, "pass_12"] == 1.0 and table.loc[0, "error"] == ""


# ------------------------------------------------------------------ analysis against known functions

def _synthetic(study, stage, selected=None):
    """A table of points whose outputs are known functions of the unit values."""
    pts = study.points(stage, selected)
    names = [f.name for f in study.stage_factors(stage, selected)]
    u = np.array([p.unit for p in pts])
    table = pd.DataFrame(u, columns=[f"u_{n}" for n in names])
    table["point"] = range(len(pts))
    for out in {**OUTPUTS, **analysis.ANALYSED}:
        table[out] = 0.0
    a, b = u[:, 0], u[:, 1]
    table["deficit_percent"] = 10 * a + 2 * b        # additive: S1 = ST, 25:1 in variance
    table["wt_stress_kPa"] = a * b                    # pure interaction between the first two
    return table


def test_morris_ranks_factors_by_their_effect_and_selects_the_leaders():
    c = _config(factors=["desmin_spring_nN_per_um", "tendon_length_um", "placement_sd_links"],
                morris={"trajectories": 8}, sobol={"n_factors": 2})
    study = GlobalStudy(c)
    res = analysis.analyze(study, "morris", _synthetic(study, "morris"))
    d = res[res["output"] == "deficit_percent"].set_index("factor")
    assert d.loc["desmin_spring_nN_per_um", "mu_star"] == pytest.approx(10, rel=1e-9)
    assert d.loc["tendon_length_um", "mu_star"] == pytest.approx(2, rel=1e-9)
    assert d.loc["placement_sd_links", "mu_star"] == 0
    assert d["sigma"].max() == pytest.approx(0, abs=1e-9)  # linear: no spread of the effects
    inter = res[res["output"] == "wt_stress_kPa"].set_index("factor")
    assert inter.loc["desmin_spring_nN_per_um", "sigma"] > 0
    assert analysis.select_factors(study, res) == ["desmin_spring_nN_per_um", "tendon_length_um"]


def test_morris_leaves_out_trajectories_with_a_failed_point():
    c = _config(factors=["desmin_spring_nN_per_um", "tendon_length_um"], morris={"trajectories": 6})
    study = GlobalStudy(c)
    table = _synthetic(study, "morris")
    table.loc[4, "deficit_percent"] = np.nan  # in the second trajectory (3 points each)
    res = analysis.analyze(study, "morris", table, outputs=["deficit_percent"])
    assert (res["trajectories"] == 5).all()
    assert res.set_index("factor").loc["desmin_spring_nN_per_um", "mu_star"] == pytest.approx(10)


def test_sobol_indices_of_an_additive_function():
    c = _config(factors=["desmin_spring_nN_per_um", "tendon_length_um"],
                sobol={"base_samples": 256, "factors": ["desmin_spring_nN_per_um", "tendon_length_um"]})
    study = GlobalStudy(c)
    res = analysis.analyze(study, "sobol", _synthetic(study, "sobol"), outputs=["deficit_percent"])
    s = res.set_index("factor")
    # variances 100/12 and 4/12: S1 = ST = 25/26 and 1/26
    assert s.loc["desmin_spring_nN_per_um", "S1"] == pytest.approx(25 / 26, abs=0.05)
    assert s.loc["tendon_length_um", "ST"] == pytest.approx(1 / 26, abs=0.02)
    assert (s["ST_conf"] > 0).all()


def test_a_choice_factor_the_sobol_sample_never_switches_is_unresolved_not_zero():
    fs = ff.select(["desmin_spring_nN_per_um", "ecm_model"])
    # two base samples in SALib's row order (A, AB_1, AB_2, B): ecm_model's A and AB_2 share a
    # level in both (0.1 and 0.3 linear, 0.6 and 0.8 exponential)
    X = np.array([[0.2, 0.1], [0.7, 0.1], [0.2, 0.3], [0.7, 0.3],
                  [0.4, 0.6], [0.9, 0.6], [0.4, 0.8], [0.9, 0.8]])
    assert analysis.unresolved(fs, X) == ["ecm_model"]
    X[2, 1] = 0.9  # the first AB_2 switches to exponential
    assert analysis.unresolved(fs, X) == []


def test_the_morris_figure_draws_every_factor_group_and_no_input_descriptor():
    import matplotlib
    matplotlib.use("Agg")
    from fiber.studies.global_sensitivity import report

    one_each = [next(f.name for f in FACTORS if f.group == g) for g in ff.GROUPS]
    rows = [dict(output=out, factor=n, mu=1.0, mu_star=1.0 + i, sigma=0.5, mu_star_conf=0.1,
                 mu_star_norm=1.0, trajectories=4) for out in analysis.ANALYSED for i, n in enumerate(one_each)]
    fig = report.morris_figure(pd.DataFrame(rows))
    assert [t.get_text() for t in fig.legends[0].get_texts()] == [f"{g} factors" for g in ff.GROUPS]
    ax = fig.axes[0]
    assert sum(len(line.get_xdata()) for line in ax.lines if line.get_marker() == "o") == len(one_each)
    assert not set(analysis.DESCRIPTORS) & set(analysis.ANALYSED)


# ------------------------------------------------------------------ joint calibration

def test_violation_is_zero_exactly_inside_every_target_interval():
    from fiber.studies.global_sensitivity import calibration as cal

    inside = {"deficit_percent": 20.0, "att_ecm_1": 40.0, "att_random_1": 10.0, "att_central_1": 0.0,
              "att_ecm_50": 97.0, "att_random_50": 88.0, "att_central_90": 90.0, "att_interfaces": 95.0,
              "passive_sl_cv_percent": 1.0}
    assert float(cal.violation(inside)) == 0.0
    # 5 %-points below the 1 % ECM interval: half a unit (violations count in 10 %-points)
    assert float(cal.violation({**inside, "att_ecm_1": 20.0})) == pytest.approx(0.5)
    assert float(cal.violation({**inside, "passive_sl_cv_percent": 3.0})) == pytest.approx(1.0)


def test_implausibility_is_zero_exactly_for_plausible_sets_and_grows_outside_the_ranges():
    default = fiber.Params()
    assert ff.implausibility(default) == 0.0 and ff.plausible(default)
    # 50 nm of SE extension is a plausible constant (P-2) but not a plausible reading (4-12 nm)
    se = fiber.Params(se_extension_at_p0_um=0.05)
    assert ff.implausibility(se) == pytest.approx(50 / 12 - 1) and not ff.plausible(se)
    # a constant no reading supersedes counts with its own range (desmin modulus 1-20 MPa) ...
    stiff = default.replace(desmin_modulus_MPa=30.0, myofibril_spacing_nm=50.0)  # spring in range
    assert ff.implausibility(stiff) == pytest.approx(0.5) and not ff.plausible(stiff)
    # ... one a reading supersedes does not: p far above its P-2 range with the 3 um reading kept
    late = default.replace(passive_m_um=6.5, passive_stress_at_m_kPa=370.0 * math.exp(2.0))
    assert ff.implausibility(late) == 0.0 and ff.plausible(late)


def test_candidates_are_the_plausible_points_passing_the_most():
    from fiber.studies.global_sensitivity import calibration as cal

    inside = {"deficit_percent": 20.0, "att_ecm_1": 40.0, "att_random_1": 10.0, "att_central_1": 0.0,
              "att_ecm_50": 97.0, "att_random_50": 88.0, "att_central_90": 90.0, "att_interfaces": 95.0,
              "passive_sl_cv_percent": 1.0}
    rows = [dict(inside, point=0, stage="morris", error="", plausible=0.0, n_pass=9.0, set_desmin_modulus_MPa=20.0),
            dict(inside, point=1, stage="morris", error="", plausible=1.0, n_pass=7.0, set_desmin_modulus_MPa=5.0),
            dict(inside, point=2, stage="sobol", error="", plausible=1.0, n_pass=7.0, set_desmin_modulus_MPa=6.0,
                 deficit_percent=5.0),
            dict(inside, point=3, stage="sobol", error="boom", plausible=1.0, n_pass=math.nan)]
    got = cal.candidates(pd.DataFrame(rows), n=2)
    # point 0 passes more but its readings are implausible; of the two 7s the nearer to target first
    assert [c["name"] for c in got] == ["morris 1", "sobol 2"]
    assert got[0]["overrides"] == {"desmin_modulus_MPa": 5.0}
    assert cal.n_candidates(GlobalStudy(_config())) == 3


def test_unit_of_inverts_every_factor_at_the_default_set():
    base = fiber.Params()
    for f in FACTORS:
        u = f.unit_of(base)
        back = base.replace(**f.overrides(u, base))
        for k, v in f.overrides(u, base).items():
            ref = getattr(base, k)
            if isinstance(ref, str):
                assert v == ref
            elif f.scale == "integer":
                assert v == ref
            else:
                assert v == pytest.approx(ref, rel=1e-5), (f.name, k)
        assert back is not None


def test_the_surrogate_finds_a_set_meeting_a_target_the_samples_bracket():
    """A synthetic landscape: the deficit grows with the desmin modulus; the optimiser must
    put it inside 10-30 % and say so in its prediction."""
    from fiber.studies.global_sensitivity import calibration as cal

    c = _config(factors=["desmin_spring_nN_per_um", "tendon_length_um"], morris={"trajectories": 10})
    study = GlobalStudy(c)
    table = _synthetic(study, "morris").assign(error="", plausible=1.0)
    u = table["u_desmin_spring_nN_per_um"]
    table["deficit_percent"] = 40.0 * u                      # 10-30 % for u in 0.25-0.75
    for out, good in (("att_ecm_1", 40.0), ("att_random_1", 10.0), ("att_central_1", 0.0), ("att_ecm_50", 97.0),
                      ("att_random_50", 88.0), ("att_central_90", 90.0), ("att_interfaces", 95.0),
                      ("passive_sl_cv_percent", 1.0)):
        table[out] = good
    prop = cal.propose(study, table, ["desmin_spring_nN_per_um", "tendon_length_um"])
    assert prop["predicted_violation"] == pytest.approx(0.0, abs=1e-6)
    assert 10.0 <= prop["predicted"]["deficit_percent"] <= 30.0
    assert 0.2 <= prop["unit"][0] <= 0.8
    # the reading is set through the desmin modulus: 10-62 nN/um at the default diameter
    k = fiber.Params.create(**{**fiber.Params().model_dump(), **prop["overrides"]}).derived().k_desmin_nN_per_um
    assert 10.0 * (1 - 1e-5) <= k <= 62.0 * (1 + 1e-5)
    assert prop["loo_rmse"]["deficit_percent"] < 1.0


# ------------------------------------------------------------------ the workflow

@pytest.mark.slow
def test_global_smoke_workflow_and_its_reruns(tmp_path):
    from test_workflow import _dry_jobs, _smoke_run

    repo = _smoke_run(tmp_path, "config/global_smoke.yaml")
    cfg = yaml.safe_load((repo / "config" / "global_smoke.yaml").read_text())["global_sensitivity"]
    k = len(cfg["factors"])
    points = pd.read_parquet(repo / "results/global/morris_points.parquet")
    assert len(points) == cfg["morris"]["trajectories"] * (k + 1)
    assert (points["error"] == "").all()
    sobol = pd.read_parquet(repo / "results/global/sobol.parquet")
    assert set(sobol["factor"]) == set(yaml.safe_load(
        (repo / "results/global/morris/selected_factors.json").read_text())["factors"])
    page = (repo / "results/global_sensitivity.md").read_text()
    assert "## Screening (Morris)" in page and "## Sobol indices" in page and "## Joint calibration" in page
    checked = pd.read_parquet(repo / "results/global/calibration_points.parquet").set_index("set")
    # the default, the surrogate's set and up to 3 sampled candidates
    assert {"default", "calibrated"} <= set(checked.index) and len(checked) <= 5
    assert (checked["seeds"] == 2).all()
    assert (checked["error"] == "").all()
    for f in cfg["factors"]:
        assert f"`{f}`" in page
    for fig in ("global_morris", "global_sobol"):
        assert (repo / f"results/figures/{fig}.png").stat().st_size > 10_000
    # the reproduction's outputs are not built by this config
    assert not (repo / "results/validation.md").exists()

    # editing the analysis reruns the analyses and the page, and the Sobol points, whose rows
    # follow the screening's (regenerated) selection, but no Morris or default point
    path = repo / "src/fiber/studies/global_sensitivity/analysis.py"
    path.write_text(path.read_text() + "\n# edited\n")
    rules = {r for r, _ in _dry_jobs(repo, "config/global_smoke.yaml")}
    assert rules == {"global_default", "global_screening", "global_point_sobol", "global_sobol",
                     "global_calibration", "global_report", "all"}
    path = repo / "src/fiber/studies/global_sensitivity/report.py"
    path.write_text(path.read_text() + "\n# edited\n")
    (repo / "src/fiber/studies/global_sensitivity/analysis.py").write_text(
        (REPO / "src/fiber/studies/global_sensitivity/analysis.py").read_text())
    rules = {r for r, _ in _dry_jobs(repo, "config/global_smoke.yaml")}
    assert rules == {"global_report", "all"}

"""The scale study (fiber.studies.scale): its design, statistics, verdicts and workflow."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from fiber.studies.paper.design import DesignError
from fiber.studies.scale import ScaleStudy
from fiber.studies.scale import analysis as sa

REPO = Path(__file__).resolve().parents[1]


def _config(**block) -> dict:
    c = yaml.safe_load((REPO / "config" / "config.yaml").read_text())
    c["scale_study"] = {"enabled": True, "planar": [4], "hexagonal": [7], "n_sarcomeres": 20,
                        "seeds": 2, "fractions": [0.1], "placements": ["ecm", "random"], **block}
    return c


# ------------------------------------------------------------------ design

def test_study_registers_every_fiber_condition_and_seed():
    study = ScaleStudy(_config())
    batches = study.batches()
    # per fiber: passive and fixed-end of wt and null, 1 x 2 partial contents, the ECM links
    assert len(batches) == 2 * (4 + 2 + 1)
    assert all(len(runs) == 2 for runs in batches.values())
    runs = study.runs()
    spec = runs["results/scale/runs/hexagonal/7x20/fixed-end/0.1-ecm/seed2.parquet"]
    assert spec.params["geometry"] == "hexagonal" and spec.params["n_myofibrils"] == 7
    assert spec.desmin_fraction == 0.1 and spec.placement == "ecm" and spec.seed == 2
    links = runs["results/scale/runs/hexagonal/7x20/fixed-end/ecm_links/seed1.parquet"]
    assert links.placement == "nearest_ecm" and links.desmin_fraction == pytest.approx(18 / 30)
    planar = runs["results/scale/runs/planar/4x20/fixed-end/ecm_links/seed1.parquet"]
    assert planar.desmin_fraction == pytest.approx(2 / 5)
    passive = runs["results/scale/runs/planar/4x20/passive/null/seed1.parquet"]
    assert passive.protocol["kind"] == "passive" and passive.desmin_fraction == 0.0
    wt1, null1 = study.section_runs()
    assert wt1.endswith("hexagonal/7x20/fixed-end/wt/seed1.parquet")
    # the map's and the animation's runs keep their node positions, no other run does
    assert {p for p, s in runs.items() if s.record_positions} == {wt1, null1}
    assert study.paths(large=True) == []


def test_large_fiber_is_its_own_batches():
    study = ScaleStudy(_config(large={"n_myofibrils": 19, "n_sarcomeres": 30, "seeds": [3]}))
    assert set(study.batches(large=True)) == {"hexagonal/19x30/fixed-end/wt", "hexagonal/19x30/fixed-end/null"}
    assert all(p.endswith("seed3.parquet") for p in study.paths(large=True))


def test_disabled_study_has_no_runs():
    c = _config()
    c["scale_study"]["enabled"] = False
    assert ScaleStudy(c).paths() == []


@pytest.mark.parametrize("block, key", [
    ({"planar": [], "hexagonal": []}, "scale_study"),
    ({"hexagonal": [10 ** 7]}, "scale_study.hexagonal"),            # beyond this machine's memory
    ({"large": {"n_myofibrils": 10 ** 7, "n_sarcomeres": 10 ** 4}}, "scale_study.large"),
])
def test_bad_study_names_its_key(block, key):
    with pytest.raises(DesignError) as info:
        ScaleStudy(_config(**block))
    assert info.value.key == key


# ------------------------------------------------------------------ statistics and verdicts

def _runs(deficit: dict, atts: dict, seeds=range(1, 7), stagger_ratio=3.0) -> pd.DataFrame:
    """Synthetic run rows: per fiber (geometry, R) a null deficit (%) and attenuations by condition."""
    rng = np.random.default_rng(0)
    rows = []
    for (geo, R), d in deficit.items():
        for s in seeds:
            wt = 300 + rng.normal(0, 1)
            null = wt * (1 - d / 100) + rng.normal(0, 0.3)
            base = dict(geometry=geo, n_myofibrils=R, n_sarcomeres=200, seed=s, wall_s=1.0,
                        source_fingerprint="x", path="")
            for proto in ("fixed-end", "passive"):
                for cond, frac, st in (("wt", 1.0, 0.02), ("null", 0.0, 0.02 * stagger_ratio)):
                    stress = (wt if cond == "wt" else null) if proto == "fixed-end" else np.nan
                    rows.append(dict(base, protocol=proto, condition=cond, desmin_fraction=frac,
                                     placement="random", stress_kPa=stress, stress_myofibril_kPa=stress,
                                     stress_total_kPa=stress, stagger_um=st * (1 + 0.05 * rng.normal())))
            for cond, a in atts.get((geo, R), {}).items():
                frac, pl = (0.6, "nearest_ecm") if cond == sa.ECM_LINKS else (float(cond.split("-")[0]), cond.split("-")[1])
                x = null + a * (wt - null)
                rows.append(dict(base, protocol="fixed-end", condition=cond, desmin_fraction=frac, placement=pl,
                                 stress_kPa=x, stress_myofibril_kPa=x, stress_total_kPa=x, stagger_um=0.03))
    return pd.DataFrame(rows)


def test_fiber_summary_and_attenuation_recover_the_inputs():
    runs = _runs({("planar", 10): 10.0}, {("planar", 10): {"0.1-ecm": 0.5, sa.ECM_LINKS: 0.8}})
    fibers = sa.fiber_summary(runs)
    r = fibers.iloc[0]
    assert r.deficit_myofibril_pct == pytest.approx(10.0, abs=0.3)
    assert r.p_stress_myofibril < 1e-6 and r.max_ecm_distance == 5 and r.n_rows == 12
    assert r.fixed_end_stagger_null_um / r.fixed_end_stagger_wt_um == pytest.approx(3.0, rel=0.1)
    atts = sa.attenuations(runs).set_index("condition")
    assert atts.loc["0.1-ecm", "attenuation"] == pytest.approx(0.5, abs=1e-9)
    assert atts.loc[sa.ECM_LINKS, "attenuation"] == pytest.approx(0.8, abs=1e-9)
    assert 0 < atts.loc["0.1-ecm", "attenuation_se"] < 0.2


@pytest.mark.parametrize("hex_deficit, hex_links, verdict", [
    (20.0, 0.9, "supported"),        # the bundle loses more and its ECM links restore more
    (5.0, 0.5, "not supported"),
    (20.0, 0.5, "mixed"),
])
def test_c1_compares_fibers_at_equal_distance_from_the_ecm(hex_deficit, hex_links, verdict):
    runs = _runs({("planar", 10): 10.0, ("hexagonal", 61): hex_deficit},
                 {("planar", 10): {sa.ECM_LINKS: 0.6}, ("hexagonal", 61): {sa.ECM_LINKS: hex_links}})
    fibers, atts = sa.fiber_summary(runs), sa.attenuations(runs)
    assert [(p.n_myofibrils, h.n_myofibrils) for p, h in sa.equal_distance_pairs(fibers)] == [(10, 61)]
    assert sa.verdict_c1(fibers, atts)["verdict"] == verdict


@pytest.mark.parametrize("large_gap, verdict", [(0.05, "supported"), (0.4, "not supported")])
def test_c2_asks_whether_random_approaches_central(large_gap, verdict):
    atts_in = {("planar", 10): {"0.1-random": 0.5, "0.1-central": 0.2},
               ("planar", 40): {"0.1-random": 0.2 + large_gap, "0.1-central": 0.2}}
    runs = _runs({("planar", 10): 10.0, ("planar", 40): 10.0}, atts_in)
    assert sa.verdict_c2(sa.attenuations(runs))["verdict"] == verdict


def test_c3_needs_direction_everywhere_and_the_same_placement_order():
    same = {"0.1-ecm": 0.6, "0.1-random": 0.4, "0.1-central": 0.1}
    swapped = {"0.1-ecm": 0.1, "0.1-random": 0.4, "0.1-central": 0.6}
    runs = _runs({("planar", 10): 10.0, ("hexagonal", 61): 12.0},
                 {("planar", 10): same, ("hexagonal", 61): same})
    assert sa.verdict_c3(sa.fiber_summary(runs), sa.attenuations(runs))["verdict"] == "supported"
    runs = _runs({("planar", 10): 10.0, ("hexagonal", 61): 12.0},
                 {("planar", 10): same, ("hexagonal", 61): swapped})
    assert sa.verdict_c3(sa.fiber_summary(runs), sa.attenuations(runs))["verdict"] == "mixed"
    runs = _runs({("planar", 10): 10.0, ("hexagonal", 61): 12.0}, {}, stagger_ratio=1.0)
    assert sa.verdict_c3(sa.fiber_summary(runs), sa.attenuations(runs))["verdict"] == "not supported"


# ------------------------------------------------------------------ the workflow

@pytest.mark.slow
def test_scale_smoke_workflow(tmp_path):
    from test_workflow import _dry_jobs, _smoke_run

    repo = _smoke_run(tmp_path, "config/scale_smoke.yaml")
    page = (repo / "results/scale.md").read_text()
    for claim in ("C1", "C2", "C3"):
        assert f"| {claim} |" in page
    assert "## The large fiber" in page
    verdicts = pd.read_parquet(repo / "results/scale/tables/scale_verdicts.parquet")
    assert set(verdicts.verdict) <= {"supported", "mixed", "not supported", "not judged"}
    fibers = pd.read_parquet(repo / "results/scale/tables/scale_fibers.parquet")
    assert sorted(zip(fibers.geometry, fibers.n_myofibrils)) == [("hexagonal", 7), ("planar", 2), ("planar", 4)]
    for fig in ("scale_size", "scale_attenuation", "scale_section"):
        assert (repo / f"results/scale/figures/{fig}.png").stat().st_size > 10_000
    from PIL import Image
    with Image.open(repo / "results/scale/figures/scale_animation.gif") as gif:
        assert gif.n_frames > 5
    assert not (repo / "results/validation.md").exists()
    # nothing left to do, and an edit of the report reruns the page, no simulation
    report = repo / "src/fiber/studies/scale/report.py"
    report.write_text(report.read_text() + "\n# edited\n")
    rules = {r for r, _ in _dry_jobs(repo, "config/scale_smoke.yaml")}
    assert rules and not any(r.startswith("scale_simulate") for r in rules)


# ------------------------------------------------------------------ the two force definitions

def _two_forces(deficit: dict, atts: dict, seeds=range(1, 7)) -> pd.DataFrame:
    """Synthetic runs whose myofibril stress and total (myofibril + ECM) stress differ, as in
    the model (M-13): per fiber (geometry, R) the null deficit (%) of each,
    ``(myofibril, total)``, and per partial condition the attenuation of each."""
    rng = np.random.default_rng(1)
    rows = []
    for (geo, R), (d_myo, d_total) in deficit.items():
        for s in seeds:
            wt = {"myofibril": 300 + rng.normal(0, 1), "total": 600 + rng.normal(0, 1)}
            null = {"myofibril": wt["myofibril"] * (1 - d_myo / 100) + rng.normal(0, 0.3),
                    "total": wt["total"] * (1 - d_total / 100) + rng.normal(0, 0.3)}
            base = dict(geometry=geo, n_myofibrils=R, n_sarcomeres=200, seed=s, wall_s=1.0,
                        source_fingerprint="x", path="")
            for cond, frac, stress, stagger in (("wt", 1.0, wt, 0.02), ("null", 0.0, null, 0.06)):
                rows.append(dict(base, protocol="fixed-end", condition=cond, desmin_fraction=frac,
                                 placement="random", stress_kPa=stress["myofibril"],
                                 stress_myofibril_kPa=stress["myofibril"], stress_total_kPa=stress["total"],
                                 stagger_um=stagger * (1 + 0.05 * rng.normal())))
                rows.append(dict(base, protocol="passive", condition=cond, desmin_fraction=frac,
                                 placement="random", stress_kPa=np.nan, stress_myofibril_kPa=np.nan,
                                 stress_total_kPa=np.nan, stagger_um=stagger * (1 + 0.05 * rng.normal())))
            for cond, (a_myo, a_total) in atts.get((geo, R), {}).items():
                frac, pl = ((0.6, "nearest_ecm") if cond == sa.ECM_LINKS
                            else (float(cond.split("-")[0]), cond.split("-")[1]))
                myo = null["myofibril"] + a_myo * (wt["myofibril"] - null["myofibril"])
                total = null["total"] + a_total * (wt["total"] - null["total"])
                rows.append(dict(base, protocol="fixed-end", condition=cond, desmin_fraction=frac,
                                 placement=pl, stress_kPa=myo, stress_myofibril_kPa=myo,
                                 stress_total_kPa=total, stagger_um=0.03))
    return pd.DataFrame(rows)


def test_fiber_summary_and_attenuation_keep_the_two_forces_apart():
    runs = _two_forces({("planar", 10): (10.0, 2.0)},
                       {("planar", 10): {"0.1-ecm": (0.5, 0.2), sa.ECM_LINKS: (0.8, 0.3)}})
    r = sa.fiber_summary(runs).iloc[0]
    assert r.deficit_myofibril_pct == pytest.approx(10.0, abs=0.3)
    assert r.deficit_total_pct == pytest.approx(2.0, abs=0.3)
    assert r.wt_myofibril_kPa == pytest.approx(300, abs=1) and r.wt_total_kPa == pytest.approx(600, abs=1)
    myo = sa.attenuations(runs).set_index("condition")  # the paper's force by default
    total = sa.attenuations(runs, force="total").set_index("condition")
    assert myo.loc["0.1-ecm", "attenuation"] == pytest.approx(0.5, abs=1e-9)
    assert myo.loc[sa.ECM_LINKS, "attenuation"] == pytest.approx(0.8, abs=1e-9)
    assert total.loc["0.1-ecm", "attenuation"] == pytest.approx(0.2, abs=1e-9)
    assert total.loc[sa.ECM_LINKS, "attenuation"] == pytest.approx(0.3, abs=1e-9)
    assert myo.loc["0.1-ecm", "mean_kPa"] < 400 < total.loc["0.1-ecm", "mean_kPa"]


def test_verdicts_judge_the_myofibril_force():
    """C1 and C3 (S-1, S-3) on the myofibril stress, the paper's: with the total
    stress telling the opposite story (no null deficit, as in the model where the ECM takes
    up the load; the bundle's ECM-link restoration smaller, the placements reversed), the
    verdicts follow the myofibril one."""
    same, swapped = (0.6, 0.1), (0.1, 0.6)
    atts = {("planar", 10): {sa.ECM_LINKS: (0.6, 0.6), "0.1-ecm": same, "0.1-central": swapped},
            ("hexagonal", 61): {sa.ECM_LINKS: (0.9, 0.3), "0.1-ecm": same, "0.1-central": swapped}}
    runs = _two_forces({("planar", 10): (10.0, -1.0), ("hexagonal", 61): (20.0, -1.5)}, atts)
    fibers = sa.fiber_summary(runs)
    v = sa.verdicts(fibers, sa.attenuations(runs)).set_index("claim")["verdict"]
    assert v["C1"] == "supported" and v["C3"] == "supported"
    # judged on the total stress the same runs support neither: the data tell the two apart
    on_total = runs.assign(stress_myofibril_kPa=runs.stress_total_kPa)
    total = sa.verdicts(sa.fiber_summary(on_total), sa.attenuations(on_total)).set_index("claim")["verdict"]
    assert total["C1"] != "supported" and total["C3"] != "supported"


def test_collect_reads_both_forces_from_the_run_file(tmp_path):
    import fiber

    result = fiber.simulate(fiber.FixedEnd(activation_duration_s=0.2),
                            fiber.Params(n_myofibrils=3, n_sarcomeres=10), fiber.Desmin(), seed=1)
    path = result.to_parquet(tmp_path / "planar/3x10/fixed-end/wt/seed1.parquet")
    run = sa.collect([str(path)]).iloc[0]
    s = result.summary
    assert s["fixed_end_stress_total_kPa"] > s["fixed_end_stress_myofibril_kPa"] > 0
    assert run.stress_myofibril_kPa == s["fixed_end_stress_myofibril_kPa"]
    assert run.stress_total_kPa == s["fixed_end_stress_total_kPa"]
    assert run.stress_kPa == s["fixed_end_stress_kPa"]
    assert (run.condition, run.seed, run.protocol, run.n_myofibrils) == ("wt", 1, "fixed-end", 3)


def test_analyse_tables_are_of_the_myofibril_force(monkeypatch):
    """The study's tables (analyse) attenuate and judge the myofibril stress, and its fiber
    table keeps both deficits; the runs are synthetic (collect stands in for the files)."""
    atts = {("planar", 4): {"0.1-ecm": (0.5, 0.2), sa.ECM_LINKS: (0.6, 0.4)},
            ("hexagonal", 7): {"0.1-ecm": (0.7, 0.1), sa.ECM_LINKS: (0.9, 0.2)}}
    runs = _two_forces({("planar", 4): (10.0, 1.0), ("hexagonal", 7): (15.0, 2.0)}, atts)
    monkeypatch.setattr(sa, "collect", lambda paths: runs)
    tables = sa.analyse(ScaleStudy(_config()))
    got = tables["scale_attenuation"].set_index(["geometry", "condition"]).attenuation
    for (geo, _), by_condition in atts.items():
        for cond, (a_myo, _) in by_condition.items():
            assert got[(geo, cond)] == pytest.approx(a_myo, abs=1e-9), (geo, cond)
    fibers = tables["scale_fibers"].set_index("geometry")
    assert fibers.deficit_myofibril_pct.to_dict() == pytest.approx({"planar": 10.0, "hexagonal": 15.0}, abs=0.3)
    assert fibers.deficit_total_pct.to_dict() == pytest.approx({"planar": 1.0, "hexagonal": 2.0}, abs=0.3)


def _result_file(path: Path, fraction: float, placement: str) -> Path:
    """A file with a run's metadata (what collect reads) and no tables."""
    import json

    import pyarrow as pa
    import pyarrow.parquet as pq

    meta = dict(version=1, seed=3, integrator="default", protocol={"kind": "fixed-end"},
                params={"geometry": "planar", "n_myofibrils": 4, "n_sarcomeres": 20},
                desmin={"fraction": fraction, "placement": placement},
                summary={"fixed_end_stress_kPa": 1.0, "final_mean_stagger_um": 0.1})
    table = pa.table({"table": ["summary"]}).replace_schema_metadata({b"fiber": json.dumps(meta).encode()})
    path.parent.mkdir(parents=True)
    pq.write_table(table, path)
    return path


@pytest.mark.parametrize("fraction, placement, condition", [
    (1.0, "random", "wt"), (0.0, "random", "null"), (0.1, "ecm", "0.1-ecm"),
    (0.01, "central", "0.01-central"), (0.137, "nearest_ecm", "ecm_links")])
def test_collect_reads_the_condition_from_the_metadata_not_the_path(tmp_path, fraction, placement,
                                                                    condition):
    # a file moved or renamed keeps its condition: the folder names the wrong one
    path = _result_file(tmp_path / "fixed-end" / "0.5-random" / "seed3.parquet", fraction, placement)
    runs = sa.collect([path])
    assert runs.condition.tolist() == [condition]
    assert runs.desmin_fraction.tolist() == [fraction] and runs.seed.tolist() == [3]


def test_c3_with_nothing_to_rank_against_the_reference_is_never_supported():
    """all() over no ranking is True: a design of the reference fiber alone, or of no fiber,
    judges nothing (S-3), even where the direction holds."""
    atts = {("planar", 10): {"0.1-ecm": (0.6, 0.6), "0.1-central": (0.1, 0.1)}}
    runs = _two_forces({("planar", 10): (10.0, 1.0)}, atts)
    fibers, table = sa.fiber_summary(runs), sa.attenuations(runs)
    assert sa.verdict_c3(fibers, table)["verdict"] == "not judged"
    assert sa.verdict_c3(fibers.iloc[:0], table.iloc[:0])["verdict"] == "not judged"

"""fiber.studies.paper.design: the runs of a configuration, the same for the workflow and a notebook."""

from pathlib import Path

import pytest
import yaml

import fiber
from fiber.studies.paper.design import Design, DesignError

REPO = Path(__file__).resolve().parents[1]
SMOKE = yaml.safe_load((REPO / "config" / "smoke.yaml").read_text())


@pytest.fixture(scope="module")
def design():
    return Design(SMOKE)


def test_every_run_of_the_smoke_design_once(design):
    n = {st: len(design.paths(st)) for st in ("passive", "fixed-end", "desmin", "sensitivity", "length_tension", "mesh")}
    # desmin: 2 fractions x 3 placements and the exact ECM-interface links, 2 seeds each
    assert n == {"passive": 4, "fixed-end": 4, "desmin": (2 * 3 + 1) * 2, "sensitivity": 2 * 2 * 2,
                 "length_tension": 2 * 2 * 2, "mesh": 2 * 2 * 2}
    # the 3.0 um length-tension point and mesh scale 1 are the fixed-end runs themselves
    assert set(design.paths("fixed-end")) <= set(design.paths("length_tension"))
    assert set(design.paths("fixed-end")) <= set(design.paths("mesh"))
    assert len(design.runs) == sum(n.values()) - 4 - 4
    assert "results/runs/length_tension/2.4/null/seed2.parquet" in design.runs
    assert "results/runs/length_tension/3/null/seed2.parquet" not in design.runs


def test_batches_are_the_seeds_of_one_condition_fraction_or_direction(design):
    batches = design.batches()
    # passive 2, fixed-end 2, desmin 2 fractions + the interface links, Table 1 2 directions,
    # length-tension 1 new SL x 2, mesh 1 new scale x 2
    assert len(batches) == 2 + 2 + 3 + 2 + 2 + 2
    # 2 of the 5 interfaces of 4 myofibrils are at the ECM
    assert [r.spec.placement for r in batches["desmin/0.4/nearest_ecm"]] == ["nearest_ecm"] * 2
    # a fraction's job: every drawn placement, all seeds
    assert [(r.spec.placement, r.spec.seed) for r in batches["desmin/0.5"]] == [
        (p, s) for p in SMOKE["desmin_study"]["placements"] for s in (1, 2)]
    # a Table 1 direction's job: every parameter, all seeds
    names = SMOKE["sensitivity"]["parameters"]
    assert [r.path.split("/")[-3:] for r in batches["sensitivity/minus"]] == [
        [n, "minus", f"seed{s}.parquet"] for n in names for s in (1, 2)]
    # the length-tension points short of the fixed-end SL: one job per condition
    assert [r.spec.seed for r in batches["length_tension/wt"]] == [1, 2]
    assert design.length_tension_short == ["2.4"] and design.length_tension_beyond == []
    # a batch is named by its study folder and the keys its runs share
    for b, members in batches.items():
        study, *keys = b.split("/")
        for r in members:
            folders = r.path.split("/")[2:-1]
            assert folders[0] == study and set(keys) <= set(folders[1:])


def test_specs_hold_what_the_run_is_and_the_study_labels(design):
    spec = design.spec("results/runs/sensitivity/desmin_modulus_MPa/plus/seed2.parquet")
    assert spec.params["desmin_modulus_MPa"] == pytest.approx(1.1 * fiber.Params().desmin_modulus_MPa)
    assert spec.params["n_myofibrils"] == 4 and spec.labels == {}  # labels never reach a job
    lt = design.spec("results/runs/length_tension/2.4/wt/seed1.parquet")
    assert lt.protocol["sl_activation_um"] == 2.4 and lt.protocol["activation_duration_s"] == 0.3
    labelled = design.specs("length_tension")
    assert len(labelled) == len(design.paths("length_tension"))
    assert {s.labels["study"] for s in labelled} == {"length_tension"}
    sens = design.specs("sensitivity")
    assert {(s.labels["parameter"], s.labels["direction"]) for s in sens} == {
        (p, d) for p in SMOKE["sensitivity"]["parameters"] for d in ("plus", "minus")}
    assert design.sensitivity_baseline() == ["results/runs/fixed-end/wt/seed1.parquet",
                                             "results/runs/fixed-end/wt/seed2.parquet"]


def test_a_notebook_reproduces_a_pipeline_run(design, tmp_path):
    """The design's spec of a path is the job's spec: run_one gives that file's run."""
    from fiber.studies.specs import run_one
    path = "results/runs/desmin/0.1/central/seed1.parquet"
    a = run_one(design.spec(path))
    b = run_one(Design(SMOKE).spec(path))  # rebuilt from the config: the same spec
    assert a.summary["fixed_end_stress_kPa"] == b.summary["fixed_end_stress_kPa"]
    assert a.summary["n_links"] == round(0.1 * 5 * 19)


@pytest.mark.parametrize("edit, key", [
    (lambda c: c.update(integrator="rk4"), "integrator"),
    (lambda c: c["desmin_study"]["fractions"].append(1.0), "desmin_study.fractions[2]"),
    (lambda c: c["desmin_study"]["placements"].append("edge"), "desmin_study.placements[3]"),
    (lambda c: c["sensitivity"].update(parameters=["spring"]), "sensitivity.parameters[0]"),
    (lambda c: c["sensitivity"].update(seeds=9), "sensitivity.seeds"),
    (lambda c: c["model"].update(n_myofibrils=1), "model"),
    (lambda c: c["protocols"]["passive"].update(sl_end_um=2.0), "protocols.passive"),
    (lambda c: c["length_tension"].update(sl_activation_um=[1.5]), "length_tension.sl_activation_um[0]"),
    (lambda c: c["mesh_check"].update(scales=[0.5, 1e5]), "mesh_check.scales[1]"),  # beyond memory
])
def test_bad_config_names_its_key(edit, key):
    cfg = yaml.safe_load((REPO / "config" / "smoke.yaml").read_text())
    edit(cfg)
    with pytest.raises(DesignError) as info:
        Design(cfg)
    assert info.value.key == key and str(info.value).startswith(f"'{key}': ")


def test_the_paper_design_from_its_file():
    design = Design.from_yaml(REPO / "config" / "config.yaml")
    # passive 2 x 10, fixed-end 2 x 10, desmin (6 x 3 + the ECM-interface links) x 10,
    # Table 1 17 x 2 x 10, length-tension 7 new SLs x 2 x 10 (3.0 um is the fixed-end runs),
    # mesh 2 x 2 x 3
    assert len(design.runs) == 20 + 20 + 190 + 340 + 140 + 12
    # jobs: desmin one per fraction + the interface links, Table 1 one per direction,
    # length-tension 2.2-2.8 um one per condition and 3.2-3.6 um one per point and condition
    assert len(design.batches()) == 2 + 2 + (6 + 1) + 2 + (2 + 6) + 4
    assert design.length_tension_short == ["2.2", "2.4", "2.6", "2.8"] and design.length_tension_beyond == ["3.2", "3.4", "3.6"]


def test_the_calibration_sweeps_around_a_design(design):
    from fiber.studies.paper import calibration

    specs = calibration.specs(calibration.OPEN_CONSTANTS[:1], seeds=(1,), design=design)
    assert len(specs) == 2 * len(calibration.OPEN_CONSTANTS[0].values)
    for s in specs:
        assert s.protocol == design.fixed_end.model_dump()  # the smoke config's 0.3 s activation
        assert s.params["n_myofibrils"] == 4 and s.integrator == design.integrator
    assert {s.params["ecm_sl_max_um"] for s in specs} == set(calibration.OPEN_CONSTANTS[0].values)


def test_lookups_without_a_study_cover_the_design_and_an_unknown_name_lists_the_names():
    from fiber.studies.paper.design import STUDIES

    design = Design.from_yaml(REPO / "config/config.yaml", REPO / "config/smoke.yaml")
    every = design.paths()
    assert every == design.paths(*STUDIES) and len(every) > 0
    assert len(design.specs()) == len(every) == len(design.labels())
    with pytest.raises(ValueError, match="unknown study 'length-tension': the design's studies "
                       "are passive, fixed-end, desmin, sensitivity, length_tension, mesh"):
        design.specs("length-tension")

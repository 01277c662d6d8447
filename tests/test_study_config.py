"""The config blocks as models (fiber.studies.base) and the schema generated from them."""

from __future__ import annotations

import copy
from pathlib import Path

import pytest
import yaml

from fiber.model.protocols import Eccentric, FixedEnd
from fiber.studies import config as wc
from fiber.studies.base import (
    ConfigBlock,
    DesignError,
    Study,
    field_type,
    merged_config,
    unique_list,
)
from fiber.studies.eccentric import EccentricStudy
from fiber.studies.global_sensitivity import GlobalStudy
from fiber.studies.paper.design import Design, LengthTensionBlock
from fiber.studies.scale import ScaleStudy

REPO = Path(__file__).resolve().parents[1]
SCHEMA = REPO / "workflow" / "schemas" / "config.schema.yaml"
CONFIGS = sorted((REPO / "config").glob("*.yaml"))
OVER = {"global_paper_mesh.yaml": "global.yaml", "scale_reduced.yaml": "scale.yaml"}


def _merged(name: str) -> dict:
    """A config file as the workflow reads it: over config/config.yaml (and what it extends)."""
    paths = [REPO / "config" / "config.yaml"]
    if name in OVER:
        paths.append(REPO / "config" / OVER[name])
    if name != "config.yaml":
        paths.append(REPO / "config" / name)
    return merged_config(*paths)


def _validate(config: dict) -> None:
    from snakemake.utils import validate

    validate(config, str(SCHEMA))


def test_the_committed_schema_is_the_generated_one():
    assert SCHEMA.read_text() == wc.schema_yaml(), (
        "regenerate: python -m fiber.studies.config --schema > workflow/schemas/config.schema.yaml")


@pytest.mark.parametrize("path", CONFIGS, ids=lambda p: p.name)
def test_every_config_file_passes_models_and_schema(path):
    config = _merged(path.name)
    wc.check_config(config)
    _validate(config)
    wc.check_config(config)  # and still after the schema filled in its defaults


# One invalid value in every block: the models name its key, the schema refuses it too.
BAD = [
    (lambda c: c.update(targets=["everything"]), "targets[0]"),
    (lambda c: c.update(integrator=3), "integrator"),
    (lambda c: c.update(model=[1]), "model"),
    (lambda c: c["protocols"].update(passive=2.5), "protocols.passive"),
    (lambda c: c["passive"].update(seeds=0), "passive.seeds"),
    (lambda c: c["fixed_end"].update(seeds=1001), "fixed_end.seeds"),
    (lambda c: c["desmin_study"].update(fractions=[0.1, 1.5]), "desmin_study.fractions[1]"),
    (lambda c: c["desmin_study"].update(ecm_interfaces="yes"), "desmin_study.ecm_interfaces"),
    (lambda c: c["sensitivity"].update(change=1.0), "sensitivity.change"),
    (lambda c: c["length_tension"].update(sl_activation_um=[2.2, 6.0]), "length_tension.sl_activation_um[1]"),
    (lambda c: c["mesh_check"].update(scales=[0.5, 0.0]), "mesh_check.scales[1]"),
    (lambda c: c["figures"]["fig3"].update(seed=0), "figures.fig3.seed"),
    (lambda c: c["figures"]["fig7"]["colors"].update(edge="#000000"), "figures.fig7.colors.edge"),
    (lambda c: c["global_sensitivity"].update(morris={"levels": 1}), "global_sensitivity.morris.levels"),
    (lambda c: c["global_sensitivity"].update(calibration={"candidates": 21}),
     "global_sensitivity.calibration.candidates"),
    (lambda c: c.update(scale_study={"enabled": True, "planar": [1]}), "scale_study.planar[0]"),
    (lambda c: c.update(scale_study={"enabled": True, "large": {"n_myofibrils": 7}}),
     "scale_study.large.n_sarcomeres"),
    (lambda c: c.update(eccentric_study={"enabled": True, "speeds_L_per_s": [1.0, 11.0]}),
     "eccentric_study.speeds_L_per_s[1]"),
    (lambda c: c.update(eccentric_study={"enabled": True, "placements": ["ecm", "ecm"]}),
     "eccentric_study.placements"),
]


@pytest.mark.parametrize("edit, key", BAD, ids=[k for _, k in BAD])
def test_an_invalid_value_in_each_block_is_refused_naming_its_key(edit, key):
    from snakemake.exceptions import WorkflowError

    config = _merged("smoke.yaml")
    edit(config)
    with pytest.raises(DesignError) as info:
        wc.check_config(config)
    assert info.value.key == key and str(info.value).startswith(f"'{key}': ")
    with pytest.raises(WorkflowError):
        _validate(copy.deepcopy(config))


def test_the_schema_fills_the_defaults_the_models_apply():
    config = _merged("global_smoke.yaml")
    for key in ("morris", "calibration"):
        del config["global_sensitivity"][key]
    filled = copy.deepcopy(config)
    _validate(filled)
    assert filled["global_sensitivity"]["morris"] == {"trajectories": 5, "levels": 4, "seed": 1}
    assert filled["global_sensitivity"]["calibration"] == {"enabled": True, "seeds": 10, "seed": 1,
                                                           "candidates": 3}
    a, b = GlobalStudy(config), GlobalStudy(filled)
    assert (a.morris, a.sobol, a.calibration) == (b.morris, b.sobol, b.calibration)
    assert a.block == b.block


def test_ranges_of_the_model_and_protocols_are_reused_not_restated():
    schema = wc.json_schema()["$defs"]
    sl = schema["LengthTensionBlock"]["properties"]["sl_activation_um"]["items"]
    assert (sl["exclusiveMinimum"], sl["exclusiveMaximum"]) == (1.0, 6.0)
    # the protocol's own limit, through the config block: the same value is refused by both
    for bad in (1.0, 6.0):
        with pytest.raises(ValueError):
            FixedEnd(sl_activation_um=bad)
        with pytest.raises(DesignError):
            LengthTensionBlock.parse({"enabled": True, "sl_activation_um": [bad], "seeds": 1},
                                     "length_tension")
    strain = schema["EccentricBlock"]["properties"]["strains"]["anyOf"][0]["items"]
    limit = Eccentric.model_fields["strain"].metadata
    assert (strain["exclusiveMinimum"], strain["maximum"]) == (limit[0].gt, limit[1].le)


class _Block(ConfigBlock):
    counts: unique_list(field_type(FixedEnd, "sl_activation_um"), min_length=1)
    inner: LengthTensionBlock | None = None


def test_a_block_names_the_dotted_key_of_the_value_it_refuses():
    with pytest.raises(DesignError) as info:
        _Block.parse({"counts": [2.0, 3.0, 7.0]}, "outer")
    assert info.value.key == "outer.counts[2]"
    with pytest.raises(DesignError) as info:
        _Block.parse({"counts": [2.0], "inner": {"enabled": True, "sl_activation_um": [2.0], "seed": 1}},
                     "outer")
    assert info.value.key == "outer.inner.seed" and "unknown key" in str(info.value)
    with pytest.raises(DesignError, match="values repeat") as info:
        _Block.parse({"counts": [2.0, 2.0]}, "outer")
    assert info.value.key == "outer.counts"
    with pytest.raises(DesignError) as info:
        _Block.parse(None, "outer")
    assert info.value.key == "outer.counts"


@pytest.mark.parametrize("cls", [Design, GlobalStudy, ScaleStudy, EccentricStudy])
def test_every_study_stands_on_the_shared_base(cls, tmp_path):
    assert issubclass(cls, Study)
    files = [REPO / "config" / "config.yaml", REPO / "config" / "smoke.yaml"]
    a = cls.from_yaml(*files)
    b = cls.from_config(merged_config(*files))
    assert (a.base, a.passive, a.fixed_end, a.integrator) == (b.base, b.passive, b.fixed_end, b.integrator)
    assert a.base.n_myofibrils == 4 and a.fixed_end.activation_duration_s == 0.3  # smoke.yaml won
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump({"integrator": "rk4"}))
    with pytest.raises(DesignError, match="allowed: default, paper") as info:
        cls.from_yaml(*files, bad)
    assert info.value.key == "integrator"


def test_the_memory_check_names_the_key_that_asked_for_the_mesh():
    study = Design(_merged("smoke.yaml"))
    with pytest.raises(DesignError) as info:
        study.check_fits(study.base.replace(n_myofibrils=10 ** 7, n_sarcomeres=10 ** 4), "some.key")
    assert info.value.key == "some.key" and "GiB" in str(info.value)

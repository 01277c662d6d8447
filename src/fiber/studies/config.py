"""The workflow's config checked as a whole, as the Snakefile checks it before planning any job.

After the schema (``workflow/schemas/config.schema.yaml``, applied by Snakemake's ``validate``,
which also fills in its defaults), :func:`check_config` builds every study object the workflow
plans from (:class:`~fiber.studies.paper.design.Design`, the global sensitivity, scale and eccentric studies),
checks that each target a config names is enabled and that every figure colour is one
matplotlib can draw. Every error is a :class:`~fiber.studies.paper.design.DesignError` naming its config key.

>>> from snakemake.utils import validate                                    # doctest: +SKIP
>>> from fiber.studies.paper.design import merged_config                                 # doctest: +SKIP
>>> config = merged_config("config/config.yaml", "config/smoke.yaml")       # doctest: +SKIP
>>> validate(config, "workflow/schemas/config.schema.yaml")                 # doctest: +SKIP
>>> checked = check_config(config)                                          # doctest: +SKIP
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from matplotlib.colors import is_color_like

from fiber.studies.eccentric import EccentricStudy
from fiber.studies.global_sensitivity import GlobalStudy
from fiber.studies.paper.design import Design, DesignError
from fiber.studies.scale import ScaleStudy

# where each study writes, relative to the workflow's working directory
RUNS_DIR = "results/runs"
GLOBAL_DIR = "results/global"
SCALE_DIR = "results/scale"
ECCENTRIC_DIR = "results/eccentric"


@dataclass(frozen=True)
class CheckedConfig:
    """Every study a config plans, built and checked."""

    design: Design
    global_study: GlobalStudy
    scale: ScaleStudy
    eccentric: EccentricStudy
    targets: tuple[str, ...]


def _check_targets(checked: CheckedConfig) -> None:
    targets = set(checked.targets)
    if "global_sensitivity" in targets and not checked.global_study.enabled:
        raise DesignError("targets", "global_sensitivity is a target but global_sensitivity.enabled is false")
    if {"scale", "scale_large"} & targets and not checked.scale.enabled:
        raise DesignError("targets", "scale is a target but scale_study.enabled is false")
    if "scale_large" in targets and not checked.scale.large:
        raise DesignError("targets", "scale_large is a target but scale_study.large is not given")
    if "eccentric" in targets and not checked.eccentric.enabled:
        raise DesignError("targets", "eccentric is a target but eccentric_study.enabled is false")


def _check_colours(figures: Mapping[str, Any]) -> None:
    """The schema checks every style key and type; colours need matplotlib to be checked."""
    for name, block in figures.items():
        block = block or {}
        colors = {k: block[k] for k in ("wt_color", "null_color") if k in block}
        colors.update({f"colors.{k}": v for k, v in (block.get("colors") or {}).items()})
        for key, value in colors.items():
            if not is_color_like(value):
                raise DesignError(f"figures.{name}.{key}", f"{value!r} is not a matplotlib colour (a "
                                  "name such as 'black', '#rrggbb' or a grey level such as '0.5')")


def check_config(config: Mapping[str, Any]) -> CheckedConfig:
    """Build every study of a schema-validated ``config`` (raises :class:`DesignError`)."""
    checked = CheckedConfig(design=Design(config, runs_dir=RUNS_DIR),
                            global_study=GlobalStudy(config, out_dir=GLOBAL_DIR),
                            scale=ScaleStudy(config, out_dir=SCALE_DIR),
                            eccentric=EccentricStudy(config, out_dir=ECCENTRIC_DIR),
                            targets=tuple(config.get("targets", ["reproduction"])))
    _check_targets(checked)
    _check_colours(config.get("figures") or {})
    return checked

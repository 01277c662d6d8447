"""The workflow's config checked as a whole, as the Snakefile checks it before planning any job.

:class:`WorkflowConfig` is the config as one pydantic model, made of the blocks each study
declares (:mod:`fiber.studies.base`); the workflow's JSON schema
(``workflow/schemas/config.schema.yaml``, applied by Snakemake's ``validate``, which also fills
in its defaults) is generated from it::

    python -m fiber.studies.config --schema > workflow/schemas/config.schema.yaml

:func:`check_config` checks the config against the model, builds every study object the
workflow plans from (:class:`~fiber.studies.paper.design.Design`, the global sensitivity, scale
and eccentric studies), checks that each target a config names is enabled and that every figure
colour is one matplotlib can draw. Every error is a :class:`~fiber.studies.base.DesignError`
naming its config key.

>>> from fiber.studies.base import merged_config                            # doctest: +SKIP
>>> config = merged_config("config/config.yaml", "config/smoke.yaml")       # doctest: +SKIP
>>> checked = check_config(config)                                          # doctest: +SKIP
"""

from __future__ import annotations

import sys
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, Literal

from matplotlib.colors import is_color_like
from pydantic import Field

from fiber.studies.base import ConfigBlock, DesignError, Integrator, unique_list
from fiber.studies.eccentric import EccentricStudy
from fiber.studies.eccentric.study import EccentricBlock
from fiber.studies.global_sensitivity import GlobalStudy
from fiber.studies.global_sensitivity.study import GlobalBlock
from fiber.studies.paper.design import (
    Design,
    DesminBlock,
    LengthTensionBlock,
    MeshCheckBlock,
    SeedsBlock,
    SensitivityBlock,
)
from fiber.studies.scale import ScaleStudy
from fiber.studies.scale.study import ScaleBlock

# where each study writes, relative to the workflow's working directory
RUNS_DIR = "results/runs"
GLOBAL_DIR = "results/global"
SCALE_DIR = "results/scale"
ECCENTRIC_DIR = "results/eccentric"


class FigureColors(ConfigBlock):
    """Colours of the Fig 7 placements (names, '#rrggbb' or grey levels; checked by matplotlib)."""

    random: str | None = None
    ecm: str | None = None
    central: str | None = None
    nearest_ecm: str | None = None


class FigureStyle(ConfigBlock):
    """The style of one figure; unset keys keep the common block's or the figure's default."""

    dpi: int | None = Field(None, ge=30, le=1200)
    font_size: float | None = Field(None, gt=0)
    width_in: float | None = Field(None, gt=0)
    height_in: float | None = Field(None, gt=0)
    wt_color: str | None = None
    null_color: str | None = None
    marker_size: float | None = Field(None, gt=0)
    line_width: float | None = Field(None, gt=0)
    capsize: float | None = Field(None, ge=0)
    seed: int | None = Field(None, ge=1, description="the run drawn")
    zdisk_step: int | None = Field(None, ge=1)
    log_x: bool | None = None
    colors: FigureColors | None = None


class Figures(ConfigBlock):
    """``figures``: ``common`` applies to every figure, a figure's own block overrides it."""

    common: FigureStyle
    fig2: FigureStyle | None = None
    fig3: FigureStyle | None = None
    fig4: FigureStyle | None = None
    fig5: FigureStyle | None = None
    fig6: FigureStyle | None = None
    fig7: FigureStyle | None = None
    length_tension: FigureStyle | None = None


class Protocols(ConfigBlock):
    """``protocols``: fields of fiber.PassiveStretch and fiber.FixedEnd (checked by their create)."""

    passive: dict[str, Any]
    fixed_end: dict[str, Any]


Target = Literal["reproduction", "global_sensitivity", "scale", "scale_large", "eccentric"]


class WorkflowConfig(ConfigBlock):
    """Configuration of the Meyer et al. (2010) reproduction workflow."""

    reduced: str | None = Field(None, min_length=1, description=(
        "set by a configuration that cuts its study's design (a smoke test's mesh, fewer seeds, "
        "a subset of the runs): what it cuts. Every results page then says so under its title "
        "(fiber.studies.reduced); unset for a full configuration"))
    targets: unique_list(Target, min_length=1, description=(
        "what `snakemake` builds by default; the paper's reproduction unless set")) = ["reproduction"]
    integrator: Integrator
    model: dict[str, Any] | None = Field(description="overrides of fiber.Params fields (checked by fiber.Params.create)")
    protocols: Protocols
    passive: SeedsBlock
    fixed_end: SeedsBlock
    desmin_study: DesminBlock
    sensitivity: SensitivityBlock
    length_tension: LengthTensionBlock
    mesh_check: MeshCheckBlock
    figures: Figures
    global_sensitivity: GlobalBlock | None = None
    scale_study: ScaleBlock | None = None
    eccentric_study: EccentricBlock | None = None


def _schema_of(node: Any) -> Any:
    """Pydantic's schema as the config file reads: no titles; a None default (unset) is no
    default, since Snakemake's validate writes every default into the config."""
    if isinstance(node, list):
        return [_schema_of(n) for n in node]
    if not isinstance(node, dict):
        return node
    out = {k: _schema_of(v) for k, v in node.items() if k != "title"}
    if out.get("default", 0) is None:
        del out["default"]
    elif isinstance(out.get("default"), dict):  # a block's defaults: its unset keys left out
        out["default"] = _set_values(out["default"])
    return out


def _set_values(values: dict[str, Any]) -> dict[str, Any]:
    return {k: _set_values(v) if isinstance(v, dict) else v for k, v in values.items() if v is not None}


def json_schema() -> dict[str, Any]:
    """The JSON schema of :class:`WorkflowConfig` (``workflow/schemas/config.schema.yaml``)."""
    return {"$schema": "https://json-schema.org/draft/2020-12/schema",
            **_schema_of(WorkflowConfig.model_json_schema())}


def schema_yaml() -> str:
    import yaml

    header = ("# Generated from fiber.studies.config.WorkflowConfig; do not edit. Regenerate with\n"
              "#   python -m fiber.studies.config --schema > workflow/schemas/config.schema.yaml\n")
    return header + yaml.safe_dump(json_schema(), sort_keys=False, width=100)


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
    """Check ``config`` against :class:`WorkflowConfig` and build every study of it (raises
    :class:`DesignError`)."""
    WorkflowConfig.parse(config, "")
    checked = CheckedConfig(design=Design(config, runs_dir=RUNS_DIR),
                            global_study=GlobalStudy(config, out_dir=GLOBAL_DIR),
                            scale=ScaleStudy(config, out_dir=SCALE_DIR),
                            eccentric=EccentricStudy(config, out_dir=ECCENTRIC_DIR),
                            targets=tuple(config.get("targets", ["reproduction"])))
    _check_targets(checked)
    _check_colours(config.get("figures") or {})
    return checked


if __name__ == "__main__":
    if sys.argv[1:] != ["--schema"]:
        sys.exit("usage: python -m fiber.studies.config --schema > workflow/schemas/config.schema.yaml")
    sys.stdout.write(schema_yaml())

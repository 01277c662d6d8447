"""The eccentric study's design object: conditions x seeds, and the file and spec of each run.

Built from the workflow's config (the ``eccentric_study`` block, with the ``model`` and
``integrator`` of the reproduction), validated here with errors naming the config key. Three
families of conditions share one protocol (:class:`~fiber.model.protocols.Eccentric`, its fields from
``eccentric_study.protocol``):

- ``grid``: wild type and null at every strain x speed, with the study's damage law;
- ``content``: the Fig 7 partial contents (``fractions`` x ``placements``) at the protocol's own
  strain and speed, with the same damage law, plus wild type and null there;
- ``controls``: wild type and null at the protocol's strain and speed under other damage
  fractions (0: the law off, the costamere-load reading alone).

The same object drives the workflow (one job per condition, all seeds) and a notebook:

>>> study = EccentricStudy.from_yaml("config/config.yaml", "config/eccentric.yaml")  # doctest: +SKIP
>>> from fiber.studies.specs import run_one
>>> path, spec = next(iter(study.runs().items()))                                  # doctest: +SKIP
>>> run_one(spec).contractions                                                     # doctest: +SKIP
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from pydantic import Field, ValidationError

from fiber.errors import ParameterError
from fiber.model.params import Params
from fiber.model.protocols import Eccentric
from fiber.studies.base import (
    DRAWN_PLACEMENTS,
    DesignError,
    DrawnPlacement,
    PartialFraction,
    Seeds,
    Study,
    StudyBlock,
    field_type,
    unique_list,
)
from fiber.studies.paper.design import number
from fiber.studies.specs import RunSpec

KEY = "eccentric_study"
PLACEMENTS = DRAWN_PLACEMENTS
FAMILIES = ("grid", "content", "controls")


class EccentricBlock(StudyBlock):
    """``eccentric_study``: repeated lengthening contractions of wild type, null and the Fig 7
    partial contents; strains, speeds and damage fractions share the protocol's ranges."""

    n_myofibrils: field_type(Params, "n_myofibrils") = 5
    n_sarcomeres: field_type(Params, "n_sarcomeres") = 100
    seeds: Seeds = 10
    protocol: dict[str, Any] | None = Field(None, description=(
        "fiber.model.protocols.Eccentric fields; strain and speed here are those of the content "
        "and control series"))
    strains: unique_list(field_type(Eccentric, "strain"), min_length=1,
                         description="grid strains; default the protocol's") | None = None
    speeds_L_per_s: unique_list(field_type(Eccentric, "speed_L_per_s"), min_length=1,
                                description="grid speeds; default the protocol's") | None = None
    fractions: unique_list(PartialFraction) = []
    placements: unique_list(DrawnPlacement) = list(DRAWN_PLACEMENTS)
    damage_controls: unique_list(field_type(Eccentric, "damage_fraction"), description=(
        "damage fractions of the wild-type and null control runs (0 = the law off)")) = []


@dataclass(frozen=True)
class Condition:
    family: str       # grid | content | controls
    label: str        # wt | null | 0.1-ecm
    fraction: float
    placement: str
    strain: float
    speed_L_per_s: float
    damage_fraction: float

    @property
    def case(self) -> str:
        """Protocol folder of the condition, e.g. ``s0.1-v1-d0.5``."""
        return f"s{number(self.strain)}-v{number(self.speed_L_per_s)}-d{number(self.damage_fraction)}"

    @property
    def batch(self) -> str:
        return f"{self.case}/{self.label}"


class EccentricStudy(Study):
    """Conditions, seeds and run files of the eccentric study (config validated)."""

    OUT_DIR, KEY, BLOCK = "results/eccentric", KEY, EccentricBlock

    def __init__(self, config: Mapping[str, Any], out_dir: str = OUT_DIR):
        super().__init__(config, out_dir)
        c = self.block
        self._batches: dict[str, list[tuple[str, RunSpec]]] | None = None
        if not self.enabled:
            self.conditions, self.seeds = [], []
            return
        try:
            self.params = self.base.replace(n_myofibrils=c.n_myofibrils, n_sarcomeres=c.n_sarcomeres)
        except ParameterError as exc:
            raise DesignError(f"{KEY}.n_myofibrils / model", str(exc)) from None
        try:
            self.protocol = Eccentric(**(c.protocol or {}))
        except ValidationError as exc:
            raise DesignError(f"{KEY}.protocol", str(ParameterError.from_pydantic(exc, "protocol"))) from None
        self.seeds = list(range(1, c.seeds + 1))
        self.strains = [float(s) for s in (c.strains or [self.protocol.strain])]
        self.speeds = [float(v) for v in (c.speeds_L_per_s or [self.protocol.speed_L_per_s])]
        self.fractions = [float(f) for f in c.fractions]
        self.placements = list(c.placements)
        self.controls = [float(d) for d in c.damage_controls]
        for i, strain in enumerate(self.strains):  # the stretched fiber's SL limit
            try:
                Eccentric(**{**self.protocol.model_dump(), "strain": strain})
            except ValidationError as exc:
                raise DesignError(f"{KEY}.strains[{i}]",
                                  str(ParameterError.from_pydantic(exc, "protocol"))) from None
        self.check_fits(self.params, f"{KEY}.n_myofibrils")
        self.conditions = self._conditions()

    # ------------------------------------------------------------ what each run is
    @property
    def tag(self) -> str:
        """Folder of the fiber's runs, e.g. ``5x100``."""
        return f"{self.params.n_myofibrils}x{self.params.n_sarcomeres}"

    def _conditions(self) -> list[Condition]:
        p = self.protocol
        damage = p.damage_fraction
        out: dict[str, Condition] = {}

        def add(family, label, fraction, placement, strain, speed, d):
            cond = Condition(family, label, fraction, placement, strain, speed, d)
            out.setdefault(cond.batch, cond)  # a grid run doubles as the content series' end

        for strain in self.strains:
            for speed in self.speeds:
                for label, f in (("wt", 1.0), ("null", 0.0)):
                    add("grid", label, f, "random", strain, speed, damage)
        for label, f in (("wt", 1.0), ("null", 0.0)):
            add("content", label, f, "random", p.strain, p.speed_L_per_s, damage)
        for f in self.fractions:
            for placement in self.placements:
                add("content", f"{number(f)}-{placement}", f, placement, p.strain, p.speed_L_per_s, damage)
        for d in self.controls:
            for label, f in (("wt", 1.0), ("null", 0.0)):
                add("controls", label, f, "random", p.strain, p.speed_L_per_s, d)
        return list(out.values())

    def protocol_of(self, cond: Condition) -> Eccentric:
        return Eccentric(**{**self.protocol.model_dump(), "strain": cond.strain,
                            "speed_L_per_s": cond.speed_L_per_s, "damage_fraction": cond.damage_fraction})

    def path(self, cond: Condition, seed: int | str) -> str:
        return f"{self.out_dir}/runs/{self.tag}/{cond.batch}/seed{seed}.parquet"

    def spec(self, cond: Condition, seed: int) -> RunSpec:
        return RunSpec.create(protocol=self.protocol_of(cond), desmin=str(cond.fraction),
                              placement=cond.placement, seed=seed, params=self.params,
                              integrator=self.integrator)

    def batches(self) -> dict[str, list[tuple[str, RunSpec]]]:
        """Batch key ``case/label`` -> its runs (path, spec), one per seed (computed once)."""
        if self._batches is None:
            self._batches = {c.batch: [(self.path(c, s), self.spec(c, s)) for s in self.seeds]
                             for c in self.conditions}
        return self._batches

    def runs(self) -> dict[str, RunSpec]:
        return {p: s for runs in self.batches().values() for p, s in runs}

    def paths(self) -> list[str]:
        return list(self.runs())

    def condition(self, batch: str) -> Condition:
        return next(c for c in self.conditions if c.batch == batch)

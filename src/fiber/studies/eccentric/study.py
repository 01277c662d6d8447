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
from pathlib import Path
from typing import Any

from pydantic import ValidationError

from fiber.errors import ParameterError
from fiber.model.params import Params
from fiber.model.protocols import Eccentric
from fiber.numerics.memory import check_fits
from fiber.numerics.solvers import INTEGRATORS
from fiber.studies.paper.design import DesignError, merged_config, number
from fiber.studies.specs import RunSpec

KEY = "eccentric_study"
PLACEMENTS = ("random", "ecm", "central")
FAMILIES = ("grid", "content", "controls")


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


class EccentricStudy:
    """Conditions, seeds and run files of the eccentric study (config validated)."""

    def __init__(self, config: Mapping[str, Any], out_dir: str = "results/eccentric"):
        self.out_dir = out_dir
        c = config.get(KEY) or {}
        self.enabled = bool(c.get("enabled", False))
        self.integrator = config.get("integrator", "default")
        if self.integrator not in INTEGRATORS:
            raise DesignError("integrator", f"unknown integrator {self.integrator!r}; "
                              f"allowed: {', '.join(INTEGRATORS)}")
        self._batches: dict[str, list[tuple[str, RunSpec]]] | None = None
        if not self.enabled:
            self.conditions, self.seeds = [], []
            return
        model = dict(config.get("model") or {})
        model.update(n_myofibrils=int(c.get("n_myofibrils", 5)), n_sarcomeres=int(c.get("n_sarcomeres", 100)))
        try:
            self.params = Params.create(**model)
        except ParameterError as exc:
            raise DesignError(f"{KEY}.n_myofibrils / model", str(exc)) from None
        try:
            self.protocol = Eccentric(**(c.get("protocol") or {}))
        except ValidationError as exc:
            raise DesignError(f"{KEY}.protocol", str(ParameterError.from_pydantic(exc, "protocol"))) from None
        seeds = c.get("seeds", 10)
        self.seeds = list(range(1, seeds + 1)) if isinstance(seeds, int) else [int(s) for s in seeds]
        self.strains = [float(s) for s in c.get("strains", [self.protocol.strain])]
        self.speeds = [float(v) for v in c.get("speeds_L_per_s", [self.protocol.speed_L_per_s])]
        self.fractions = [float(f) for f in c.get("fractions", [])]
        self.placements = list(c.get("placements", PLACEMENTS))
        self.controls = [float(d) for d in c.get("damage_controls", [])]
        bad = [p for p in self.placements if p not in PLACEMENTS]
        if bad:
            raise DesignError(f"{KEY}.placements", f"unknown {bad}; allowed: {', '.join(PLACEMENTS)}")
        # partial contents only: 0 and 1 are the null and wild type every series already has
        for key, values, ok, allowed in (
                ("strains", self.strains, lambda v: 0 < v <= 0.6, "(0, 0.6]"),
                ("speeds_L_per_s", self.speeds, lambda v: 0 < v <= 10, "(0, 10]"),
                ("fractions", self.fractions, lambda v: 0 < v < 1, "(0, 1)"),
                ("damage_controls", self.controls, lambda v: 0 <= v <= 1, "[0, 1]")):
            out = [v for v in values if not ok(v)]
            if out:
                raise DesignError(f"{KEY}.{key}", f"values {out} outside {allowed}")
        for strain in self.strains:  # the stretched fiber's SL limit
            try:
                Eccentric(**{**self.protocol.model_dump(), "strain": strain})
            except ValidationError as exc:
                raise DesignError(f"{KEY}.strains", str(ParameterError.from_pydantic(exc, "protocol"))) from None
        try:
            check_fits(self.params, self.integrator)
        except ParameterError as exc:
            raise DesignError(f"{KEY}.n_myofibrils", str(exc)) from None
        self.conditions = self._conditions()

    @classmethod
    def from_yaml(cls, *paths: str | Path, out_dir: str = "results/eccentric") -> EccentricStudy:
        """The study of config files merged in order (:func:`fiber.studies.paper.design.merged_config`)."""
        return cls(merged_config(*paths), out_dir)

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

"""The scale study's design object: fibers x conditions x seeds, and the file of each run.

Built from the workflow's config (the ``scale_study`` block with the ``model``, ``protocols``
and ``integrator`` of the reproduction), validated here with errors naming the config key.
Every fiber of the study runs the same conditions: passive stretch and fixed-end of wild type
and null, the Fig 7 partial contents (``fractions`` x ``placements``) and, with
``ecm_interfaces``, exactly the fiber's ECM links (placement ``nearest_ecm`` at the lattice's
ECM-pair fraction, finding 12). The ``large`` fiber (wild type and null fixed-end only) is a
separate, opt-in target. The same object drives the workflow (one job per fiber, protocol and
condition, all seeds) and a notebook:

>>> study = ScaleStudy.from_yaml("config/config.yaml", "config/scale.yaml")   # doctest: +SKIP
>>> runs = study.runs()                       # path -> RunSpec                # doctest: +SKIP
>>> from fiber.studies.specs import run_one
>>> run_one(runs[next(iter(runs))])          # one simulation                 # doctest: +SKIP
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Annotated, Any, get_args

from pydantic import Field

from fiber.mesh import lattice_of
from fiber.model.params import Params
from fiber.studies.base import (
    ConfigBlock,
    DesignError,
    DrawnPlacement,
    PartialFraction,
    Seeds,
    Study,
    StudyBlock,
    field_type,
    unique_list,
)
from fiber.studies.specs import RunSpec
from fiber.studies.stats import condition_label

KEY = "scale_study"
GEOMETRIES = get_args(Params.model_fields["geometry"].annotation)  # planar, hexagonal
ECM_LINKS = "ecm_links"  # the condition of exactly the ECM links


class LargeFiber(ConfigBlock):
    """``scale_study.large``: the opt-in target scale_large (wild type and null fixed-end)."""

    geometry: field_type(Params, "geometry") = "hexagonal"
    n_myofibrils: field_type(Params, "n_myofibrils")
    n_sarcomeres: field_type(Params, "n_sarcomeres")
    seeds: unique_list(field_type(RunSpec, "seed"), min_length=1) = [1]


class ScaleBlock(StudyBlock):
    """``scale_study``: the paper's design on planar sheets and hexagonal bundles of growing size."""

    planar: unique_list(field_type(Params, "n_myofibrils"),
                        description="myofibril counts of the planar sheets") = []
    hexagonal: unique_list(field_type(Params, "n_myofibrils"),
                           description="myofibril counts of the hexagonal bundles") = []
    n_sarcomeres: Annotated[field_type(Params, "n_sarcomeres") | None, Field(
        description="sarcomeres of every fiber; default the model's")] = None
    seeds: Seeds = 10
    fractions: unique_list(PartialFraction) = [0.01, 0.1, 0.5]
    placements: unique_list(DrawnPlacement) = ["ecm", "random", "central"]
    ecm_interfaces: bool = Field(True, description="also exactly the fiber's ECM links (finding 12)")
    large: LargeFiber | None = None


@dataclass(frozen=True)
class Fiber:
    geometry: str
    n_myofibrils: int
    n_sarcomeres: int

    @property
    def tag(self) -> str:
        """Folder of the fiber's runs, e.g. ``hexagonal/61x200``."""
        return f"{self.geometry}/{self.n_myofibrils}x{self.n_sarcomeres}"


@dataclass(frozen=True)
class Condition:
    protocol: str        # passive | fixed-end
    label: str           # wt | null | 0.1-ecm | ecm_links
    fraction: float | None  # None: the fiber's ECM-pair fraction
    placement: str


class ScaleStudy(Study):
    """Fibers, conditions and run files of the scale study (config validated)."""

    OUT_DIR, KEY, BLOCK = "results/scale", KEY, ScaleBlock

    def __init__(self, config: Mapping[str, Any], out_dir: str = OUT_DIR):
        super().__init__(config, out_dir)
        self._batches: dict[bool, dict[str, list[tuple[str, RunSpec]]]] = {}
        c = self.block
        if not self.enabled:
            self.fibers, self.large, self.seeds, self.large_seeds = [], [], [], []
            return
        n_sarc = c.n_sarcomeres if c.n_sarcomeres is not None else self.base.n_sarcomeres
        self.fibers = [Fiber(g, r, n_sarc) for g in GEOMETRIES for r in getattr(c, g)]
        if not self.fibers:
            raise DesignError(KEY, "give myofibril counts under planar and/or hexagonal")
        self.seeds = list(range(1, c.seeds + 1))
        self.fractions = [float(f) for f in c.fractions]
        self.placements = list(c.placements)
        self.ecm_interfaces = c.ecm_interfaces
        large = c.large
        self.large = [Fiber(large.geometry, large.n_myofibrils, large.n_sarcomeres)] if large else []
        self.large_seeds = list(large.seeds) if large else []
        for fiber in self.fibers:
            self.check_fits(self.params(fiber), f"{KEY}.{fiber.geometry}")
        for fiber in self.large:
            self.check_fits(self.params(fiber), f"{KEY}.large")

    # ------------------------------------------------------------ what each run is
    def params(self, fiber: Fiber) -> Params:
        return self.base.replace(geometry=fiber.geometry, n_myofibrils=fiber.n_myofibrils,
                                 n_sarcomeres=fiber.n_sarcomeres)

    def conditions(self, large: bool = False) -> list[Condition]:
        out = [Condition("fixed-end", c, f, "random") for c, f in (("wt", 1.0), ("null", 0.0))]
        if large:
            return out
        out += [Condition("passive", c, f, "random") for c, f in (("wt", 1.0), ("null", 0.0))]
        out += [Condition("fixed-end", condition_label(f, p), f, p) for f in self.fractions
                for p in self.placements]
        if self.ecm_interfaces:
            out.append(Condition("fixed-end", ECM_LINKS, None, "nearest_ecm"))
        return out

    def path(self, fiber: Fiber, condition: Condition, seed: int | str) -> str:
        return f"{self.out_dir}/runs/{fiber.tag}/{condition.protocol}/{condition.label}/seed{seed}.parquet"

    def spec(self, fiber: Fiber, condition: Condition, seed: int) -> RunSpec:
        params = self.params(fiber)
        fraction = (condition.fraction if condition.fraction is not None
                    else lattice_of(params).ecm_pair_fraction)
        protocol = self.passive if condition.protocol == "passive" else self.fixed_end
        # the cross-section map's runs also keep their node positions, for the animation
        animated = self.path(fiber, condition, seed) in (self.section_runs() or ())
        return RunSpec.create(protocol=protocol, desmin=str(fraction), placement=condition.placement,
                              seed=seed, params=params, integrator=self.integrator,
                              record_positions=animated)

    def batches(self, large: bool = False) -> dict[str, list[tuple[str, RunSpec]]]:
        """Batch key ``fiber/protocol/condition`` -> its runs (path, spec), one per seed.

        Computed once: the workflow asks for it once per job while it builds the DAG."""
        if large in self._batches:
            return self._batches[large]
        fibers, seeds = (self.large, self.large_seeds) if large else (self.fibers, self.seeds)
        out: dict[str, list[tuple[str, RunSpec]]] = {}
        for fiber in fibers:
            for cond in self.conditions(large):
                key = f"{fiber.tag}/{cond.protocol}/{cond.label}"
                out[key] = [(self.path(fiber, cond, s), self.spec(fiber, cond, s)) for s in seeds]
        self._batches[large] = out
        return out

    def runs(self, large: bool = False) -> dict[str, RunSpec]:
        return {p: s for runs in self.batches(large).values() for p, s in runs}

    def paths(self, large: bool = False) -> list[str]:
        return list(self.runs(large))

    def section_runs(self) -> tuple[str, str] | None:
        """Fixed-end wild type and null of the largest bundle, first seed (the cross-section
        map and the animation, recorded with node positions), or None without a bundle."""
        bundles = [f for f in self.fibers if f.geometry == "hexagonal"]
        if not bundles:
            return None
        big = max(bundles, key=lambda f: f.n_myofibrils)
        wt, null = (c for c in self.conditions() if c.protocol == "fixed-end" and c.label in ("wt", "null"))
        return self.path(big, wt, self.seeds[0]), self.path(big, null, self.seeds[0])

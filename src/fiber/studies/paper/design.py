"""The study design: which simulations a configuration asks for, their specs, paths and batches.

One object answers, for the workflow and for a notebook alike, what runs exist. It is built
from the same dictionary as ``config/config.yaml`` (validated here, each error naming its
config key) and holds every run as a :class:`Run`: the result file's path, its
:class:`~fiber.studies.specs.RunSpec` (labels included), its study and its batch, the group of runs one
workflow job simulates in one process (all seeds of one condition, of one desmin fraction, of
one direction of every Table 1 parameter, or of every length-tension point short of the
fixed-end SL in one condition, so a job pays Python's start-up once for many runs).

>>> from fiber.studies.paper.design import Design
>>> design = Design.from_yaml("config/config.yaml")          # doctest: +SKIP
>>> tables = run_many(design.specs("fixed-end", "desmin"))   # doctest: +SKIP

gives the same runs, bit for bit, as ``snakemake -j2`` writes under ``results/runs/``.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import Field

from fiber.errors import ParameterError
from fiber.model.desmin import Desmin
from fiber.model.params import Params
from fiber.model.protocols import FixedEnd
from fiber.studies.base import (
    DRAWN_PLACEMENTS,
    ConfigBlock,
    DesignError,
    DrawnPlacement,
    PartialFraction,
    Seeds,
    Study,
    StudyBlock,
    create_checked,
    field_type,
    merged_config,
    settings,
    unique_list,
)
from fiber.studies.paper import sensitivity as fsens
from fiber.studies.specs import RunSpec

CONDITIONS = ("wt", "null")
FRACTION = {"wt": 1.0, "null": 0.0}
PLACEMENTS = DRAWN_PLACEMENTS  # drawn placements a config may list (nearest_ecm is the exact
# ECM-interface condition, desmin_study.ecm_interfaces)
STUDIES = ("passive", "fixed-end", "desmin", "sensitivity", "length_tension", "mesh")
# config block of each study whose seeds it takes (1..n)
SEED_BLOCKS = {"passive": "passive", "fixed-end": "fixed_end", "desmin": "desmin_study",
               "sensitivity": "sensitivity", "length_tension": "length_tension", "mesh": "mesh_check"}

# DesignError, merged_config and settings moved to fiber.studies.base; still importable from here
__all__ = ["BLOCKS", "CONDITIONS", "FRACTION", "PLACEMENTS", "SEED_BLOCKS", "STUDIES", "Design",
           "DesignError", "DesminBlock", "LengthTensionBlock", "MeshCheckBlock", "Run", "SeedsBlock",
           "SensitivityBlock", "ecm_interface_fraction", "merged_config", "number", "settings"]


# ---------------------------------------------------------------- the config blocks
class SeedsBlock(ConfigBlock):
    """``passive`` and ``fixed_end``: the seeds of the two studies every other one reuses."""

    seeds: Seeds


class DesminBlock(StudyBlock):
    """``desmin_study``: Fig 7, partial desmin contents x placements."""

    enabled: bool
    fractions: unique_list(PartialFraction, min_length=1, description=(
        "partial contents; an empty list would leave the desmin aggregate nothing to compute: "
        "use enabled false"))
    placements: unique_list(DrawnPlacement, min_length=1)
    ecm_interfaces: bool = Field(True, description=(
        "also run exactly the links of the two ECM interfaces (finding 12)"))
    seeds: Seeds


class SensitivityBlock(StudyBlock):
    """``sensitivity``: Table 1, each parameter changed up and down by ``change``."""

    enabled: bool
    parameters: Literal["all"] | unique_list(str, min_length=1) = Field(
        description="all, or a list of fiber.studies.paper.sensitivity.NAMES")
    change: float = Field(gt=0, lt=1, description="relative change of each parameter")
    seeds: Seeds


class LengthTensionBlock(StudyBlock):
    """``length_tension``: fixed-end stress against the mean SL at activation."""

    enabled: bool
    sl_activation_um: unique_list(field_type(FixedEnd, "sl_activation_um"), min_length=1)
    seeds: Seeds


class MeshCheckBlock(StudyBlock):
    """``mesh_check``: myofibrils and sarcomeres both scaled (0.5 -> 5 x 100 of 10 x 200)."""

    enabled: bool
    scales: unique_list(Annotated[float, Field(gt=0)], min_length=1,
                        description="mesh scales; scale 1 (the fixed-end runs) is always compared")
    seeds: Seeds


BLOCKS: dict[str, type[ConfigBlock]] = {
    "passive": SeedsBlock, "fixed_end": SeedsBlock, "desmin_study": DesminBlock,
    "sensitivity": SensitivityBlock, "length_tension": LengthTensionBlock,
    "mesh_check": MeshCheckBlock}


def number(x: Any) -> str:
    """The canonical text of a number in paths and wildcards (3.0 -> '3', 0.10 -> '0.1')."""
    return f"{float(x):g}"


def ecm_interface_fraction(n_myofibrils: int) -> str:
    """The fraction of links at the two ECM interfaces, 2 of the R + 1 (``nearest_ecm``), as the
    canonical number text of a path; it still gives exactly their 2 (N - 1) links."""
    return number(2.0 / (n_myofibrils + 1))


@dataclass(frozen=True)
class Run:
    """One result file the design writes, and what makes it."""

    path: str       # e.g. results/runs/desmin/0.5/ecm/seed3.parquet
    batch: str      # one workflow job per batch: all seeds of one condition (e.g.
    # length_tension/3.4/wt), of every drawn placement of one desmin fraction (desmin/0.5), of
    # every Table 1 parameter in one direction (sensitivity/plus), or of every length-tension
    # point short of the fixed-end SL in one condition (length_tension/wt)
    spec: RunSpec   # without labels: exactly what the simulation depends on


class Design(Study):
    """Every run of a configuration (``config/config.yaml`` layout), validated on creation."""

    OUT_DIR = "results/runs"

    def __init__(self, config: Mapping[str, Any], runs_dir: str = OUT_DIR):
        super().__init__(config, runs_dir)
        self.runs_dir = self.out_dir
        self.blocks = {key: block.parse(config.get(key), key) for key, block in BLOCKS.items()}
        self._validate()
        self.runs: dict[str, Run] = {}  # every file the design writes
        self.members: dict[str, dict[str, dict]] = {st: {} for st in STUDIES}  # path -> labels
        self._register()

    @classmethod
    def from_yaml(cls, *paths: str | Path, runs_dir: str = OUT_DIR) -> Design:
        """The design of config files merged in order (:func:`~fiber.studies.base.merged_config`)."""
        return cls(merged_config(*paths), runs_dir=runs_dir)

    # ------------------------------------------------------------ checks
    def _validate(self) -> None:
        b = self.blocks
        n_fixed = b["fixed_end"].seeds
        self.seeds = {"passive": list(range(1, b["passive"].seeds + 1)),
                      "fixed-end": list(range(1, n_fixed + 1))}
        for study in ("desmin", "sensitivity", "length_tension", "mesh"):
            key = SEED_BLOCKS[study]
            n = b[key].seeds
            if n > n_fixed:
                raise DesignError(f"{key}.seeds", f"{n} exceeds fixed_end.seeds ({n_fixed}); the "
                                  "study reuses the fixed-end wild-type/null runs of the same seeds")
            self.seeds[study] = list(range(1, n + 1)) if b[key].enabled else []

        desmin = b["desmin_study"]
        self.fractions = [number(f) for f in desmin.fractions] if desmin.enabled else []
        if len(set(self.fractions)) != len(self.fractions):
            raise DesignError("desmin_study.fractions", "fractions repeat")
        self.placements = list(desmin.placements) if desmin.enabled else []
        # the Discussion's "until all [ECM links] are present (~20 % desmin)": exactly the links
        # of the two ECM interfaces, 2 of the R + 1 interfaces (fiber.model.desmin, nearest_ecm)
        self.interface_fraction = (ecm_interface_fraction(self.base.n_myofibrils)
                                   if desmin.enabled and desmin.ecm_interfaces else None)

        sens = b["sensitivity"]
        self.sensitivity_change = sens.change
        if sens.parameters == "all":
            names = list(fsens.NAMES)
        else:
            for i, name in enumerate(sens.parameters):
                if name not in fsens.NAMES:
                    raise DesignError(f"sensitivity.parameters[{i}]", f"unknown parameter {name!r}; "
                                      f"known: {', '.join(fsens.NAMES)}")
            names = list(sens.parameters)
        self.sensitivity_parameters = names if sens.enabled else []
        for name in self.sensitivity_parameters:
            for d in fsens.DIRECTIONS:
                try:
                    fsens.perturb(self.base, name, d, self.sensitivity_change)
                except ParameterError as exc:
                    raise DesignError("sensitivity.change", f"{name} {d}: {exc}") from None

        lt = b["length_tension"]
        self.length_tension_points = [number(x) for x in lt.sl_activation_um] if lt.enabled else []
        for i, sl in enumerate(self.length_tension_points):
            self.length_tension_protocol(sl, key=f"length_tension.sl_activation_um[{i}]")
        # short of the fixed-end SL nothing pops and a point's 10 seeds take ~1.5 s, less than
        # a job's start-up: those points are one job per condition; beyond it (sarcomeres pop,
        # 10-50 s a point) one job per point and condition
        fixed_sl = self.fixed_end.sl_activation_um
        self.length_tension_short = [sl for sl in self.length_tension_points if float(sl) < fixed_sl]
        self.length_tension_beyond = [sl for sl in self.length_tension_points if float(sl) > fixed_sl]

        mesh = b["mesh_check"]
        # scale 1 (the fixed-end runs themselves) is always part of the comparison
        self.mesh_scales = (sorted({number(s) for s in mesh.scales} | {"1"}, key=float)
                            if mesh.enabled else [])
        for i, s in enumerate(mesh.scales if mesh.enabled else []):
            self.check_fits(self.mesh_params(number(s)), f"mesh_check.scales[{i}]")

    # ------------------------------------------------------------ what each run is
    def length_tension_protocol(self, sl: str, key: str = "length_tension") -> FixedEnd:
        return create_checked(FixedEnd, {**self.fixed_end.model_dump(), "sl_activation_um": float(sl)}, key)

    def mesh_params(self, scale: str) -> Params:
        s = float(scale)
        return self.base.replace(n_myofibrils=max(2, round(self.base.n_myofibrils * s)),
                                 n_sarcomeres=max(2, round(self.base.n_sarcomeres * s)))

    def path(self, study: str, *keys: Any, seed: int | str, reuse: bool = True) -> str:
        """The result file of a run. With ``reuse``, the length-tension point at the fixed-end
        SL and mesh scale 1 are the fixed-end runs themselves and map to those files; without,
        keys may be wildcard patterns such as ``"{sl}"``."""
        if reuse and study == "length_tension" and float(keys[0]) == self.fixed_end.sl_activation_um:
            study, keys = "fixed-end", keys[1:]
        if reuse and study == "mesh" and float(keys[0]) == 1.0:
            study, keys = "fixed-end", keys[1:]
        return "/".join([self.runs_dir, study, *map(str, keys), f"seed{seed}.parquet"])

    # ------------------------------------------------------------ the registry
    def _add(self, study: str, keys: tuple, seed: int, protocol, fraction: float, placement: str,
             params: Params, labels: dict, batch_keys: tuple[int, ...] | None = None) -> None:
        """Register one run; its batch is named by the study folder and the keys at positions
        ``batch_keys`` (all of them by default: the seeds of one condition)."""
        path = self.path(study, *keys, seed=seed)
        spec = RunSpec.create(protocol=protocol, desmin=Desmin.create(fraction=fraction, placement=placement),
                              seed=seed, params=params, integrator=self.integrator)
        self.members[study][path] = labels
        if path in self.runs:  # a reused run: the same simulation, registered once
            if self.runs[path].spec != spec:
                raise AssertionError(f"{path}: two different simulations share one file")
            return
        folders = path[len(self.runs_dir) + 1:].split("/")[:-1]  # study folder, then the keys
        kept = range(len(keys)) if batch_keys is None else batch_keys
        batch = "/".join([folders[0], *(folders[1 + i] for i in kept)])
        self.runs[path] = Run(path=path, batch=batch, spec=spec)

    def _register(self) -> None:
        fe, base = self.fixed_end, self.base
        for c in CONDITIONS:
            for s in self.seeds["passive"]:
                self._add("passive", (c,), s, self.passive, FRACTION[c], "random", base, {"study": "passive"})
            for s in self.seeds["fixed-end"]:
                self._add("fixed-end", (c,), s, fe, FRACTION[c], "random", base, {"study": "fixed-end"})
        for f in self.fractions:
            for p in self.placements:
                for s in self.seeds["desmin"]:
                    self._add("desmin", (f, p), s, fe, float(f), p, base, {"study": "desmin"},
                              batch_keys=(0,))  # one job per fraction, every drawn placement
        if self.interface_fraction is not None:
            f = self.interface_fraction
            for s in self.seeds["desmin"]:
                self._add("desmin", (f, "nearest_ecm"), s, fe, float(f), "nearest_ecm", base, {"study": "desmin"})
        for name in self.sensitivity_parameters:
            for d in fsens.DIRECTIONS:
                params = fsens.perturb(base, name, d, self.sensitivity_change)
                for s in self.seeds["sensitivity"]:
                    # one job per direction, every parameter: 20 runs of ~0.2 s made a job
                    # whose start-up (~1.6 s) was a quarter of it
                    self._add("sensitivity", (name, d), s, fe, 1.0, "random", params,
                              {"study": "sensitivity", "parameter": name, "direction": d},
                              batch_keys=(1,))
        for sl in self.length_tension_points:
            for c in CONDITIONS:
                for s in self.seeds["length_tension"]:
                    self._add("length_tension", (sl, c), s, self.length_tension_protocol(sl), FRACTION[c], "random", base,
                              {"study": "length_tension"},
                              batch_keys=(1,) if sl in self.length_tension_short else None)
        for sc in self.mesh_scales:
            for c in CONDITIONS:
                for s in self.seeds["mesh"]:
                    self._add("mesh", (sc, c), s, fe, FRACTION[c], "random", self.mesh_params(sc),
                              {"study": "mesh", "mesh_scale": float(sc)})

    # ------------------------------------------------------------ queries
    def _studies(self, studies: tuple[str, ...]) -> tuple[str, ...]:
        """``studies``, or every study of the design when none is named; an unknown name is a
        ValueError listing the names there are."""
        for st in studies:
            if st not in self.members:
                raise ValueError(f"unknown study {st!r}: the design's studies are "
                                 f"{', '.join(STUDIES)}")
        return studies or STUDIES

    def paths(self, *studies: str) -> list[str]:
        """Result files each study reads (reused fixed-end runs included), in design order;
        every study's without arguments."""
        return [p for st in self._studies(studies) for p in self.members[st]]

    def labels(self, *studies: str) -> list[dict]:
        """The aggregate labels of :meth:`paths`, aligned with it."""
        return [dict(lab) for st in self._studies(studies) for lab in self.members[st].values()]

    def specs(self, *studies: str) -> list[RunSpec]:
        """The runs of ``studies`` (every study's without arguments) as specs with their
        labels, for :func:`fiber.studies.batch.run_many`."""
        return [self.runs[p].spec.model_copy(update={"labels": lab})
                for st in self._studies(studies) for p, lab in self.members[st].items()]

    def sensitivity_baseline(self) -> list[str]:
        """The wild-type fixed-end runs the Table 1 perturbations are paired with."""
        return [self.path("fixed-end", "wt", seed=s) for s in self.seeds["sensitivity"]]

    def batches(self) -> dict[str, list[Run]]:
        out: dict[str, list[Run]] = {}
        for run in self.runs.values():
            out.setdefault(run.batch, []).append(run)
        return out

    def spec(self, path: str) -> RunSpec:
        try:
            return self.runs[path].spec
        except KeyError:
            raise KeyError(f"{path}: not a run of this design") from None


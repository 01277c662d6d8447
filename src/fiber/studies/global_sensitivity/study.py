"""The global study's design object: problem spec -> sample -> evaluate -> analyze (SALib).

:class:`GlobalStudy` is built from the workflow's config (the ``global_sensitivity`` block
with the ``model``, ``protocols`` and ``integrator`` of the reproduction, validated here with
errors naming the config key). It holds the SALib problem of each stage,
the sample points (unit values and the :class:`~fiber.Params` overrides they mean), the file
each point writes and the batches a workflow job evaluates. The same object drives the
workflow (one job per point) and a notebook:

>>> study = GlobalStudy.from_yaml("config/config.yaml", "config/global.yaml")   # doctest: +SKIP
>>> points = study.points("morris")                                             # doctest: +SKIP
>>> result = study.evaluate(points[0])                                          # doctest: +SKIP
>>> from fiber.studies.global_sensitivity import analysis                               # doctest: +SKIP
>>> table = analysis.collect(study, "morris")  # after every point file exists  # doctest: +SKIP
>>> analysis.analyze(study, "morris", table)                                    # doctest: +SKIP

Stages: ``morris`` screens every factor (elementary effects, ``trajectories`` x (k + 1)
points); ``sobol`` estimates first-order and total indices of the factors that matter
(Saltelli's scheme, ``base_samples`` x (k + 2) points), either the ``n_factors`` with the
largest normalised Morris mu* over the outputs (``factors: auto``) or a list.
"""

from __future__ import annotations

import json
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np
from pydantic import Field, field_validator

from fiber.errors import ParameterError
from fiber.model.params import Params
from fiber.studies.base import ConfigBlock, DesignError, Seeds, Study, StudyBlock, unique_list
from fiber.studies.global_sensitivity import factors as ff
from fiber.studies.global_sensitivity.evaluate import FINDINGS, OUTPUTS, PointResult, evaluate_point

STAGES = ("default", "morris", "sobol")  # the base parameter set's point, screening, indices
KEY = "global_sensitivity"


FactorNames = unique_list(str, min_length=2, description="names of fiber.studies.global_sensitivity.factors.NAMES")


class MorrisBlock(ConfigBlock):
    """``global_sensitivity.morris``: the screening, trajectories x (factors + 1) points."""

    trajectories: int = Field(5, ge=2, le=1000)
    levels: int = Field(4, ge=2, le=20)
    seed: int = Field(1, ge=0, description="seed of the sample")


class SobolBlock(ConfigBlock):
    """``global_sensitivity.sobol``: first and total indices, base_samples x (factors + 2) points."""

    enabled: bool = True
    base_samples: int = Field(16, ge=2, description="a power of 2")
    factors: Literal["auto"] | FactorNames = Field("auto", description=(
        "auto (the leading n_factors of the screening), or a list of factor names"))
    n_factors: int | None = Field(None, ge=2, description="default min(6, screened factors)")
    seed: int = Field(1, ge=0, description="seed of the sample")

    @field_validator("base_samples")
    @classmethod
    def _power_of_2(cls, n: int) -> int:
        if n & (n - 1):
            raise ValueError(f"{n} is not a power of 2 (>= 2), which Saltelli's scheme with a "
                             "Sobol sequence needs")
        return n


class CalibrationBlock(ConfigBlock):
    """``global_sensitivity.calibration``: a set proposed from every point, checked by simulation."""

    enabled: bool = True
    seeds: Seeds = 10
    seed: int = Field(1, ge=0, description="seed of the optimiser")
    candidates: int = Field(3, ge=0, le=20, description="sampled sets checked beside the proposal")


class GlobalBlock(StudyBlock):
    """``global_sensitivity``: Morris screening, Sobol indices and a joint calibration."""

    factors: Literal["all"] | FactorNames = Field("all", description=(
        "all, or a list of fiber.studies.global_sensitivity.factors.NAMES"))
    seeds: Seeds = Field(2, description="seeds per point (1..n), common to all points")
    morris: MorrisBlock = MorrisBlock()
    sobol: SobolBlock = SobolBlock()
    calibration: CalibrationBlock = CalibrationBlock()


@dataclass(frozen=True)
class Point:
    stage: str
    index: int
    unit: tuple[float, ...]          # SALib's sample row, aligned with the stage's factors
    overrides: dict[str, Any]        # Params fields (base model + factors)


class GlobalStudy(Study):
    """Factors, samples and point files of the global sensitivity study (config validated)."""

    OUT_DIR, KEY, BLOCK = "results/global", KEY, GlobalBlock

    def __init__(self, config: Mapping[str, Any], out_dir: str = OUT_DIR):
        super().__init__(config, out_dir)
        self._points: dict[tuple, list[Point]] = {}
        c = self.block
        if not self.enabled:
            return
        try:
            self.factors = ff.select(c.factors)
        except KeyError as exc:
            raise DesignError(f"{KEY}.factors", exc.args[0]) from None
        if len(self.factors) < 2:
            raise DesignError(f"{KEY}.factors", "at least 2 factors are needed")
        self.seeds = list(range(1, c.seeds + 1))
        m, s = c.morris, c.sobol
        self.morris = {"trajectories": m.trajectories, "levels": m.levels, "seed": m.seed}
        self.sobol = {"enabled": s.enabled, "base_samples": s.base_samples, "factors": s.factors,
                      "n_factors": min(6, len(self.factors)) if s.n_factors is None else s.n_factors,
                      "seed": s.seed}
        cal = c.calibration
        self.calibration = {"enabled": cal.enabled, "seeds": cal.seeds, "seed": cal.seed}
        if self.sobol["factors"] != "auto":
            try:
                ff.select(self.sobol["factors"])
            except KeyError as exc:
                raise DesignError(f"{KEY}.sobol.factors", exc.args[0]) from None
        elif not 2 <= self.sobol["n_factors"] <= len(self.factors):
            raise DesignError(f"{KEY}.sobol.n_factors", f"{self.sobol['n_factors']} is not in 2..{len(self.factors)} "
                              "(the screened factors)")
        # every point must be a valid parameter set: check the corners of the unit cube
        for i, u in enumerate((0.0, 1.0)):
            try:
                Params.create(**{**self.base.model_dump(),
                                 **ff.point_overrides(self.factors, [u] * len(self.factors), self.base)})
            except ParameterError as exc:
                raise DesignError(f"{KEY}.factors", f"the {'lower' if i == 0 else 'upper'} corner of "
                                  f"the factor ranges is not a valid parameter set: {exc}") from None

    # ------------------------------------------------------------ problem and sample
    def stage_factors(self, stage: str, selected: Sequence[str] | None = None) -> tuple[ff.Factor, ...]:
        if stage == "default":
            return ()
        if stage == "morris":
            return self.factors
        names = self.sobol["factors"] if self.sobol["factors"] != "auto" else selected
        if names is None:
            raise ValueError("the Sobol factors come from the screening (factors: auto): pass `selected`")
        return ff.select(list(names))

    def problem(self, stage: str, selected: Sequence[str] | None = None) -> dict:
        """The stage's SALib problem: its factors on the unit interval."""
        fs = self.stage_factors(stage, selected)
        return {"num_vars": len(fs), "names": [f.name for f in fs],
                "bounds": [[0.0, 1.0]] * len(fs), "outputs": list(OUTPUTS)}

    def sample(self, stage: str, selected: Sequence[str] | None = None) -> np.ndarray:
        # SALib's samplers themselves, the ones ProblemSpec.sample_morris / sample_sobol call:
        # a ProblemSpec imports every analyzer (matplotlib with them), 2-4 s of every point job
        from SALib.sample import morris, sobol

        problem = self.problem(stage, selected)
        if stage == "morris":
            rows = morris.sample(problem, self.morris["trajectories"],
                                 num_levels=self.morris["levels"], seed=self.morris["seed"])
        else:
            rows = sobol.sample(problem, self.sobol["base_samples"], calc_second_order=False,
                                seed=self.sobol["seed"])
        return np.asarray(rows, float)

    def points(self, stage: str, selected: Sequence[str] | None = None) -> list[Point]:
        """The sample points of a stage; ``"default"`` is the one point of the base parameter set.

        Computed once per stage and selection: the workflow asks for one point per job."""
        key = (stage, None if selected is None else tuple(selected))
        if key not in self._points:
            self._points[key] = self._make_points(stage, selected)
        return list(self._points[key])

    def _make_points(self, stage: str, selected: Sequence[str] | None) -> list[Point]:
        fs = self.stage_factors(stage, selected)
        base, default = self.base.model_dump(), Params().model_dump()
        rows = np.zeros((1, 0)) if stage == "default" else self.sample(stage, selected)
        out = []
        for i, row in enumerate(rows):
            over = {**base, **ff.point_overrides(fs, row, self.base)}
            # keep only what differs from the parameter set's defaults: short, stable specs
            over = {k: v for k, v in over.items() if v != default[k]}
            out.append(Point(stage, i, tuple(float(u) for u in row), over))
        return out

    def runs_per_point(self) -> int:
        from fiber.studies.global_sensitivity.evaluate import PARTIAL
        return len(self.seeds) * (4 + len(PARTIAL) + 1)

    # ------------------------------------------------------------ files
    def stage_dir(self, stage: str) -> str:
        return f"{self.out_dir}/{stage}"

    def point_path(self, stage: str, index: int | str) -> str:
        return f"{self.stage_dir(stage)}/points/{int(index):04d}.parquet"

    def n_points(self, stage: str) -> int:
        """Points of a stage, known before the screening picks the Sobol factors."""
        if stage == "default":
            return 1
        if stage == "morris":
            return self.morris["trajectories"] * (len(self.factors) + 1)
        k = self.sobol["n_factors"] if self.sobol["factors"] == "auto" else len(self.sobol["factors"])
        return self.sobol["base_samples"] * (k + 2)

    def selected_path(self) -> str:
        return f"{self.stage_dir('morris')}/selected_factors.json"

    # ------------------------------------------------------------ evaluate
    def evaluate(self, point: Point, progress=None) -> PointResult:
        return evaluate_point(point.overrides, self.seeds, self.fixed_end, self.passive,
                              self.integrator, progress=progress)

    def write_point(self, point: Point, result: PointResult, path: str | os.PathLike,
                    selected: Sequence[str] | None = None) -> None:
        """One Parquet file per point: its runs as rows, the point itself in the file metadata."""
        import pyarrow as pa
        import pyarrow.parquet as pq

        from fiber.io import atomic_path

        meta = {"stage": point.stage, "index": point.index, "unit": list(point.unit),
                "factors": [f.name for f in self.stage_factors(point.stage, selected)],
                "overrides": point.overrides, "seeds": self.seeds, "outputs": result.outputs,
                "verdicts": result.verdicts, "error": result.error, "wall_s": result.wall_s,
                "source_fingerprint": result.meta.get("code")}
        table = pa.Table.from_pandas(result.runs, preserve_index=False)
        table = table.replace_schema_metadata({**(table.schema.metadata or {}),
                                               b"fiber.global_point": json.dumps(meta, default=_plain).encode()})
        with atomic_path(path) as tmp:  # a present file is a complete one
            pq.write_table(table, tmp)

    def read_selected(self, path: str | os.PathLike | None = None) -> list[str]:
        """The Sobol factors the screening chose (``selected_factors.json``)."""
        return json.loads(Path(path or self.selected_path()).read_text())["factors"]

    def sobol_selection(self, path: str | os.PathLike | None = None) -> list[str] | None:
        """The selection a Sobol point needs: from the screening's file with ``factors: auto``."""
        return self.read_selected(path) if self.sobol["factors"] == "auto" else None

    @staticmethod
    def read_point(path: str | os.PathLike) -> dict[str, Any]:
        """The metadata of a point file: stage, index, unit row, factors, outputs, verdicts, error."""
        import pyarrow.parquet as pq

        md = pq.read_schema(path).metadata or {}
        if b"fiber.global_point" not in md:
            raise ValueError(f"{path}: not a global-study point file")
        return json.loads(md[b"fiber.global_point"])


def _plain(value: Any) -> Any:
    if hasattr(value, "item"):
        return value.item()
    raise TypeError(f"not JSON serialisable: {type(value).__name__}")


__all__ = ["FINDINGS", "GlobalStudy", "Point", "STAGES"]

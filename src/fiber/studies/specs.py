"""Run specifications and batches of runs: the same per-run function for notebooks and the workflow.

A :class:`RunSpec` is everything that determines one simulation (protocol and its fields,
desmin content, seed, parameter overrides, integrator) plus free-form ``labels`` that say
which study a run belongs to (they never reach the simulator). :func:`run_one` turns a spec
into a :class:`~fiber.Result`; the workflow's simulate script calls exactly this function,
and :func:`fiber.studies.batch.run_many` calls it in parallel, so a notebook and the pipeline
give identical numbers.

>>> from fiber.studies.specs import RunSpec
>>> from fiber.studies.batch import run_many
>>> specs = [RunSpec.create(protocol={"kind": "fixed-end"}, desmin=d, seed=s)
...          for d in ("wt", "null") for s in range(1, 4)]
>>> tables = run_many(specs, n_jobs=2)           # doctest: +SKIP
>>> tables["fixed_end_stress"]                   # doctest: +SKIP
"""

from __future__ import annotations

from typing import Any

from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator

from fiber.errors import ParameterError
from fiber.model.desmin import Desmin
from fiber.model.params import Params, relevant_fields
from fiber.model.protocols import (
    PROTOCOL_CLASSES,
    Eccentric,
    FixedEnd,
    PassiveStretch,
    protocol_from_dict,
)
from fiber.run.result import Result
from fiber.run.simulation import simulate

LabelValue = str | int | float | bool | None


class RunSpec(BaseModel):
    """One simulation: protocol, desmin content, seed, parameter overrides, integrator."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    protocol: dict[str, Any] = Field(description="protocol fields including kind = passive | fixed-end | eccentric")
    desmin_fraction: float = Field(1.0, ge=0.0, le=1.0)
    placement: str = "random"
    seed: int = Field(0, ge=0)
    params: dict[str, Any] = Field(default_factory=dict, description="Params overrides")
    integrator: str = "default"
    labels: dict[str, LabelValue] = Field(default_factory=dict, description="study labels (not simulated)")
    record_positions: bool = Field(False, description="store node positions (fiber.run.animation)")

    @field_validator("protocol")
    @classmethod
    def _protocol(cls, value: dict[str, Any]) -> dict[str, Any]:
        return protocol_from_dict(value).model_dump()

    @field_validator("params")
    @classmethod
    def _params(cls, value: dict[str, Any]) -> dict[str, Any]:
        Params.create(**value)  # validate, naming the field
        return dict(value)

    @classmethod
    def create(cls, protocol: dict[str, Any] | PassiveStretch | FixedEnd | Eccentric,
               desmin: str | float | Desmin = "wt", placement: str = "random", seed: int = 0,
               params: dict[str, Any] | Params | None = None, integrator: str = "default",
               labels: dict[str, LabelValue] | None = None, minimal: bool = True,
               record_positions: bool = False) -> RunSpec:
        """Build a spec, raising :class:`~fiber.ParameterError` naming the bad field.

        ``desmin`` is ``"wt"``, ``"null"``, a fraction or a :class:`~fiber.Desmin`. With
        ``minimal`` the spec keeps only the parameters the run depends on
        (:func:`fiber.model.params.relevant_fields`) and a canonical placement for wild type and
        null, so that equal simulations have equal specs.
        """
        if isinstance(protocol, PROTOCOL_CLASSES):
            protocol = protocol.model_dump()
        if not isinstance(desmin, Desmin):
            desmin = Desmin.parse(str(desmin), placement=placement)
        if isinstance(params, Params):
            params = params.model_dump()
        params = dict(params or {})
        Params.create(**params)  # unknown or invalid fields fail here, before filtering
        if minimal:
            keep = set(relevant_fields(desmin.fraction))
            params = {k: v for k, v in params.items() if k in keep}
            if desmin.fraction in (0.0, 1.0):
                desmin = Desmin.create(fraction=desmin.fraction)
        try:
            return cls(protocol=protocol, desmin_fraction=desmin.fraction,
                       placement=desmin.placement, seed=seed, params=params,
                       integrator=integrator, labels=dict(labels or {}),
                       record_positions=record_positions)
        except ValidationError as exc:
            raise ParameterError.from_pydantic(exc, "run") from None

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> RunSpec:
        try:
            return cls(**data)
        except ValidationError as exc:
            raise ParameterError.from_pydantic(exc, "run") from None

    def to_dict(self) -> dict[str, Any]:
        """Plain builtin values only (what a Snakemake job's ``params`` may hold).

        ``record_positions`` appears only when True: the workflow compares these dicts to
        decide reruns, and specs from before the field must still match.
        """
        exclude = None if self.record_positions else {"record_positions"}
        return _plain(self.model_dump(exclude=exclude))

    def protocol_obj(self) -> PassiveStretch | FixedEnd | Eccentric:
        return protocol_from_dict(self.protocol)

    def params_obj(self) -> Params:
        return Params.create(**self.params)

    def desmin_obj(self) -> Desmin:
        return Desmin.create(fraction=self.desmin_fraction, placement=self.placement)


def _plain(value: Any) -> Any:
    """Recursively convert to builtins (numpy scalars become int/float)."""
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if hasattr(value, "item") and not isinstance(value, (str, bytes)):
        return value.item()
    return value


def run_one(spec: RunSpec | dict[str, Any], progress: bool = False) -> Result:
    """Simulate one spec. The workflow and :func:`run_many` both call this."""
    if isinstance(spec, dict):
        spec = RunSpec.from_dict(spec)
    return simulate(spec.protocol_obj(), spec.params_obj(), spec.desmin_obj(), seed=spec.seed,
                    integrator=spec.integrator, progress=progress or None,
                    record_positions=spec.record_positions)

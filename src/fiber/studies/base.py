"""What every study of the workflow's config shares: its blocks as pydantic models, its errors.

Each block of the config (``config/config.yaml`` layout) is one :class:`ConfigBlock`, a pydantic
model whose fields carry the block's types, ranges and defaults; the workflow's JSON schema is
generated from these models (:mod:`fiber.studies.config`), so a range is written once. Where a
range belongs to the model or a protocol (a mesh size, an activation SL), the block reuses that
field's type (:func:`field_type`) instead of restating its numbers. A value a block refuses
raises :class:`DesignError` naming its dotted config key (``desmin_study.fractions[2]``).

:class:`Study` is the small base of the study objects (the paper's design, the global,
scale and eccentric studies): the parameter set, protocols and integrator they all take from the
config, their construction from config files, and the memory check of a mesh naming its key.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path
from typing import Annotated, Any, ClassVar, Literal, TypeVar

from pydantic import AfterValidator, BaseModel, ConfigDict, Field, ValidationError

from fiber.errors import ParameterError
from fiber.model.params import Params
from fiber.model.protocols import FixedEnd, PassiveStretch
from fiber.numerics.memory import check_fits
from fiber.numerics.solvers import INTEGRATORS

T = TypeVar("T")


class DesignError(ValueError):
    """A configuration value the design cannot use; ``key`` is its dotted config key."""

    def __init__(self, key: str, message: str):
        self.key = key
        super().__init__(f"'{key}': {message}")


def merged_config(*paths: str | os.PathLike) -> dict[str, Any]:
    """Config files merged in order as Snakemake merges ``--configfile``: later files win, nested
    blocks merge key by key (for the study objects' ``from_yaml``)."""
    import yaml

    def merge(into: dict, new: Mapping) -> None:
        for k, v in new.items():
            if isinstance(v, Mapping) and isinstance(into.get(k), dict):
                merge(into[k], v)
            else:
                into[k] = v

    config: dict[str, Any] = {}
    for path in paths:
        merge(config, yaml.safe_load(Path(path).read_text()) or {})
    return config


# ---------------------------------------------------------------- field types
def field_type(model: type[BaseModel], name: str) -> Any:
    """The type of ``model``'s field ``name`` with its constraints (e.g. the activation SL's
    (1, 6) um of :class:`~fiber.model.protocols.FixedEnd`), for a config field of the same
    quantity."""
    info = model.model_fields[name]
    return Annotated[info.annotation, *info.metadata, Field(description=info.description)]


def _no_repeats(values: list) -> list:
    if len(set(values)) != len(values):
        raise ValueError("values repeat")
    return values


def unique_list(item: Any, min_length: int = 0, description: str | None = None) -> Any:
    """A list of ``item`` without repeats (``uniqueItems`` in the schema)."""
    return Annotated[list[item], AfterValidator(_no_repeats),
                     Field(min_length=min_length, description=description,
                           json_schema_extra={"uniqueItems": True})]


def _known_integrator(name: str) -> str:
    if name not in INTEGRATORS:
        raise ValueError(f"unknown integrator {name!r}; allowed: {', '.join(INTEGRATORS)}")
    return name


Seeds = Annotated[int, Field(ge=1, le=1000, description="number of seeds, 1..n")]
Integrator = Annotated[str, AfterValidator(_known_integrator),
                       Field(description="integrator passed to fiber.simulate (fiber.numerics.solvers.INTEGRATORS)")]
# A partial desmin content: 0 and 1 are the null and wild-type runs every study already has.
PartialFraction = Annotated[float, Field(gt=0, lt=1, description="fraction of the desmin links (0, 1)")]
# The placements drawn at random (fiber.model.desmin); nearest_ecm is the exact ECM-interface
# condition each study adds on its own (ecm_interfaces).
DrawnPlacement = Literal["random", "ecm", "central"]
DRAWN_PLACEMENTS: tuple[str, ...] = DrawnPlacement.__args__


# ---------------------------------------------------------------- blocks
def _loc_key(prefix: str, loc: tuple) -> str:
    """``("fractions", 2)`` under ``desmin_study`` -> ``desmin_study.fractions[2]``; the tags
    pydantic adds for the members of a union (``list[str]``) are no config keys and are left out."""
    key = prefix
    for part in loc:
        if isinstance(part, int):
            key += f"[{part}]"
        elif str(part).isidentifier():
            key = f"{key}.{part}" if key else str(part)
    return key


def _message(err: dict) -> str:
    if err["type"] == "extra_forbidden":
        return "unknown key"
    if err["type"] == "value_error":
        return str(err["ctx"]["error"])
    return f"{err['msg']} (got {err.get('input')!r})"


def design_error(exc: ValidationError, key: str) -> DesignError:
    """The error of a refused block, naming the deepest key refused (in a union, the member
    that got furthest)."""
    errors = exc.errors()
    depth = [sum(1 for p in e["loc"] if isinstance(p, int) or str(p).isidentifier()) for e in errors]
    # the last of the deepest: pydantic lists a union's members in order, the literal first
    err = errors[max(range(len(errors)), key=lambda i: (depth[i], i))]
    return DesignError(_loc_key(key, err["loc"]), _message(err))


class ConfigBlock(BaseModel):
    """One block of the config: unknown keys refused, values checked, defaults filled. Strict,
    as the JSON schema generated from it is: ``"yes"`` is no boolean, ``"3"`` no number."""

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False, strict=True)

    @classmethod
    def parse(cls: type[T], values: Mapping[str, Any] | None, key: str) -> T:
        """The block from its config values (None: every default), errors naming ``key``."""
        try:
            return cls.model_validate(dict(values or {}))
        except ValidationError as exc:
            raise design_error(exc, key) from None


class StudyBlock(ConfigBlock):
    """The block of a study the config may switch on: off unless enabled."""

    enabled: bool = Field(False, description="run this study")


def create_checked(cls, values: Mapping[str, Any] | None, key: str):
    """``cls.create(**values)`` (Params, a protocol), its ParameterError naming the config key."""
    try:
        return cls.create(**(values or {}))
    except ParameterError as exc:
        raise DesignError(key, str(exc)) from None


def settings(config: Mapping[str, Any]) -> tuple[Params, PassiveStretch, FixedEnd, str]:
    """A config's parameter set, protocols and integrator, validated (errors name the key)."""
    base = create_checked(Params, config.get("model"), "model")
    protocols = config.get("protocols") or {}
    passive = create_checked(PassiveStretch, protocols.get("passive"), "protocols.passive")
    fixed_end = create_checked(FixedEnd, protocols.get("fixed_end"), "protocols.fixed_end")
    try:
        integrator = _known_integrator(config.get("integrator", "default"))
    except ValueError as exc:
        raise DesignError("integrator", str(exc)) from None
    return base, passive, fixed_end, integrator


# ---------------------------------------------------------------- studies
class Study:
    """The base of a study object built from the workflow's config (validated on creation).

    Subclasses name their output folder (``OUT_DIR``) and, a study with a block of its own, its
    key and model (``KEY``, ``BLOCK``: then ``self.block`` and ``self.enabled``); they build
    their runs from ``self.base``, ``self.passive``, ``self.fixed_end`` and ``self.integrator``.
    """

    OUT_DIR: ClassVar[str]
    KEY: ClassVar[str | None] = None
    BLOCK: ClassVar[type[StudyBlock] | None] = None

    def __init__(self, config: Mapping[str, Any], out_dir: str | None = None):
        self.config = config
        self.out_dir = self.OUT_DIR if out_dir is None else out_dir
        self.base, self.passive, self.fixed_end, self.integrator = settings(config)
        if self.BLOCK is not None:
            self.block = self.BLOCK.parse(config.get(self.KEY), self.KEY)
            self.enabled = self.block.enabled

    @classmethod
    def from_config(cls, config: Mapping[str, Any], out_dir: str | None = None):
        return cls(config, out_dir)

    @classmethod
    def from_yaml(cls, *paths: str | os.PathLike, out_dir: str | None = None):
        """The study of config files merged in order (:func:`merged_config`)."""
        return cls(merged_config(*paths), out_dir)

    def check_fits(self, params: Params, key: str) -> None:
        """Refuse a mesh this machine cannot hold, naming the config key that asked for it."""
        try:
            check_fits(params, self.integrator)
        except ParameterError as exc:
            raise DesignError(key, str(exc)) from None

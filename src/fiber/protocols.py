"""Experimental protocols (Simulations section): passive stretch and fixed-end contraction.

A protocol is compiled into :class:`Phase` objects: intervals with a constant grip velocity,
a fixed activation onset and the times at which observables are sampled. Integrators restart
at phase boundaries, where the boundary motion has kinks.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Annotated, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, TypeAdapter, ValidationError, model_validator

from .errors import ParameterError


class _Protocol(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid", allow_inf_nan=False)

    sl_start_um: float = Field(2.2, gt=1.0, lt=6.0, description="mean SL of the resting fiber [um]")
    grip_speed_mm_per_s: float = Field(0.085, gt=0, description="total speed the grips move apart [mm/s]")
    stretch_sample_strain: float = Field(0.05, gt=0, le=1, description="sampling step during stretch [fiber strain]")

    @classmethod
    def create(cls, **values):
        try:
            return cls(**values)
        except ValidationError as exc:
            raise ParameterError.from_pydantic(exc, "protocol") from None


class PassiveStretch(_Protocol):
    """Grips move apart at constant speed from ``sl_start_um`` to ``sl_end_um`` (Fig 4)."""

    kind: Literal["passive"] = "passive"
    sl_end_um: float = Field(5.0, gt=1.0, lt=8.0, description="mean SL at the end of the stretch [um]")

    @model_validator(mode="after")
    def _check(self):
        if self.sl_end_um <= self.sl_start_um:
            raise ValueError(f"sl_end_um ({self.sl_end_um}) must exceed sl_start_um ({self.sl_start_um})")
        return self


class FixedEnd(_Protocol):
    """Stretch to ``sl_activation_um``, hold the grips and activate (Figs 5-7)."""

    kind: Literal["fixed-end"] = "fixed-end"
    sl_activation_um: float = Field(3.0, gt=1.0, lt=6.0, description="mean SL at activation [um]")
    activation_duration_s: float = Field(2.5, gt=0, le=60, description="time active [s]")
    sample_interval_s: float = Field(0.01, gt=0, description="force and SL trace sampling [s]")
    stagger_interval_s: float = Field(0.1, gt=0, description="Z-disk stagger sampling [s]")
    trace_myofibril: int | None = Field(None, ge=1, description="myofibril (1..R) whose SLs are traced; default the central one")

    @model_validator(mode="after")
    def _check(self):
        if self.sl_activation_um < self.sl_start_um:
            raise ValueError(
                f"sl_activation_um ({self.sl_activation_um}) must be >= sl_start_um ({self.sl_start_um})")
        if self.stagger_interval_s < self.sample_interval_s:
            raise ValueError("stagger_interval_s must be >= sample_interval_s")
        return self


Protocol = Annotated[PassiveStretch | FixedEnd, Field(discriminator="kind")]
_ADAPTER = TypeAdapter(Protocol)


def protocol_from_dict(data: dict) -> PassiveStretch | FixedEnd:
    try:
        return _ADAPTER.validate_python(data)
    except ValidationError as exc:
        raise ParameterError.from_pydantic(exc, "protocol") from None


@dataclass
class Phase:
    name: str                          # "stretch" | "activation"
    duration_s: float
    grip_velocity_um_per_s: tuple[float, float]
    active: bool                       # activation starts at the beginning of this phase
    sample_times_s: np.ndarray         # relative to the phase start, last = duration
    stagger_at: np.ndarray = field(default=None)  # bool per sample: record stagger per Z-disk
    trace_at: np.ndarray = field(default=None)    # bool per sample: record every SL of a row

    def __post_init__(self):
        n = len(self.sample_times_s)
        if self.stagger_at is None:
            self.stagger_at = np.ones(n, bool)
        if self.trace_at is None:
            self.trace_at = np.zeros(n, bool)


def _stretch_phase(sl_from: float, sl_to: float, n_sarcomeres: int, protocol: _Protocol) -> Phase:
    speed = protocol.grip_speed_mm_per_s * 1e3  # um/s
    length0 = n_sarcomeres * sl_from
    duration = n_sarcomeres * (sl_to - sl_from) / speed
    strain_end = (sl_to - sl_from) / sl_from
    strains = np.arange(1, int(np.floor(strain_end / protocol.stretch_sample_strain + 1e-9)) + 1)
    times = strains * protocol.stretch_sample_strain * length0 / speed
    times = np.unique(np.append(times[times < duration * (1 - 1e-9)], duration))
    return Phase("stretch", duration, (-speed / 2, speed / 2), False, times)


def phases(protocol: PassiveStretch | FixedEnd, n_sarcomeres: int, mean_sl0_um: float) -> list[Phase]:
    """The phases of ``protocol`` for a fiber whose actual initial mean SL is ``mean_sl0_um``.

    Targets are mean SLs; the grip travel is N x (target - initial mean SL), which neglects
    tendon strain (< 0.1 % of the fiber length for these loads).
    """
    if isinstance(protocol, PassiveStretch):
        return [_stretch_phase(mean_sl0_um, protocol.sl_end_um, n_sarcomeres, protocol)]
    out = []
    if protocol.sl_activation_um > mean_sl0_um:
        out.append(_stretch_phase(mean_sl0_um, protocol.sl_activation_um, n_sarcomeres, protocol))
    dur = protocol.activation_duration_s
    n = max(1, int(round(dur / protocol.sample_interval_s)))
    times = np.linspace(0.0, dur, n + 1)[1:]
    every = max(1, int(round(protocol.stagger_interval_s / protocol.sample_interval_s)))
    stagger_at = np.zeros(n, bool)
    stagger_at[every - 1::every] = True
    stagger_at[-1] = True
    out.append(Phase("activation", dur, (0.0, 0.0), True, times, stagger_at, np.ones(n, bool)))
    return out

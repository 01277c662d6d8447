"""Experimental protocols: passive stretch and fixed-end contraction (the paper's Simulations
section) and repeated lengthening contractions (M-20).

A protocol is compiled into :class:`Phase` objects: intervals with a constant grip velocity,
a stimulation event at their start and the times at which observables are sampled.
Integrators restart at phase boundaries, where the boundary motion has kinks.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Annotated, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, TypeAdapter, ValidationError, model_validator

from fiber.errors import ParameterError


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


def _check_activation_length(protocol) -> None:
    """An activated protocol stretches to its activation SL, never shortens to it."""
    if protocol.sl_activation_um < protocol.sl_start_um:
        raise ValueError(f"sl_activation_um ({protocol.sl_activation_um}) must be >= "
                         f"sl_start_um ({protocol.sl_start_um})")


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
        _check_activation_length(self)
        if self.stagger_interval_s < self.sample_interval_s:
            raise ValueError("stagger_interval_s must be >= sample_interval_s")
        return self


class Eccentric(_Protocol):
    """Repeated lengthening contractions (M-20).

    Stretch passively to ``sl_activation_um``; then, ``n_contractions`` times: stimulate
    isometrically for ``isometric_s``, lengthen the active fiber by ``strain`` of its starting
    length at ``speed_L_per_s``, hold for ``hold_s``, stop stimulating and relax for
    ``relax_s`` at the stretched length, return passively at the same speed and rest for
    ``rest_s`` (also before the first, not after the last). With ``damage_fraction`` > 0 a
    sarcomere stretched beyond ``damage_sl_um`` during a contraction loses that fraction of its
    remaining active capacity for the rest of the protocol (Morgan's popping-sarcomere
    hypothesis, M-22); the default 0 leaves every contraction alike.
    """

    kind: Literal["eccentric"] = "eccentric"
    sl_activation_um: float = Field(2.45, gt=1.0, lt=6.0,
                                    description="mean SL at which each contraction starts [um]")
    n_contractions: int = Field(10, ge=1, le=100, description="lengthening contractions")
    strain: float = Field(0.10, gt=0, le=0.6,
                          description="lengthening per contraction [fraction of the starting fiber length]")
    speed_L_per_s: float = Field(1.0, gt=0, le=10,
                                 description="lengthening (and return) speed [starting fiber lengths/s]")
    isometric_s: float = Field(0.2, gt=0, le=10, description="stimulation before the stretch [s]")
    hold_s: float = Field(0.1, ge=0, le=10,
                          description="stimulation held at the stretched length [s] (0: none)")
    relax_s: float = Field(0.2, gt=0, le=10,
                           description="relaxation at the stretched length after stimulation ends [s]")
    rest_s: float = Field(4.0, ge=0, le=600,
                          description="rest at the starting length before and between contractions [s]")
    sample_interval_s: float = Field(0.005, gt=0, le=1,
                                     description="sampling while stimulated or relaxing [s]")
    rest_sample_interval_s: float = Field(0.1, gt=0, le=60,
                                          description="sampling while returning and resting [s]")
    damage_fraction: float = Field(0.0, ge=0, le=1, description=(
        "active capacity a sarcomere loses per contraction in which it passes damage_sl_um "
        "[fraction of what it has left] (M-22; 0 = no damage)"))
    damage_sl_um: float | None = Field(None, gt=1.0, lt=8.0, description=(
        "SL beyond which a sarcomere counts as overstretched [um]; default the end of "
        "thick-thin filament overlap, the parameter lt_zero_long_um (M-22)"))

    @model_validator(mode="after")
    def _check(self):
        _check_activation_length(self)
        if self.sl_activation_um * (1 + self.strain) >= 6.0:
            raise ValueError(
                f"sl_activation_um x (1 + strain) = {self.sl_activation_um * (1 + self.strain):.3g} um: "
                "the stretched fiber must stay below a mean SL of 6 um")
        return self

    def overstretch_sl_um(self, lt_zero_long_um: float) -> float:
        """The SL past which a sarcomere is overstretched (``damage_sl_um`` or the overlap end)."""
        return self.damage_sl_um if self.damage_sl_um is not None else lt_zero_long_um


Protocol = Annotated[PassiveStretch | FixedEnd | Eccentric, Field(discriminator="kind")]
PROTOCOL_CLASSES = (PassiveStretch, FixedEnd, Eccentric)
_ADAPTER = TypeAdapter(Protocol)


def protocol_from_dict(data: dict) -> PassiveStretch | FixedEnd | Eccentric:
    try:
        return _ADAPTER.validate_python(data)
    except ValidationError as exc:
        raise ParameterError.from_pydantic(exc, "protocol") from None


@dataclass
class Phase:
    name: str                          # "stretch" | "activation" | an eccentric phase name
    duration_s: float
    grip_velocity_um_per_s: tuple[float, float]
    # what the stimulation does at the phase start: "start" (Eq 9 from here), "end" (relaxes
    # from here, M-21), "off" (none: a relaxed fiber) or "keep" (as in the previous phase)
    stimulation: str
    sample_times_s: np.ndarray         # relative to the phase start, last = duration
    stagger_at: np.ndarray = field(default=None)  # bool per sample: record stagger per Z-disk
    trace_at: np.ndarray = field(default=None)    # bool per sample: record every SL of a row
    contraction: int = 0               # 1..n within an eccentric protocol, else 0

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
    return Phase("stretch", duration, (-speed / 2, speed / 2), "off", times)


def _timed(name: str, duration: float, velocity: float, stimulation: str, interval: float,
           contraction: int) -> Phase:
    """A phase sampled every ``interval`` (and at its end), stagger and SL trace at its end."""
    n = max(1, int(np.ceil(duration / interval - 1e-9)))
    times = np.minimum(np.arange(1, n + 1) * interval, duration)
    times[-1] = duration
    ends = np.zeros(n, bool)
    ends[-1] = True
    return Phase(name, duration, (-velocity / 2, velocity / 2), stimulation, times, ends,
                 ends.copy(), contraction)


def _eccentric_phases(protocol: Eccentric, n_sarcomeres: int) -> list[Phase]:
    length0 = n_sarcomeres * protocol.sl_activation_um  # grip travel neglects tendon strain
    speed = protocol.speed_L_per_s * length0            # um/s, both grips together
    stretch_s = protocol.strain / protocol.speed_L_per_s
    dt, dt_rest = protocol.sample_interval_s, protocol.rest_sample_interval_s
    # the fiber rests before the first contraction too, so that every contraction starts from
    # a relaxed fiber, not the first from the viscous state the initial stretch leaves
    out = [_timed("rest", protocol.rest_s, 0.0, "off", dt_rest, 0)] if protocol.rest_s > 0 else []
    for k in range(1, protocol.n_contractions + 1):
        out.append(_timed("isometric", protocol.isometric_s, 0.0, "start", dt, k))
        out.append(_timed("lengthening", stretch_s, speed, "keep", dt, k))
        if protocol.hold_s > 0:
            out.append(_timed("hold", protocol.hold_s, 0.0, "keep", dt, k))
        out.append(_timed("relax", protocol.relax_s, 0.0, "end", dt, k))
        out.append(_timed("return", stretch_s, -speed, "off", min(dt_rest, stretch_s), k))
        if protocol.rest_s > 0 and k < protocol.n_contractions:
            out.append(_timed("rest", protocol.rest_s, 0.0, "off", dt_rest, k))
    return out


# Beyond these a protocol describes no experiment (an isolated fiber lives hours, not days) or
# asks for more samples than any figure reads; refused before any work (model reference P-4).
MAX_DURATION_S = 86_400.0
MAX_SAMPLES = 50_000  # 20 x the most any study asks for (10 eccentric contractions: ~2,500)
_TIMING_FIELDS = {
    "passive": "grip_speed_mm_per_s, stretch_sample_strain",
    "fixed-end": "grip_speed_mm_per_s, stretch_sample_strain, activation_duration_s, "
                 "sample_interval_s",
    "eccentric": "grip_speed_mm_per_s, stretch_sample_strain, n_contractions, speed_L_per_s, "
                 "the phase durations, sample_interval_s, rest_sample_interval_s",
}


def _check_size(protocol, n_sarcomeres: int, sl_from: float) -> None:
    """Refuse a protocol longer than a day or sampled more than MAX_SAMPLES times, before its
    sample times are made (a 1e-12 s interval would ask for 1e12 of them)."""
    speed = protocol.grip_speed_mm_per_s * 1e3
    sl_to = protocol.sl_end_um if isinstance(protocol, PassiveStretch) else protocol.sl_activation_um
    duration = n_sarcomeres * max(sl_to - sl_from, 0.0) / speed
    samples = max(sl_to - sl_from, 0.0) / sl_from / protocol.stretch_sample_strain
    if isinstance(protocol, FixedEnd):
        duration += protocol.activation_duration_s
        samples += protocol.activation_duration_s / protocol.sample_interval_s
    elif isinstance(protocol, Eccentric):
        stretch = protocol.strain / protocol.speed_L_per_s
        active = protocol.isometric_s + stretch + protocol.hold_s + protocol.relax_s
        resting = stretch + protocol.rest_s
        duration += protocol.n_contractions * (active + resting) + protocol.rest_s
        samples += protocol.n_contractions * (active / protocol.sample_interval_s
                                              + resting / protocol.rest_sample_interval_s)
    what = f"protocol {protocol.kind} ({_TIMING_FIELDS[protocol.kind]})"
    if duration > MAX_DURATION_S:
        raise ParameterError(f"{what}: lasts {duration:.3g} s on {n_sarcomeres} sarcomeres, more "
                             f"than a day ({MAX_DURATION_S:g} s): no experiment on an isolated "
                             "fiber lasts that long")
    if samples > MAX_SAMPLES:
        raise ParameterError(f"{what}: asks for {samples:.3g} samples, more than "
                             f"{MAX_SAMPLES:,}: sample less often")


def phases(protocol: PassiveStretch | FixedEnd | Eccentric, n_sarcomeres: int,
           mean_sl0_um: float) -> list[Phase]:
    """The phases of ``protocol`` for a fiber whose actual initial mean SL is ``mean_sl0_um``.

    Targets are mean SLs; the grip travel is N x (target - initial mean SL), which neglects
    tendon strain (< 0.1 % of the fiber length for these loads). Raises
    :class:`~fiber.ParameterError` for a protocol longer than a day or sampled more than
    :data:`MAX_SAMPLES` times.
    """
    _check_size(protocol, n_sarcomeres, mean_sl0_um)
    if isinstance(protocol, PassiveStretch):
        return [_stretch_phase(mean_sl0_um, protocol.sl_end_um, n_sarcomeres, protocol)]
    out = []
    if protocol.sl_activation_um > mean_sl0_um:
        out.append(_stretch_phase(mean_sl0_um, protocol.sl_activation_um, n_sarcomeres, protocol))
    if isinstance(protocol, Eccentric):
        return out + _eccentric_phases(protocol, n_sarcomeres)
    dur = protocol.activation_duration_s
    n = max(1, int(round(dur / protocol.sample_interval_s)))
    times = np.linspace(0.0, dur, n + 1)[1:]
    every = max(1, int(round(protocol.stagger_interval_s / protocol.sample_interval_s)))
    stagger_at = np.zeros(n, bool)
    stagger_at[every - 1::every] = True
    stagger_at[-1] = True
    out.append(Phase("activation", dur, (0.0, 0.0), "start", times, stagger_at, np.ones(n, bool)))
    return out

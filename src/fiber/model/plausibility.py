"""Plausibility of inputs and results: legal but implausible values get a warning, not an error.

Validation (:mod:`fiber.model.params`) refuses what the model cannot run. Between that and what a
muscle can be lies a wide band of values that run to a result nobody should trust (a
contractile stress of 1e6 kPa collapses every sarcomere onto the length-tension bound). These
checks are cheap and run with every simulation; each finding is a :class:`PlausibilityWarning`
and a line in the result's ``summary["warnings"]``.
"""

from __future__ import annotations

import warnings

import numpy as np
import pandas as pd

from fiber.model.parameter_sets.meyer2010 import PLAUSIBLE_RANGES
from fiber.model.params import Params

# A fiber in which this share of sarcomeres ends on the short bound has collapsed as a whole; a
# few end sarcomeres collapsing is a finding of the model (Fig 5), not a fault.
COLLAPSED_SHARE = 0.5
# Beyond overlap, half the sarcomeres popping is what the model predicts for activation far down
# the descending limb (3.6 um, Morgan's popping sarcomeres); nearly all of them is not: with the
# grips held at a mean SL below 3.9 um it needs the tendons to have given way.
OVERSTRETCHED_SHARE = 0.95
# Passive stress below this [kPa] is compression of the whole fiber, not rounding.
NEGATIVE_STRESS_KPA = -1e-3


class PlausibilityWarning(UserWarning):
    """A legal input or a result outside what the model's physics makes plausible."""


def plausible_range(field: str) -> tuple[float, float, str] | None:
    """``(low, high, basis)`` of a parameter, or None where it has none (mesh sizes, choices)."""
    return PLAUSIBLE_RANGES.get(field)


def parameter_warnings(params: Params) -> list[str]:
    """One line per parameter outside its plausible range (P-n, docs/reference/model/)."""
    out = []
    for name, (low, high, basis) in PLAUSIBLE_RANGES.items():
        value = getattr(params, name)
        if not low <= value <= high:
            out.append(f"parameter {name} = {value:g} is outside its plausible range "
                       f"{low:g}-{high:g} ({basis})")
    return out


PASSIVE_PHASES = ("initial", "stretch", "rest")


def result_warnings(time_series: pd.DataFrame, final_sl_um: np.ndarray, params: Params) -> list[str]:
    """Cheap checks of a finished run: compressed passive fiber, sarcomeres piled on a bound."""
    out = []
    # phases of a passive fiber held or pulled: a relaxed fiber pushed back at speed (the
    # eccentric "return") goes briefly slack by its viscosity, which is expected
    passive = time_series[time_series["phase"].isin(PASSIVE_PHASES)]
    if len(passive) and passive["stress_kPa"].min() < NEGATIVE_STRESS_KPA:
        row = passive.loc[passive["stress_kPa"].idxmin()]
        out.append(f"negative passive stress {row.stress_kPa:.3g} kPa at t = {row.t_s:.4g} s: the "
                   "passive fiber is in compression")
    sl = np.asarray(final_sl_um, float)
    for bound, name, side, share in (
            (params.lt_zero_short_um, "lt_zero_short_um", "at or below", COLLAPSED_SHARE),
            (params.lt_zero_long_um, "lt_zero_long_um", "at or beyond", OVERSTRETCHED_SHARE)):
        at = sl <= bound + 1e-2 if side == "at or below" else sl >= bound - 1e-2
        if at.mean() >= share and "activation" in set(time_series["phase"]):
            out.append(f"{at.mean():.0%} of sarcomeres end {side} the length-tension bound "
                       f"{name} = {bound:g} um: the fiber as a whole left the filament overlap")
    return out


def warn(messages: list[str]) -> None:
    for m in messages:
        warnings.warn(m, PlausibilityWarning, stacklevel=3)

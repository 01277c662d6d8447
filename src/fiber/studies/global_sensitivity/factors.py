"""The factors of the global study: which constants vary, over which ranges, on which scale.

Every factor is sampled on the unit interval (SALib's problem has bounds [0, 1] for all of
them) and :meth:`Factor.overrides` maps a unit value to :class:`~fiber.Params` fields:

- ``linear`` / ``log``: a value between ``low`` and ``high``, uniform in the value or in its
  logarithm (every range spanning a factor of 4 or more is sampled in the logarithm, so a
  decade counts the same wherever it lies), kept to 6 significant digits;
- ``integer``: a mesh size, the study's own scaled by a factor between ``low`` and ``high``
  and rounded;
- ``width``: Table 1's length-tension widths, scaled by the unit value's factor about their
  midpoints, as the one-at-a-time analysis does (:mod:`fiber.studies.paper.sensitivity`);
- ``choice``: one of ``levels``, the unit interval cut into equal parts (a structural reading
  the paper leaves open).

A *reading* factor (``field`` set, group ``reading``) is a linear or log factor whose value is
a derived reading of ``fiber.studies.paper.validation.CHOICES`` (e.g. the myofibril passive stress at 3 um),
not a constant: :func:`point_overrides` sets the other factors first and then scales ``field``,
to which the reading is proportional, until the reading has the sampled value. Sampling the
readings over their plausible ranges keeps every point plausible as a whole, where sampling the
constants they combine (p, m and lambda of Eq 3) mostly was not (G-1).

Ranges are the plausible ranges P-1 and P-2 (docs/reference/model/; ``meyer2010.PLAUSIBLE_RANGES``)
unless the factor says otherwise; G-1 lists every factor with its reason.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from fiber.model.parameter_sets.meyer2010 import PLAUSIBLE_RANGES
from fiber.model.params import Params
from fiber.studies.paper import validation
from fiber.studies.paper.sensitivity import PROBLEM as TABLE1

SCALES = ("linear", "log", "integer", "width", "choice")
GROUPS = ("table1", "reading", "open", "structural")
READINGS = {c.name: c for c in validation.CHOICES}


@dataclass(frozen=True)
class Factor:
    name: str                       # a Params field, or a Table 1 width (lt_base_width, lt_peak_width)
    scale: str                      # one of SCALES
    low: float = 0.0                # range in the units of the field (a factor of the width for "width")
    high: float = 1.0
    group: str = "open"             # one of GROUPS
    basis: str = ""                 # why this range
    levels: tuple[str, ...] = ()    # "choice" only
    field: str = ""                 # a reading factor: the Params field set to give the reading

    def overrides(self, u: float, base: Params) -> dict[str, Any]:
        """The Params fields this factor sets at unit value ``u`` in [0, 1] (a reading factor:
        ``field`` such that the reading of ``base`` with it is the sampled value)."""
        if not 0.0 <= u <= 1.0:
            raise ValueError(f"factor {self.name}: unit value {u} outside [0, 1]")
        if self.scale == "choice":
            return {self.name: self.levels[min(int(u * len(self.levels)), len(self.levels) - 1)]}
        if self.scale == "log":
            lo, hi = math.log(self.low), math.log(self.high)
            value = math.exp(lo + u * (hi - lo))
        else:
            value = self.low + u * (self.high - self.low)
        if self.scale == "integer":  # a mesh size: the base mesh scaled by the value, rounded
            return {self.name: int(round(getattr(base, self.name) * value))}
        if self.scale == "width":
            fields = next(e.fields for e in TABLE1 if e.name == self.name)
            lo, hi = (float(getattr(base, f)) for f in fields)
            mid, half = 0.5 * (lo + hi), 0.5 * (hi - lo) * value
            return {fields[0]: mid - half, fields[1]: mid + half}
        if self.field:
            now = READINGS[self.name].value(base)
            if not (math.isfinite(now) and now > 0):
                raise ValueError(f"factor {self.name}: the reading of the base set is {now}, "
                                 f"so no {self.field} gives {value:g}")
            # not rounded: the reading is to sit where the sample puts it, bounds included
            return {self.field: getattr(base, self.field) * value / now}
        return {self.name: float(f"{value:.6g}")}

    def unit_of(self, params: Params) -> float:
        """The unit value at which this factor gives ``params``'s value (the inverse of
        :meth:`overrides`, clipped to [0, 1]; a choice sits mid-interval of its level)."""
        if self.scale == "choice":
            k = len(self.levels)
            return (self.levels.index(getattr(params, self.name)) + 0.5) / k
        if self.scale == "width":
            fields = next(e.fields for e in TABLE1 if e.name == self.name)
            lo, hi = (float(getattr(params, f)) for f in fields)
            ref = [float(getattr(Params(), f)) for f in fields]
            value = (hi - lo) / (ref[1] - ref[0])
        elif self.scale == "integer":
            value = 1.0  # the study's own mesh
        elif self.field:
            value = READINGS[self.name].value(params)
        else:
            value = float(getattr(params, self.name))
        if self.scale == "log":
            u = math.log(value / self.low) / math.log(self.high / self.low)
        else:
            u = (value - self.low) / (self.high - self.low)
        return min(max(u, 0.0), 1.0)

    def describe(self) -> str:
        """The range as text, e.g. '0.1-5 (log)' or 'linear / exponential'."""
        if self.scale == "choice":
            return " / ".join(self.levels)
        unit = {"width": " x width", "integer": " x mesh"}.get(self.scale, "")
        via = f", sets `{self.field}`" if self.field else ""
        return f"{self.low:g}-{self.high:g}{unit} ({self.scale}{via})"


def _plausible(name: str, group: str, **kw: Any) -> Factor:
    lo, hi, basis = PLAUSIBLE_RANGES[name]
    scale = "log" if lo > 0 and hi / lo >= 4 else "linear"
    return Factor(name=name, scale=kw.pop("scale", scale), low=kw.pop("low", lo), high=kw.pop("high", hi),
                  group=group, basis=kw.pop("basis", basis), **kw)


# Constants the readings set, or that no longer matter once a reading is fixed: Eq 3's m enters
# only as p exp(-m / lambda), so with the passive stress at 3 um given it changes nothing; the
# desmin diameter enters only through the spring constant (G-1).
SET_BY_READINGS = frozenset({c.field for c in validation.CHOICES}
                            | {"passive_m_um", "desmin_filament_diameter_nm"})
# Constants whose plausible range (P-1, P-2) is its reading's range translated at the default
# m, lambda, SL_max and ECM law, so that the reading, not the constant, decides (G-6); the
# desmin modulus keeps its own range (a material property, the spring also has the spacing).
SUPERSEDED = frozenset({"passive_stress_at_m_kPa", "ecm_stress_at_slmax_kPa"})


def implausibility(params: Params) -> float:
    """Relative distance outside their ranges of the derived readings (``fiber.studies.paper.validation.CHOICES``)
    and of the constants (``fiber.model.plausibility``) no reading supersedes; 0 for a plausible set."""
    bounds = [(c.value(params), c.low, c.high) for c in validation.CHOICES]
    bounds += [(getattr(params, name), lo, hi) for name, (lo, hi, _) in PLAUSIBLE_RANGES.items()
               if name not in SUPERSEDED]
    slack = 1e-9  # a reading solved for at a bound lands on it up to rounding
    return sum(max(0.0, lo * (1 - slack) - v) / (lo or hi) + max(0.0, v - hi * (1 + slack)) / hi
               for v, lo, hi in bounds)


def plausible(params: Params) -> bool:
    """Every derived reading and every constant a reading does not supersede in its range."""
    return implausibility(params) == 0.0


def _catalogue() -> tuple[Factor, ...]:
    out: list[Factor] = []
    for e in TABLE1:
        if e.name in SET_BY_READINGS:
            continue
        if e.kind == "width":
            # Table 1 confidence 4: the base width is the filament lengths (+-10 %); the peak
            # width (bare zone) is less certain, +-50 %
            lo, hi = (0.9, 1.1) if e.name == "lt_base_width" else (0.5, 1.5)
            out.append(Factor(e.name, "width", lo, hi, "table1",
                              f"Table 1 confidence {e.confidence}: x{lo:g}-{hi:g} about the midpoint"))
        elif e.kind == "integer":
            out.append(Factor(e.name, "integer", 0.9, 1.1, "table1",
                              "the model's mesh: Table 1's own +-10 % of the study's mesh"))
        else:
            out.append(_plausible(e.name, "table1"))
    for c in validation.CHOICES:
        scale = "log" if c.high / c.low >= 4 else "linear"
        out.append(Factor(c.name, scale, c.low, c.high, "reading",
                          f"{c.quantity} [{c.unit}]: {c.basis}", field=c.field))
    for name in ("lt_knee_um", "lt_knee_force", "fv_lengthening_slope_ratio", "fv_lengthening_max",
                 "lambda_variation", "ecm_lambda_um", "mesh_depth_um", "tendon_length_um",
                 "activation_time_constant_s", "placement_sd_links"):
        out.append(_plausible(name, "open"))
    out += [
        Factor("ecm_model", "choice", group="structural", levels=("linear", "exponential"),
               basis="M-7: the paper calls the ECM value a modulus but gives no law"),
        Factor("myofibril_section", "choice", group="structural", levels=("slice", "circle"),
               basis="M-17: a 2D slice or a round myofibril"),
        Factor("placement_columns", "choice", group="structural", levels=("natural", "rotated"),
               basis="M-18: how link ids run within an interface in the placement vector"),
    ]
    return tuple(out)


FACTORS: tuple[Factor, ...] = _catalogue()
NAMES: tuple[str, ...] = tuple(f.name for f in FACTORS)
_BY_NAME = {f.name: f for f in FACTORS}


def factor(name: str) -> Factor:
    try:
        return _BY_NAME[name]
    except KeyError:
        raise KeyError(f"unknown factor {name!r}; known: {', '.join(NAMES)}") from None


def select(names: Sequence[str] | str) -> tuple[Factor, ...]:
    """The factors named (in catalogue order), or all of them for ``"all"``."""
    if names == "all":
        return FACTORS
    unknown = [n for n in names if n not in _BY_NAME]
    if unknown:
        raise KeyError(f"unknown factor(s) {', '.join(map(repr, unknown))}; known: {', '.join(NAMES)}")
    return tuple(f for f in FACTORS if f.name in set(names))


def point_overrides(factors: Sequence[Factor], unit_row: Sequence[float], base: Params) -> dict[str, Any]:
    """Params fields of one sample point (unit values aligned with ``factors``): the constants
    first, then each reading on the set they make."""
    out: dict[str, Any] = {}
    pairs = list(zip(factors, unit_row, strict=True))
    for f, u in pairs:
        if not f.field:
            out.update(f.overrides(float(u), base))
    readings = [(f, u) for f, u in pairs if f.field]
    at = base.replace(**out) if readings else base
    for f, u in readings:
        over = f.overrides(float(u), at)
        out.update(over)
        at = at.replace(**over)
    return out

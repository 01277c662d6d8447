"""One-at-a-time sensitivity analysis of Table 1 (Model parameters, Methods).

The problem spec (:data:`PROBLEM`, SALib-like: names, and for each the fields it moves) lists
the paper's 17 parameters with the reference, value, confidence and sensitivity the paper
reports. :func:`perturb` changes one of them by +/- 10 %: plain values are scaled, the two
length-tension widths are scaled about the interval's midpoint, and integers are rounded to
the nearest value distinct from the reference (10 -> 11 / 9, 200 -> 220 / 180).
:func:`analyze` turns fixed-end forces of perturbed and baseline runs (same seeds, i.e.
common random numbers) into the percent change of fixed-end force per parameter.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd

from fiber.model.params import Params

DIRECTIONS = ("plus", "minus")


@dataclass(frozen=True)
class Entry:
    name: str                 # identifier used in configs and paths
    label: str                # the paper's wording
    fields: tuple[str, ...]   # Params fields it moves (two for an interval width)
    kind: str                 # "scale" | "width" | "integer"
    reference: str
    value: str
    confidence: int
    paper_sensitivity_percent: float


PROBLEM: tuple[Entry, ...] = (
    Entry("myofibril_spacing_nm", "Myofibril spacing", ("myofibril_spacing_nm",), "scale", "(30)", "19 nm", 3, 0.0),
    Entry("myofibril_diameter_um", "Myofibril diameter", ("myofibril_diameter_um",), "scale", "(6,31)", "0.6 um", 4, 8.1),
    Entry("max_contractile_stress_kPa", "Maximum contractile stress (of a sarcomere)",
          ("max_contractile_stress_kPa",), "scale", "(15,32)", "368 kPa", 4, 8.1),
    Entry("sl_range_um", "Sarcomere length range (end to center)", ("sl_range_um",), "scale", "(9,19)", "0.2 um", 3, 0.3),
    Entry("n_sarcomeres", "Number of sarcomeres in series", ("n_sarcomeres",), "integer", "(15,33)", "200", 2, 0.6),
    Entry("n_myofibrils", "Number of myofibrils in parallel", ("n_myofibrils",), "integer", "(6,15)", "10", 2, 7.7),
    Entry("passive_m_um", "Passive tension exponential constant (m)", ("passive_m_um",), "scale", "(6,9)", "5.5 um", 2, 0.3),
    Entry("passive_lambda_um", "Passive tension exponential constant (lambda)", ("passive_lambda_um",), "scale",
          "(6,9)", "0.5", 2, 0.2),
    Entry("lt_base_width", "Length-tension curve (base width)", ("lt_zero_short_um", "lt_zero_long_um"), "width",
          "(15)", "1.27-3.9 um", 4, 4.3),
    Entry("lt_peak_width", "Length-tension curve (peak width)", ("lt_plateau_start_um", "lt_plateau_end_um"),
          "width", "(15)", "2.1-2.45 um", 4, 0.0),
    Entry("desmin_modulus_MPa", "Desmin elastic modulus", ("desmin_modulus_MPa",), "scale", "", "3.7 MPa", 2, 0.2),
    Entry("passive_viscosity_kPa_s", "Passive viscosity coefficient", ("passive_viscosity_kPa_s",), "scale", "(18)",
          "0.8 kN-s/m^2", 2, 1.0),
    Entry("hill_a_over_p0", "Hill coefficients (a/P0, b/Vmax)", ("hill_a_over_p0",), "scale", "(15)", "0.2", 3, 0.9),
    Entry("vmax_L_per_s", "Maximum velocity in shortening", ("vmax_L_per_s",), "scale", "(15,34)", "4 L/s", 3, 1.0),
    Entry("ecm_stress_at_slmax_kPa", "ECM passive stress at SLmax", ("ecm_stress_at_slmax_kPa",), "scale", "(25-27)",
          "743 kPa", 1, 1.9),
    Entry("endomysium_thickness_um", "Endomysium thickness", ("endomysium_thickness_um",), "scale", "(25,27)",
          "0.1 um", 3, 1.9),
    Entry("tendon_modulus_MPa", "Tendon elastic modulus", ("tendon_modulus_MPa",), "scale", "(35,36)", "500 MPa", 3, 0.0),
)
NAMES: tuple[str, ...] = tuple(e.name for e in PROBLEM)
_BY_NAME = {e.name: e for e in PROBLEM}


def entry(name: str) -> Entry:
    try:
        return _BY_NAME[name]
    except KeyError:
        raise KeyError(f"unknown sensitivity parameter {name!r}; known: {', '.join(NAMES)}") from None


def problem() -> dict[str, Any]:
    """The SALib-style problem dictionary: ``num_vars``, ``names``, ``fields``."""
    return {"num_vars": len(PROBLEM), "names": list(NAMES), "fields": [list(e.fields) for e in PROBLEM]}


def _sign(direction: str | int) -> int:
    if direction in ("plus", "+", 1, "+1"):
        return 1
    if direction in ("minus", "-", -1, "-1"):
        return -1
    raise ValueError(f"direction must be 'plus' or 'minus' (got {direction!r})")


def perturbation(params: Params, name: str, direction: str | int, change: float = 0.1) -> dict[str, Any]:
    """The field values of ``params`` after changing Table 1 parameter ``name`` by ``change``."""
    e, sign = entry(name), _sign(direction)
    if not 0 < change < 1:
        raise ValueError(f"change must be in (0, 1) (got {change})")
    factor = 1.0 + sign * change
    if e.kind == "width":
        lo, hi = (float(getattr(params, f)) for f in e.fields)
        mid, half = 0.5 * (lo + hi), 0.5 * (hi - lo) * factor
        return {e.fields[0]: mid - half, e.fields[1]: mid + half}
    (field,) = e.fields
    value = getattr(params, field)
    if e.kind == "integer":
        new = int(round(value * factor))
        if new == value:
            new = value + sign
        return {field: new}
    return {field: float(value) * factor}


def perturb(params: Params, name: str, direction: str | int, change: float = 0.1) -> Params:
    """A copy of ``params`` with Table 1 parameter ``name`` changed by +/- ``change``."""
    return params.replace(**perturbation(params, name, direction, change))


def analyze(table: pd.DataFrame, value: str = "fixed_end_force_nN") -> pd.DataFrame:
    """Percent change of ``value`` per parameter and direction, paired by seed.

    ``table`` has one row per run with columns ``parameter`` (``"baseline"`` for the
    unperturbed runs), ``direction``, ``seed`` and ``value``. For each perturbed run the
    change is 100 (F - F_base) / F_base against the baseline of the same seed; the
    sensitivity of a parameter is the mean absolute change over both directions (the
    Methods: "relative change in force production resulting from a 10% parameter change").
    """
    base = table[table["parameter"] == "baseline"].set_index("seed")[value]
    if base.empty:
        raise ValueError("analyze: no baseline rows (parameter == 'baseline')")
    pert = table[table["parameter"] != "baseline"].copy()
    missing = sorted(set(pert["seed"]) - set(base.index))
    if missing:
        raise ValueError(f"analyze: no baseline for seeds {missing}")
    pert["change_percent"] = 100.0 * (pert[value] / pert["seed"].map(base).to_numpy() - 1.0)
    rows = []
    for name, group in pert.groupby("parameter", sort=False):
        row: dict[str, Any] = {"parameter": name, "n_seeds": int(group["seed"].nunique())}
        for d in DIRECTIONS:
            g = group[group["direction"] == d]["change_percent"]
            row[f"change_{d}_percent"] = float(g.mean()) if len(g) else math.nan
            row[f"change_{d}_sd_percent"] = float(g.std(ddof=1)) if len(g) > 1 else math.nan
        row["sensitivity_percent"] = float(np.nanmean(
            [abs(row["change_plus_percent"]), abs(row["change_minus_percent"])]))
        rows.append(row)
    out = pd.DataFrame(rows)
    order = {n: i for i, n in enumerate(NAMES)}
    return out.sort_values("parameter", key=lambda s: s.map(order)).reset_index(drop=True)


def table1(analysis: pd.DataFrame) -> pd.DataFrame:
    """The paper's Table 1 with this model's sensitivity next to the paper's."""
    ours = analysis.set_index("parameter")
    rows = []
    for e in PROBLEM:
        if e.name not in ours.index:
            continue
        r = ours.loc[e.name]
        rows.append({
            "parameter": e.name, "description": e.label, "reference": e.reference, "value": e.value,
            "confidence": e.confidence, "paper_sensitivity_percent": e.paper_sensitivity_percent,
            "sensitivity_percent": r["sensitivity_percent"],
            "change_plus_percent": r["change_plus_percent"],
            "change_minus_percent": r["change_minus_percent"], "n_seeds": int(r["n_seeds"]),
        })
    return pd.DataFrame(rows)


def to_markdown(table: pd.DataFrame) -> str:
    """Table 1 as a Markdown table (bold where confidence <= 2 and sensitivity > 4 %, as the paper)."""
    head = ["Parameter", "Reference", "Value", "Confidence", "Sensitivity (paper) [%]",
            "Sensitivity (this model) [%]", "+10 % [%]", "-10 % [%]"]
    lines = ["| " + " | ".join(head) + " |", "|" + "|".join(["---"] * 3 + ["---:"] * 5) + "|"]
    for r in table.itertuples(index=False):
        ours = f"{r.sensitivity_percent:.1f}"
        if r.confidence <= 2 and r.sensitivity_percent > 4:
            ours = f"**{ours}**"
        lines.append("| " + " | ".join([
            r.description, r.reference, r.value, str(r.confidence), f"{r.paper_sensitivity_percent:.1f}",
            ours, f"{r.change_plus_percent:+.2f}", f"{r.change_minus_percent:+.2f}"]) + " |")
    n = int(table["n_seeds"].min()) if len(table) else 0
    lines.append("")
    lines.append(f"Percent change of fixed-end force for a 10 % parameter change (mean over {n} "
                 "seeds paired with the unperturbed wild type; sensitivity = mean of |+10 %| and |-10 %|).")
    return "\n".join(lines) + "\n"

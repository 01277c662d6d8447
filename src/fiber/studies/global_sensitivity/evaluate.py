"""One sample point of the global study: its runs, its outputs and its finding verdicts.

A point is a parameter set. :func:`evaluate_point` runs, for every seed, the conditions the
findings need (passive stretch and fixed-end of wild type and null, the partial-desmin
conditions of Fig 7 that findings 2-4 compare and exactly the ECM-interface links of
finding 12), reduces them with :mod:`fiber.studies.paper.aggregate` and judges them with
:func:`fiber.studies.paper.validation.findings`, so a point's verdicts are computed exactly as
``results/validation.md`` computes them. The outputs (:data:`OUTPUTS`) are scalars per point.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import pandas as pd

from fiber.errors import ParameterError, SimulationError
from fiber.model.constitutive import ecm_modulus_MPa
from fiber.model.params import Params
from fiber.model.protocols import FixedEnd, PassiveStretch
from fiber.studies.global_sensitivity.factors import plausible
from fiber.studies.paper import aggregate, validation
from fiber.studies.paper.design import ecm_interface_fraction
from fiber.studies.specs import RunSpec, run_one

# (fraction, placement) of the partial-desmin conditions the findings compare
PARTIAL = ((0.01, "ecm"), (0.01, "random"), (0.01, "central"),
           (0.5, "ecm"), (0.5, "random"), (0.5, "central"),
           (0.9, "ecm"), (0.9, "random"), (0.9, "central"))

# name -> description with units
OUTPUTS: dict[str, str] = {
    "wt_stress_kPa": "wild-type fixed-end stress [kPa]",
    "deficit_percent": "desmin-null fixed-end stress deficit, 1 - s_null/s_wt [%]",
    "deficit_total_percent": "the same deficit of the total grip force [%]",
    "att_ecm_1": "attenuation of the deficit by 1 % desmin at the ECM [%]",
    "att_random_1": "attenuation by 1 % random desmin [%]",
    "att_central_1": "attenuation by 1 % central desmin [%]",
    "att_ecm_50": "attenuation by 50 % desmin at the ECM [%]",
    "att_random_50": "attenuation by 50 % random desmin [%]",
    "att_central_50": "attenuation by 50 % central desmin [%]",
    "att_ecm_90": "attenuation by 90 % desmin at the ECM [%]",
    "att_random_90": "attenuation by 90 % random desmin [%]",
    "att_central_90": "attenuation by 90 % central desmin [%]",
    "att_interfaces": "attenuation by exactly the ECM-interface links [%]",
    "passive_stagger_wt_um": "wild-type mean Z-disk stagger at the end of the passive stretch [um]",
    "passive_stagger_null_um": "desmin-null mean stagger at the end of the passive stretch [um]",
    "fixed_end_stagger_wt_um": "wild-type mean stagger at the end of activation [um]",
    "fixed_end_stagger_null_um": "desmin-null mean stagger at the end of activation [um]",
    "passive_sl_cv_percent": "SL coefficient of variation at the end of the passive stretch [%]",
    "wt_overstretched_percent": "wild-type sarcomeres beyond filament overlap (SL > lt_zero_long_um) "
                                "at the end of the fixed-end activation [%]: how far the set pops",
    "ecm_modulus_at_activation_MPa": "ECM tangent modulus at the activation SL [MPa] (M-7)",
    "plausible": "1 if every calibrated reading (fiber.studies.paper.validation.CHOICES) and every constant a "
                 "reading does not supersede is in its plausible range "
                 "(fiber.studies.global_sensitivity.factors.plausible), else 0",
    "n_pass": "findings passed (myofibril-force definition, of those a point can judge)",
}

# the findings a point can judge (Table 1, length-tension and mesh need other designs)
FINDINGS = ("1", "2", "3", "4", "12", "5a", "5b", "5c", "6a", "6b", "7a", "7b", "8")
FORCE_TAG = " [myofibril force]"


@dataclass
class PointResult:
    """Everything one point produced; ``error`` is set (and outputs NaN) if a run failed."""

    outputs: dict[str, float]
    verdicts: dict[str, bool | None]   # finding id -> pass / fail / None (not judged)
    runs: pd.DataFrame                 # one row per run: condition, seed, summary scalars
    findings: pd.DataFrame             # the validation rows of the point
    wall_s: float
    error: str | None = None
    meta: dict[str, Any] = field(default_factory=dict)


def point_specs(overrides: dict[str, Any], seeds: Sequence[int], fixed_end: FixedEnd,
                passive: PassiveStretch, integrator: str = "default") -> list[RunSpec]:
    """The runs of one point, labelled for :func:`fiber.studies.paper.aggregate.reduce_run`."""
    params = Params.create(**overrides)
    interfaces = float(ecm_interface_fraction(params.n_myofibrils))
    conditions = [(passive, 1.0, "random", "passive"), (passive, 0.0, "random", "passive"),
                  (fixed_end, 1.0, "random", "fixed-end"), (fixed_end, 0.0, "random", "fixed-end")]
    conditions += [(fixed_end, f, pl, "desmin") for f, pl in PARTIAL]
    conditions.append((fixed_end, interfaces, "nearest_ecm", "desmin"))
    return [RunSpec.create(protocol=proto, desmin=str(f), placement=pl, seed=s, params=params,
                           integrator=integrator, labels={"study": study})
            for s in seeds for proto, f, pl, study in conditions]


def _readings(params: Params) -> dict[str, float]:
    """The ECM modulus at the activation SL and whether the set is plausible as a whole
    (constants in range are not enough: e.g. a stiff exponential ECM far beyond its SL_max)."""
    modulus = ecm_modulus_MPa(validation.ACTIVATION_SL_UM, params)
    return {"ecm_modulus_at_activation_MPa": float(modulus), "plausible": float(plausible(params))}


def _outputs(tables: dict[str, pd.DataFrame], report: pd.DataFrame) -> dict[str, float]:
    out = dict.fromkeys(OUTPUTS, math.nan)
    stress = tables["fixed_end_stress"]
    for force, col in validation.STRESS_COLUMNS.items():
        fe = stress[stress["study"] == "fixed-end"]
        wt = fe.loc[fe["condition"] == "wt", col].mean()
        null = fe.loc[fe["condition"] == "null", col].mean()
        key = "deficit_percent" if force == "myofibril" else "deficit_total_percent"
        out[key] = 100 * (1 - null / wt)
        if force == "myofibril":
            out["wt_stress_kPa"] = wt
    summ = aggregate.desmin_summary(stress, value=validation.STRESS_COLUMNS["myofibril"])
    for r in summ.itertuples():
        if not 0 < r.desmin_fraction < 1:
            continue
        key = ("att_interfaces" if r.placement == "nearest_ecm"
               else f"att_{r.placement}_{round(100 * r.desmin_fraction)}")
        if key in out:
            out[key] = 100 * r.attenuation
    runs = tables["runs"]
    for study, name in (("passive", "passive"), ("fixed-end", "fixed_end")):
        part = runs[runs["study"] == study]
        for cond in ("wt", "null"):
            out[f"{name}_stagger_{cond}_um"] = part.loc[part["condition"] == cond, "final_mean_stagger_um"].mean()
    out["passive_sl_cv_percent"] = 100 * runs.loc[runs["study"] == "passive", "final_sl_cv"].mean()
    out["n_pass"] = float(sum(v is True for v in _verdicts(report).values()))
    return {k: float(v) for k, v in out.items()}


def _verdicts(report: pd.DataFrame) -> dict[str, bool | None]:
    by_id = dict(zip(report["id"], report["verdict"]))
    out: dict[str, bool | None] = {}
    for fid in FINDINGS:
        v = by_id.get(fid + FORCE_TAG, by_id.get(fid))
        out[fid] = None if v in (None, "not run") else v == "pass"
    return out


def evaluate_point(overrides: dict[str, Any], seeds: Sequence[int], fixed_end: FixedEnd,
                   passive: PassiveStretch, integrator: str = "default", progress=None) -> PointResult:
    """Run one point's simulations and judge them (a failed run gives NaN outputs and ``error``)."""
    t0 = time.perf_counter()
    params = Params.create(**overrides)
    specs = point_specs(overrides, seeds, fixed_end, passive, integrator)
    reduced, rows, popped = [], [], []
    try:
        for spec in specs:
            result = run_one(spec)
            if spec.labels.get("study") == "fixed-end" and spec.desmin_fraction == 1.0:
                sl = result.sarcomeres["sl_final_um"].to_numpy()
                popped.append(100.0 * float((sl > params.lt_zero_long_um).mean()))
            reduced.append(aggregate.reduce_run(spec.labels, result))
            rows.append(reduced[-1]["run"])
            if progress is not None:
                progress()
    except (SimulationError, ParameterError) as exc:
        failed = (f"{spec.protocol['kind']} run, desmin {spec.desmin_fraction:g} {spec.placement}, "
                  f"seed {spec.seed}")
        outputs = {**dict.fromkeys(OUTPUTS, math.nan), **_readings(params)}
        return PointResult(outputs=outputs, verdicts=dict.fromkeys(FINDINGS),
                           runs=pd.DataFrame(rows, columns=list(aggregate.RUN_COLUMNS)),
                           findings=pd.DataFrame(), wall_s=time.perf_counter() - t0,
                           error=f"{failed}: {exc}")
    aggregate.check_same_code(reduced)
    tables = aggregate.tables(reduced)
    report = validation.findings(tables)
    outputs = {**_outputs(tables, report), **_readings(params),
               "wt_overstretched_percent": sum(popped) / len(popped) if popped else math.nan}
    return PointResult(outputs={k: outputs[k] for k in OUTPUTS}, verdicts=_verdicts(report),
                       runs=pd.DataFrame(rows, columns=list(aggregate.RUN_COLUMNS)), findings=report,
                       wall_s=time.perf_counter() - t0,
                       meta={"code": reduced[0]["source_fingerprint"]})


def verdict_columns(verdicts: dict[str, bool | None]) -> dict[str, float]:
    """Verdicts as numbers for a table: 1 pass, 0 fail, NaN not judged."""
    return {f"pass_{k}": (math.nan if v is None else float(v)) for k, v in verdicts.items()}


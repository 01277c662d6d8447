"""Calibration study: the desmin-null fixed-end stress deficit as a function of the open constants.

The paper's headline (null ~20 % below wild type) depends on constants it leaves open
(docs/reference/model/). This module sweeps each of them one at a time over its literature-plausible
range (and any pair on a grid), runs wild type and null of the same seeds at each point and
reports the deficit ``1 - s_null / s_wt`` under both stress definitions (myofibril tendon
force and total grip force, M-13). ``python -m fiber.studies.paper.calibration --out DIR`` writes
``calibration.csv``, ``calibration_summary.csv`` and ``calibration.png``; ``--config
config/config.yaml`` sweeps around the workflow's own design (fiber.studies.paper.design).
"""

from __future__ import annotations

import argparse
import itertools
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from fiber.io import save_figure, write_csv
from fiber.model.constitutive import ecm_modulus_MPa
from fiber.model.params import Params
from fiber.model.protocols import FixedEnd
from fiber.studies.paper.design import Design
from fiber.studies.specs import RunSpec, run_one


@dataclass(frozen=True)
class OpenConstant:
    field: str
    values: tuple[float | str, ...]
    label: str
    basis: str  # why this range (its model-reference entry and source)
    axis: Callable[[float], float] | None = None  # plotted quantity (e.g. the modulus a value implies)
    log: bool = False  # log-scaled x axis


def _ecm_modulus_for_sl_max(sl_max_um: float) -> float:
    """ECM modulus at the activation SL of the default law anchored at ``sl_max_um`` (M-7)."""
    return ecm_modulus_MPa(FixedEnd().sl_activation_um, Params.create(ecm_sl_max_um=sl_max_um))


# Plausible ranges (M-n; sources there), around the default set.
OPEN_CONSTANTS: tuple[OpenConstant, ...] = (
    OpenConstant("ecm_sl_max_um", (2.3, 2.45, 2.7, 3.0, 3.9, 5.0), "ECM modulus [MPa] (Hookean)",
                 "M-7: 743 kPa reached at SL_max, i.e. E = 16-0.6 MPa; literature 1-20 MPa",
                 axis=_ecm_modulus_for_sl_max, log=True),
    OpenConstant("ecm_model", ("exponential", "linear"), "ECM law (743 kPa at 2.45 um)", "M-7"),
    OpenConstant("myofibril_section", ("circle", "slice"), "myofibril section", "M-17"),
    OpenConstant("se_extension_at_p0_um", (0.005, 0.01, 0.02, 0.05), "SE extension at P0 [um]",
                 "M-4: cross-bridge only (5 nm) to a Hill-type lumped SE (2 % SL)"),
    OpenConstant("tendon_length_um", (2.0, 10.0, 30.0, 100.0), "tendon length [um]", "M-9", log=True),
    OpenConstant("desmin_modulus_MPa", (3.7, 10.0, 15.0), "desmin modulus [MPa]",
                 "Table 1 (3.7) to Kreplak et al. 2008 (10-15)"),
    OpenConstant("desmin_filament_diameter_nm", (8.0, 10.0, 12.0), "desmin diameter [nm]", "M-10"),
    OpenConstant("passive_stress_at_m_kPa", (370.0, 740.0, 1480.0), "passive scale p [kPa]", "M-5: 1x-4x"),
    OpenConstant("fv_lengthening_max", (1.5, 1.8), "eccentric max [P0]", "M-2: 1.5-1.8 P0"),
)


def specs(constants: Sequence[OpenConstant] = OPEN_CONSTANTS, seeds: Sequence[int] = (1, 2),
          base: dict | None = None, grid: tuple[str, str] | None = None,
          protocol: dict | None = None, design: Design | None = None) -> list[RunSpec]:
    """Wild-type and null runs at every point of a one-at-a-time sweep (or a 2-field grid).

    With a ``design`` (:class:`fiber.studies.paper.design.Design`, e.g. the pipeline's config) the sweep is
    around its parameter set, fixed-end protocol and integrator; ``base`` and ``protocol``
    then override those.
    """
    integrator = "default"
    if design is not None:
        base = {**design.base.model_dump(), **(base or {})}
        protocol = protocol or design.fixed_end.model_dump()
        integrator = design.integrator
    base = dict(base or {})
    protocol = protocol or {"kind": "fixed-end"}
    by_field = {c.field: c for c in constants}
    if grid:
        points = [dict(zip(grid, vals)) for vals in
                  itertools.product(by_field[grid[0]].values, by_field[grid[1]].values)]
    else:
        points = [{c.field: v} for c in constants for v in c.values]
    out = []
    for i, point in enumerate(points):
        for desmin, seed in itertools.product(("wt", "null"), seeds):
            labels = {"point": i, "desmin": desmin, **{f"set_{k}": v for k, v in point.items()}}
            out.append(RunSpec.create(protocol=protocol, desmin=desmin, seed=seed,
                                      params={**base, **point}, labels=labels, minimal=False,
                                      integrator=integrator))
    return out


def _summarise(spec: RunSpec) -> dict:
    s = run_one(spec).summary
    return {**spec.labels, "seed": spec.seed,
            **{k: s[k] for k in ("fixed_end_stress_myofibril_kPa", "fixed_end_stress_total_kPa",
                                 "final_mean_stagger_um")}}


def run(spec_list: list[RunSpec], n_jobs: int = -1) -> pd.DataFrame:
    """One row per run: the labels of its sweep point, seed and fixed-end stresses."""
    from joblib import Parallel, delayed
    return pd.DataFrame(Parallel(n_jobs=n_jobs)(delayed(_summarise)(s) for s in spec_list))


def deficits(runs: pd.DataFrame) -> pd.DataFrame:
    """Per sweep point: mean and SD over seeds of the null deficit, both stress definitions."""
    keys = [c for c in runs.columns if c.startswith("set_")]
    wide = runs.pivot_table(index=["point", "seed"], columns="desmin",
                            values=["fixed_end_stress_myofibril_kPa", "fixed_end_stress_total_kPa",
                                    "final_mean_stagger_um"])
    rows = []
    for point, df in wide.groupby(level="point"):
        row = {"point": point}
        first = runs[runs.point == point].iloc[0]
        row.update({k: first[k] for k in keys})
        for force in ("myofibril", "total"):
            col = f"fixed_end_stress_{force}_kPa"
            d = 100 * (1 - df[(col, "null")] / df[(col, "wt")])
            row[f"deficit_{force}_percent"] = d.mean()
            row[f"deficit_{force}_sd"] = d.std(ddof=1) if len(d) > 1 else float("nan")
            row[f"wt_{force}_kPa"] = df[(col, "wt")].mean()
        row["stagger_ratio_null_wt"] = (df[("final_mean_stagger_um", "null")]
                                        / df[("final_mean_stagger_um", "wt")]).mean()
        rows.append(row)
    return pd.DataFrame(rows)


def plot(summary: pd.DataFrame, path: Path, constants: Sequence[OpenConstant] = OPEN_CONSTANTS) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    n = len(constants)
    cols = 3
    fig, axes = plt.subplots((n + cols - 1) // cols, cols, figsize=(10, 2.6 * ((n + cols - 1) // cols)),
                             sharey=True, squeeze=False)
    for ax, c in zip(axes.flat, constants):
        col = f"set_{c.field}"
        part = summary[summary[col].notna()].sort_values(col) if col in summary else summary.iloc[0:0]
        x = part[col].map(c.axis) if c.axis else part[col]
        for force, style in (("myofibril", "o-"), ("total", "s--")):
            ax.errorbar(x, part[f"deficit_{force}_percent"], yerr=part[f"deficit_{force}_sd"],
                        fmt=style, ms=4, capsize=2, label=f"{force} force")
        if c.log:
            ax.set_xscale("log")
        ax.axhspan(10, 30, color="0.9", zorder=0)
        ax.set_xlabel(c.label)
        ax.set_ylabel("null deficit [%]")
    for ax in axes.flat[n:]:
        ax.set_visible(False)
    axes.flat[0].legend(fontsize=7)
    fig.suptitle("Desmin-null fixed-end stress deficit vs open constants (grey: paper's 10-30 %)", fontsize=9)
    fig.tight_layout()
    save_figure(fig, [path], dpi=150)


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="results/calibration")
    ap.add_argument("--seeds", type=int, default=2)
    ap.add_argument("--jobs", type=int, default=-1)
    ap.add_argument("--myofibrils", type=int)
    ap.add_argument("--sarcomeres", type=int)
    ap.add_argument("--grid", nargs=2, metavar="FIELD", help="sweep two constants on a grid")
    ap.add_argument("--config", help="sweep around this workflow config's parameter set and "
                                     "fixed-end protocol (e.g. config/config.yaml)")
    args = ap.parse_args(argv)
    design = Design.from_yaml(args.config) if args.config else None
    base = {k: v for k, v in (("n_myofibrils", args.myofibrils), ("n_sarcomeres", args.sarcomeres))
            if v is not None}
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    runs = run(specs(seeds=range(1, args.seeds + 1), base=base,
                     grid=tuple(args.grid) if args.grid else None, design=design), n_jobs=args.jobs)
    summary = deficits(runs)
    stem = "calibration_grid" if args.grid else "calibration"
    write_csv(runs, out / f"{stem}.csv")
    write_csv(summary, out / f"{stem}_summary.csv")
    if not args.grid:
        plot(summary, out / f"{stem}.png")
    print(summary.to_string(index=False, float_format=lambda v: f"{v:.3g}"))


if __name__ == "__main__":
    main()

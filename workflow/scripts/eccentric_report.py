"""Figures and results/eccentric.md of the eccentric study (fiber.studies.eccentric.report)."""

import logging
import sys
from pathlib import Path

import pandas as pd

from fiber.studies.eccentric import EccentricStudy, report
from fiber.studies.eccentric.analysis import READINGS, content_series
from fiber.studies.paper.figures import save
from fiber.studies.reduced import with_notice

snakemake = globals()["snakemake"]  # injected by Snakemake's script directive
logging.basicConfig(filename=snakemake.log[0], level=logging.INFO, format="%(asctime)s %(message)s")
sys.stderr = open(snakemake.log[0], "a")

inp, out = snakemake.input, snakemake.output
study = EccentricStudy(snakemake.config)
p = study.protocol
tables = {name: pd.read_parquet(inp[f"{name}_parquet"]) for name in (
    "eccentric_runs", "eccentric_contractions", "eccentric_conditions", "eccentric_tests",
    "eccentric_verdicts", "eccentric_stretch_sl")}
runs, stats = tables["eccentric_runs"], tables["eccentric_conditions"]

save(report.contractions_figure(tables["eccentric_contractions"], p),
     [out.eccentric_contractions_png, out.eccentric_contractions_pdf], dpi=150)
main = runs[(runs.strain == p.strain) & (runs.speed_L_per_s == p.speed_L_per_s)
            & (runs.damage_fraction == p.damage_fraction)]
series, ends = {}, {}
for reading, outcome in READINGS.items():
    series[reading] = content_series(runs, study, outcome)
    wt, null = (main.loc[main.condition == c, outcome] for c in ("wt", "null"))
    ends[reading] = (null.mean(), null.std(ddof=1), wt.mean(), wt.std(ddof=1))
save(report.content_figure(series, ends), [out.eccentric_content_png, out.eccentric_content_pdf], dpi=150)
save(report.grid_figure(stats, p.damage_fraction), [out.eccentric_grid_png, out.eccentric_grid_pdf], dpi=150)
save(report.mechanism_figure(tables["eccentric_stretch_sl"], p.overstretch_sl_um(study.params.lt_zero_long_um)),
     [out.eccentric_mechanism_png, out.eccentric_mechanism_pdf], dpi=150)

root = Path(out.page).parent
figures = {name: Path(out[f"{name}_png"]).relative_to(root).as_posix()
           for name in ("eccentric_contractions", "eccentric_content", "eccentric_grid", "eccentric_mechanism")}
page = report.to_markdown(runs, stats, tables["eccentric_tests"], tables["eccentric_verdicts"], figures, p,
                          mesh=study.tag, seeds=snakemake.params.seeds)
tmp = Path(out.page).with_suffix(".tmp")
tmp.write_text(with_notice(page, snakemake.params.reduced))
tmp.replace(out.page)
logging.info("wrote %s", list(out))

"""Figures and results/eccentric.md of the eccentric study (fiber.studies.eccentric.report)."""

import logging
import sys
from pathlib import Path

import pandas as pd

from fiber.io import save_figure, write_text
from fiber.studies.eccentric import EccentricStudy, report
from fiber.studies.reduced import with_notice

snakemake = globals()["snakemake"]  # injected by Snakemake's script directive
logging.basicConfig(filename=snakemake.log[0], level=logging.INFO, format="%(asctime)s %(message)s")
sys.stderr = open(snakemake.log[0], "a")

inp, out = snakemake.input, snakemake.output
tables = {name: pd.read_parquet(inp[f"{name}_parquet"]) for name in report.TABLES}
root = Path(out.page).parent
links = {name: Path(out[f"{name}_png"]).relative_to(root).as_posix() for name in report.FIGURES}
figures, page = report.build(tables, EccentricStudy(snakemake.config), links, seeds=snakemake.params.seeds)
for name, fig in figures.items():
    save_figure(fig, [out[f"{name}_png"], out[f"{name}_pdf"]], dpi=150)
write_text(out.page, with_notice(page, snakemake.params.reduced))
logging.info("wrote %s", list(out))

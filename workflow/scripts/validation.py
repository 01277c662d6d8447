"""Write results/validation.md and results/tables/validation.csv from the aggregate tables."""

import sys

import pandas as pd

from fiber.io import write_csv, write_text
from fiber.run.result import read_metadata
from fiber.studies.paper import validation
from fiber.studies.reduced import with_notice

snakemake = globals()["snakemake"]  # injected by Snakemake's script directive
sys.stderr = open(snakemake.log[0], "w")

tables = {name: pd.read_parquet(path) for name, path in snakemake.input.items()
          if name != "passive_runs"}
report, page = validation.validate(tables, [read_metadata(p) for p in snakemake.input.passive_runs])
write_csv(report, snakemake.output.table)
write_text(snakemake.output.report, with_notice(page, snakemake.params.reduced))

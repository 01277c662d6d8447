"""Write results/validation.md and results/tables/validation.csv from the aggregate tables."""

import sys
from pathlib import Path

import pandas as pd

from fiber.run.result import read_metadata
from fiber.studies.paper import aggregate, validation
from fiber.studies.reduced import with_notice

snakemake = globals()["snakemake"]  # injected by Snakemake's script directive
sys.stderr = open(snakemake.log[0], "w")

tables = {name: pd.read_parquet(path) for name, path in snakemake.input.items()
          if name != "passive_runs"}
metadata = [read_metadata(p) for p in snakemake.input.passive_runs]
tables["runs"] = pd.DataFrame([aggregate.run_row({}, m) for m in metadata])
report = validation.findings(tables)
report.to_csv(snakemake.output.table, index=False)
params = metadata[0]["params"] if metadata else None
page = validation.to_markdown(report, params=params)
Path(snakemake.output.report).write_text(with_notice(page, snakemake.params.reduced))

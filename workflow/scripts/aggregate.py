"""Reduce the input runs and write the tables named by the outputs (fiber.studies.paper.aggregate)."""

import logging
import sys
from pathlib import Path

from fiber.io import write_table, write_text
from fiber.studies.paper import aggregate, sensitivity
from fiber.studies.reduced import with_notice

snakemake = globals()["snakemake"]  # injected by Snakemake's script directive
logging.basicConfig(filename=snakemake.log[0], level=logging.INFO, format="%(asctime)s %(message)s")
sys.stderr = open(snakemake.log[0], "a")

paths = list(snakemake.input.runs)
reduced = aggregate.reduce_paths(paths, snakemake.params.labels, n_jobs=snakemake.threads)
logging.info("reduced %d runs", len(reduced))
tables = aggregate.tables(reduced)
written = set()
for out in snakemake.output:
    path = Path(out)
    if path.suffix == ".md":
        write_text(path, with_notice(sensitivity.to_markdown(tables["sensitivity"]), snakemake.params.reduced))
        continue
    stem = path.with_suffix("")
    if stem.name in written:
        continue
    if stem.name not in tables:
        raise KeyError(f"{stem.name}: not computable from these runs (have {sorted(tables)})")
    write_table(tables[stem.name], stem)
    written.add(stem.name)
    logging.info("wrote %s (%d rows)", stem, len(tables[stem.name]))

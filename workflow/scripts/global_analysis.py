"""Collect a stage's point files and analyse them with SALib (fiber.studies.global_sensitivity)."""

import json
import logging
import sys
from pathlib import Path

from fiber.studies.global_sensitivity import GlobalStudy, analysis
from fiber.studies.paper.aggregate import write_table

snakemake = globals()["snakemake"]  # injected by Snakemake's script directive
logging.basicConfig(filename=snakemake.log[0], level=logging.INFO, format="%(asctime)s %(message)s")
sys.stderr = open(snakemake.log[0], "a")

study = GlobalStudy(snakemake.config, out_dir=snakemake.params.out_dir)
stage = snakemake.params.stage
selected = study.sobol_selection(snakemake.input.selected) if stage == "sobol" else None
table = analysis.collect(study, stage, list(snakemake.input.points))
write_table(table, Path(snakemake.output.points).with_suffix(""))
logging.info("%d points, %d failed", len(table), int((table["error"] != "").sum()))
indices = None if stage == "default" else analysis.analyze(study, stage, table, selected)
if indices is not None:
    write_table(indices, Path(snakemake.output.analysis).with_suffix(""))
if stage == "morris":
    chosen = analysis.select_factors(study, indices)
    tmp = Path(snakemake.output.selected).with_suffix(".tmp")
    tmp.write_text(json.dumps({"factors": chosen, "rule": "largest mean normalised mu* over the outputs"},
                              indent=1) + "\n")
    tmp.replace(snakemake.output.selected)
    logging.info("selected for the Sobol stage: %s", chosen)

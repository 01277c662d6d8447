"""Collect a stage's point files and analyse them with SALib (fiber.studies.global_sensitivity)."""

import json
import logging
import sys
from pathlib import Path

from fiber.io import write_table, write_text
from fiber.studies.global_sensitivity import GlobalStudy, analysis

snakemake = globals()["snakemake"]  # injected by Snakemake's script directive
logging.basicConfig(filename=snakemake.log[0], level=logging.INFO, format="%(asctime)s %(message)s")
sys.stderr = open(snakemake.log[0], "a")

study = GlobalStudy(snakemake.config, out_dir=snakemake.params.out_dir)
stage = snakemake.params.stage
selected = study.sobol_selection(snakemake.input.selected) if stage == "sobol" else None
out = analysis.stage_tables(study, stage, list(snakemake.input.points), selected)
write_table(out["points"], Path(snakemake.output.points).with_suffix(""))
logging.info("%d points, %d failed", len(out["points"]), int((out["points"]["error"] != "").sum()))
if out["analysis"] is not None:
    write_table(out["analysis"], Path(snakemake.output.analysis).with_suffix(""))
if out["selected"] is not None:
    write_text(snakemake.output.selected, json.dumps(out["selected"], indent=1) + "\n")
    logging.info("selected for the Sobol stage: %s", out["selected"]["factors"])

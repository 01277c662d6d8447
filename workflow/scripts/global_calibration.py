"""Joint calibration (fiber.studies.global_sensitivity.calibration): propose a set, simulate it beside the default."""

import json
import logging
import sys
from pathlib import Path

import pandas as pd

from fiber.io import write_table, write_text
from fiber.studies.global_sensitivity import GlobalStudy, calibration

snakemake = globals()["snakemake"]  # injected by Snakemake's script directive
logging.basicConfig(filename=snakemake.log[0], level=logging.INFO, format="%(asctime)s %(message)s")
sys.stderr = open(snakemake.log[0], "a")

study = GlobalStudy(snakemake.config, out_dir=snakemake.params.out_dir)
parts = [pd.read_parquet(snakemake.input.morris_points).assign(stage="morris")]
if "sobol_points" in snakemake.input.keys():
    parts.append(pd.read_parquet(snakemake.input.sobol_points).assign(stage="sobol"))
points = pd.concat(parts, ignore_index=True)
factors = json.loads(Path(snakemake.input.selected).read_text())["factors"]
checked, summary = calibration.calibrate(study, points, factors, n_jobs=snakemake.threads)
write_table(checked, Path(snakemake.output.checked).with_suffix(""))
write_text(snakemake.output.summary, json.dumps(summary, indent=1, default=str) + "\n")

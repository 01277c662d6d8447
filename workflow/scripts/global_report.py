"""Figures and results/global_sensitivity.md of the global study (fiber.studies.global_sensitivity.report)."""

import json
import logging
import sys
from pathlib import Path

import pandas as pd

from fiber.studies.global_sensitivity import report
from fiber.studies.paper.figures import save
from fiber.studies.reduced import with_notice

snakemake = globals()["snakemake"]  # injected by Snakemake's script directive
logging.basicConfig(filename=snakemake.log[0], level=logging.INFO, format="%(asctime)s %(message)s")
sys.stderr = open(snakemake.log[0], "a")

inp = snakemake.input
morris_points, morris = pd.read_parquet(inp.morris_points), pd.read_parquet(inp.morris)
selected = json.loads(Path(inp.selected).read_text())["factors"]
sobol_points = pd.read_parquet(inp.sobol_points) if "sobol" in inp.keys() else None
sobol = pd.read_parquet(inp.sobol) if "sobol" in inp.keys() else None
default = pd.read_parquet(inp.default).iloc[0].to_dict()

save(report.morris_figure(morris), [snakemake.output.morris_png, snakemake.output.morris_pdf], dpi=150)
if sobol is not None and len(sobol):
    save(report.sobol_figure(sobol), [snakemake.output.sobol_png, snakemake.output.sobol_pdf], dpi=150)
cal = json.loads(Path(inp.calibration).read_text()) if "calibration" in inp.keys() else None
checked = pd.read_parquet(inp.calibration_points) if "calibration_points" in inp.keys() else None
page = report.to_markdown(morris_points, morris, selected, sobol_points, sobol,
                          setup=dict(snakemake.params.setup), default_point=default,
                          calibration=cal, checked=checked)
tmp = Path(snakemake.output.page).with_suffix(".tmp")
tmp.write_text(with_notice(page, snakemake.params.reduced))
tmp.replace(snakemake.output.page)
logging.info("wrote %s", list(snakemake.output))

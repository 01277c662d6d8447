"""Figures and results/global_sensitivity.md of the global study (fiber.studies.global_sensitivity.report)."""

import json
import logging
import sys
from pathlib import Path

import pandas as pd

from fiber.io import save_figure, write_text
from fiber.studies.global_sensitivity import report
from fiber.studies.reduced import with_notice

snakemake = globals()["snakemake"]  # injected by Snakemake's script directive
logging.basicConfig(filename=snakemake.log[0], level=logging.INFO, format="%(asctime)s %(message)s")
sys.stderr = open(snakemake.log[0], "a")

inp, out = snakemake.input, snakemake.output
figures, page = report.build(
    pd.read_parquet(inp.morris_points), pd.read_parquet(inp.morris),
    json.loads(Path(inp.selected).read_text())["factors"],
    pd.read_parquet(inp.sobol_points) if "sobol" in inp.keys() else None,
    pd.read_parquet(inp.sobol) if "sobol" in inp.keys() else None,
    setup=dict(snakemake.params.setup), default_point=pd.read_parquet(inp.default).iloc[0].to_dict(),
    calibration=json.loads(Path(inp.calibration).read_text()) if "calibration" in inp.keys() else None,
    checked=pd.read_parquet(inp.calibration_points) if "calibration_points" in inp.keys() else None)
for name, fig in figures.items():
    save_figure(fig, [out[f"{name}_png"], out[f"{name}_pdf"]], dpi=150)
write_text(out.page, with_notice(page, snakemake.params.reduced))
logging.info("wrote %s", list(out))

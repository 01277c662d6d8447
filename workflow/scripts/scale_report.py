"""Figures and results/scale.md of the scale study (fiber.studies.scale.report)."""

import logging
import sys
from pathlib import Path

import pandas as pd

from fiber import read_result
from fiber.io import save_figure, write_text
from fiber.studies.reduced import with_notice
from fiber.studies.scale import report

snakemake = globals()["snakemake"]  # injected by Snakemake's script directive
logging.basicConfig(filename=snakemake.log[0], level=logging.INFO, format="%(asctime)s %(message)s")
sys.stderr = open(snakemake.log[0], "a")

inp, out = snakemake.input, snakemake.output
section = (tuple(read_result(inp[f"section_{name}"]) for name in ("wt", "null"))
           if "section_wt" in inp.keys() else None)
root = Path(out.page).parent
links = {name: Path(out[f"{name}_png"]).relative_to(root).as_posix()
         for name in ("scale_size", "scale_attenuation", *(["scale_section"] if section else []))}
if "animation" in inp.keys():
    links["scale_animation"] = Path(inp.animation).relative_to(root).as_posix()
figures, page = report.build(
    pd.read_parquet(inp.scale_fibers_parquet), pd.read_parquet(inp.scale_attenuation_parquet),
    pd.read_parquet(inp.scale_verdicts_parquet), links, section=section,
    large=pd.read_parquet(inp.large) if "large" in inp.keys() else None, seeds=snakemake.params.seeds)
for name, fig in figures.items():
    save_figure(fig, [out[f"{name}_png"], out[f"{name}_pdf"]], dpi=150)
write_text(out.page, with_notice(page, snakemake.params.reduced))
logging.info("wrote %s", list(out))

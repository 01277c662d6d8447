"""Figures and results/scale.md of the scale study (fiber.studies.scale.report)."""

import logging
import sys
from pathlib import Path

import pandas as pd

from fiber import read_result
from fiber.studies.paper.figures import save
from fiber.studies.reduced import with_notice
from fiber.studies.scale import report

snakemake = globals()["snakemake"]  # injected by Snakemake's script directive
logging.basicConfig(filename=snakemake.log[0], level=logging.INFO, format="%(asctime)s %(message)s")
sys.stderr = open(snakemake.log[0], "a")

inp, out = snakemake.input, snakemake.output
fibers = pd.read_parquet(inp.scale_fibers_parquet)
atts = pd.read_parquet(inp.scale_attenuation_parquet)
verdicts = pd.read_parquet(inp.scale_verdicts_parquet)
save(report.size_figure(fibers, atts), [out.scale_size_png, out.scale_size_pdf], dpi=150)
save(report.attenuation_figure(atts), [out.scale_attenuation_png, out.scale_attenuation_pdf], dpi=150)
figures = ["scale_size", "scale_attenuation"]
if "section_wt" in inp.keys():
    runs = {name: read_result(inp[f"section_{name}"]) for name in ("wt", "null")}
    first = runs["wt"]
    title = (f"hexagonal {first.params.n_myofibrils} x {first.params.n_sarcomeres}, seed {first.seed}: "
             "end sarcomeres after activation")
    fig = report.section_figure({("wild type" if k == "wt" else "desmin null"): r.myofibrils
                                 for k, r in runs.items()}, title)
    save(fig, [out.scale_section_png, out.scale_section_pdf], dpi=150)
    figures.append("scale_section")
large = pd.read_parquet(inp.large) if "large" in inp.keys() else None
root = Path(out.page).parent
figures = {name: Path(out[f"{name}_png"]).relative_to(root).as_posix() for name in figures}
if "animation" in inp.keys():
    figures["scale_animation"] = Path(inp.animation).relative_to(root).as_posix()
page = report.to_markdown(fibers, atts, verdicts, figures, large=large, seeds=snakemake.params.seeds)
tmp = Path(out.page).with_suffix(".tmp")
tmp.write_text(with_notice(page, snakemake.params.reduced))
tmp.replace(out.page)
logging.info("wrote %s", list(out))

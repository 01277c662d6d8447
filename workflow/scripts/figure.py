"""Draw one figure (fiber.studies.paper.figures) from its input tables and write PNG and PDF."""

import logging
import sys

import pandas as pd

from fiber.io import save_figure
from fiber.studies.paper import figures

snakemake = globals()["snakemake"]  # injected by Snakemake's script directive
logging.basicConfig(filename=snakemake.log[0], level=logging.INFO, format="%(asctime)s %(message)s")
sys.stderr = open(snakemake.log[0], "a")

style = dict(snakemake.params.style)
tables = {name: pd.read_parquet(path) for name, path in snakemake.input.items()}
kwargs = dict(tables)
if "model" in snakemake.params.keys():
    kwargs["model"] = dict(snakemake.params.model)
fig = figures.FIGURES[snakemake.params.figure](**kwargs, style=style)
save_figure(fig, list(snakemake.output), dpi=int(style.get("dpi", 200)))
logging.info("wrote %s", list(snakemake.output))

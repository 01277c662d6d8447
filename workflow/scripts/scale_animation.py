"""The scale study's animation: the largest bundle's Z-disks, wild type beside null (fiber.run.animation)."""

import logging
import sys

from fiber import read_metadata
from fiber.run.animation import animate
from fiber.studies.scale.report import animation_zoom

snakemake = globals()["snakemake"]  # injected by Snakemake's script directive
logging.basicConfig(filename=snakemake.log[0], level=logging.INFO, format="%(asctime)s %(message)s")
sys.stderr = open(snakemake.log[0], "a")

zoom = animation_zoom(read_metadata(snakemake.input[0])["params"]["n_sarcomeres"])
animate(list(snakemake.input), snakemake.output[0], labels=["wild type", "desmin null"], zoom_ends=zoom)
logging.info("wrote %s", snakemake.output[0])

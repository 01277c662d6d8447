"""Tables of the eccentric study (fiber.studies.eccentric.analysis) from its run files."""

import logging
import sys

from fiber.io import write_table
from fiber.studies.eccentric import EccentricStudy
from fiber.studies.eccentric.analysis import analyse

snakemake = globals()["snakemake"]  # injected by Snakemake's script directive
logging.basicConfig(filename=snakemake.log[0], level=logging.INFO, format="%(asctime)s %(message)s")
sys.stderr = open(snakemake.log[0], "a")

study = EccentricStudy(snakemake.config, out_dir=snakemake.params.out_dir)
tables = analyse(study)
for key, path in snakemake.output.items():
    if key.endswith("_parquet"):
        write_table(tables[key[: -len("_parquet")]], path[: -len(".parquet")])
logging.info("wrote %s", list(snakemake.output))

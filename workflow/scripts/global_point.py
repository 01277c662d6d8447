"""Evaluate one sample point of the global study (fiber.studies.global_sensitivity) into one Parquet file."""

import logging
import sys

from fiber.studies.global_sensitivity import GlobalStudy

snakemake = globals()["snakemake"]  # injected by Snakemake's script directive
logging.basicConfig(filename=snakemake.log[0], level=logging.INFO, format="%(asctime)s %(message)s")
sys.stderr = open(snakemake.log[0], "a")  # numba/pandas warnings land in the job's log

study = GlobalStudy(snakemake.config, out_dir=snakemake.params.out_dir)
stage, index = snakemake.params.point["stage"], int(snakemake.wildcards.point)
selected = study.sobol_selection(snakemake.input.selected) if stage == "sobol" else None
point = study.points(stage, selected)[index]
planned = snakemake.params.point.get("overrides")  # Morris rows are planned at DAG time
if planned is not None and point.overrides != planned:
    raise RuntimeError(f"{stage} point {index}: the sample differs from the one the job was planned with")
logging.info("%s point %d: %s", stage, index, point.overrides)
done = [0]


def progress():
    done[0] += 1
    logging.info("run %d done", done[0])


result = study.evaluate(point, progress=progress)
if result.error:
    logging.info("point failed (recorded with NaN outputs): %s", result.error)
study.write_point(point, result, snakemake.output[0], selected)
logging.info("outputs %s; verdicts %s; %.1f s", result.outputs, result.verdicts, result.wall_s)

"""Run one batch of simulations (fiber.studies.specs.run_one per RunSpec), one Parquet file each."""

import json
import logging
import sys
import time
from pathlib import Path

from fiber.io import remove_stale_temporaries
from fiber.studies.specs import RunSpec, run_one

snakemake = globals()["snakemake"]  # injected by Snakemake's script directive
logging.basicConfig(filename=snakemake.log[0], level=logging.INFO, format="%(asctime)s %(message)s")
sys.stderr = open(snakemake.log[0], "a")  # numba/pandas warnings land in the job's log

outputs = [Path(p) for p in snakemake.output]
specs = [RunSpec.from_dict(s) for s in snakemake.params.specs]
if len(specs) != len(outputs):
    raise ValueError(f"{len(specs)} specs for {len(outputs)} outputs")
t_batch = time.perf_counter()
for i, (out, spec) in enumerate(zip(outputs, specs), 1):
    # temporary files of an earlier attempt at this output killed mid-write (kill -9, a crash);
    # fiber.Result.to_parquet removes its own on any error it survives
    for stale in remove_stale_temporaries(out):
        logging.info("removed %s, left by an interrupted earlier attempt", stale)
    logging.info("run %d/%d %s spec %s", i, len(specs), out, json.dumps(spec.to_dict(), sort_keys=True))
    t0 = time.perf_counter()
    result = run_one(spec)
    result.to_parquet(out)
    summary = {k: v for k, v in result.summary.items() if isinstance(v, (int, float, str))}
    logging.info("summary %s", json.dumps(summary, sort_keys=True))
    logging.info("run %d/%d done in %.2f s", i, len(specs), time.perf_counter() - t0)
logging.info("batch of %d runs done in %.2f s", len(specs), time.perf_counter() - t_batch)

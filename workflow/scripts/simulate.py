"""Run one simulation from the job's RunSpec (fiber.study.run_one) and write its Parquet file."""

import json
import logging
import sys
import time
from pathlib import Path

from fiber.study import RunSpec, run_one

snakemake = globals()["snakemake"]  # injected by Snakemake's script directive
logging.basicConfig(filename=snakemake.log[0], level=logging.INFO, format="%(asctime)s %(message)s")
sys.stderr = open(snakemake.log[0], "a")  # numba/pandas warnings land in the job's log

out = Path(snakemake.output[0])
# temporary files of an earlier attempt at this output killed mid-write (kill -9, a crash);
# fiber.Result.to_parquet removes its own on any error it survives
for stale in out.parent.glob(f".{out.name}.*.tmp"):
    stale.unlink(missing_ok=True)
    logging.info("removed %s, left by an interrupted earlier attempt", stale)

spec = RunSpec.from_dict(snakemake.params.spec)
logging.info("spec %s", json.dumps(spec.to_dict(), sort_keys=True))
t0 = time.perf_counter()
result = run_one(spec)
result.to_parquet(out)
summary = {k: v for k, v in result.summary.items() if isinstance(v, (int, float, str))}
logging.info("summary %s", json.dumps(summary, sort_keys=True))
logging.info("done in %.2f s", time.perf_counter() - t0)

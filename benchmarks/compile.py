"""What numba's compile costs a fresh install: the warm-up and a first CLI run, cold and warm.

Every case runs as a whole process in a numba cache directory of its own (``NUMBA_CACHE_DIR``,
empty unless the case says otherwise), so nothing a developer has cached counts:

- ``warmup --integrator default --no-sparse``: cold, the workflow's compile job for a design
  of the default integrator without pcg or mg (the paper's config);
- ``warmup --no-sparse``: ``python -m fiber.numerics.warmup --no-sparse`` cold (both integrators);
- ``warmup``: ``python -m fiber.numerics.warmup`` cold (every path, as for the scale study);
- ``fiber run (cold)``: ``fiber run fixed-end`` (10 x 200) cold: the first run after an install;
- ``fiber run (warm)``: the same again in the cache the cold run left.

    python benchmarks/compile.py [--repeats 1] [--out RESULTS.json]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))  # records.py, beside this script
from records import add_record_option, write_record  # noqa: E402

FIBER = str(Path(sys.executable).parent / "fiber")


def _timed(cmd: list[str], cache: str, cwd: str) -> float:
    env = {**os.environ, "NUMBA_CACHE_DIR": cache}
    t0 = time.perf_counter()
    subprocess.run(cmd, env=env, cwd=cwd, check=True, stdout=subprocess.DEVNULL)
    return time.perf_counter() - t0


def measure() -> dict[str, float]:
    with tempfile.TemporaryDirectory() as tmp:  # a new, empty cache directory per case
        run = [FIBER, "run", "fixed-end", "--out", os.path.join(tmp, "run.parquet")]
        warmup = [sys.executable, "-m", "fiber.numerics.warmup"]
        times = {
            "warmup --integrator default --no-sparse": _timed(
                warmup + ["--integrator", "default", "--no-sparse"], os.path.join(tmp, "d"), tmp),
            "warmup --no-sparse": _timed(warmup + ["--no-sparse"], os.path.join(tmp, "a"), tmp),
            "warmup": _timed(warmup, os.path.join(tmp, "b"), tmp),
        }
        cache = os.path.join(tmp, "c")
        times["fiber run (cold)"] = _timed(run, cache, tmp)
        times["fiber run (warm)"] = _timed(run, cache, tmp)
        return times


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--repeats", type=int, default=1)
    parser.add_argument("--out", help="write the medians as JSON here")
    add_record_option(parser)
    args = parser.parse_args()
    samples = [measure() for _ in range(args.repeats)]
    medians = {k: statistics.median(s[k] for s in samples) for k in samples[0]}
    for name, seconds in medians.items():
        print(f"{name:40s} {seconds:6.1f} s")
    if args.out:
        Path(args.out).write_text(json.dumps(medians, indent=1))
    if args.record:
        write_record("compile", args, dict(medians_s=medians, samples_s=samples))


if __name__ == "__main__":
    main()

"""The whole design end to end: ``snakemake -j2`` from an empty ``results/``, timed and split.

    python benchmarks/design.py                                     # HEAD, once
    python benchmarks/design.py --rev HEAD~3 --rev HEAD --repeat 2  # alternating: A B A B
    python benchmarks/design.py --configfile config/smoke.yaml [--out out/design.json]

Each measurement is a fresh clone of this repository at a commit (uncommitted changes are not
measured), run with the clone's own ``src/`` first on the path, so the code is that commit's and
the dependencies this environment's, and with an empty numba cache, so the kernels are compiled
on the way as on a first run after an install. This machine's speed drifts by 5-25 % within an
hour (benchmarks/README.md): compare commits only within one invocation, where ``--repeat``
alternates them.
While a run goes, Snakemake's progress (``N of M steps``) is shown every few seconds.

Per run it reports the wall time and the job count, and splits the jobs' time using every job's
benchmark file and the simulation batches' logs:
- the runs' own time (their ``wall_s``), and of that the length-tension points beyond the
  fixed-end SL, where sarcomeres pop;
- building and writing the run files (each batch's time beyond its runs' ``wall_s``);
- the simulation jobs' start-up before their first run (interpreter, imports, the script wrapper);
- the compile job, the figures, and the other jobs (aggregates, the report);
- the core-seconds outside any job: a core idle while the kernels compile or at the end of the
  DAG, and Snakemake's own handling around the jobs.
It also gives the peak memory of one job, the validation verdicts, and whether every table
under ``results/tables/`` is identical to the first run's, run-time columns aside.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pandas as pd

sys.path.insert(0, str(Path(__file__).resolve().parent))  # records.py, beside this script
from records import add_record_option, write_record  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
# columns of the tables that measure the run, not its result
RUN_TIME_COLUMNS = re.compile(r"wall|source_fingerprint|^version$")
BATCH_DONE = re.compile(r"batch of (\d+) runs done in ([0-9.]+) s")
SUMMARY = re.compile(r" summary (\{.*\})$", re.MULTILINE)
DESCENDING_RULE = "simulate_length_tension"  # the points beyond the fixed-end SL, one per job
PROGRESS = re.compile(r"^\d+ of \d+ steps \(\d+%\) done", re.MULTILINE)


def _benchmark(path: Path) -> tuple[float, float]:
    """(seconds, max_rss in MB) of a Snakemake benchmark file."""
    row = pd.read_csv(path, sep="\t").iloc[-1]
    rss = pd.to_numeric(row["max_rss"], errors="coerce")  # '-' where it could not be measured
    return float(row["s"]), float(rss) if pd.notna(rss) else 0.0


def split(results: Path, cores: int, wall_s: float) -> dict:
    """The per-part split of one finished run of the workflow whose outputs are in ``results``.

    Every job writes ``results/benchmarks/<rule>/<job>.tsv`` next to its log
    ``results/logs/<rule>/<job>.log``; a simulation job's log has one ``summary`` line per run
    (with its ``wall_s``) and a closing ``batch of N runs done in X s``.
    """
    bench_dir, log_dir = results / "benchmarks", results / "logs"
    out = dict(wall_s=wall_s, cores=cores, jobs_benchmarked=0, job_s=0.0, runs=0, runs_wall_s=0.0,
               descending_runs=0, descending_wall_s=0.0, write_s=0.0, sim_jobs=0,
               sim_startup_s=0.0, compile_s=0.0, other_s=0.0, figures_s=0.0,
               peak_rss_mb=0.0, logs_without_benchmark=[])
    for log in sorted(log_dir.rglob("*.log")):
        rel = log.relative_to(log_dir)
        if not (bench_dir / rel).with_suffix(".tsv").exists():
            out["logs_without_benchmark"].append(str(rel))
    for tsv in sorted(bench_dir.rglob("*.tsv")):
        rel = tsv.relative_to(bench_dir)
        seconds, rss = _benchmark(tsv)
        out["jobs_benchmarked"] += 1
        out["job_s"] += seconds
        out["peak_rss_mb"] = max(out["peak_rss_mb"], rss)
        rule = rel.parts[0].removesuffix(".tsv")
        log = (log_dir / rel).with_suffix(".log")
        text = log.read_text() if log.exists() else ""
        done = BATCH_DONE.search(text)
        if done:  # a simulation batch
            walls = [json.loads(s)["wall_s"] for s in SUMMARY.findall(text)]
            batch_s = float(done.group(2))
            out["sim_jobs"] += 1
            out["runs"] += len(walls)
            out["runs_wall_s"] += sum(walls)
            out["write_s"] += batch_s - sum(walls)
            out["sim_startup_s"] += seconds - batch_s
            if rule == DESCENDING_RULE:
                out["descending_runs"] += len(walls)
                out["descending_wall_s"] += sum(walls)
        elif rule == "compile_kernels":
            out["compile_s"] += seconds
        elif rule.startswith("fig"):
            out["figures_s"] += seconds
        else:
            out["other_s"] += seconds
    out["outside_jobs_core_s"] = cores * wall_s - out["job_s"]
    return out


def table_digests(results: Path) -> dict[str, str]:
    """A digest of each table under ``results/tables`` without its run-time columns."""
    digests = {}
    for path in sorted((results / "tables").glob("*.parquet")):
        df = pd.read_parquet(path)
        df = df[[c for c in df.columns if not RUN_TIME_COLUMNS.search(str(c))]]
        h = hashlib.sha256(json.dumps([str(c) for c in df.columns]).encode())
        h.update(pd.util.hash_pandas_object(df, index=True).to_numpy().tobytes())
        digests[path.name] = h.hexdigest()[:16]
    return digests


def verdicts(results: Path) -> dict[str, int]:
    path = results / "tables" / "validation.csv"
    if not path.exists():
        return {}
    return {str(k): int(v) for k, v in pd.read_csv(path)["verdict"].value_counts().items()}


def _snakemake() -> list[str]:
    exe = Path(sys.executable).parent / "snakemake"
    return [str(exe)] if exe.exists() else [sys.executable, "-m", "snakemake"]


def resolve(rev: str) -> str | None:
    """The short commit id of ``rev`` in this repository, None if it names no commit."""
    proc = subprocess.run(["git", "-C", str(REPO), "rev-parse", "--short", "--verify", "--quiet",
                           f"{rev}^{{commit}}"], capture_output=True, text=True)
    return proc.stdout.strip() if proc.returncode == 0 else None


def measure(rev: str, commit: str, workdir: Path, cores: int, configfile: str | None) -> dict:
    """Clone ``commit`` into ``workdir``, run the workflow there from nothing, and split it."""
    subprocess.run(["git", "clone", "-q", str(REPO), str(workdir)], check=True)
    subprocess.run(["git", "-C", str(workdir), "checkout", "-q", commit], check=True)
    cache = workdir.parent / f"{workdir.name}.numba"
    cache.mkdir()
    env = {**os.environ, "NUMBA_CACHE_DIR": str(cache),
           "PYTHONPATH": os.pathsep.join([str(workdir / "src"),
                                          *filter(None, [os.environ.get("PYTHONPATH")])])}
    cmd = [*_snakemake(), "-j", str(cores)] + (["--configfile", configfile] if configfile else [])
    log = workdir.parent / f"{workdir.name}.snakemake.log"
    t0 = time.perf_counter()
    with open(log, "w") as f:
        proc = subprocess.Popen(cmd, cwd=workdir, env=env, stdout=f, stderr=subprocess.STDOUT)
        shown = ""
        while True:  # waits on the process itself, so the wall time is not rounded to the poll
            try:
                proc.wait(timeout=5)
                break
            except subprocess.TimeoutExpired:  # progress: Snakemake's latest "N of M steps"
                done = PROGRESS.findall(log.read_text())
                if done and done[-1] != shown:
                    shown = done[-1]
                    print(f"    {shown} after {time.perf_counter() - t0:.0f} s",
                          file=sys.stderr, flush=True)
    wall = time.perf_counter() - t0
    text = log.read_text()
    if proc.returncode != 0:
        raise SystemExit(f"snakemake failed at {commit} (exit {proc.returncode}); the end of "
                         f"{log}:\n{text[-3000:]}")
    steps = re.findall(r"(\d+) of (\d+) steps \(100%\) done", text)
    results = workdir / "results"
    out = dict(rev=rev, commit=commit, jobs=int(steps[-1][1]) if steps else None,
               **split(results, cores, wall), verdicts=verdicts(results))
    out["tables"] = table_digests(results)
    return out


ROWS = (
    ("wall time", lambda r: f"{int(r['wall_s'] // 60)} min {int(r['wall_s'] % 60):02d} s"),
    ("jobs", lambda r: f"{r['jobs']}"),
    ("summed job time", lambda r: f"{r['job_s']:.0f} s"),
    ("the runs' own time (`wall_s`)", lambda r: f"{r['runs_wall_s']:.0f} s ({r['runs']} runs)"),
    ("of which beyond the fixed-end SL",
     lambda r: f"{r['descending_wall_s']:.0f} s ({r['descending_runs']} runs)"),
    ("building and writing the run files", lambda r: f"{r['write_s']:.0f} s"),
    ("simulation jobs' start-up", lambda r: f"{r['sim_startup_s']:.0f} s ({r['sim_jobs']} jobs)"),
    ("the compile job", lambda r: f"{r['compile_s']:.1f} s"),
    ("aggregates, report and other jobs; figures",
     lambda r: f"{r['other_s']:.0f} s; {r['figures_s']:.0f} s"),
    ("core-seconds outside any job", lambda r: f"{r['outside_jobs_core_s']:.0f} s"),
    ("peak memory of one job", lambda r: f"{r['peak_rss_mb']:.0f} MB"),
    ("validation", lambda r: ", ".join(f"{v} {k}" for k, v in sorted(r["verdicts"].items()))),
    ("tables", lambda r: r["same_tables"]),
)


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--rev", action="append", help="commit to measure (repeatable; default HEAD)")
    ap.add_argument("--repeat", type=int, default=1, help="rounds over the commits, alternating")
    ap.add_argument("--cores", type=int, default=2, help="snakemake -j (default 2)")
    ap.add_argument("--configfile", help="passed to snakemake, a path in the repository: each "
                    "commit's own file (default: config/config.yaml)")
    ap.add_argument("--keep", help="keep the clones and their results in this directory")
    ap.add_argument("--out", help="write every measurement as JSON here")
    add_record_option(ap)
    args = ap.parse_args(argv)
    if args.repeat < 1 or args.cores < 1:
        ap.error("--repeat and --cores must be at least 1")
    revs = args.rev or ["HEAD"]
    commits = {rev: resolve(rev) for rev in revs}
    unknown = [rev for rev, commit in commits.items() if commit is None]
    if unknown:
        ap.error(f"--rev {', '.join(unknown)}: not a commit of {REPO}")
    if args.configfile:
        missing = [rev for rev in revs if subprocess.run(
            ["git", "-C", str(REPO), "cat-file", "-e", f"{commits[rev]}:{args.configfile}"],
            capture_output=True).returncode != 0]
        if missing:
            ap.error(f"--configfile {args.configfile}: no such file at {', '.join(missing)}")
    if args.keep and Path(args.keep).exists() and any(Path(args.keep).iterdir()):
        ap.error(f"--keep {args.keep}: not empty; give a new or empty directory")
    with tempfile.TemporaryDirectory(prefix="design-") as tmp:
        base = Path(args.keep) if args.keep else Path(tmp)
        base.mkdir(parents=True, exist_ok=True)
        runs = []
        for _ in range(args.repeat):
            for i, rev in enumerate(revs):
                n = len(runs) + 1
                print(f"[{n}/{args.repeat * len(revs)}] {rev}: snakemake -j{args.cores} "
                      "from an empty results/ ...", file=sys.stderr, flush=True)
                r = measure(rev, commits[rev], base / f"run{n}_{i}", args.cores, args.configfile)
                print(f"    {r['wall_s']:.1f} s", file=sys.stderr, flush=True)
                runs.append(r)
    first = runs[0]["tables"]
    for r in runs:
        differ = sorted(k for k in set(first) | set(r["tables"]) if first.get(k) != r["tables"].get(k))
        r["same_tables"] = ("identical to run 1" if not differ
                            else f"{len(differ)} differ from run 1: {', '.join(differ)}")
    print("| | " + " | ".join(f"run {n} ({r['commit']})" for n, r in enumerate(runs, 1)) + " |")
    print("|---" * (len(runs) + 1) + "|")
    for label, fmt in ROWS:
        print(f"| {label} | " + " | ".join(fmt(r) for r in runs) + " |")
    if args.out:
        Path(args.out).parent.mkdir(parents=True, exist_ok=True)
        Path(args.out).write_text(json.dumps(runs, indent=1))
    if args.record:
        write_record("design", args, runs)


if __name__ == "__main__":
    main()

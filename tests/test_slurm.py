"""The smoke workflow through a real single-node SLURM cluster gives the local results.

A module fixture starts SLURM on this machine with tests/slurm/cluster.sh (slurmctld, slurmd,
munged on localhost; Debian packages installed if missing) and stops exactly those daemons
afterwards. The workflow then runs in a temporary copy of the repository with

    snakemake --executor slurm --workflow-profile workflow/profiles/slurm \
        --configfile config/smoke.yaml -j4

and the same targets run locally (-j2) in a second copy. The tests check that every job of
the DAG ran inside a SLURM job (the snakemake log's "submitted with SLURM jobid" lines, the
SLURM job logs, which record every rule executed in them, and SLURM's job completion log),
and that the run and table Parquet files equal the local run's bit for bit.

Only part of the smoke DAG runs, to keep the test near two minutes on a 2-core machine: the
passive and fixed-end run files plus one aggregate (passive_stagger_stats), i.e. 8
simulations in 4 batch jobs (all seeds of one condition each), the compile job they wait for
(fiber.numerics.warmup) and 1 aggregate. Through SLURM every job pays for a SLURM step and a snakemake
start-up (~5-8 s on that machine); the whole 50-job smoke DAG takes about 5 minutes there
(1 + 4 + 1 SLURM jobs with the profile as is) and gives the same tables as a local run.
The profile's grouping bundles 3 batch jobs per SLURM job; here --group-components sim=2
splits the 4 batches into two single-CPU SLURM jobs that run side by side on the 2-CPU node.

Skipped (with the reason) where SLURM cannot be started: FIBER_SKIP_SLURM=1, not root, the
executor plugin missing (pip install ".[slurm]"), or neither slurmctld nor apt-get present.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import time
from collections import Counter
from pathlib import Path

import pandas as pd
import pytest
import yaml

REPO = Path(__file__).resolve().parents[1]
BIN = Path(sys.executable).parent
SNAKEMAKE = str(BIN / "snakemake")
CLUSTER_SH = REPO / "tests" / "slurm" / "cluster.sh"
SBIN = ("/usr/local/sbin", "/usr/sbin", "/sbin")
SMOKE = yaml.safe_load((REPO / "config" / "smoke.yaml").read_text())

TARGETS = [
    "results/tables/passive_stagger_stats.parquet",  # aggregate_passive <- the passive runs
    *(f"results/runs/fixed-end/{c}/seed{s}.parquet"
      for c in ("wt", "null") for s in range(1, SMOKE["fixed_end"]["seeds"] + 1)),
]
# Two SLURM jobs of 2 batches each instead of the profile's one of 3 (see the docstring).
# Given on the command line, group-components replaces the profile's list as a whole.
SIM_PER_GROUP = 2
SLURM_ARGS = [
    "--executor", "slurm", "--workflow-profile", "workflow/profiles/slurm",
    "--configfile", "config/smoke.yaml", "-j4",
    "--group-components", f"sim={SIM_PER_GROUP}", "post=20",
    "--slurm-keep-successful-logs",  # the SLURM job logs are part of the evidence
]

try:  # same copy as the workflow tests
    from test_workflow import _copy_repo
except ImportError:  # pragma: no cover - test_workflow moved or renamed
    def _copy_repo(dest: Path) -> Path:
        ignore = shutil.ignore_patterns("results", ".snakemake", ".git", "__pycache__",
                                        "*.egg-info", ".pytest_cache", "out")
        shutil.copytree(REPO, dest, ignore=ignore)
        return dest


def _why_no_slurm() -> str | None:
    if os.environ.get("FIBER_SKIP_SLURM") == "1":
        return "FIBER_SKIP_SLURM=1"
    if not sys.platform.startswith("linux"):
        return "the local SLURM cluster (tests/slurm/cluster.sh) needs Linux"
    if os.geteuid() != 0:
        return "starting slurmctld/slurmd/munged (tests/slurm/cluster.sh) needs root"
    try:
        import snakemake_executor_plugin_slurm  # noqa: F401
    except ImportError:
        return "snakemake-executor-plugin-slurm is not installed (pip install '.[slurm]')"
    if shutil.which("bash") is None:
        return "bash not found"
    if _which("slurmctld") is None and _which("apt-get") is None:
        return "SLURM is not installed and apt-get is unavailable to install slurm-wlm/munge"
    return None


def _which(cmd: str) -> str | None:
    return shutil.which(cmd, path=os.pathsep.join([os.environ.get("PATH", ""), *SBIN]))


_REASON = _why_no_slurm()
pytestmark = [pytest.mark.slurm, pytest.mark.slow,
              pytest.mark.skipif(_REASON is not None, reason=str(_REASON))]


def _client_env(slurm_conf: Path) -> dict[str, str]:
    """This venv first on PATH (the jobs run its python and snakemake), our SLURM_CONF and
    no SLURM_* variables of an enclosing SLURM job."""
    env = {k: v for k, v in os.environ.items()
           if not k.startswith("SLURM_") and k != "SNAKEMAKE_PROFILE"}
    env["PATH"] = os.pathsep.join([str(BIN), env.get("PATH", "/usr/bin:/bin"), *SBIN])
    env["SLURM_CONF"] = str(slurm_conf)
    return env


def _cluster(action: str, state: Path, env: dict[str, str]) -> subprocess.CompletedProcess:
    # start may run apt-get (about 15 s on a fresh Debian machine)
    return subprocess.run(["bash", str(CLUSTER_SH), action, str(state)], env=env,
                          stdin=subprocess.DEVNULL, capture_output=True, text=True, timeout=600)


def _pids(state: Path) -> dict[str, int]:
    return {p.stem: int(p.read_text().strip() or 0) for p in (state / "pids").glob("*.pid")}


def _alive(pid: int) -> bool:
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return False
    return stat.rsplit(")", 1)[1].split()[0] not in ("Z", "X")


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    """A running single-node SLURM cluster; always stopped afterwards."""
    state = tmp_path_factory.mktemp("slurm")
    env = _client_env(state / "slurm.conf")
    had_slurm = _which("slurmctld") is not None
    started = {}
    try:
        proc = _cluster("start", state, env)
        started = _pids(state)
        if proc.returncode != 0:
            if not had_slurm and _which("slurmctld") is None:
                pytest.skip("could not install slurm-wlm/munge: " + proc.stderr[-1500:])
            pytest.fail("tests/slurm/cluster.sh start failed:\n" + proc.stderr[-5000:])
        assert set(started) == {"munged", "slurmctld", "slurmd"}, started
        yield state, env
    finally:
        stop = _cluster("stop", state, env)
        left = {n: p for n, p in started.items() if p and _alive(p)}
        assert stop.returncode == 0 and not left, (
            f"cluster.sh stop left {left} running:\n{stop.stderr[-3000:]}")


def _snakemake(cwd: Path, *args: str, env=None, timeout: float = 900):
    return subprocess.run([SNAKEMAKE, *args], cwd=cwd, env=env, stdin=subprocess.DEVNULL,
                          capture_output=True, text=True, timeout=timeout)


def _executed_jobs(text: str, marker: str) -> list[tuple[str, tuple[str, ...]]]:
    """(rule, outputs) of every job block snakemake printed with `marker`, a regex: 'rule'
    for the jobs it hands to an executor, 'localrule' for the jobs it runs itself."""
    jobs, lines = [], text.splitlines()
    for i, line in enumerate(lines):
        m = re.match(rf"^{marker} (\w+):$", line.strip())
        if not m:
            continue
        for nxt in lines[i + 1:i + 4]:
            if nxt.strip().startswith("output:"):
                outs = tuple(s.strip() for s in nxt.split(":", 1)[1].split(","))
                jobs.append((m.group(1), outs))
                break
    return jobs


@pytest.fixture(scope="module")
def dag_jobs(tmp_path_factory):
    """(rule, outputs) of every job of TARGETS, from a dry run in a fresh copy."""
    repo = _copy_repo(tmp_path_factory.mktemp("dry") / "repo")
    proc = _snakemake(repo, *TARGETS, "-n", "--configfile", "config/smoke.yaml")
    assert proc.returncode == 0, proc.stderr[-3000:]
    jobs = _executed_jobs(proc.stdout + proc.stderr, "(?:local)?rule")
    assert jobs, proc.stdout[-3000:]
    return jobs


@pytest.fixture(scope="module")
def slurm_run(cluster, tmp_path_factory):
    state, env = cluster
    repo = _copy_repo(tmp_path_factory.mktemp("slurm_wf") / "repo")
    t0 = time.perf_counter()
    proc = _snakemake(repo, *TARGETS, *SLURM_ARGS, env=env)
    elapsed = time.perf_counter() - t0
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-6000:]
    return repo, proc.stdout + proc.stderr, state, elapsed


@pytest.fixture(scope="module")
def local_run(tmp_path_factory):
    repo = _copy_repo(tmp_path_factory.mktemp("local_wf") / "repo")
    proc = _snakemake(repo, *TARGETS, "-j2", "--configfile", "config/smoke.yaml")
    assert proc.returncode == 0, proc.stderr[-5000:]
    return repo


def _jobcomp(state: Path) -> dict[int, dict[str, str]]:
    """SLURM's record of every finished job (jobcomp/filetxt), by job id."""
    records = {}
    for line in (state / "log" / "jobcomp.log").read_text().splitlines():
        fields = dict(re.findall(r"(\w+)=(\S*)", line))
        if "JobId" in fields:
            records[int(fields["JobId"])] = fields
    return records


def test_every_job_ran_inside_a_slurm_job(slurm_run, dag_jobs):
    repo, log, state, _ = slurm_run
    n_sim = sum(1 for rule, _ in dag_jobs if rule.startswith("simulate_"))
    # the batches, the kernels' compile job they wait for and the aggregate
    assert n_sim == 4 and len(dag_jobs) == n_sim + 2, dag_jobs
    assert sum(1 for rule, _ in dag_jobs if rule == "compile_kernels") == 1

    # The submit host executed nothing itself ...
    assert _executed_jobs(log, "localrule") == []
    # ... it submitted SLURM jobs: the compile job, the simulations in groups of
    # SIM_PER_GROUP, the aggregate.
    submitted = {int(j): Path(p) for j, p in re.findall(
        r"has been submitted with SLURM jobid (\d+) \(log: (\S+?)\)", log)}
    assert len(submitted) == 1 + -(-n_sim // SIM_PER_GROUP) + 1, log[-3000:]

    # SLURM itself recorded each of them as completed, in this working directory.
    records = _jobcomp(state)
    for jobid in submitted:
        assert records[jobid]["JobState"] == "COMPLETED", records.get(jobid)
        assert Path(records[jobid]["WorkDir"]).resolve() == repo.resolve()

    # Every job of the DAG ran exactly once, inside one of those SLURM jobs: its SLURM log
    # (written by slurmd for that job id) shows snakemake running the rule there.
    ran = Counter()
    for jobid, path in submitted.items():
        assert path.name == f"{jobid}.log"
        ran.update(_executed_jobs(path.read_text(), "localrule"))
    assert ran == Counter(dag_jobs)
    assert sum(n for (rule, _), n in ran.items() if rule.startswith("simulate_")) == n_sim


def _runs(repo: Path) -> list[Path]:
    return sorted(p.relative_to(repo) for p in (repo / "results" / "runs").rglob("*.parquet"))


def test_slurm_results_equal_the_local_run_bit_for_bit(slurm_run, local_run, dag_jobs):
    import fiber
    from fiber.run.result import TABLES

    slurm_repo = slurm_run[0]
    expected = sorted(Path(o) for rule, outs in dag_jobs if rule.startswith("simulate_")
                      for o in outs)
    assert _runs(slurm_repo) == _runs(local_run) == expected

    for rel in expected:
        a, b = fiber.read_result(slurm_repo / rel), fiber.read_result(local_run / rel)
        for name in TABLES:
            ta, tb = getattr(a, name), getattr(b, name)
            assert ta.equals(tb) and (ta.dtypes == tb.dtypes).all(), f"{rel}: {name}"
        assert len(a.time_series) > 1, rel
        ma, mb = a.metadata(), b.metadata()
        sa, sb = ma.pop("summary"), mb.pop("summary")
        assert ma == mb, rel
        sa.pop("wall_s"), sb.pop("wall_s")  # the only field that depends on the machine's load
        assert sa == sb, rel

    tables = sorted(p.relative_to(slurm_repo)
                    for p in (slurm_repo / "results" / "tables").glob("*.parquet"))
    assert tables == sorted(p.relative_to(local_run)
                            for p in (local_run / "results" / "tables").glob("*.parquet"))
    assert Path("results/tables/passive_stagger_stats.parquet") in tables
    for rel in tables:
        ta, tb = pd.read_parquet(slurm_repo / rel), pd.read_parquet(local_run / rel)
        assert list(ta.columns) == list(tb.columns), rel
        wall = [c for c in ta.columns if c.startswith("wall_")]  # run times, as above
        assert ta.drop(columns=wall).equals(tb.drop(columns=wall)), rel

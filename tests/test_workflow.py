"""End-to-end checks of the Snakemake workflow on config/smoke.yaml, in a temporary copy.

One module-scoped fixture runs the whole smoke DAG once; the rerun tests then only dry-run
edited configs against that completed copy. Two more runs have copies of their own: the smoke
workflow killed with kill -9 and resumed (compared with the fixture's tables), and
config/pinned.yaml, whose validation verdicts pin the findings the full design reproduces.
Every job imports the package from its copy's src/ (PYTHONPATH), a snapshot of the code.
"""

from __future__ import annotations

import os
import re
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest
import yaml

REPO = Path(__file__).resolve().parents[1]
BIN = Path(sys.executable).parent
SNAKEMAKE = str(BIN / "snakemake")
SMOKE = yaml.safe_load((REPO / "config" / "smoke.yaml").read_text())

pytestmark = pytest.mark.slow


def _copy_repo(dest: Path) -> Path:
    ignore = shutil.ignore_patterns("results", ".snakemake", ".git", "__pycache__", "*.egg-info",
                                    ".pytest_cache", "out")
    shutil.copytree(REPO, dest, ignore=ignore)
    return dest


def _env(cwd: Path) -> dict[str, str]:
    """The jobs import the package from the copy's src/ (a snapshot), not from the
    repository the venv's editable install points at, which may change while they run."""
    env = dict(os.environ)
    if (cwd / "src" / "fiber").is_dir():
        env["PYTHONPATH"] = os.pathsep.join(
            [str(cwd / "src"), *filter(None, [env.get("PYTHONPATH")])])
    return env


def _snakemake(cwd: Path, *args: str, timeout: float = 600) -> subprocess.CompletedProcess:
    return subprocess.run([SNAKEMAKE, *args], cwd=cwd, capture_output=True, text=True,
                          timeout=timeout, env=_env(cwd))


def _smoke_run(tmp_path: Path, configfile: str, limit_s: float = 300) -> Path:
    """A copy of the repository in which ``snakemake -j2 --configfile configfile`` succeeded
    within ``limit_s`` seconds (the studies' smoke tests)."""
    repo = _copy_repo(tmp_path / "repo")
    t0 = time.perf_counter()
    proc = _snakemake(repo, "-j2", "--configfile", configfile)
    assert proc.returncode == 0, proc.stderr[-5000:]
    assert time.perf_counter() - t0 < limit_s
    return repo


def _dry_jobs(cwd: Path, configfile: str) -> list[tuple[str, list[str]]]:
    """(rule, outputs) of every job a dry run would execute."""
    proc = _snakemake(cwd, "-n", "-j1", "--configfile", configfile)
    assert proc.returncode == 0, proc.stderr + proc.stdout
    text = proc.stdout + proc.stderr
    jobs, rule = [], None
    for line in text.splitlines():
        m = re.match(r"^(?:local)?rule (\w+):", line.strip())
        if m:
            rule = m.group(1)
            jobs.append((rule, []))
        elif line.strip().startswith("output:") and jobs:
            jobs[-1][1].extend(s.strip() for s in line.split(":", 1)[1].split(","))
    return jobs


def _write_config(repo: Path, name: str, edit) -> str:
    cfg = yaml.safe_load((repo / "config" / "smoke.yaml").read_text())
    edit(cfg)
    path = repo / "config" / name
    path.write_text(yaml.safe_dump(cfg, sort_keys=False))
    return f"config/{name}"


@pytest.fixture(scope="module")
def smoke(tmp_path_factory):
    repo = _copy_repo(tmp_path_factory.mktemp("wf") / "repo")
    t0 = time.perf_counter()
    proc = _snakemake(repo, "-j2", "--configfile", "config/smoke.yaml")
    elapsed = time.perf_counter() - t0
    assert proc.returncode == 0, proc.stderr[-5000:]
    return repo, elapsed


def _seeds(block: str) -> int:
    return SMOKE[block]["seeds"]


def test_every_expected_output_exists_and_is_sane(smoke):
    repo, _ = smoke
    res = repo / "results"
    n_fe, n_pa = _seeds("fixed_end"), _seeds("passive")
    fr, pl = SMOKE["desmin_study"]["fractions"], SMOKE["desmin_study"]["placements"]
    n_de, n_se = _seeds("desmin_study"), _seeds("sensitivity")
    params = SMOKE["sensitivity"]["parameters"]

    runs = sorted((res / "runs").rglob("*.parquet"))
    counts = {k: sum(1 for p in runs if p.relative_to(res / "runs").parts[0] == k)
              for k in ("passive", "fixed-end", "desmin", "sensitivity", "length_tension", "mesh")}
    assert counts["passive"] == 2 * n_pa
    assert counts["fixed-end"] == 2 * n_fe
    # the drawn conditions, and exactly the ECM-interface links (finding 12)
    n_cond = len(fr) * len(pl) + 1
    assert counts["desmin"] == n_cond * n_de
    assert counts["sensitivity"] == len(params) * 2 * n_se
    # the 3.0 um point of the length-tension sweep reuses the fixed-end runs
    n_lt = sum(1 for x in SMOKE["length_tension"]["sl_activation_um"] if x != 3.0)
    assert counts["length_tension"] == n_lt * 2 * _seeds("length_tension")
    assert counts["mesh"] == len(SMOKE["mesh_check"]["scales"]) * 2 * _seeds("mesh_check")
    for p in runs:  # every batch job has its log, naming each of its runs, and a benchmark
        rel = p.relative_to(res / "runs").with_suffix("")
        rule = {"passive": "simulate_passive", "fixed-end": "simulate_fixed_end",
                "desmin": "simulate_desmin", "sensitivity": "simulate_sensitivity",
                "length_tension": "simulate_length_tension", "mesh": "simulate_mesh"}[rel.parts[0]]
        batch = Path(*rel.parts[1:-1])  # all seeds of one condition are one job ...
        if rel.parts[0] == "desmin" and rel.parts[2] == "nearest_ecm":
            rule = "simulate_desmin_interface"
            batch = Path(rel.parts[1])
        elif rel.parts[0] == "desmin":  # ... or of a fraction ...
            batch = Path(rel.parts[1])
        elif rel.parts[0] == "sensitivity":  # ... or of one direction of every parameter
            batch = Path(rel.parts[2])
        elif (rel.parts[0] == "length_tension"
              and float(rel.parts[1]) < SMOKE["protocols"]["fixed_end"]["sl_activation_um"]):
            rule = "simulate_length_tension_short"  # ... or of the points short of the fixed-end SL
            batch = Path(rel.parts[2])
        log = (res / "logs" / rule / f"{batch}.log").read_text()  # not with_suffix: 0.5 -> 0.log
        assert f"{p.relative_to(repo)} spec" in log and "batch of" in log
        assert (res / "benchmarks" / rule / f"{batch}.tsv").exists()

    stress = pd.read_parquet(res / "tables" / "fixed_end_stress.parquet")
    assert len(stress) == 2 * n_fe + n_cond * n_de
    assert pd.read_csv(res / "tables" / "fixed_end_stress.csv").shape == stress.shape

    summary = pd.read_parquet(res / "tables" / "desmin_summary.parquet")
    assert len(summary) == len(pl) * (len(fr) + 2) + 3  # nearest_ecm: null, its fraction, wild type
    ends = summary[summary["desmin_fraction"].isin([0.0, 1.0])]
    assert ends["attenuation"].round(12).isin([0.0, 1.0]).all()

    for name, key in (("passive_stagger_stats", "sample"), ("passive_zdisk_stats", "zdisk"),
                      ("fixed_end_stagger_stats", "t_activation_s"),
                      ("fixed_end_zdisk_stats", "zdisk"), ("length_tension_stats", "sl_activation_um")):
        st = pd.read_parquet(res / "tables" / f"{name}.parquet")
        assert len(st) > 1 and st[key].is_unique
        p = st["p_value"].dropna()
        assert len(p) and p.between(0, 1).all()
        assert (st["n_wt"] > 0).all() and (st["n_null"] > 0).all()
    passive = pd.read_parquet(res / "tables" / "passive_stagger_stats.parquet")
    assert passive["mean_sl_um"].iloc[-1] == pytest.approx(SMOKE["protocols"]["passive"]["sl_end_um"], abs=0.05)

    sens = pd.read_parquet(res / "tables" / "sensitivity.parquet")
    assert list(sens["parameter"]) == params
    assert sens["sensitivity_percent"].notna().all()
    # myofibrils in parallel: force scales with their number (4 -> 5 / 3)
    row = sens.set_index("parameter").loc["n_myofibrils"]
    assert row["change_plus_percent"] > 10 and row["change_minus_percent"] < -10
    md = (res / "tables" / "table1.md").read_text()
    assert "Number of myofibrils in parallel" in md and md.count("\n|") >= 1 + len(params)

    report = pd.read_csv(res / "tables" / "validation.csv")
    assert {"1 [myofibril force]", "12 [myofibril force]", "5a", "8", "9a", "10", "11"} <= set(report["id"])
    assert set(report["verdict"]) <= {"pass", "fail", "not run"}
    assert "| id | finding |" in (res / "validation.md").read_text()
    # a smoke run's pages say, under their title, that their verdicts test nothing
    for page in (res / "validation.md", res / "tables" / "table1.md"):
        assert "Made from a reduced configuration:** a 4 x 20 mesh" in page.read_text()[:400], page

    for fig in ("fig2", "fig3", "fig4", "fig5", "fig6", "fig7", "length_tension"):
        png = res / "figures" / f"{fig}.png"
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 10_000
        assert (res / "figures" / f"{fig}.pdf").read_bytes()[:5] == b"%PDF-"


SUMMARY_COLUMNS = ("fixed_end_stress_kPa", "fixed_end_stress_myofibril_kPa",
                   "fixed_end_stress_total_kPa", "fixed_end_force_nN", "final_mean_stagger_um",
                   "time_of_peak_s")


def test_stress_table_is_the_run_files_and_obeys_the_physics(smoke):
    """Each row of fixed_end_stress is its run file's summary, which is the peak of the
    file's own force trace; and the numbers obey what the model must do."""
    import fiber

    repo, _ = smoke
    res = repo / "results"
    stress = pd.read_parquet(res / "tables" / "fixed_end_stress.parquet")
    files = sorted((res / "runs" / "fixed-end").rglob("*.parquet"))
    files += sorted((res / "runs" / "desmin").rglob("*.parquet"))
    assert len(files) == len(stress)
    key = ["study", "desmin_fraction", "placement", "seed"]
    rows = stress.set_index(key)
    assert rows.index.is_unique
    for path in files:
        r = fiber.read_result(path)
        study = "fixed-end" if "fixed-end" in path.parts else "desmin"
        placement = r.desmin.placement if 0 < r.desmin.fraction < 1 else ""
        row = rows.loc[(study, r.desmin.fraction, placement, r.seed)]
        for col in SUMMARY_COLUMNS:
            assert row[col] == r.summary[col], (path, col)
        act = r.time_series[r.time_series["phase"] == "activation"]
        assert row["fixed_end_stress_myofibril_kPa"] == act["stress_myofibril_kPa"].max(), path
        assert row["fixed_end_stress_total_kPa"] == act["stress_total_kPa"].max(), path
        assert row["time_of_peak_s"] == act.loc[act["stress_kPa"].idxmax(), "t_activation_s"]

    p_max = SMOKE["model"].get("max_contractile_stress_kPa", fiber.Params().max_contractile_stress_kPa)
    # the paper's stress is the myofibril force over the myofibril area (M-13)
    assert (stress["fixed_end_stress_kPa"] == stress["fixed_end_stress_myofibril_kPa"]).all()
    assert (stress["fixed_end_stress_myofibril_kPa"] > 0.2 * p_max).all()
    assert (stress["fixed_end_stress_myofibril_kPa"] < p_max).all()  # activated at 3 um
    # the ECM carries load in parallel with the myofibrils
    assert (stress["fixed_end_stress_total_kPa"] > stress["fixed_end_stress_myofibril_kPa"]).all()
    fe = stress[stress["study"] == "fixed-end"].set_index(["condition", "seed"])
    wt, null = fe.xs("wt"), fe.xs("null")
    assert sorted(wt.index) == sorted(null.index) == list(range(1, _seeds("fixed_end") + 1))
    # paired by seed: without desmin the myofibrils carry less and stagger more
    assert (wt["fixed_end_stress_myofibril_kPa"] > null["fixed_end_stress_myofibril_kPa"]).all()
    assert (null["final_mean_stagger_um"] > 2 * wt["final_mean_stagger_um"]).all()


def test_workflow_and_run_one_give_identical_results(smoke):
    import fiber
    from fiber.studies.specs import RunSpec, run_one

    repo, _ = smoke
    path = repo / "results" / "runs" / "desmin" / "0.5" / "ecm" / "seed1.parquet"
    meta = fiber.read_metadata(path)
    spec = RunSpec.create(protocol={"kind": "fixed-end", **SMOKE["protocols"]["fixed_end"]},
                          desmin=0.5, placement="ecm", seed=1, params=SMOKE["model"])
    result = run_one(spec)
    assert result.summary["fixed_end_stress_kPa"] == meta["summary"]["fixed_end_stress_kPa"]
    assert result.summary["final_mean_stagger_um"] == meta["summary"]["final_mean_stagger_um"]


def test_every_job_has_a_benchmark_and_the_design_benchmark_splits_them(smoke, benchmark_script):
    """benchmarks/design.py reads the finished workflow's own files: one benchmark next to
    every job's log, one summary line per run in its batch's log."""
    design = benchmark_script("design")
    repo, elapsed = smoke
    res = repo / "results"
    split = design.split(res, 2, elapsed)
    assert split["logs_without_benchmark"] == []
    assert split["jobs_benchmarked"] == sum(1 for _ in (res / "logs").rglob("*.log"))
    assert split["runs"] == sum(1 for _ in (res / "runs").rglob("*.parquet"))
    assert split["sim_jobs"] == sum(1 for _ in (res / "logs").glob("simulate_*/**/*.log"))
    assert split["compile_s"] > 0 and split["figures_s"] > 0 and split["other_s"] > 0
    # each batch's time covers its runs and the writes, each job's benchmark its batch
    assert 0 < split["runs_wall_s"] and split["write_s"] > 0 and split["sim_startup_s"] > 0
    assert split["descending_runs"] == 0  # the smoke sweep stops short of the fixed-end SL
    assert 0 <= split["outside_jobs_core_s"] < 2 * elapsed
    report = pd.read_csv(res / "tables" / "validation.csv")
    assert design.verdicts(res) == report["verdict"].value_counts().to_dict()


def test_design_benchmark_compares_tables_without_their_run_times(smoke, tmp_path,
                                                                  benchmark_script):
    design = benchmark_script("design")
    repo, _ = smoke
    before = design.table_digests(repo / "results")
    stress = pd.read_parquet(repo / "results" / "tables" / "fixed_end_stress.parquet")
    (tmp_path / "tables").mkdir()
    copy = tmp_path / "tables" / "fixed_end_stress.parquet"
    stress.assign(wall_s=stress["wall_s"] * 2).to_parquet(copy)
    assert design.table_digests(tmp_path) == {copy.name: before[copy.name]}
    stress.assign(fixed_end_stress_kPa=stress["fixed_end_stress_kPa"] + 1e-9).to_parquet(copy)
    assert design.table_digests(tmp_path)[copy.name] != before[copy.name]


def test_complete_run_has_nothing_to_do(smoke):
    repo, _ = smoke
    proc = _snakemake(repo, "-n", "--configfile", "config/smoke.yaml")
    assert proc.returncode == 0
    assert "Nothing to be done" in proc.stdout + proc.stderr


def test_editing_desmin_modulus_reruns_desmin_jobs_but_no_null_job(smoke):
    repo, _ = smoke
    cfg = _write_config(repo, "edit_desmin.yaml",
                        lambda c: c["model"].update(desmin_modulus_MPa=5.0))
    jobs = _dry_jobs(repo, cfg)
    rules = [r for r, _ in jobs]
    sim_outputs = {o for r, outs in jobs if r.startswith("simulate_") for o in outs}
    expected = {str(p.relative_to(repo)) for p in (repo / "results" / "runs").rglob("*.parquet")
                if "/null/" not in str(p)}
    assert sim_outputs == expected
    assert not any("/null/" in o for o in sim_outputs)
    assert {"aggregate_stress", "aggregate_sensitivity", "aggregate_passive",
            "aggregate_fixed_end"} <= set(rules)
    assert "fig2" not in rules  # Fig 2 does not depend on desmin


def test_adding_a_fraction_adds_its_jobs_and_the_aggregates(smoke):
    repo, _ = smoke
    cfg = _write_config(repo, "edit_fraction.yaml",
                        lambda c: c["desmin_study"]["fractions"].append(0.25))
    jobs = _dry_jobs(repo, cfg)
    counts = pd.Series([r for r, _ in jobs]).value_counts().to_dict()
    # one batch job: every placement, all seeds
    assert counts == {"simulate_desmin": 1, "aggregate_stress": 1, "fig7": 1, "validation": 1, "all": 1}
    outs = [o for r, outs in jobs if r == "simulate_desmin" for o in outs]
    assert all("/0.25/" in o for o in outs)
    assert len(outs) == len(SMOKE["desmin_study"]["placements"]) * _seeds("desmin_study")


def test_changing_a_figure_style_reruns_only_that_figure(smoke):
    repo, _ = smoke
    cfg = _write_config(repo, "edit_style.yaml",
                        lambda c: c["figures"]["fig4"].update(marker_size=6))
    assert sorted(r for r, _ in _dry_jobs(repo, cfg)) == ["all", "fig4"]


def test_report_has_every_figure_with_a_caption(smoke):
    repo, _ = smoke
    proc = _snakemake(repo, "--configfile", "config/smoke.yaml", "--report", "results/report.html")
    assert proc.returncode == 0, proc.stderr[-3000:]
    html = (repo / "results" / "report.html").read_text(errors="replace")
    for fig in ("fig2", "fig3", "fig4", "fig5", "fig6", "fig7", "length_tension"):
        assert f"{fig}.png" in html
    for caption in sorted((repo / "workflow" / "report").glob("fig*.rst")):
        first_words = caption.read_text().split("**")[1]  # e.g. "Figure 4."
        assert first_words in html, caption.name
    # the validation report and its table, with their captions
    assert '"results/validation.md": {"name": "validation.md"' in html
    assert '"results/tables/validation.csv": {"name": "validation.csv"' in html
    assert "<strong>Validation.</strong>" in html and "<strong>Validation table.</strong>" in html
    assert "Made from a reduced configuration:</strong> a 4 x 20 mesh" in html


def test_lint_and_format_clean():
    proc = _snakemake(REPO, "--lint")
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "Congratulations" in proc.stdout + proc.stderr
    fmt = subprocess.run([str(BIN / "snakefmt"), "--check", "workflow/Snakefile", "workflow/rules"],
                         cwd=REPO, capture_output=True, text=True)
    assert fmt.returncode == 0, fmt.stderr


BAD_CONFIGS = [
    (lambda c: c.update(unknown_block=1), "unknown_block"),
    (lambda c: c["passive"].update(seeds="ten"), "seeds"),
    (lambda c: c["desmin_study"]["fractions"].append(1.5), "desmin_study.fractions[2]"),
    (lambda c: c["desmin_study"]["placements"].append("edge"), "desmin_study.placements[3]"),
    (lambda c: c["sensitivity"].update(parameters=["n_myofibrils", "spring"]), "sensitivity.parameters[1]"),
    (lambda c: c["model"].update(desmin_modulus=3.7), "desmin_modulus"),
    (lambda c: c["protocols"]["fixed_end"].update(activation_duration_s=-1), "activation_duration_s"),
    (lambda c: c.update(integrator="rk4"), ("'integrator'", "'rk4'", "allowed: default, paper")),
    (lambda c: c.update(integrator=3), "integrator"),
    (lambda c: c["figures"]["common"].update(wt_color="blackish"), "figures.common.wt_color"),
    (lambda c: c["figures"]["fig7"]["colors"].update(ecm="#12345"), "figures.fig7.colors.ecm"),
    (lambda c: c["figures"]["fig4"].update(dpi=0), "dpi"),
    (lambda c: c["figures"]["fig4"].update(markersize=3), "markersize"),
    (lambda c: c["mesh_check"].update(scales=[-0.5]), "scales"),
    (lambda c: c["desmin_study"].update(placements=[]), "placements"),
    (lambda c: c["sensitivity"].update(seeds=5), "sensitivity.seeds"),
    (lambda c: c["length_tension"].update(sl_activation_um=[1.5]), "length_tension.sl_activation_um[0]"),
    (lambda c: c.update(targets=["scale"]), "scale is a target but scale_study.enabled is false"),
]


def _parts(key) -> tuple[str, ...]:
    return (key,) if isinstance(key, str) else key


@pytest.mark.parametrize("edit, key", BAD_CONFIGS)
def test_bad_config_is_rejected_naming_the_key(edit, key):
    """The Snakefile's checks in order, in this process: fiber.studies.config.check_config (the
    config models and the studies), then the schema generated from those models (Snakemake's
    validate, as the Snakefile calls it)."""
    from snakemake.exceptions import WorkflowError
    from snakemake.utils import validate

    from fiber.studies.config import check_config
    from fiber.studies.paper.design import DesignError, merged_config

    cfg = merged_config(REPO / "config" / "config.yaml", REPO / "config" / "smoke.yaml")
    edit(cfg)  # the smoke config's values win the merge key by key, so this is the edited file
    with pytest.raises((WorkflowError, DesignError)) as exc:
        check_config(cfg)
        validate(cfg, str(REPO / "workflow" / "schemas" / "config.schema.yaml"))
    for part in _parts(key):
        assert part in str(exc.value)


# Through the workflow itself: one case of the schema, of the design, of the colours and the
# integrator (the case: it used to pass a dry run).
@pytest.mark.parametrize("edit, key", [BAD_CONFIGS[i] for i in (0, 2, 7, 9)])
def test_bad_config_fails_before_any_job_naming_the_key(tmp_path, edit, key):
    repo = tmp_path / "repo"
    shutil.copytree(REPO / "config", repo / "config")
    shutil.copytree(REPO / "workflow", repo / "workflow",
                    ignore=shutil.ignore_patterns("__pycache__"))
    cfg = _write_config(repo, "bad.yaml", edit)
    procs = [_snakemake(repo, "-j1", "--configfile", cfg)]
    if "integrator" in str(key):
        procs.append(_snakemake(repo, "-n", "-j1", "--configfile", cfg))
    for p in procs:
        assert p.returncode != 0
        for part in _parts(key):
            assert part in p.stdout + p.stderr, p.stderr[-2000:]
        assert "rule " not in p.stdout  # no job was scheduled
    assert not (repo / "results").exists()


# ---------------------------------------------------------------- interruption and corruption
def _copy_finished(done: Path, dest: Path, *leave_out: str) -> Path:
    """A copy of a finished workflow run (results and Snakemake's records, mtimes kept)."""
    shutil.copytree(done, dest, symlinks=True, ignore=shutil.ignore_patterns("locks", *leave_out))
    return dest


def _tables(repo: Path) -> dict[str, pd.DataFrame]:
    tables = repo / "results" / "tables"
    out = {p.name: pd.read_parquet(p) for p in sorted(tables.glob("*.parquet"))}
    out["validation.csv"] = pd.read_csv(tables / "validation.csv")
    return out


def test_kill_and_resume_gives_the_uninterrupted_results(smoke, tmp_path):
    """kill -9 of the whole snakemake process group mid-run, then the documented recovery
    (snakemake --unlock, the same command again) ends with the tables of an uninterrupted run.
    The run starts from a copy of the finished smoke workflow without the run files of the
    partial-desmin, Table 1, length-tension and mesh-check studies and without its tables (what a
    half-done run looks like, at half the cost of starting from nothing)."""
    done, _ = smoke
    repo = _copy_finished(done, tmp_path / "repo")
    runs = repo / "results" / "runs"
    for study in ("desmin", "sensitivity", "length_tension", "mesh"):
        shutil.rmtree(runs / study)
    shutil.rmtree(repo / "results" / "tables")  # else the up-to-date aggregates need no runs
    (repo / "results" / "validation.md").unlink()
    n_kept = len(list(runs.rglob("*.parquet")))
    cmd = [SNAKEMAKE, "-j2", "--configfile", "config/smoke.yaml"]
    log = (tmp_path / "first.log").open("w")
    proc = subprocess.Popen(cmd, cwd=repo, stdout=log, stderr=subprocess.STDOUT, env=_env(repo),
                            start_new_session=True)  # its own process group, jobs included
    n_total = len(list((done / "results" / "runs").rglob("*.parquet")))
    assert n_total - n_kept >= 20
    deadline = time.monotonic() + 300
    try:
        while len(list(runs.rglob("*.parquet"))) < n_kept + 6:
            assert proc.poll() is None, "the workflow ended before it could be interrupted"
            assert time.monotonic() < deadline, "no run files after 300 s"
            time.sleep(0.1)
    finally:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
        log.close()
    n_before = len(list(runs.rglob("*.parquet")))
    assert n_kept + 6 <= n_before < n_total
    assert proc.returncode == -signal.SIGKILL

    # the killed run left its lock: the same command refuses to start and says how to go on
    again = _snakemake(repo, *cmd[1:])
    text = again.stdout + again.stderr
    assert again.returncode != 0 and "--unlock" in text, text
    # the documented recovery (README, docs/how-to/recover-after-a-crash.md): unlock, then the same command (the
    # default profile sets rerun-incomplete, so the jobs that were cut off run again)
    assert _snakemake(repo, "--unlock", "--configfile", "config/smoke.yaml").returncode == 0
    resumed = _snakemake(repo, *cmd[1:])
    assert resumed.returncode == 0, resumed.stderr[-5000:]
    dry = _snakemake(repo, "-n", "--configfile", "config/smoke.yaml")
    assert "Nothing to be done" in dry.stdout + dry.stderr

    # nothing half-written is left: every run file reads, no temporary file remains
    import fiber

    assert sorted(p.relative_to(repo) for p in runs.rglob("*.parquet")) == sorted(
        p.relative_to(done) for p in (done / "results" / "runs").rglob("*.parquet"))
    assert not list((repo / "results").rglob("*.tmp"))
    for path in runs.rglob("*.parquet"):
        fiber.read_result(path)

    ours, theirs = _tables(repo), _tables(done)
    assert sorted(ours) == sorted(theirs) and len(ours) > 15
    for name, table in ours.items():
        other = theirs[name]
        assert list(table.columns) == list(other.columns), name
        wall = [c for c in table.columns if c.startswith("wall_")]  # run times differ
        pd.testing.assert_frame_equal(table.drop(columns=wall), other.drop(columns=wall),
                                      check_exact=True, obj=name)
    assert (repo / "results" / "tables" / "table1.md").read_text() == (
        done / "results" / "tables" / "table1.md").read_text()


def test_corrupt_run_file_is_named_in_the_aggregate_log(smoke, tmp_path):
    repo = _copy_finished(smoke[0], tmp_path / "repo", "figures", "report.html")
    rel = "results/runs/passive/null/seed2.parquet"
    data = (repo / rel).read_bytes()
    (repo / rel).write_bytes(data[: len(data) // 3])  # e.g. a copy cut short
    target = "results/tables/passive_stagger_stats.parquet"
    proc = _snakemake(repo, target, "-j1", "--configfile", "config/smoke.yaml")
    assert proc.returncode != 0
    assert re.findall(r"^(?:local)?rule (\w+):", proc.stdout + proc.stderr, re.M) == [
        "aggregate_passive"]  # the newer (corrupt) input reruns the aggregate, nothing else
    log = (repo / "results" / "logs" / "aggregate_passive.log").read_text()
    assert f"{rel}: not a readable fiber result file" in log
    assert f"rm {rel} && snakemake -j2 {rel}" in log  # what to do, with this file's path
    assert "magic bytes" in log  # pyarrow's reason is kept


# ---------------------------------------------------------------- pinned findings
# What the full design (config/config.yaml) reproduces today (README "What is reproduced",
# docs/explanation/reproduction.md). config/pinned.yaml keeps the paper's mesh and protocols with fewer
# seeds and only the runs these findings read, about 2 min on 2 cores.
PINNED = ("1 [myofibril force]", "4 [total force]", "5a", "5c", "6a", "7a", "7b", "8",
          "9a", "9b", "9c", "9d", "10", "11")


def test_findings_reproduced_today_still_pass(tmp_path):
    repo = _copy_repo(tmp_path / "repo")
    target = "results/tables/validation.csv"
    proc = _snakemake(repo, target, "-j2", "--configfile", "config/pinned.yaml", timeout=900)
    assert proc.returncode == 0, proc.stderr[-5000:]
    report = pd.read_csv(repo / target).set_index("id")
    verdicts = report.loc[list(PINNED), "verdict"]
    failed = verdicts[verdicts != "pass"]
    assert failed.empty, "no longer reproduced:\n" + report.loc[failed.index, ["model", "tolerance"]].to_string()

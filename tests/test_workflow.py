"""End-to-end checks of the Snakemake workflow on config/smoke.yaml, in a temporary copy.

One module-scoped fixture runs the whole smoke DAG once; the rerun tests then only dry-run
edited configs against that completed copy.
"""

from __future__ import annotations

import re
import shutil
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


def _snakemake(cwd: Path, *args: str, timeout: float = 600) -> subprocess.CompletedProcess:
    return subprocess.run([SNAKEMAKE, *args], cwd=cwd, capture_output=True, text=True,
                          timeout=timeout)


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


def test_smoke_runs_fast(smoke):
    _, elapsed = smoke
    # target < 2 min on 2 cores; leave headroom for a loaded CI machine
    assert elapsed < 180, f"smoke workflow took {elapsed:.0f} s"


def test_every_expected_output_exists_and_is_sane(smoke):
    repo, _ = smoke
    res = repo / "results"
    n_fe, n_pa = _seeds("fixed_end"), _seeds("passive")
    fr, pl = SMOKE["desmin_study"]["fractions"], SMOKE["desmin_study"]["placements"]
    n_de, n_se = _seeds("desmin_study"), _seeds("sensitivity")
    params = SMOKE["sensitivity"]["parameters"]

    runs = sorted((res / "runs").rglob("*.parquet"))
    counts = {k: sum(1 for p in runs if p.relative_to(res / "runs").parts[0] == k)
              for k in ("passive", "fixed-end", "desmin", "sensitivity", "length-tension", "mesh")}
    assert counts["passive"] == 2 * n_pa
    assert counts["fixed-end"] == 2 * n_fe
    assert counts["desmin"] == len(fr) * len(pl) * n_de
    assert counts["sensitivity"] == len(params) * 2 * n_se
    # the 3.0 um point of the length-tension sweep reuses the fixed-end runs
    n_lt = sum(1 for x in SMOKE["length_tension"]["sl_activation_um"] if x != 3.0)
    assert counts["length-tension"] == n_lt * 2 * _seeds("length_tension")
    assert counts["mesh"] == len(SMOKE["mesh_check"]["scales"]) * 2 * _seeds("mesh_check")
    for p in runs:  # every job has its log and benchmark
        rel = p.relative_to(res / "runs").with_suffix("")
        rule = {"passive": "simulate_passive", "fixed-end": "simulate_fixed_end",
                "desmin": "simulate_desmin", "sensitivity": "simulate_sensitivity",
                "length-tension": "simulate_length_tension", "mesh": "simulate_mesh"}[rel.parts[0]]
        sub = Path(*rel.parts[1:])
        assert (res / "logs" / rule / sub).with_suffix(".log").stat().st_size > 0
        assert (res / "benchmarks" / rule / sub).with_suffix(".tsv").exists()

    stress = pd.read_parquet(res / "tables" / "fixed_end_stress.parquet")
    assert len(stress) == 2 * n_fe + len(fr) * len(pl) * n_de
    assert stress["fixed_end_stress_kPa"].between(1, 2000).all()
    assert pd.read_csv(res / "tables" / "fixed_end_stress.csv").shape == stress.shape

    summary = pd.read_parquet(res / "tables" / "desmin_summary.parquet")
    assert len(summary) == len(pl) * (len(fr) + 2)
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
    assert {"1 [myofibril force]", "5a", "8", "9a", "10", "11"} <= set(report["id"])
    assert set(report["verdict"]) <= {"pass", "fail", "not run"}
    assert "| id | finding |" in (res / "validation.md").read_text()

    for fig in ("fig2", "fig3", "fig4", "fig5", "fig6", "fig7", "length_tension"):
        png = res / "figures" / f"{fig}.png"
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 10_000
        assert (res / "figures" / f"{fig}.pdf").read_bytes()[:5] == b"%PDF-"


def test_workflow_and_run_one_give_identical_results(smoke):
    import fiber
    from fiber.study import RunSpec, run_one

    repo, _ = smoke
    path = repo / "results" / "runs" / "desmin" / "0.5" / "ecm" / "seed1.parquet"
    meta = fiber.read_metadata(path)
    spec = RunSpec.create(protocol={"kind": "fixed-end", **SMOKE["protocols"]["fixed_end"]},
                          desmin=0.5, placement="ecm", seed=1, params=SMOKE["model"])
    result = run_one(spec)
    assert result.summary["fixed_end_stress_kPa"] == meta["summary"]["fixed_end_stress_kPa"]
    assert result.summary["final_mean_stagger_um"] == meta["summary"]["final_mean_stagger_um"]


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
    n = len(SMOKE["desmin_study"]["placements"]) * _seeds("desmin_study")
    assert counts == {"simulate_desmin": n, "aggregate_stress": 1, "fig7": 1, "validation": 1, "all": 1}
    assert all("/0.25/" in o for r, outs in jobs if r == "simulate_desmin" for o in outs)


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


def test_lint_and_format_clean():
    proc = _snakemake(REPO, "--lint")
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "Congratulations" in proc.stdout + proc.stderr
    fmt = subprocess.run([str(BIN / "snakefmt"), "--check", "Snakefile", "workflow/rules"],
                         cwd=REPO, capture_output=True, text=True)
    assert fmt.returncode == 0, fmt.stderr


@pytest.mark.parametrize("edit, key", [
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
    (lambda c: c["sensitivity"].update(seeds=5), "sensitivity.seeds"),
    (lambda c: c["length_tension"].update(sl_activation_um=[1.5]), "length_tension.sl_activation_um[0]"),
])
def test_bad_config_fails_before_any_job_naming_the_key(tmp_path, edit, key):
    repo = tmp_path / "repo"
    shutil.copytree(REPO / "config", repo / "config")
    shutil.copytree(REPO / "workflow", repo / "workflow",
                    ignore=shutil.ignore_patterns("__pycache__"))
    shutil.copy(REPO / "Snakefile", repo / "Snakefile")
    cfg = _write_config(repo, "bad.yaml", edit)
    procs = [_snakemake(repo, "-j1", "--configfile", cfg)]
    if "integrator" in str(key):  # the case: it used to pass a dry run
        procs.append(_snakemake(repo, "-n", "-j1", "--configfile", cfg))
    for p in procs:
        assert p.returncode != 0
        for part in (key,) if isinstance(key, str) else key:
            assert part in p.stdout + p.stderr, p.stderr[-2000:]
        assert "rule " not in p.stdout  # no job was scheduled
    assert not (repo / "results").exists()

"""Results stay right after code edits: kernels recompile, the workflow reruns what an edit
affects, and runs of different code are never aggregated together (fiber.provenance)."""

from __future__ import annotations

import importlib.util
import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest
from jit_stats import CACHE_STATS

import fiber
from fiber import provenance
from fiber.numerics import jit_cache
from fiber.studies.paper import aggregate as A

REPO = Path(__file__).resolve().parents[1]
PYTHON = sys.executable
SNAKEMAKE = str(Path(sys.executable).parent / "snakemake")
IGNORE = shutil.ignore_patterns("results", ".snakemake", ".git", "__pycache__", "*.egg-info",
                                ".pytest_cache", "out", "build")


def _env(src: Path) -> dict[str, str]:
    """Make subprocesses import the package copy under ``src``, not the installed one."""
    return {**os.environ, "PYTHONPATH": str(src)}


def _edit(path: Path, extra: str) -> None:
    path.write_text(path.read_text() + extra)


# A wrapper appended to constitutive.py rebinds the law the kernels import: twice the passive
# tension, whatever the body of the original looks like.
DOUBLE_PASSIVE = '''

_original_passive_tension = passive_tension


@njit(cache=True)
def passive_tension(length_um, p_nN, m_um, lam_um):
    pt, dpt = _original_passive_tension(length_um, p_nN, m_um, lam_um)
    return 2.0 * pt, 2.0 * dpt
'''

RUN = """
import json, fiber
r = fiber.simulate(fiber.FixedEnd(sl_activation_um=2.6, activation_duration_s=0.05),
                   fiber.Params(n_myofibrils=3, n_sarcomeres=10), fiber.Desmin(fraction=0.0), seed=1)
print(json.dumps({"file": fiber.__file__, "stress": r.time_series["stress_kPa"].tolist()}))
"""


def _fingerprint(src: Path) -> str:
    code = "from fiber import provenance; print(provenance.source_fingerprint())"
    proc = subprocess.run([PYTHON, "-c", code], env=_env(src), capture_output=True, text=True,
                          timeout=120)
    assert proc.returncode == 0, proc.stderr[-3000:]
    return proc.stdout.strip()


def _run_copy(src: Path) -> dict:
    proc = subprocess.run([PYTHON, "-c", RUN], env=_env(src), capture_output=True, text=True,
                          timeout=300)
    assert proc.returncode == 0, proc.stderr[-3000:]
    return json.loads(proc.stdout.strip().splitlines()[-1])


def test_editing_a_law_recompiles_the_kernels_that_inline_it(tmp_path):
    src = tmp_path / "src"
    shutil.copytree(REPO / "src" / "fiber", src / "fiber", ignore=IGNORE)
    before = _run_copy(src)  # the code of the original: its kernels, compiled or cached
    assert Path(before["file"]).is_relative_to(src)
    _edit(src / "fiber" / "model" / "constitutive.py", DOUBLE_PASSIVE)
    after = _run_copy(src)  # kernels.py is unchanged: numba alone would load its old code
    assert after["stress"] != before["stress"], "the kernels kept the old passive law"


def test_package_kernels_are_stamped_other_functions_are_not(tmp_path):
    from fiber.numerics import kernels
    locator = kernels.elastic_forces._cache._impl.locator
    assert isinstance(locator, jit_cache.PackageCacheLocator)
    assert locator.get_source_stamp() == ("fiber", provenance.source_fingerprint())
    stamp = provenance.source_fingerprint()
    assert Path(locator.get_cache_path()) == Path(jit_cache.cache_root()) / stamp / "numerics"
    (tmp_path / "elsewhere.py").write_text(
        "from numba import njit\n\n@njit(cache=True)\ndef f(x):\n    return x\n")
    spec = importlib.util.spec_from_file_location("elsewhere", tmp_path / "elsewhere.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    other = mod.f._cache._impl.locator
    assert not isinstance(other, jit_cache.PackageCacheLocator)
    assert Path(other.get_cache_path()) != Path(locator.get_cache_path())


COUNT_MISSES = """
import fiber
fiber.simulate(fiber.FixedEnd(sl_activation_um=2.6, activation_duration_s=0.05),
               fiber.Params(n_myofibrils=3, n_sarcomeres=10), seed=1)
""" + CACHE_STATS


def test_a_copy_of_the_code_elsewhere_loads_the_kernels_compiled_for_it(tmp_path):
    """The cache is keyed by the code's fingerprint, not the source's path (fiber.numerics.jit_cache):
    once this process has run a simulation, a copy of the package in another folder runs the
    same one without compiling anything."""
    fiber.simulate(fiber.FixedEnd(sl_activation_um=2.6, activation_duration_s=0.05),
                   fiber.Params(n_myofibrils=3, n_sarcomeres=10), seed=1)
    src = tmp_path / "src"
    shutil.copytree(REPO / "src" / "fiber", src / "fiber", ignore=IGNORE)
    proc = subprocess.run([PYTHON, "-c", COUNT_MISSES], env=_env(src), capture_output=True,
                          text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-3000:]
    copy = json.loads(proc.stdout.strip().splitlines()[-1])
    assert Path(copy["file"]).is_relative_to(src)
    assert copy["misses"] == {} and copy["hits"] > 0


def test_an_unwritable_cache_root_falls_back_to_numbas_own_place(tmp_path):
    blocked = tmp_path / "blocked"
    blocked.write_text("a file where the cache folder would go")
    code = ("import fiber; from fiber.numerics import kernels; "
            "print(kernels.elastic_forces._cache._impl.locator.get_cache_path())")
    env = {**os.environ, "NUMBA_CACHE_DIR": str(blocked)}
    proc = subprocess.run([PYTHON, "-c", code], env=env, capture_output=True, text=True,
                          timeout=120)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert not Path(proc.stdout.strip()).is_relative_to(blocked / "fiber")


def test_a_locator_override_that_bypasses_the_stamp_is_reported():
    env = {**os.environ, "NUMBA_CACHE_LOCATOR_CLASSES": "InTreeCacheLocator"}
    proc = subprocess.run([PYTHON, "-c", "import fiber"], env=env, capture_output=True,
                          text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "bypasses fiber.numerics.jit_cache.PackageCacheLocator" in proc.stderr


def test_the_static_closure_covers_every_module_a_run_loads():
    # The simulation fingerprint (results, rerun triggers, the kernels' cache stamp) is read
    # from the import statements; a run must load no package module outside it, and no study.
    code = ("import sys, fiber\n"
            "fiber.simulate(fiber.FixedEnd(activation_duration_s=0.02), "
            "fiber.Params(n_myofibrils=2, n_sarcomeres=6), fiber.Desmin(fraction=0.0), seed=1)\n"
            "print(' '.join(sorted(m for m in sys.modules if m.split('.')[0] == 'fiber')))")
    proc = subprocess.run([PYTHON, "-c", code], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-3000:]
    loaded = {f"fiber/{m.removeprefix('fiber').lstrip('.').replace('.', '/')}" for m in proc.stdout.split()}
    static = {f"fiber/{rel[:-3]}".removesuffix("/__init__") for rel in provenance.closure(provenance.RESULT_MAKER)}
    static = {s.removesuffix("/") for s in static}
    loaded = {s.removesuffix("/") for s in loaded}
    assert loaded <= static, loaded - static
    assert not any(s.startswith("fiber/studies") for s in static)


def test_a_module_counts_where_it_is_imported_even_inside_a_function(tmp_path):
    script = tmp_path / "job.py"
    script.write_text("def main():\n    from fiber.studies.paper import figures\n")
    rels = provenance.closure(script=script)
    assert "studies/paper/figures.py" in rels and "model/constitutive.py" in rels
    assert "run/simulation.py" not in rels
    other = tmp_path / "other.py"
    other.write_text("import fiber.studies.paper.figures  # the same code, another script\n")
    assert provenance.script_fingerprint(script) != provenance.script_fingerprint(other)
    with pytest.raises(ValueError, match="not a module of fiber"):
        provenance.closure("fiber.nowhere")


# ------------------------------------------------------------------ mixed-code refusal

def _result_file(path: Path, seed: int, code: str | None) -> Path:
    """A result file with no tables (enough for the sensitivity study) made by ``code``."""
    summary = {"fixed_end_stress_kPa": 100.0 + seed}
    if code is not None:
        summary["source_fingerprint"] = code
    empty = pd.DataFrame()
    r = fiber.Result(protocol=fiber.FixedEnd(), params=fiber.Params(),
                     desmin=fiber.Desmin(fraction=1.0), seed=seed, integrator="default",
                     summary=summary, time_series=empty, stagger=empty, sl_trace=empty,
                     sarcomeres=empty)
    return r.to_parquet(path)


def test_runs_of_different_code_are_refused(tmp_path):
    current = provenance.source_fingerprint()
    codes = [current, current, current, "0123456789abcdef", None]
    paths = [_result_file(tmp_path / f"seed{i}.parquet", i, c) for i, c in enumerate(codes)]
    labels = [{"study": "sensitivity"}] * len(paths)
    assert len(A.reduce_paths(paths[:3], labels[:3])) == 3  # one code: fine
    with pytest.raises(A.MixedCodeError) as err:
        A.reduce_paths(paths, labels)
    msg = str(err.value)
    assert "5 runs were made by 3 different versions" in msg
    assert f"3 run(s) with {current} (the current code)" in msg
    assert "1 run(s) with 0123456789abcdef, e.g. " + str(paths[3]) in msg
    assert "1 run(s) with unknown (older files" in msg and str(paths[4]) in msg
    assert "--forcerun" in msg and "allow_mixed_code=True" in msg
    mixed = A.reduce_paths(paths, labels, allow_mixed_code=True)
    assert [r["source_fingerprint"] for r in mixed] == [*codes[:4], "unknown"]


# ------------------------------------------------------------------ workflow reruns

TARGETS = ("results/figures/fig2.png", "results/runs/fixed-end/null/seed1.parquet")


def _snakemake(repo: Path, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run([SNAKEMAKE, "--configfile", "config/smoke.yaml", *args, *TARGETS],
                          cwd=repo, env=_env(repo / "src"), capture_output=True, text=True,
                          timeout=600)


def _dry_rules(repo: Path) -> list[str]:
    """Rules of the jobs a dry run would execute (as in tests/test_workflow.py)."""
    proc = _snakemake(repo, "-n", "-j1")
    assert proc.returncode == 0, proc.stderr + proc.stdout
    return [m.group(1) for line in (proc.stdout + proc.stderr).splitlines()
            if (m := re.match(r"^(?:local)?rule (\w+):", line.strip()))]


@pytest.fixture(scope="module")
def workflow_copy(tmp_path_factory):
    repo = tmp_path_factory.mktemp("wf") / "repo"
    shutil.copytree(REPO, repo, ignore=IGNORE)
    proc = _snakemake(repo, "-j2")
    assert proc.returncode == 0, proc.stderr[-5000:]
    meta = fiber.read_metadata(repo / TARGETS[1])
    assert meta["summary"]["source_fingerprint"] == _fingerprint(repo / "src")  # the copy ran
    return repo


def test_code_edits_rerun_only_the_rules_they_affect(workflow_copy):
    repo = workflow_copy
    assert _dry_rules(repo) == []
    _edit(repo / "src" / "fiber" / "studies" / "paper" / "figures.py", "\n# an edited figure function\n")
    assert _dry_rules(repo) == ["fig2"]  # and no simulation
    _edit(repo / "src" / "fiber" / "model" / "constitutive.py", "\n# an edited law\n")
    # new simulation code: its kernels are compiled once before the runs (rule compile_kernels)
    assert sorted(_dry_rules(repo)) == ["compile_kernels", "fig2", "simulate_fixed_end"]

"""The package's layers hold (import-linter contracts in pyproject.toml): the core never
imports a study, a study never the CLI, and the studies past the paper not each other."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
LINT_IMPORTS = str(Path(sys.executable).parent / "lint-imports")


def _lint(root: Path) -> subprocess.CompletedProcess:
    # PYTHONPATH: import-linter reads the package it can import, here the copy under test
    return subprocess.run([LINT_IMPORTS, "--config", str(root / "pyproject.toml")], cwd=root,
                          env={"PYTHONPATH": str(root / "src"), "PATH": ""},
                          capture_output=True, text=True, timeout=300)


def test_the_layer_contracts_are_kept():
    proc = _lint(REPO)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "0 broken" in proc.stdout


def test_a_core_module_importing_a_study_breaks_the_contract(tmp_path):
    shutil.copytree(REPO / "src", tmp_path / "src",
                    ignore=shutil.ignore_patterns("__pycache__", "*.egg-info"))
    shutil.copy(REPO / "pyproject.toml", tmp_path)
    observables = tmp_path / "src/fiber/run/observables.py"
    observables.write_text(observables.read_text()
                           + "\n\ndef _late():\n    from fiber.studies.paper import aggregate\n")
    proc = _lint(tmp_path)
    assert proc.returncode != 0
    assert "fiber.run.observables -> fiber.studies.paper.aggregate" in proc.stdout

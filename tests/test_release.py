"""The release files agree with the package: citation, changelog, licence and version."""

import re
import tomllib
from importlib.metadata import metadata
from pathlib import Path

import pytest
import yaml

import fiber

ROOT = Path(__file__).resolve().parents[1]
PAPER_DOI = "10.1016/j.bpj.2009.10.014"


def test_citation_cites_this_version_and_the_paper():
    cff = yaml.safe_load((ROOT / "CITATION.cff").read_text())
    assert cff["type"] == "software" and str(cff["version"]) == fiber.__version__
    assert [r["doi"] for r in cff["references"]] == [PAPER_DOI]
    assert cff["license"] == metadata("desmin-fiber")["License-Expression"] == "MIT"


def test_citation_is_valid_cff():
    # not in the test extra: cffconvert pins jsonschema < 4, which snakemake outgrew; .ci/run
    # validates the file in a venv of its own
    create = pytest.importorskip("cffconvert.cli.create_citation").create_citation
    create(str(ROOT / "CITATION.cff"), None).validate()


def test_changelog_has_this_version_and_an_unreleased_section():
    heads = re.findall(r"^## \[([^\]]+)\]", (ROOT / "CHANGELOG.md").read_text(), re.M)
    assert heads[:2] == ["Unreleased", fiber.__version__]


def test_version_is_kept_in_one_place():
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())
    assert "version" not in project["project"] and "version" in project["project"]["dynamic"]
    assert project["tool"]["setuptools"]["dynamic"]["version"]["attr"] == "fiber._version.__version__"
    assert metadata("desmin-fiber")["Version"] == fiber.__version__


def test_licence_is_mit():
    assert (ROOT / "LICENSE").read_text().startswith("MIT License\n\nCopyright (c) 2026 the fiber developers")

"""The result-file reference (docs/reference/result-file.md) names every summary key, table and
column a run writes, so the page cannot fall behind the code."""

import re
from pathlib import Path

import pytest

import fiber

PAGE = Path(__file__).resolve().parents[1] / "docs" / "reference" / "result-file.md"


def _documented_names() -> set[str]:
    """Every `name` in the first cell of a table row of the page (cells may list several)."""
    names = set()
    for line in PAGE.read_text().splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if not line.startswith("|") or len(cells) < 2:
            continue
        for cell in cells[:2]:  # the positions table names its table first, then the column
            names.update(re.findall(r"`([A-Za-z_0-9]+)`", cell))
    return names


def _headings() -> set[str]:
    return {name for line in PAGE.read_text().splitlines() if line.startswith("### ")
            for name in re.findall(r"`([a-z_]+)`", line)}


PROTOCOLS = {
    "passive": fiber.PassiveStretch(),
    "fixed-end": fiber.FixedEnd(activation_duration_s=0.2),
    "eccentric": fiber.Eccentric(n_contractions=2, rest_s=0.5),
}


@pytest.fixture(scope="module", params=sorted(PROTOCOLS))
def result(request):
    params = fiber.Params(n_myofibrils=3, n_sarcomeres=10)
    return fiber.simulate(PROTOCOLS[request.param], params, record_positions=True)


def test_every_summary_key_is_documented(result):
    missing = sorted(set(result.summary) - _documented_names())
    assert not missing, f"summary keys missing from {PAGE.name}: {missing}"


def test_every_table_and_column_is_documented(result):
    names, tables = _documented_names(), _headings()
    from fiber.run.result import TABLES
    for table in TABLES:
        frame = getattr(result, table)
        if frame.columns.empty:
            continue
        assert table in tables, f"table {table} has no section in {PAGE.name}"
        missing = sorted(set(frame.columns) - names)
        assert not missing, f"columns of {table} missing from {PAGE.name}: {missing}"


def test_every_metadata_field_is_documented(result, tmp_path):
    meta = fiber.read_metadata(result.to_parquet(tmp_path / "run.parquet"))
    missing = sorted(set(meta) - _documented_names())
    assert not missing, f"metadata fields missing from {PAGE.name}: {missing}"

"""The reference pages keep up with the code: the result-file page (docs/reference/result-file.md)
names every summary key, table and column a run writes, and the model reference
(docs/reference/model/) has a page for every entry the code cites, each naming real tests."""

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


# --- the model reference (docs/reference/model/) ----------------------------------------------
REPO = PAGE.parents[2]
MODEL = REPO / "docs" / "reference" / "model"
ENTRY_ID = re.compile(r"(?<![\w-])([MPNGSE])-(\d{1,2})(?![\w-])")


def _entry_page(kind: str, number: str) -> Path:
    return MODEL / f"{kind.lower()}-{int(number):02d}.md"


def test_every_entry_the_code_cites_has_a_page():
    cited = {}
    for folder in ("src", "workflow", "tests", "benchmarks", "config"):
        for path in (REPO / folder).rglob("*"):
            if path.suffix not in (".py", ".smk", ".yaml", ".md") and path.name != "Snakefile":
                continue
            for kind, number in ENTRY_ID.findall(path.read_text(errors="replace")):
                cited.setdefault(f"{kind}-{int(number)}", path.relative_to(REPO))
    missing = {i: str(p) for i, p in cited.items() if not _entry_page(*i.split("-")).exists()}
    assert not missing, f"entries cited in the code without a page in {MODEL}: {missing}"


def test_every_test_a_model_page_names_exists():
    named = re.compile(r"`(tests/[\w/]+\.py)::(\w+)`")
    missing = []
    for page in sorted(MODEL.glob("*.md")):
        for path, name in named.findall(page.read_text()):
            source = REPO / path
            if not source.exists() or not re.search(rf"^\s*def {name}\(", source.read_text(), re.M):
                missing.append(f"{page.name}: {path}::{name}")
    assert not missing, "model pages name tests that do not exist:\n" + "\n".join(missing)


def test_every_entry_page_is_in_the_index():
    index = (MODEL / "index.md").read_text()
    unlisted = [p.name for p in MODEL.glob("*.md") if p.name != "index.md" and f"({p.name})" not in index]
    assert not unlisted, f"entry pages missing from {MODEL / 'index.md'}: {unlisted}"

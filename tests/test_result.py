"""Result files: round trip, metadata, atomic durable writes, unreadable files named."""

import json
import os
import stat
from pathlib import Path

import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq
import pytest

import fiber
from fiber.run.result import _OPTIONAL_TABLES, TABLES, ResultFileError
from fiber.studies.paper import aggregate

TINY = dict(n_myofibrils=3, n_sarcomeres=10)


@pytest.fixture(scope="module")
def result():
    return fiber.simulate(fiber.FixedEnd(activation_duration_s=0.2), fiber.Params(**TINY),
                          fiber.Desmin(fraction=0.5, placement="ecm"), seed=4)


def test_round_trip(result, tmp_path):
    path = result.to_parquet(tmp_path / "r.parquet")
    back = fiber.read_result(path)
    for name in ("time_series", "stagger", "sl_trace", "sarcomeres"):
        assert back.__getattribute__(name).equals(getattr(result, name)), name
    assert back.params == result.params and back.protocol == result.protocol
    assert back.desmin == result.desmin and back.seed == 4
    assert back.summary == result.summary


def _former_layout(result, path):
    """The file as to_parquet wrote it before the tables were joined by Arrow: one pandas
    concat, every column dictionary-encoded (x_um byte-stream split)."""
    frames = [getattr(result, n).assign(table=n) for n in TABLES
              if n not in _OPTIONAL_TABLES or len(getattr(result, n).columns)]
    table = pa.Table.from_pandas(pd.concat(frames, ignore_index=True), preserve_index=False)
    table = table.replace_schema_metadata({b"fiber": json.dumps(result.metadata()).encode()})
    split = ["x_um"] if "x_um" in table.column_names else []
    encoding = dict(use_byte_stream_split=split, use_dictionary=[
        c for c in table.column_names if c not in split]) if split else {}
    pq.write_table(table, path, compression="zstd", **encoding)
    return path


@pytest.mark.parametrize("protocol, options", [
    (fiber.FixedEnd(activation_duration_s=0.05), {"record_positions": True}),
    (fiber.PassiveStretch(sl_end_um=2.6), {}),
    (fiber.Eccentric(n_contractions=2, rest_s=0.1), {}),
])
def test_files_of_the_former_layout_read_back_the_same(protocol, options, tmp_path):
    """Every table (the optional ones included) of a file written now equals, dtype for dtype,
    the same table of the file the former pandas-concat layout wrote, and the column order is the same."""
    run = fiber.simulate(protocol, fiber.Params(**TINY), fiber.Desmin(), seed=2, **options)
    new = fiber.read_result(run.to_parquet(tmp_path / "new.parquet"))
    old = fiber.read_result(_former_layout(run, tmp_path / "old.parquet"))
    for name in TABLES:
        pd.testing.assert_frame_equal(getattr(new, name), getattr(old, name), check_exact=True)
    assert len(new.positions) == len(run.positions) and (len(run.positions) > 0) == bool(options)
    assert pq.read_schema(tmp_path / "new.parquet").names == pq.read_schema(
        tmp_path / "old.parquet").names


def test_metadata_carries_everything(result, tmp_path):
    path = result.to_parquet(tmp_path / "r.parquet")
    meta = json.loads(pq.read_schema(path).metadata[b"fiber"])
    assert meta["params"]["n_sarcomeres"] == 10
    assert meta["protocol"]["kind"] == "fixed-end"
    assert meta["desmin"] == {"fraction": 0.5, "placement": "ecm"}
    assert meta["seed"] == 4 and meta["version"] == fiber.__version__
    assert meta["summary"]["fixed_end_stress_kPa"] > 0


@pytest.mark.parametrize("where", ["mid-write", "at rename"])
def test_failed_write_leaves_nothing_and_keeps_the_old_file(result, tmp_path, monkeypatch, where):
    """The write fails after bytes reached the temporary file: neither a partial destination
    nor the temporary file remains, and an older file at the destination survives intact."""
    real_write, real_replace = pq.write_table, os.replace
    seen = {}

    def write_then_fail(table, where_to, **kwargs):
        real_write(table, where_to, **kwargs)
        where_to.flush()
        seen["bytes"] = os.fstat(where_to.fileno()).st_size  # on disk, in the temporary file
        raise KeyboardInterrupt

    def replace_fails(src, dst):
        seen["bytes"] = Path(src).stat().st_size
        raise OSError("disk gone")

    if where == "mid-write":
        monkeypatch.setattr(pq, "write_table", write_then_fail)
        expected = KeyboardInterrupt
    else:
        monkeypatch.setattr(os, "replace", replace_fails)
        expected = OSError

    # a fresh destination: nothing at all is left
    with pytest.raises(expected):
        result.to_parquet(tmp_path / "new" / "r.parquet")
    assert seen["bytes"] > 1000  # the failure came after the data reached the temporary file
    assert list((tmp_path / "new").iterdir()) == []

    # an existing older result at the destination is untouched
    older = fiber.simulate(fiber.FixedEnd(activation_duration_s=0.1), fiber.Params(**TINY),
                           fiber.Desmin(fraction=0.0), seed=1)
    monkeypatch.setattr(pq, "write_table", real_write)
    monkeypatch.setattr(os, "replace", real_replace)
    dest = older.to_parquet(tmp_path / "old" / "r.parquet")
    before = dest.read_bytes()
    monkeypatch.setattr(pq, "write_table", write_then_fail if where == "mid-write" else real_write)
    monkeypatch.setattr(os, "replace", replace_fails if where == "at rename" else real_replace)
    seen.clear()
    with pytest.raises(expected):
        result.to_parquet(dest)
    assert seen["bytes"] > 1000
    assert [p.name for p in (tmp_path / "old").iterdir()] == ["r.parquet"]
    assert dest.read_bytes() == before
    assert fiber.read_result(dest).seed == 1


def test_write_syncs_the_file_before_the_rename_and_the_directory_after(result, tmp_path,
                                                                        monkeypatch):
    events = []
    real_fsync, real_replace = os.fsync, os.replace

    def fsync(fd):
        events.append(("fsync", "dir" if stat.S_ISDIR(os.fstat(fd).st_mode) else "file"))
        real_fsync(fd)

    def replace(src, dst):
        events.append(("replace", Path(dst).name))
        real_replace(src, dst)

    monkeypatch.setattr(os, "fsync", fsync)
    monkeypatch.setattr(os, "replace", replace)
    result.to_parquet(tmp_path / "r.parquet")
    assert events == [("fsync", "file"), ("replace", "r.parquet"), ("fsync", "dir")]


# ---------------------------------------------------------------- unreadable files
def _corrupt(good, path):
    data = good.read_bytes()
    path.write_bytes(data[: len(data) // 2])  # e.g. a copy cut short
    return path


def _foreign(_good, path):
    pd.DataFrame({"x": [1.0, 2.0]}).to_parquet(path)  # valid Parquet, not a result
    return path


def _bad_pages(good, path):
    data = bytearray(good.read_bytes())
    data[100:400] = bytes(300)  # footer intact, compressed pages destroyed
    path.write_bytes(bytes(data))
    return path


BAD_FILES = {"corrupt": _corrupt, "foreign": _foreign}


@pytest.fixture
def good_file(result, tmp_path):
    return result.to_parquet(tmp_path / "good.parquet")


@pytest.mark.parametrize("kind", sorted(BAD_FILES))
@pytest.mark.parametrize("reader", ["read_metadata", "read_result"])
def test_unreadable_file_names_itself_and_the_remedy(good_file, tmp_path, kind, reader):
    (tmp_path / "runs").mkdir()
    path = BAD_FILES[kind](good_file, tmp_path / "runs" / "seed3.parquet")
    with pytest.raises(ResultFileError) as info:
        getattr(fiber, reader)(path)
    assert isinstance(info.value, ValueError)
    msg = str(info.value)
    assert str(path) in msg and info.value.path == str(path)
    assert "Delete it and rerun" in msg and f"snakemake -j2 {path}" in msg
    assert "fiber" in msg and ("metadata" in msg if kind == "foreign" else "Parquet" in msg)


def test_corrupt_table_pages_are_named_too(good_file, tmp_path):
    path = _bad_pages(good_file, tmp_path / "pages.parquet")
    assert fiber.read_metadata(path)["seed"] == 4  # the footer is still readable
    with pytest.raises(ResultFileError, match="pages.parquet.*corrupt table data"):
        fiber.read_result(path)
    with pytest.raises(ResultFileError, match="pages.parquet.*corrupt table data"):
        aggregate.read_tables(path, ["time_series"])  # what the aggregate rules read


def test_missing_file_stays_a_file_not_found_error(tmp_path):
    with pytest.raises(FileNotFoundError):
        fiber.read_metadata(tmp_path / "nope.parquet")


@pytest.mark.parametrize("kind", sorted(BAD_FILES))
def test_cli_summary_of_an_unreadable_file(good_file, tmp_path, capsys, kind):
    from fiber.cli import main

    path = BAD_FILES[kind](good_file, tmp_path / f"{kind}.parquet")
    assert main(["summary", str(path)]) == 2
    out, err = capsys.readouterr()
    assert out == ""
    assert err.startswith(f"fiber: error: {path}: not a readable fiber result file")
    assert "Traceback" not in err and "Delete it and rerun" in err
    assert err.count("\n") == 1  # one line, no traceback

"""fiber.io: every writer is atomic (complete file or none, old file kept on error) and durable."""

from __future__ import annotations

import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import pandas as pd  # noqa: E402
import pytest  # noqa: E402

from fiber import io  # noqa: E402
from fiber.io import write_table  # noqa: E402

OLD = b"old, complete content\n"


def _leftovers(folder):
    return sorted(p.name for p in folder.iterdir() if p.name.startswith("."))


def _fail_mid_write(tmp):
    with open(tmp, "wb") as f:
        f.write(b"half of the new")
    raise RuntimeError("disk full")


def _figure():
    fig, ax = plt.subplots(figsize=(1, 1))
    ax.plot([0, 1], [0, 1])
    return fig


WRITERS = {
    "text": (lambda p: io.write_text(p, "new text\n"), "out.md"),
    "bytes": (lambda p: io.write_bytes(p, b"\x00new"), "out.bin"),
    "csv": (lambda p: io.write_csv(pd.DataFrame({"a": [1, 2]}), p), "out.csv"),
    "parquet": (lambda p: io.write_parquet(pd.DataFrame({"a": [1, 2]}), p), "out.parquet"),
    "figure": (lambda p: io.save_figure(_figure(), [p]), "out.png"),
}


@pytest.mark.parametrize("kind", sorted(WRITERS))
def test_writers_write_complete_files_and_leave_nothing_behind(tmp_path, kind):
    write, name = WRITERS[kind]
    path = tmp_path / "sub" / name
    write(path)
    assert path.stat().st_size > 0 and _leftovers(path.parent) == []
    if kind == "csv":
        pd.testing.assert_frame_equal(pd.read_csv(path), pd.DataFrame({"a": [1, 2]}))
    if kind == "parquet":
        pd.testing.assert_frame_equal(pd.read_parquet(path), pd.DataFrame({"a": [1, 2]}))
    if kind == "figure":  # the format follows the target's suffix, not the temporary's
        assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_figures_carry_no_timestamp(tmp_path):
    a, b = tmp_path / "a.pdf", tmp_path / "b.pdf"
    io.save_figure(_figure(), [a])
    io.save_figure(_figure(), [b])
    assert a.read_bytes() == b.read_bytes()


def test_an_error_mid_write_keeps_the_old_file_and_removes_the_temporary(tmp_path):
    path = tmp_path / "report.md"
    path.write_bytes(OLD)
    with pytest.raises(RuntimeError, match="disk full"):
        io.write_with(path, _fail_mid_write)
    assert path.read_bytes() == OLD
    assert _leftovers(tmp_path) == []


def test_an_error_mid_write_leaves_no_file_where_there_was_none(tmp_path):
    path = tmp_path / "report.md"
    with pytest.raises(RuntimeError):
        io.write_with(path, _fail_mid_write)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("kind", sorted(WRITERS))
@pytest.mark.parametrize("step", ["fsync", "replace"])
def test_a_failing_flush_or_rename_keeps_the_old_file(tmp_path, monkeypatch, kind, step):
    write, name = WRITERS[kind]
    path = tmp_path / name
    path.write_bytes(OLD)

    def fail(*args, **kwargs):
        raise OSError(f"{step} failed")

    monkeypatch.setattr(os, step, fail)
    with pytest.raises(OSError, match=step):
        write(path)
    monkeypatch.undo()
    assert path.read_bytes() == OLD
    assert _leftovers(tmp_path) == []


def test_the_data_is_flushed_before_the_rename(tmp_path, monkeypatch):
    events = []
    real_fsync, real_replace = os.fsync, os.replace
    monkeypatch.setattr(os, "fsync", lambda fd: (events.append("fsync"), real_fsync(fd))[1])
    monkeypatch.setattr(os, "replace", lambda a, b: (events.append("replace"), real_replace(a, b))[1])
    io.write_text(tmp_path / "x.txt", "x")
    # the file's bytes, then the rename, then the folder's entry
    assert events == ["fsync", "replace", "fsync"]


def test_temporaries_are_hidden_and_never_match_the_targets_suffix(tmp_path):
    path = tmp_path / "seed1.parquet"
    tmp = io.temporary_name(path)
    assert tmp.parent == path.parent and tmp.name.startswith(".") and tmp.suffix == ".tmp"
    tmp.write_bytes(b"partial")
    assert list(tmp_path.glob("*.parquet")) == []  # a half-written file is never a result
    assert io.temporary_name(path, keep_suffix=True).suffix == ".parquet"
    assert io.temporary_name(path) != io.temporary_name(path)


def test_stale_temporaries_are_those_of_killed_attempts(tmp_path):
    path = tmp_path / "seed1.parquet"
    killed = [io.temporary_name(path), io.temporary_name(path, keep_suffix=True)]
    other = io.temporary_name(tmp_path / "seed2.parquet")
    for p in (*killed, other):
        p.write_bytes(b"partial")
    assert io.stale_temporaries(path) == sorted(killed)
    assert io.remove_stale_temporaries(path) == sorted(killed)
    assert not any(p.exists() for p in killed) and other.exists()


def test_write_table_writes_csv_and_parquet(tmp_path):
    df = pd.DataFrame({"a": [1, 2], "b": ["x", "y"]})
    csv, pq = write_table(df, tmp_path / "sub" / "t")
    pd.testing.assert_frame_equal(pd.read_csv(csv), df)
    pd.testing.assert_frame_equal(pd.read_parquet(pq), df)


def _write_interrupted(df, stem, monkeypatch, k: int) -> bool:
    """write_table with its (k+1)-th rename or unlink failing; True if it got that far."""
    real = {name: getattr(os, name) for name in ("replace", "rename", "unlink")}
    calls = [0]

    def failing(name):
        def call(*args, **kwargs):
            calls[0] += 1
            if calls[0] == k + 1:
                raise OSError(f"interrupted at step {k} ({name})")
            return real[name](*args, **kwargs)
        return call

    with monkeypatch.context() as m:
        for name in real:
            m.setattr(os, name, failing(name))
        try:
            write_table(df, stem)
        except OSError:
            return True
    return False


def test_write_table_never_leaves_a_pair_that_disagrees(tmp_path, monkeypatch):
    # Interrupt the replacement of a table at each file-system step in turn: whatever is
    # left, a present Parquet has its CSV beside it and both hold the same table.
    old, new = pd.DataFrame({"a": [1, 2]}), pd.DataFrame({"a": [3, 4, 5]})
    stem = tmp_path / "t"
    csv, parquet = stem.with_suffix(".csv"), stem.with_suffix(".parquet")
    for k in range(20):
        write_table(old, stem)
        interrupted = _write_interrupted(new, stem, monkeypatch, k)
        if parquet.exists():
            assert csv.exists(), f"step {k}: a Parquet without its CSV"
            pd.testing.assert_frame_equal(pd.read_csv(csv), pd.read_parquet(parquet))
        if not interrupted:
            break
    assert k >= 2 and not interrupted  # it was cut at every step, then ran through
    pd.testing.assert_frame_equal(pd.read_parquet(parquet), new)

"""Atomic, durable writes: every file the package and the workflow write goes through here.

A file appears under its name complete or not at all. Each writer writes a temporary file in
the same folder (so the rename stays on one file system), flushes it to disk, renames it over
the target and flushes the folder; on any error the temporary file is removed and an old file
of that name is left untouched. A rename is atomic but not durable by itself: after a power cut
the name may point at bytes that never reached the disk, or the rename may be lost, hence the
two flushes.

Temporary names are ``.<name>.<random>.tmp``: hidden, unique per attempt, and never matched by
a glob for the target's suffix (``*.parquet``), so a half-written file is never taken for a
result. Writers that can only pick the format from the suffix (the animation writers) ask for
``.<name>.<random>.tmp<suffix>`` instead; matplotlib figures are told their format. A process
killed mid-write (``kill -9``) leaves one behind; :func:`remove_stale_temporaries` clears them
before a retry.
"""

from __future__ import annotations

import os
import uuid
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    import pandas as pd


def fsync_file(path: str | os.PathLike) -> None:
    with open(path, "rb") as f:
        os.fsync(f.fileno())


def fsync_directory(directory: str | os.PathLike) -> None:
    """Flush a directory's entries (renames, removals); a no-op where that is impossible."""
    try:
        fd = os.open(Path(directory), os.O_RDONLY)
    except OSError:  # platforms without directory handles (Windows)
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def temporary_name(path: str | os.PathLike, keep_suffix: bool = False) -> Path:
    """A fresh temporary name beside ``path`` (nothing is created); with ``keep_suffix`` it
    ends in ``path``'s suffix."""
    path = Path(path)
    return path.with_name(f".{path.name}.{uuid.uuid4().hex[:12]}.tmp"
                          + (path.suffix if keep_suffix else ""))


def stale_temporaries(path: str | os.PathLike) -> list[Path]:
    """Temporary files of earlier attempts at ``path`` that were killed mid-write."""
    path = Path(path)
    patterns = {f".{path.name}.*.tmp", f".{path.name}.*.tmp{path.suffix}"}
    return sorted({p for pattern in patterns for p in path.parent.glob(pattern)})


def remove_stale_temporaries(path: str | os.PathLike) -> list[Path]:
    """Remove :func:`stale_temporaries` of ``path``; returns what was removed."""
    stale = stale_temporaries(path)
    for p in stale:
        p.unlink(missing_ok=True)
    return stale


@contextmanager
def atomic_path(path: str | os.PathLike, keep_suffix: bool = False) -> Iterator[Path]:
    """A temporary path to write the content of ``path`` to; on leaving the block without
    error it is flushed and renamed onto ``path``, on any error it is removed. With
    ``keep_suffix`` the temporary name ends in ``path``'s suffix.

    >>> with atomic_path("out/table.csv") as tmp:     # doctest: +SKIP
    ...     df.to_csv(tmp, index=False)
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = temporary_name(path, keep_suffix)
    try:
        yield tmp
        fsync_file(tmp)  # the bytes are on disk before the name points at them
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    fsync_directory(path.parent)  # ... and the rename itself survives a crash


def write_with(path: str | os.PathLike, write: Callable[[Path], Any]) -> Path:
    """Atomically write ``path`` with ``write(temporary_path)``; returns ``path``."""
    with atomic_path(path) as tmp:
        write(tmp)
    return Path(path)


def write_bytes(path: str | os.PathLike, data: bytes) -> Path:
    return write_with(path, lambda tmp: tmp.write_bytes(data))


def write_text(path: str | os.PathLike, text: str, encoding: str = "utf-8") -> Path:
    return write_with(path, lambda tmp: tmp.write_text(text, encoding=encoding))


def write_csv(df: pd.DataFrame, path: str | os.PathLike) -> Path:
    """One table as CSV, without the index."""
    return write_with(path, lambda tmp: df.to_csv(tmp, index=False))


def write_parquet(df: pd.DataFrame, path: str | os.PathLike) -> Path:
    """One table as Parquet, without the index."""
    return write_with(path, lambda tmp: df.to_parquet(tmp, index=False))


def write_table(df: pd.DataFrame, stem: str | os.PathLike) -> tuple[Path, Path]:
    """Write ``stem``.csv and ``stem``.parquet so that a crash never leaves two that disagree.

    Both are written to temporary names and flushed to disk, the old pair is removed
    (Parquet first), then the CSV and last the Parquet are renamed into place: a present
    Parquet means a complete, matching pair; an interruption leaves a missing file (which
    Snakemake reruns), never a new CSV beside an old Parquet.
    """
    stem = Path(stem)
    stem.parent.mkdir(parents=True, exist_ok=True)
    csv, parquet = stem.with_suffix(".csv"), stem.with_suffix(".parquet")
    tmp_csv, tmp_parquet = temporary_name(csv), temporary_name(parquet)
    try:
        df.to_csv(tmp_csv, index=False)
        df.to_parquet(tmp_parquet, index=False)
        for t in (tmp_csv, tmp_parquet):
            fsync_file(t)
        for old in (parquet, csv):
            old.unlink(missing_ok=True)
        fsync_directory(stem.parent)  # the removals reach the disk before the new names do
        os.replace(tmp_csv, csv)
        os.replace(tmp_parquet, parquet)
    finally:
        for t in (tmp_csv, tmp_parquet):
            t.unlink(missing_ok=True)
    fsync_directory(stem.parent)
    return csv, parquet


def save_figure(fig: Any, paths: Sequence[str | os.PathLike], dpi: float | None = None,
                close: bool = True) -> list[Path]:
    """Write a matplotlib figure to each path (format from the suffix), without timestamps."""
    out = []
    try:
        for path in paths:
            path = Path(path)
            meta = {"CreationDate": None} if path.suffix == ".pdf" else {}
            out.append(write_with(path, lambda tmp, meta=meta, fmt=path.suffix[1:]: fig.savefig(
                tmp, format=fmt, dpi=dpi or fig.dpi, metadata=meta)))
    finally:
        if close:
            import matplotlib.pyplot as plt  # only figure writers pay for matplotlib

            plt.close(fig)
    return out

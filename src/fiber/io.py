"""Durable writes: flush a file's bytes, and a directory's entries, to disk.

A rename is atomic but not durable by itself: after a power cut the new name may point at
bytes that never reached the disk, or the rename may be lost. Result files
(:meth:`fiber.Result.to_parquet`) and table pairs (:func:`fiber.studies.paper.aggregate.write_table`)
flush the temporary file before renaming it and the directory after.
"""

from __future__ import annotations

import os
from pathlib import Path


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

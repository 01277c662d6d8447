"""A run's outcome as tidy tables, stored as one self-describing Parquet file.

The file holds the union of the tables with a ``table`` column naming each row's table;
its schema metadata (key ``fiber``) carries the full parameter set, protocol, desmin
content, seed, integrator, package version and the scalar summary. Files are written to a
temporary name in the destination's directory, flushed to disk and renamed, so an interrupted
write (a crash, ``kill -9``, a full disk) never leaves a complete-looking file. A file that
cannot be read as a result (truncated, corrupt, or a foreign Parquet file) raises
:class:`ResultFileError` naming the file and how to regenerate it.
"""

from __future__ import annotations

import json
import os
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

from fiber.io import atomic_path
from fiber.model.desmin import Desmin
from fiber.model.params import Params
from fiber.model.protocols import Eccentric, FixedEnd, PassiveStretch, protocol_from_dict

TABLES = ("time_series", "stagger", "sl_trace", "sarcomeres", "myofibrils", "positions",
          "cross_section", "contractions")
_INTEGER_COLUMNS = ("zdisk", "myofibril", "sarcomere", "ecm_distance", "row", "contraction")
_FLOAT32_COLUMNS = ("x_um",)
# positions and cross_section only with simulate(record_positions=True), contractions only for
# the eccentric protocol
_OPTIONAL_TABLES = ("positions", "cross_section", "contractions")
METADATA_KEY = b"fiber"
_METADATA_FIELDS = ("version", "seed", "integrator", "protocol", "params", "desmin", "summary")


class ResultFileError(ValueError):
    """A file that is not a readable fiber result: truncated, corrupt or foreign."""

    def __init__(self, path: str | os.PathLike, problem: str):
        self.path = str(path)
        super().__init__(
            f"{self.path}: not a readable fiber result file ({problem}). Delete it and rerun "
            f"the simulation that writes it; in the workflow: rm {self.path} && "
            f"snakemake -j2 {self.path}")


@dataclass
class Result:
    """Tables and metadata of one simulation."""

    protocol: PassiveStretch | FixedEnd | Eccentric
    params: Params
    desmin: Desmin
    seed: int
    integrator: str
    summary: dict[str, Any]
    time_series: pd.DataFrame   # one row per sample: forces, stress, mean SL, mean stagger
    stagger: pd.DataFrame       # stagger per Z-disk at the stagger samples
    sl_trace: pd.DataFrame      # every SL of the traced myofibril over the activation
    sarcomeres: pd.DataFrame    # per sarcomere: lambda, p, initial / final SL (and at activation;
    #                             eccentric: capacity_final, the active capacity the damage law left)
    # per myofibril: cross-section position, ECM distance, end SL (empty in files before it)
    myofibrils: pd.DataFrame = field(default_factory=pd.DataFrame)
    # Only with simulate(record_positions=True), else empty (and absent from older files).
    # positions: one row per (stagger sample, mesh row, Z-disk): t_s, phase, t_activation_s,
    # row (0..nrow-1), zdisk (0..N), x_um (float32, the node's position along the fiber).
    positions: pd.DataFrame = field(default_factory=pd.DataFrame)
    # cross_section: one row per mesh row: row, kind (myofibril | ecm), myofibril (1..R, -1
    # for ECM), y_um, z_um (its place in the cross-section, fiber.mesh.Lattice)
    cross_section: pd.DataFrame = field(default_factory=pd.DataFrame)
    # Eccentric protocol only, else empty: one row per contraction (fiber.run.contractions), peaks
    # of stress, SL, stagger and link forces, overstretched fraction and active capacity
    contractions: pd.DataFrame = field(default_factory=pd.DataFrame)
    version: str = field(default="")

    def metadata(self) -> dict[str, Any]:
        return {
            "version": self.version,
            "seed": self.seed,
            "integrator": self.integrator,
            "protocol": self.protocol.model_dump(),
            "params": self.params.model_dump(),
            "desmin": self.desmin.model_dump(),
            "summary": self.summary,
        }

    def to_parquet(self, path: str | os.PathLike) -> Path:
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        # optional tables not recorded add nothing: the file is as before they existed. The
        # tables are joined by Arrow (a column a table lacks is null there), which reads back
        # as the pandas concat it replaced did (tests/test_result.py) at half its cost
        # (in this thread: a pool for a few small frames cost a third of the conversion)
        parts = [pa.Table.from_pandas(getattr(self, name).assign(table=name), preserve_index=False,
                                      nthreads=1)
                 for name in TABLES if name not in _OPTIONAL_TABLES or len(getattr(self, name).columns)]
        table = pa.concat_tables(parts, promote_options="permissive")
        # dictionaries only for the text columns (table, phase): on the float columns, whose
        # values barely repeat, they cost time and space. Both changes together: a 10 x 200
        # fixed-end run writes in 29 instead of 45 ms, 578 instead of 613 kB. Node positions:
        # byte-stream split lets zstd compress them (+28 % instead of +65 % for that run)
        split = [c for c in _FLOAT32_COLUMNS if c in table.column_names]
        encoding = dict(use_byte_stream_split=split or False, use_dictionary=[
            f.name for f in table.schema if pa.types.is_string(f.type)])
        meta = dict(table.schema.metadata or {})
        meta[METADATA_KEY] = json.dumps(self.metadata()).encode()
        table = table.replace_schema_metadata(meta)
        with atomic_path(path) as tmp, open(tmp, "wb") as f:
            pq.write_table(table, f, compression="zstd", **encoding)
        return path


@contextmanager
def result_file_errors(path: str | os.PathLike, problem: str) -> Iterator[None]:
    """Turn pyarrow's errors about a file's content into a ResultFileError naming the file;
    a missing or unreadable path stays the OSError it is."""
    try:
        yield
    except (FileNotFoundError, PermissionError, IsADirectoryError):
        raise
    except (pa.ArrowException, OSError) as exc:  # ArrowInvalid, and OSError for bad pages
        raise ResultFileError(path, f"{problem}: {exc}") from exc


def read_metadata(path: str | os.PathLike) -> dict[str, Any]:
    """The ``fiber`` metadata of a result file without reading its tables.

    Raises :class:`ResultFileError` if the file is not a readable fiber result (and
    FileNotFoundError if it does not exist).
    """
    with result_file_errors(path, "not a valid Parquet file"):
        schema = pq.read_schema(path)
    meta = schema.metadata or {}
    if METADATA_KEY not in meta:
        raise ResultFileError(path, f"a Parquet file without the '{METADATA_KEY.decode()}' "
                                    "metadata every result carries")
    try:
        out = json.loads(meta[METADATA_KEY])
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ResultFileError(path, f"unreadable '{METADATA_KEY.decode()}' metadata: {exc}") from exc
    missing = [k for k in _METADATA_FIELDS if not isinstance(out, dict) or k not in out]
    if missing:
        raise ResultFileError(path, f"metadata lacks {', '.join(missing)}")
    return out


def read_result(path: str | os.PathLike) -> Result:
    """A result file as a :class:`Result` (:class:`ResultFileError` if it is not one)."""
    meta = read_metadata(path)
    with result_file_errors(path, "corrupt table data"):
        df = pq.read_table(path).to_pandas()
    if "table" not in df.columns:
        raise ResultFileError(path, "no 'table' column")
    tables = {}
    for name in TABLES:
        part = df[df["table"] == name].drop(columns="table").dropna(axis=1, how="all")
        for col in _INTEGER_COLUMNS:
            if col in part:
                part[col] = part[col].astype("int64")
        for col in _FLOAT32_COLUMNS:
            if col in part:
                part[col] = part[col].astype("float32")
        tables[name] = part.reset_index(drop=True)
    return Result(
        protocol=protocol_from_dict(meta["protocol"]),
        params=Params.create(**meta["params"]),
        desmin=Desmin.create(**meta["desmin"]),
        seed=meta["seed"],
        integrator=meta["integrator"],
        summary=meta["summary"],
        version=meta["version"],
        **tables,
    )

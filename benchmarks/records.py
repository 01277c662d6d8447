"""Benchmark records: one JSON file per benchmark invocation, so a figure can be measured again.

Every script in ``benchmarks/`` takes ``--record [DIR]``. After its run it writes
``DIR/<benchmark>-<UTC time>-<commit>.json`` (``DIR`` defaults to ``benchmarks/records/``)
holding what ran (the script and its arguments), on which code (the commit, whether ``src/`` or
``benchmarks/`` had uncommitted changes, the fiber version and simulation-code fingerprint),
where (host name, CPU count, platform, Python) and the script's results, as it prints them.
A benchmark figure belongs in such a record, not in a page's prose.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

REPO = Path(__file__).resolve().parents[1]
RECORDS_DIR = REPO / "benchmarks" / "records"


def add_record_option(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--record", nargs="?", const=str(RECORDS_DIR), default=None, metavar="DIR",
                        help="also write this run's results as a JSON record in DIR "
                             "(default benchmarks/records/)")


def _git(*args: str) -> str:
    try:
        return subprocess.run(["git", *args], cwd=REPO, capture_output=True, text=True,
                              check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return ""


def _code() -> dict[str, Any]:
    import fiber
    from fiber.provenance import source_fingerprint

    return dict(commit=_git("rev-parse", "HEAD") or None,
                dirty=bool(_git("status", "--porcelain", "--", "src", "benchmarks")),
                fiber_version=fiber.__version__, source_fingerprint=source_fingerprint())


def record(benchmark: str, args: argparse.Namespace | None, results: Any,
           directory: str | os.PathLike | None = None) -> dict[str, Any]:
    """The record of one invocation of ``benchmark`` (a JSON-ready dict)."""
    options = {k: v for k, v in vars(args).items() if k != "record"} if args is not None else {}
    return dict(
        benchmark=benchmark,
        utc=time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
        argv=sys.argv[1:], options=options, code=_code(),
        machine=dict(host=platform.node(), cpus=os.cpu_count(), platform=platform.platform(),
                     python=platform.python_version()),
        results=results)


def write_record(benchmark: str, args: argparse.Namespace, results: Any) -> Path:
    """Write the record of this invocation to ``args.record`` and return its path."""
    rec = record(benchmark, args, results)
    commit = (rec["code"]["commit"] or "nocommit")[:10] + ("-dirty" if rec["code"]["dirty"] else "")
    stamp = rec["utc"].replace(":", "").replace("-", "")
    out = Path(args.record) / f"{benchmark}-{stamp}-{commit}.json"
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(rec, indent=1, default=str) + "\n")
    print(f"record: {out}", file=sys.stderr)
    return out

"""The campaign directory's result files: one Parquet file per finished chunk, named by its
content hash, and ``results.parquet``, all rows in case order.

A chunk's name is the SHA-256 of its cases (:meth:`Case.key`), the code version and the
scenario file's bytes, so a chunk file is reused only for the same runs by the same code. Each
is written to a temporary name and renamed into place: an interrupted write never looks done.
"""

from __future__ import annotations

import hashlib
import json
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import pyarrow as pa
import pyarrow.parquet as pq

from mass_control.campaign.design import Case
from mass_sim.config_files import config_file

CHUNKS = "chunks"
RESULTS = "results.parquet"


def campaign_version(code: str, scenario: str) -> str:
    """The code version combined with the scenario file's contents."""
    digest = hashlib.sha256(code.encode())
    digest.update(config_file("scenarios", scenario).read_bytes())
    return digest.hexdigest()


def chunk_hash(cases: Sequence[Case], version: str) -> str:
    """Content address of a chunk: its cases and the campaign version."""
    text = json.dumps({"version": version, "cases": [case.key() for case in cases]},
                      sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()


def chunk_path(out: Path, digest: str) -> Path:
    """Where the chunk with content hash ``digest`` is stored."""
    return out / CHUNKS / f"{digest}.parquet"


def write_table(path: Path, table: pa.Table) -> None:
    """Write ``table`` to ``path`` atomically (temporary file in the same folder, rename)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    temporary = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        pq.write_table(table, temporary)
        os.replace(temporary, path)
    except BaseException:  # Ctrl-C included: no partial file stays behind
        temporary.unlink(missing_ok=True)
        raise


def write_chunk(path: Path, rows: Sequence[dict[str, Any]]) -> None:
    """A finished chunk's rows, atomically."""
    write_table(path, pa.Table.from_pylist(list(rows)))


def combine(paths: Sequence[Path]) -> pa.Table:
    """The rows of the chunk files, in case order (columns that are null in one chunk take
    the type they have in the others)."""
    table = pa.concat_tables([pq.read_table(path) for path in paths],
                             promote_options="permissive")
    return table.sort_by("case_index")


def read_results(out: Path) -> pa.Table:
    """``results.parquet`` of a campaign directory."""
    return pq.read_table(out / RESULTS)

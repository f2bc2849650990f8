"""Run a campaign's chunks on a Dask cluster and keep what is done (docs/campaigns.md).

Chunks whose file exists in ``DIR/chunks`` are skipped (content-addressed,
:mod:`mass_control.campaign.results`); the others go to the workers as one task each, and
the client writes each finished chunk as soon as it arrives, so an interrupted campaign keeps
every chunk that finished. Dask recomputes the chunks of a worker that dies. The rows must
come from the same code version as the client's (a worker with other code is refused).
"""

from __future__ import annotations

import json
from collections.abc import Callable
from contextlib import AbstractContextManager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from distributed import Client, as_completed

from mass_control.campaign.design import Case, campaign_cases, chunks, probe_cases
from mass_control.campaign.engine import BatchEngine, Engine, ScalarEngine, code_version
from mass_control.campaign.results import (
    RESULTS,
    campaign_version,
    chunk_hash,
    chunk_path,
    combine,
    write_chunk,
    write_table,
)
from mass_control.campaign.spec import CampaignSpec
from mass_control.ros.progress import progress_bar, show

CAMPAIGN_FILE = "campaign.json"


class CampaignError(RuntimeError):
    """A chunk could not be computed, or a worker returned rows of another code version."""


@dataclass(frozen=True)
class CampaignProgress:
    """How a run of the campaign went: chunks in all, skipped as done, computed now."""

    cases: int
    chunks: int
    skipped: int
    computed: int


def check_spec(spec: CampaignSpec, engine: ScalarEngine) -> None:
    """Build every law, axis value and design bound once: a bad one fails before any run."""
    for case in probe_cases(spec):
        engine.check(case)


def run_campaign(spec: CampaignSpec, out: Path,
                 connect: Callable[[], AbstractContextManager[Client]],
                 engine: Engine | None = None, *, progress: bool = True,
                 report: Callable[[str], Any] = print) -> CampaignProgress:
    """Compute the missing chunks on the cluster of the client that ``connect()`` opens (not
    opened when nothing is missing), then write ``results.parquet`` (rows in case order)
    and ``campaign.json`` (the spec and code version)."""
    engine = engine or BatchEngine()
    version = campaign_version(code_version(), spec.scenario)
    cases = campaign_cases(spec)
    parts = chunks(cases, spec.chunk_size)
    digests = [chunk_hash(part, version) for part in parts]
    todo = [(part, digest) for part, digest in zip(parts, digests)
            if not chunk_path(out, digest).exists()]
    skipped = len(parts) - len(todo)
    report(f"campaign {spec.name}: {len(cases)} scenarios in {len(parts)} chunks; skipped "
           f"{skipped} chunks already done, computing {len(todo)}")
    out.mkdir(parents=True, exist_ok=True)
    if todo:
        with connect() as client:
            _compute(client, engine, todo, out, progress)
    write_table(out / RESULTS, combine([chunk_path(out, digest) for digest in digests]))
    (out / CAMPAIGN_FILE).write_text(json.dumps(
        {"spec": spec.to_mapping(), "version": version, "chunks": digests}, indent=2) + "\n")
    return CampaignProgress(len(cases), len(parts), skipped, len(todo))


def _compute(client: Client, engine: Engine, todo: list[tuple[list[Case], str]], out: Path,
             progress: bool) -> None:
    """Submit one task per chunk; write each chunk's file as its rows arrive."""
    bar = progress_bar(sum(len(part) for part, _ in todo), "campaign", "scenarios",
                       enabled=progress, log_interval_s=10.0)
    futures = {client.submit(engine.run_chunk, part, key=f"chunk-{digest}", pure=False):
               (part, digest) for part, digest in todo}
    done = 0
    try:
        for future in as_completed(futures):
            part, digest = futures.pop(future)
            try:
                rows = future.result()
            except Exception as error:  # the worker's exception, or Dask's KilledWorker
                raise CampaignError(f"chunk of cases {part[0].index}..{part[-1].index} "
                                    f"failed: {type(error).__name__}: {error}") from None
            if any(row.get("code_version") != code_version() for row in rows):
                raise CampaignError("a worker runs another version of mass_control; start "
                                    "the workers from the same source as this command")
            write_chunk(chunk_path(out, digest), rows)
            done += len(part)
            elapsed = bar.format_dict["elapsed"]
            show(bar, done, f"{done / elapsed:.2f} scenarios/s" if elapsed > 0 else None)
    finally:
        for future in futures:
            future.cancel()
        bar.close()

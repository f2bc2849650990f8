"""A small campaign end to end over a local Dask cluster: Ctrl-C exits 130 and keeps the
finished chunks, the run resumes, its Parquet rows equal direct offline runs, and a third run
skips every chunk."""

import json
import os
import signal
import time

import pyarrow.parquet as pq
import pytest
from campaign_harness import run_campaign, start, stop, write_spec

from mass_control.analysis.metrics import run_metrics
from mass_control.scenario import load_scenario
from mass_control.simulate import simulate_law

SPEC = """name: small
scenario: paper
duration_s: 11
laws: [cst, ast_tde]
seeds: 2
axes:
  sea_state: [0, 2]
chunk_size: 1
"""
REQUIRED = ["law", "seed", "sea_state", "inertia_scale", "damping_scale", "odometry_rate_hz",
            "bounded", "diverged_at_s", "effort_eq32_x", "effort_eq32_y", "effort_eq32_psi",
            "rms_error_after_10s_x", "rms_error_after_10s_y", "rms_error_after_10s_psi",
            "max_abs_u_x", "max_abs_u_y", "max_abs_u_psi", "saturation_share", "wall_s"]
COMPARED = ("effort_eq32", "rms_error_after_10s", "max_abs_u", "chattering", "overshoot")


def _interrupt_after_the_first_chunk(spec, out):
    """Start ``run``, send SIGINT to its process group (a terminal's Ctrl-C) once a chunk
    is done; returns the process after it exited."""
    process = start(["mass_control.campaign", "run", str(spec), "--out", str(out),
                     "--workers", "2", "--no-progress"])
    try:
        deadline = time.monotonic() + 120.0
        while not list((out / "chunks").glob("*.parquet")):
            assert process.poll() is None, process.communicate()
            assert time.monotonic() < deadline, "no chunk finished within 120 s"
            time.sleep(0.1)
        os.killpg(process.pid, signal.SIGINT)
        process.stdout_text, process.stderr_text = process.communicate(timeout=60)
    finally:
        stop(process)
    return process


def test_interrupted_campaign_resumes_equals_direct_runs_and_then_skips_everything(tmp_path):
    spec, out = write_spec(tmp_path / "small.yaml", SPEC), tmp_path / "out"
    interrupted = _interrupt_after_the_first_chunk(spec, out)
    assert interrupted.returncode == 130, interrupted.stderr_text
    assert "Traceback" not in interrupted.stderr_text + interrupted.stdout_text
    assert "interrupted; the finished chunks are kept" in interrupted.stderr_text
    kept = len(list((out / "chunks").glob("*.parquet")))
    assert 1 <= kept < 8
    assert not list((out / "chunks").glob(".*tmp"))  # no partial chunk left behind

    resumed = run_campaign("run", str(spec), "--out", str(out), "--workers", "2")
    assert resumed.returncode == 0, resumed.stderr
    assert f"skipped {kept} chunks already done, computing {8 - kept}" in resumed.stdout
    table = pq.read_table(out / "results.parquet")
    assert table.num_rows == 8
    assert set(REQUIRED) <= set(table.column_names)
    rows = table.to_pylist()
    assert [row["case_index"] for row in rows] == list(range(8))
    assert {(r["law"], r["seed"], r["sea_state"]) for r in rows} == {
        (law, seed, sea) for law in ("cst", "ast_tde") for seed in (0, 1) for sea in (0, 2)}
    for row in rows:
        scenario = load_scenario("paper", {"sea_state": row["sea_state"], "seed": row["seed"]})
        run = simulate_law(scenario, row["law"], duration_s=11.0)
        assert row["bounded"] is True and row["diverged_at_s"] is None
        assert (row["inertia_scale"], row["damping_scale"], row["odometry_rate_hz"]) == (
            1.0, 1.0, 1000.0)
        assert row["saturation_share"] == 0.0  # the paper's limits never act (reliability.md)
        metrics = run_metrics(run.series)
        for key in COMPARED:
            for axis, value in metrics[key].items():
                assert row[f"{key}_{axis}"] == pytest.approx(value, rel=1e-12, abs=1e-12), \
                    (key, axis, row["law"], row["seed"], row["sea_state"])
    summary = json.loads((out / "summary.json").read_text())
    assert summary["runs"] == 8
    assert len(summary["cells"]) == 2 * 2  # sea states x laws
    assert {entry["against"] for entry in summary["comparisons"]} == {"cst"}
    for name in ("report.md", "report.html", "box_tracking_error_m.png"):
        assert (out / "report" / name).stat().st_size > 0

    again = run_campaign("run", str(spec), "--out", str(out))
    assert again.returncode == 0, again.stderr
    assert "skipped 8 chunks already done, computing 0" in again.stdout
    assert pq.read_table(out / "results.parquet").equals(table)
    remade = run_campaign("report", str(out))
    assert remade.returncode == 0, remade.stderr
    assert json.loads((out / "summary.json").read_text()) == summary

"""The ``simulate`` command as a user runs it: a real process, its stdout and exit code."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np

from mass_control.analysis.series import RunSeries

REPO = Path(__file__).resolve().parents[1]
RUN_KEYS = {"law", "bounded", "diverged_at_s", "divergence_reason", "steps", "wall_s",
            "measured_on", "effort_eq32", "effort_eq32_body", "mean_abs_u", "mean_abs_e",
            "rms_error_after_10s", "max_abs_error_after_10s", "max_abs_u", "chattering"}


def simulate(*args, timeout=300):
    return subprocess.run([sys.executable, "-m", "mass_control.simulate", *args], cwd=REPO,
                          capture_output=True, text=True, timeout=timeout, check=False)


def test_json_output_is_exactly_one_object_with_the_documented_schema():
    result = simulate("--law", "all", "--preset", "paper", "--duration", "2", "--json")
    assert result.returncode == 0, result.stderr
    document = json.loads(result.stdout)  # fails on any extra output
    assert document["preset"] == "paper"
    assert (document["duration_s"], document["dt_s"]) == (2.0, 0.001)
    assert [run["law"] for run in document["runs"]] == ["cst", "st_tde", "ast_tde"]
    for run in document["runs"]:
        assert set(run) >= RUN_KEYS
        assert run["bounded"] is True and run["diverged_at_s"] is None
        assert run["steps"] == 2000
        assert set(run["effort_eq32"]) == {"x", "y", "psi"}
        assert set(run["effort_eq32_body"]) == {"surge", "sway", "yaw"}
        # The 20 m initial y error dominates the first 2 s: the ship only starts to close it.
        assert 15.0 < run["mean_abs_e"]["y"] <= 20.0


def test_table_output_names_every_law():
    result = simulate("--law", "all", "--duration", "1")
    assert result.returncode == 0, result.stderr
    for law in ("cst", "st_tde", "ast_tde"):
        assert law in result.stdout


def test_out_writes_series_summary_and_figures(tmp_path):
    result = simulate("--law", "st_tde", "--duration", "1", "--out", str(tmp_path))
    assert result.returncode == 0, result.stderr
    names = {path.name for path in tmp_path.iterdir()}
    assert {"st_tde.npz", "summary.json", "st_tde_tracking.png", "st_tde_commands.png",
            "st_tde_tde.png"} <= names
    series = RunSeries.load_npz(tmp_path / "st_tde.npz")
    assert len(series) == 1000
    assert np.all(np.isfinite(series.tde_estimate))
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["runs"][0]["steps"] == 1000


def test_unknown_preset_is_a_clear_error_listing_the_presets():
    result = simulate("--preset", "no_such_preset")
    assert result.returncode == 2
    assert "no_such_preset" in result.stderr and "paper_literal" in result.stderr
    assert "Traceback" not in result.stderr


def test_unknown_law_is_rejected_by_the_command_line():
    result = simulate("--law", "pid")
    assert result.returncode == 2
    assert "invalid choice: 'pid'" in result.stderr


def test_non_positive_duration_is_rejected_naming_the_option():
    result = simulate("--duration", "-5")
    assert result.returncode == 2
    assert "--duration" in result.stderr and "> 0" in result.stderr

"""The issue's killed-worker test: a real ``dask scheduler`` and two ``dask worker``
processes on this host, a campaign with ``--scheduler``, one worker SIGKILLed by its pid
mid-run; the results equal a serial run of the same cases."""

import os
import signal
import socket
import time

import pyarrow.parquet as pq
from campaign_harness import free_port, run_campaign, start, stop, write_spec
from distributed import Client

from mass_control.campaign.design import campaign_cases
from mass_control.campaign.engine import ScalarEngine
from mass_control.campaign.spec import load_spec

SPEC = """name: killed
scenario: paper
duration_s: 4
laws: all
seeds: 2
axes:
  sea_state: [0, 2]
chunk_size: 1
"""
UNCOMPARED = {"wall_s"}  # the only column that depends on the machine


def _wait_for_port(port: int, timeout: float) -> None:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        with socket.socket() as sock:
            if sock.connect_ex(("127.0.0.1", port)) == 0:
                return
        time.sleep(0.2)
    raise AssertionError(f"nothing listens on port {port} after {timeout} s")


def test_killed_worker_chunks_are_recomputed_and_equal_a_serial_run(tmp_path):
    port = free_port()
    address = f"tcp://127.0.0.1:{port}"
    processes = [start(["distributed.cli.dask_scheduler", "--host", "127.0.0.1", "--port",
                        str(port), "--no-dashboard"], tmp_path / "scheduler.log")]
    try:
        _wait_for_port(port, 60.0)
        workers = [start(["distributed.cli.dask_worker", address, "--nthreads", "1",
                          "--no-nanny", "--no-dashboard", "--host", "127.0.0.1", "--name",
                          f"w{index}"], tmp_path / f"worker{index}.log") for index in (1, 2)]
        processes += workers
        with Client(address, timeout=30) as client:
            client.wait_for_workers(2, timeout=60)
        spec = write_spec(tmp_path / "killed.yaml", SPEC)
        out = tmp_path / "out"
        campaign = start(["mass_control.campaign", "run", str(spec), "--out", str(out),
                          "--scheduler", address, "--no-progress"])
        processes.append(campaign)
        deadline = time.monotonic() + 120.0
        while not list((out / "chunks").glob("*.parquet")):
            assert campaign.poll() is None, campaign.communicate()
            assert time.monotonic() < deadline, "no chunk finished within 120 s"
            time.sleep(0.05)
        os.kill(workers[0].pid, signal.SIGKILL)
        stdout, stderr = campaign.communicate(timeout=180)
        assert campaign.returncode == 0, stderr
        assert workers[0].wait(timeout=10) == -signal.SIGKILL
        assert workers[1].poll() is None  # the other one finished the campaign
        done = len(list((out / "chunks").glob("*.parquet")))
        assert done == 12, stdout
    finally:
        for process in reversed(processes):
            stop(process)
    rows = pq.read_table(out / "results.parquet").to_pylist()
    serial = ScalarEngine().run_chunk(campaign_cases(load_spec(spec)))
    assert len(rows) == len(serial) == 12
    for row, expected in zip(rows, serial, strict=True):
        assert set(row) == set(expected)
        assert {k: v for k, v in row.items() if k not in UNCOMPARED} == {
            k: v for k, v in expected.items() if k not in UNCOMPARED}
    again = run_campaign("run", str(spec), "--out", str(out), "--scheduler", address)
    assert again.returncode == 0 and "computing 0" in again.stdout  # no cluster needed

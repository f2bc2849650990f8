"""The runner with an in-process Dask cluster and stand-in engines: a worker's exception or
rows of another code version stop the campaign with one clear error, and no chunk of it is
counted as done."""

import contextlib

import pytest
from distributed import Client, LocalCluster

from mass_control.campaign.runner import CampaignError, run_campaign
from mass_control.campaign.spec import spec_from_mapping

SPEC = spec_from_mapping({"name": "t", "scenario": "paper", "duration_s": 1.0,
                          "laws": ["cst"], "seeds": 4, "chunk_size": 2})


class OtherVersion:
    """Rows as a worker running other code would return them."""

    def run_chunk(self, cases):
        return [{"case_index": case.index, "code_version": "other"} for case in cases]


class Failing:
    """A worker whose run raises."""

    def run_chunk(self, cases):
        raise ValueError("the plant exploded")


@contextlib.contextmanager
def in_process():
    with LocalCluster(n_workers=1, processes=False, threads_per_worker=1,
                      dashboard_address=":0") as cluster, Client(cluster) as client:
        yield client


@pytest.mark.parametrize("engine, message", [
    (OtherVersion(), "a worker runs another version of mass_control"),
    (Failing(), "failed: ValueError: the plant exploded"),
])
def test_bad_worker_rows_stop_the_campaign(tmp_path, engine, message):
    with pytest.raises(CampaignError, match=message):
        run_campaign(SPEC, tmp_path, in_process, engine, progress=False, report=lambda _: None)
    assert not list((tmp_path / "chunks").glob("*"))
    assert not (tmp_path / "results.parquet").exists()

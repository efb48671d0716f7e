"""Dask waits are bounded (issue 22, item 7): a scheduler with no worker, or whose last worker
died, is an error after a stated time; a worker that joins in time lets the run finish."""

from __future__ import annotations

import threading
import time

import pytest

from leglab.errors import LeglabError
from leglab.sweep import dask_gather

distributed = pytest.importorskip("distributed")


def _square(x: int) -> int:
    return x * x


@pytest.fixture
def cluster():
    c = distributed.LocalCluster(n_workers=0, processes=False, dashboard_address=None)
    client = distributed.Client(c)
    yield c, client
    client.close()
    c.close()


def test_no_worker_is_an_error_after_the_stated_time(cluster):
    _, client = cluster
    futures = [client.submit(_square, k, pure=False) for k in range(3)]
    t = time.monotonic()
    with pytest.raises(LeglabError, match="no worker for 2 s"):
        dask_gather(client, futures, workerless_s=2.0, poll_s=0.2)
    assert time.monotonic() - t < 10


def test_a_worker_that_joins_in_time_finishes_the_run(cluster):
    c, client = cluster
    futures = [client.submit(_square, k, pure=False) for k in range(4)]
    threading.Timer(1.0, c.scale, args=(1,)).start()
    seen = []
    assert dask_gather(client, futures, lambda k, n: seen.append((k, n)), workerless_s=20.0, poll_s=0.2) == [0, 1, 4, 9]
    assert seen[-1] == (4, 4)

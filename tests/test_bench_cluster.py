"""The bench's Dask scaling (reports.bench_cluster): each timing computes every run from a results
cache of its own, the user's cache untouched; without dask.distributed, one line says why."""
import os
import sys

import pytest

from nanoptera.derive import cache as derived
from nanoptera.paths import CACHE_ENV, cache_root
from nanoptera.reports import bench_cluster


def test_without_dask_the_scaling_is_a_line_not_an_error(monkeypatch):
    monkeypatch.setitem(sys.modules, "distributed", None)  # import fails as if not installed
    assert "dask.distributed is not installed" in bench_cluster.cluster_scaling()["skipped"]


def test_a_timing_starts_from_the_derivations_alone_and_leaves_the_cache_as_it_was():
    before = os.environ.get(CACHE_ENV)
    derived.entry_path("x").parent.mkdir(parents=True, exist_ok=True)
    with bench_cluster._fresh_results() as folder:
        assert cache_root() == folder
        assert sorted(p.name for p in folder.iterdir()) in (["derived"], ["derived", "numba"])
        assert derived.entry_path("x").parent.is_dir()  # this code's derivations, copied in
    assert os.environ.get(CACHE_ENV) == before and not folder.exists()


@pytest.mark.slow  # two local Dask clusters (~20 s)
def test_a_scenes_sweep_is_computed_on_each_cluster():
    pytest.importorskip("distributed")
    out = bench_cluster.cluster_scaling("woodpile-timeseries")
    assert out["runs"] == 1
    for n in bench_cluster.WORKERS:
        assert out[n]["computed"] == 1 and out[n]["failed"] == 0 and out[n]["wall_s"] > 0

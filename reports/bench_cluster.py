"""How the report's sweeps scale on a Dask cluster: one sweep of a scene's runs (the quick version's
runs of the woodpile's tails, each controlled to convergence) computed on a local Dask cluster of 1, then of 2 workers (one
thread each), from a results cache of its own, so every run is computed; the derived functions and
numba's compiled kernels are copied in, so what is timed is the runs. Skipped, with the reason, where
``dask.distributed`` (the ``cluster`` extra) is not installed.
"""
from __future__ import annotations

import os
import shutil
import tempfile
import time
from pathlib import Path

from nanoptera.paths import CACHE_ENV, cache_root

from .sweep import Pool, sweep

SCENE = "woodpile-amplitude-k1"  # its quick version's runs: several, enough to keep two workers busy
WORKERS = (1, 2)


def cluster_scaling(scene: str = SCENE, workers: tuple[int, ...] = WORKERS) -> dict:
    """Wall time of the sweep of ``scene``'s quick runs on a local Dask cluster of each number of
    ``workers``, its speedup over one worker, and the runs computed; ``{"skipped": why}`` without
    ``dask.distributed``."""
    try:
        import distributed
    except ImportError:
        return {"skipped": "dask.distributed is not installed (pip install 'nanoptera[cluster]'): the "
                           "sweeps' scaling on a cluster is not timed"}
    from . import scenes

    jobs = scenes.SCENES[scene].jobs(True)
    out: dict = {"scene": scene, "runs": len(jobs)}
    for n in workers:
        with _fresh_results():
            with distributed.LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                                          dashboard_address=None) as cluster:
                with Pool(scheduler=cluster.scheduler_address) as pool:
                    start = time.perf_counter()
                    _, stats = sweep(jobs, pool, f"{scene} on {n} Dask workers", progress=False)
                    out[n] = {"wall_s": time.perf_counter() - start, "computed": stats.computed,
                              "failed": stats.failed}
    out["speedup"] = out[workers[0]]["wall_s"] / out[workers[-1]]["wall_s"]
    return out


class _fresh_results:
    """``NANOPTERA_CACHE`` pointed, while in use, at a new folder holding a copy of the current
    cache's derived functions (this code's version) and numba kernels, no results (the cluster's
    workers inherit it); then restored, and the folder removed."""

    def __enter__(self) -> Path:
        from nanoptera.derive import cache as derived

        self.before = os.environ.get(CACHE_ENV)
        kept = [derived.entry_path("x").parent, cache_root() / "numba"]
        self.folder = Path(tempfile.mkdtemp(prefix="nanoptera-bench-"))
        for folder in kept:
            if folder.is_dir():
                shutil.copytree(folder, self.folder / folder.relative_to(cache_root()))
        os.environ[CACHE_ENV] = str(self.folder)
        return self.folder

    def __exit__(self, *exc) -> None:
        if self.before is None:
            os.environ.pop(CACHE_ENV, None)
        else:
            os.environ[CACHE_ENV] = self.before
        shutil.rmtree(self.folder, ignore_errors=True)

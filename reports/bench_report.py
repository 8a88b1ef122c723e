"""How long the report takes from an empty cache: ``nanoptera report`` (the quick version, or the
full one) in a fresh process, on a results cache and a build folder of its own, so every run,
check, derivation and compiled kernel is computed; its build record (``build.json``) gives the
time by phase and by scene, and the cache it filled the compute time by kind of result (each
result's own ``compute_s``). Timings are printed, never asserted.
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from nanoptera.paths import CACHE_ENV

from .report import BUILD_RECORD
from .scenes.base import BUILD_ENV


def report_timing(quick: bool, extra: tuple[str, ...] = ()) -> dict:
    """The report's wall time from an empty cache (the process's, start to exit), its build record
    and the compute time by kind (:func:`compute_by_kind`); ``extra``: more of the command's
    arguments (``--model NAME``: one section); ``{"failed": line}`` where the report does not build."""
    with tempfile.TemporaryDirectory(prefix="nanoptera-bench-cache-") as cache_dir, \
            tempfile.TemporaryDirectory(prefix="nanoptera-bench-build-") as build:
        env = os.environ | {CACHE_ENV: cache_dir, BUILD_ENV: build}
        command = [sys.executable, "-m", "nanoptera", "report", "--no-pdf", *(["--quick"] if quick else []), *extra]
        start = time.perf_counter()
        done = subprocess.run(command, env=env, capture_output=True, text=True)
        wall = time.perf_counter() - start
        if done.returncode != 0:
            lines = done.stderr.strip().splitlines()
            return {"failed": lines[-1] if lines else f"exit status {done.returncode}"}
        record = json.loads((Path(build) / BUILD_RECORD).read_text())
        return {"quick": quick, "process_s": wall, "build": record, "compute_s_by_kind": compute_by_kind(Path(cache_dir))}


def compute_by_kind(cache_dir: Path) -> list[dict]:
    """Each kind of result in ``cache_dir`` (its folder): how many, their summed and largest
    ``compute_s``, the largest sum first."""
    kinds = []
    for folder in sorted(p for p in cache_dir.iterdir() if p.is_dir()):
        times = [t for t in map(_compute_s, folder.glob("*.json")) if t is not None]
        if times:
            kinds.append({"kind": folder.name, "results": len(times), "sum_s": sum(times), "max_s": max(times)})
    return sorted(kinds, key=lambda kind: -kind["sum_s"])


def _compute_s(path: Path) -> float | None:
    try:
        result = json.loads(path.read_text()).get("result")
    except (OSError, ValueError):
        return None
    return result.get("compute_s") if isinstance(result, dict) else None

"""The process pool under signals and worker deaths, with real processes: Ctrl-C or SIGTERM ends
the command and its workers within 2 s, and a worker killed mid-run costs no run (the runs it broke
go to a fresh pool)."""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from nanoptera.numerics.simulate import SimulationConfig
from nanoptera.reports import sweep
from nanoptera.reports.sweep import Job, Pool

PROMPT_S = 2.0  # how soon the command and its workers must be gone after the signal

SCRIPT = """
import os, sys, time
from nanoptera.numerics.simulate import SimulationConfig
from nanoptera.reports import interrupts, sweep
from nanoptera.reports.sweep import Job, Pool

def asleep(job):
    print(os.getpid(), flush=True)  # the worker's pid, for the test to see it gone
    time.sleep(60)
    return {"n": 1}

sweep.TASKS["asleep"] = asleep
interrupts.raise_on_sigterm()
try:
    with Pool(workers=1) as pool:
        sweep.sweep([Job("asleep", SimulationConfig(1.5, 5.0, 0.3, eta)) for eta in (0.2, 0.3, 0.4)], pool,
                    progress=False)
except KeyboardInterrupt:
    sys.exit(130)
except interrupts.Terminated:
    sys.exit(143)
"""


def gone(pid: int) -> bool:
    """The process has exited (a zombie left unreaped by a container's init counts as exited)."""
    try:
        return Path(f"/proc/{pid}/stat").read_text().split(") ")[1][0] == "Z"
    except (FileNotFoundError, IndexError):
        return True


@pytest.mark.parametrize("sig,status", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_a_signal_ends_the_command_and_its_workers(tmp_path, sig, status):
    env = os.environ | {"NANOPTERA_CACHE": str(tmp_path)}
    proc = subprocess.Popen([sys.executable, "-c", SCRIPT], env=env, stdout=subprocess.PIPE, text=True)
    worker = int(proc.stdout.readline())  # a run is in flight on the worker
    proc.send_signal(sig)
    start = time.perf_counter()
    proc.wait(timeout=30)
    while not gone(worker) and time.perf_counter() - start < PROMPT_S:
        time.sleep(0.05)
    assert proc.returncode == status
    assert time.perf_counter() - start < PROMPT_S and gone(worker)


def test_a_killed_worker_costs_no_run(tmp_path, monkeypatch):
    monkeypatch.setenv("NANOPTERA_CACHE", str(tmp_path))
    pids = tmp_path / "pids"

    def brief(job: Job) -> dict:
        with open(pids, "a") as fh:
            fh.write(f"{os.getpid()}\n")
        time.sleep(1.0)
        return {"eta": job.cfg.eta}

    monkeypatch.setitem(sweep.TASKS, "brief", brief)

    def kill_the_first_worker() -> None:
        while not pids.exists() or not pids.read_text().strip():
            time.sleep(0.02)
        os.kill(int(pids.read_text().split()[0]), signal.SIGKILL)

    killer = threading.Thread(target=kill_the_first_worker)
    killer.start()
    etas = (0.2, 0.3, 0.4, 0.5)
    with Pool(workers=1) as pool:
        results, stats = sweep.sweep([Job("brief", SimulationConfig(1.5, 5.0, 0.3, eta)) for eta in etas], pool,
                                     progress=False)
    killer.join()
    assert stats.failed == 0 and [r["eta"] for r in results] == list(etas)

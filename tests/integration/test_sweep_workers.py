"""Local sweep workers live for many runs, and one that dies is replaced (with real processes, bounded in time)."""
from __future__ import annotations

import os
import signal
import sys
import time
from pathlib import Path

import pytest

from test_sweep_runner_faults import finished_runs, rows, start, sweep_file, wait_for, workers_of

pytestmark = [pytest.mark.skipif(not Path("/proc/self/stat").exists() or sys.platform != "linux",
                                 reason="finds worker processes through /proc"),
              pytest.mark.slow]


@pytest.fixture()
def fmus(fmu_dir, fmu_names, monkeypatch):
    from fmuhelp import runner_fmus
    return runner_fmus(("Bogie12", "TrackCurvature"), fmu_dir, fmu_names, monkeypatch)


def _watch(proc, seen: set[int], kill_after: float | None = None) -> int | None:
    """Note every worker process until the sweep ends; with ``kill_after`` [s], SIGKILL one of them then."""
    t0, killed = time.monotonic(), None
    while proc.poll() is None:
        ws = workers_of(proc)
        seen.update(ws)
        if kill_after is not None and killed is None and ws and time.monotonic() - t0 > kill_after:
            try:
                os.kill(ws[0], signal.SIGKILL)
                killed = ws[0]
            except ProcessLookupError:
                pass
        time.sleep(0.02)
    return killed


def test_two_workers_run_six_points_and_a_killed_one_is_replaced(fmus, tmp_path):
    p = sweep_file(tmp_path, stop=8.0)                     # 6 runs
    out = tmp_path / "out"
    proc = start(p, out, "--workers", "2")
    seen: set[int] = set()
    try:
        wait_for(lambda: workers_of(proc), 60, "a worker process")
        _watch(proc, seen)
        _, err = proc.communicate(timeout=120)
    finally:
        proc.kill()
    assert proc.returncode == 0, err
    sw = out / "fig4a_kpx"
    assert [x["status"] for x in rows(sw)] == ["ok"] * 6
    assert len(seen) == 2, seen                            # the same two processes ran all six runs

    p = sweep_file(tmp_path, stop=300.0)                   # runs of about 1.5 s: the kill lands inside one
    out = tmp_path / "out2"
    proc = start(p, out, "--workers", "2")
    seen = set()
    try:
        wait_for(lambda: workers_of(proc), 60, "a worker process")
        killed = _watch(proc, seen, kill_after=0.5)
        _, err = proc.communicate(timeout=120)
    finally:
        proc.kill()
    assert killed is not None
    assert proc.returncode == 3, err                       # one run failed: the killed worker's
    sw = out / "fig4a_kpx"
    assert len(finished_runs(sw)) == 5 and len(rows(sw)) == 6
    assert len(seen) == 3, seen                            # the two, and the one that took the killed one's place

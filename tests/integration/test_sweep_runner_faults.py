"""``railfmu sweep`` under faults, with real processes and signals (each test bounded in time): a killed worker
fails its own run and the sweep goes on; SIGTERM and Ctrl-C stop the workers, keep and summarise the finished
runs, exit non-zero, and ``--resume`` completes the sweep; a second sweep into the same folder is refused."""
from __future__ import annotations

import csv
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from fmuhelp import runner_fmus

from railfmu.cli import main
from railfmu.cosim.scenario import SCENARIO_DIR

pytestmark = [pytest.mark.skipif(not Path("/proc/self/stat").exists() or sys.platform != "linux",
                                 reason="finds worker processes through /proc"),
              pytest.mark.slow]   # about a minute and a half: each case runs whole sweeps in subprocesses


@pytest.fixture()
def fmus(fmu_dir, fmu_names, monkeypatch):
    return runner_fmus(("Bogie12", "TrackCurvature"), fmu_dir, fmu_names, monkeypatch)


def sweep_file(tmp_path: Path, stop: float, speeds=(100, 200, 300)) -> Path:
    """fig4a_kpx with a shorter run and grid: len(speeds) x 2 runs."""
    text = (SCENARIO_DIR / "fig4a_kpx.toml").read_text()
    text = text.replace("stop = 10.0", f"stop = {stop}").replace("from = 5.0, ", "").replace(
        "values = [100, 150, 200, 250, 300, 350, 400, 450, 500]", f"values = {list(speeds)}")
    p = tmp_path / "sw.toml"
    p.write_text(text)
    return p


def start(p: Path, out: Path, *extra: str, new_session: bool = False) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "railfmu", "sweep", str(p), "--out", str(out), *extra],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=dict(os.environ),
                            start_new_session=new_session)


def children(pid: int) -> list[int]:
    out = []
    for d in Path("/proc").iterdir():
        if d.name.isdigit():
            try:
                stat = (d / "stat").read_text()
            except OSError:
                continue
            if int(stat.rsplit(")", 1)[1].split()[1]) == pid:
                out.append(int(d.name))
    return out


def descendants(pid: int) -> list[int]:
    out, todo = [], [pid]
    while todo:
        c = children(todo.pop())
        out += c
        todo += c
    return out


def alive(pid: int) -> bool:
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return False
    return stat.rsplit(")", 1)[1].split()[0] != "Z"


def wait_for(cond, timeout: float, what: str):
    t_end = time.monotonic() + timeout
    while time.monotonic() < t_end:
        v = cond()
        if v:
            return v
        time.sleep(0.05)
    raise AssertionError(f"timed out after {timeout} s waiting for {what}")


def workers_of(proc: subprocess.Popen) -> list[int]:
    """The run processes: children of the forkserver, itself a child of the sweep."""
    return [w for fs in children(proc.pid) for w in children(fs)]


def finished_runs(out: Path) -> list[str]:
    return sorted(p.stem for p in (out / "runs").glob("run_*.json")) if (out / "runs").exists() else []


def rows(out: Path) -> list[dict]:
    with (out / "sweep.csv").open() as fh:
        return list(csv.DictReader(fh))


def test_a_killed_worker_fails_its_run_and_the_sweep_goes_on(fmus, tmp_path):
    p = sweep_file(tmp_path, stop=300.0)                  # runs of about 1.5 s: the kill lands inside one
    out = tmp_path / "out"
    proc = start(p, out, "--workers", "2")
    try:
        wait_for(lambda: workers_of(proc), 60, "a worker process")
        time.sleep(0.5)                                   # inside a run

        def kill_a_running_worker():                      # the first one may have finished its run already
            for w in workers_of(proc):
                try:
                    os.kill(w, signal.SIGKILL)
                    return True
                except ProcessLookupError:
                    pass
            return False
        wait_for(kill_a_running_worker, 60, "a running worker to kill")
        _, err = proc.communicate(timeout=120)
    finally:
        proc.kill()
    assert proc.returncode == 3, err
    assert "Traceback" not in err and "BrokenProcessPool" not in err
    sw = out / "fig4a_kpx"
    r = rows(sw)
    assert len(r) == 6
    bad = [x for x in r if x["status"] != "ok"]
    assert len(bad) == 1, r
    doc = json.loads((sw / "sweep.json").read_text())
    msg = next(x["message"] for x in doc["results"] if x["status"] != "ok")
    assert msg == ("the worker process running it died (killed by SIGKILL) before the run finished; nothing of it "
                   "was kept; --resume runs it again")
    assert len(finished_runs(sw)) == 5
    # --resume runs the killed point again, and only it
    assert main(["sweep", str(p), "--out", str(out), "--resume", "--workers", "2"]) == 0
    assert [x["status"] for x in rows(sw)] == ["ok"] * 6 and len(finished_runs(sw)) == 6


@pytest.mark.parametrize("how", ["SIGTERM", "Ctrl-C", "SIGTERM-in-process"])
def test_a_signal_stops_the_sweep_keeps_what_finished_and_resume_completes_it(fmus, tmp_path, how):
    p = sweep_file(tmp_path, stop=40.0)                   # runs of about 0.2 s: the signal comes before the last
    out = tmp_path / "out"
    sw = out / "fig4a_kpx"
    workers = "1" if how.endswith("in-process") else "2"
    proc = start(p, out, "--workers", workers, new_session=True)
    try:
        wait_for(lambda: finished_runs(sw), 90, "a first finished run")
        procs = descendants(proc.pid)
        if how == "Ctrl-C":
            os.killpg(proc.pid, signal.SIGINT)            # the terminal signals the whole process group
        else:
            os.kill(proc.pid, signal.SIGTERM)
        t0 = time.monotonic()
        _, err = proc.communicate(timeout=60)
        took = time.monotonic() - t0
    finally:
        proc.kill()
    signum = signal.SIGINT if how == "Ctrl-C" else signal.SIGTERM
    assert proc.returncode == 128 + signum, err
    assert took < 30.0                                    # the workers are ended, not waited for
    assert "Traceback" not in err
    name = signal.Signals(signum).name
    done = finished_runs(sw)
    assert 1 <= len(done) < 6
    assert f"railfmu: error: sweep 'fig4a_kpx' stopped by {name}: {len(done)} of 6 runs are complete in " in err
    assert "continue with --resume" in err
    assert sorted(x["run_id"] for x in rows(sw)) == done and all(x["status"] == "ok" for x in rows(sw))
    # nothing is left running or writing
    wait_for(lambda: not any(alive(q) for q in procs), 10, "the workers and the forkserver to end")
    listing = sorted(x.name for x in (sw / "runs").iterdir())
    time.sleep(1.0)
    assert sorted(x.name for x in (sw / "runs").iterdir()) == listing
    assert not [x for x in listing if x.endswith(".part")]
    before = {r: (sw / "runs" / f"{r}.csv").read_text() for r in done}
    assert main(["sweep", str(p), "--out", str(out), "--resume", "--workers", "2"]) == 0
    assert len(finished_runs(sw)) == 6 and [x["status"] for x in rows(sw)] == ["ok"] * 6
    assert {r: (sw / "runs" / f"{r}.csv").read_text() for r in done} == before


def test_a_second_sweep_into_the_same_folder_is_refused(fmus, tmp_path, capsys):
    p = sweep_file(tmp_path, stop=40.0)                   # runs of about 0.2 s: the first sweep is still running
    out = tmp_path / "out"
    proc = start(p, out, "--workers", "2")
    try:
        wait_for(lambda: (out / "fig4a_kpx" / ".sweep.lock").exists() and workers_of(proc), 60, "the first sweep")
        assert main(["sweep", str(p), "--out", str(out), "--workers", "2"]) == 2
        err = capsys.readouterr().err
        assert err.strip() == (f"railfmu: error: {out / 'fig4a_kpx'}: another sweep (process {proc.pid}) is "
                               f"writing into this folder; wait for it to finish, stop it, or give another --out")
        _, err1 = proc.communicate(timeout=120)
    finally:
        proc.kill()
    assert proc.returncode == 0, err1
    assert [x["status"] for x in rows(out / "fig4a_kpx")] == ["ok"] * 6
    # the lock went with its process: the next sweep may write here
    assert main(["sweep", str(p), "--out", str(out), "--resume"]) == 0

"""The gate under faults, as a user meets them at the command line: ``--resume`` sees an edited data file
wherever its key stands; a file-size limit loses no computed summary and leaves no cut file under its final
name; a sweep's temporary folders go with it on SIGTERM, and those of a killed one with the next run; a
large grid starts at once; the Dask path refuses a bad scheduler in one line and stops on SIGTERM."""
from __future__ import annotations

import json
import os
import resource
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from fmuhelp import one_line_error, runner_fmus

from railfmu.cli import main

DATA = Path(__file__).parents[1] / "data"

pytestmark = pytest.mark.skipif(sys.platform != "linux", reason="file-size limits and /proc are Linux's")

SWEEP = """\
[scenario]
name = "sw"
stop = {stop}
step = 0.01

[fmus.quake]
fmu = "Earthquake"
parameters = {{ t_delay = 0.0, scaling = "record"{params} }}

[record]
signals = ["quake.a_gy", "quake.a_gz"]

[metrics]
peak_z = {{ signal = "quake.a_gz", kind = "maxabs" }}

[[sweep.axis]]
name = "pga"
targets = ["quake.pga"]
values = {values}
"""


@pytest.fixture()
def fmus(fmu_dir, fmu_names, monkeypatch):
    return runner_fmus(("Earthquake",), fmu_dir, fmu_names, monkeypatch)


def sweep_file(folder: Path, params: str, stop: float = 0.2, values: str = "[1.0, 2.0]") -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    p = folder / "sw.toml"
    p.write_text(SWEEP.format(stop=stop, params=f", {params}" if params else "", values=values))
    return p


def write_at2(path: Path, amplitude_g: float) -> None:
    """A small PEER .AT2 record: a constant acceleration in g."""
    path.write_text("PEER test record\nsynthetic\nACCELERATION TIME SERIES IN UNITS OF G\n"
                    "NPTS=   101, DT=   .0100 SEC\n" + "\n".join(f"{amplitude_g:.6f}" for _ in range(101)) + "\n")


# --------------------------------------------------------------------------- resume fingerprints
@pytest.mark.parametrize("where", ["record_file_z", "home"])
def test_resume_refuses_results_of_an_edited_data_file(fmus, tmp_path, tmp, capsys, monkeypatch, where):
    home = tmp_path / "home"
    home.mkdir()
    monkeypatch.setenv("HOME", str(home))
    d = tmp_path / "scen"
    d.mkdir()
    write_at2(d / "y.AT2", 0.1)
    write_at2(d / "z.AT2", 0.05)
    write_at2(home / "y.AT2", 0.1)
    edited = d / "z.AT2" if where == "record_file_z" else home / "y.AT2"
    params = ('record_file = "y.AT2", record_file_z = "z.AT2"' if where == "record_file_z"
              else 'record_file = "~/y.AT2"')
    p = sweep_file(d, params)
    out = tmp_path / "out"
    assert main(["sweep", str(p), "--out", str(out)]) == 0, capsys.readouterr().err
    capsys.readouterr()
    assert main(["sweep", str(p), "--out", str(out), "--resume"]) == 0    # unchanged: everything is kept
    capsys.readouterr()
    write_at2(edited, 0.07)
    assert main(["sweep", str(p), "--out", str(out), "--resume"]) == 2
    msg = one_line_error(capsys.readouterr().err)
    assert msg == (f"{out / 'sw' / 'runs' / 'run_0000.json'}: was computed from another version of the scenario or "
                   f"of its FMUs or data files; use a fresh --out directory or drop --resume")


# --------------------------------------------------------------------------- write faults
def _limited(max_bytes: int):
    def pre():
        resource.setrlimit(resource.RLIMIT_FSIZE, (max_bytes, max_bytes))
    return pre


def railfmu(args: list[str], tmp: Path, limit: int | None = None, timeout: float = 180) -> subprocess.CompletedProcess:
    env = dict(os.environ, TMPDIR=str(tmp))
    return subprocess.run([sys.executable, "-m", "railfmu", *args], capture_output=True, text=True, env=env,
                          timeout=timeout, preexec_fn=_limited(limit) if limit else None)


#: A file-size limit [bytes] above every file an FMU unpacks (its largest binary is about 250 kB) and every
#: summary or figure, below the CSV of a 200 s synthetic record at 10 ms (20001 rows, about 1 MB).
LIMIT = 400_000


def test_a_run_under_a_file_size_limit_keeps_its_summary_and_no_cut_file(fmus, tmp_path, tmp):
    d = tmp_path / "scen"
    p = sweep_file(d, "duration = 200.0", stop=200.0)
    out = tmp_path / "out"
    r = railfmu(["run", str(p), "--out", str(out)], tmp, limit=LIMIT)
    assert r.returncode == 2, r.stderr
    msg = one_line_error(r.stderr)
    head = f"--out: writing the results into '{out / 'sw'}' failed (File too large, at {out / 'sw' / 'sw.csv'}); "
    assert msg.startswith(head), msg
    kept = Path(msg.split("the summary is in ")[1].split(" instead")[0])
    assert kept.parent.parent == tmp and kept.name == "sw.summary.json"
    s = json.loads(kept.read_text())
    assert s["status"] == "ok" and s["t_end_reached"] == pytest.approx(200.0) and s["metrics"]["peak_z"] > 0
    assert msg.endswith("(the other files could not be written there either: File too large)")
    # nothing cut under a final name: no CSV at all, no half file
    assert sorted(x.name for x in (out / "sw").iterdir()) == []
    assert sorted(x.name for x in kept.parent.iterdir()) == ["sw.summary.json"]


def test_an_ssp_export_under_a_file_size_limit_names_the_file_and_leaves_nothing_cut(fmus, tmp_path, tmp):
    """The export writes each FMU copy, the .ssd and the archive through a temporary name: the first file
    over the limit (the Earthquake copy with its start values, about 570 kB) ends it with its name, and
    no file under a final name is cut; without the limit the same export completes."""
    p = sweep_file(tmp_path / "scen", "")
    out = tmp_path / "out" / "sw_ssp"
    r = railfmu(["export-ssp", str(p), "--out", str(out)], tmp, limit=LIMIT)
    assert r.returncode == 2, r.stderr
    target = out / "fmus" / "Earthquake_quake.fmu"
    assert one_line_error(r.stderr) == (f"export-ssp: writing {target} failed (File too large); nothing cut is "
                                        f"left under that name: free space or raise the file-size limit, or give "
                                        f"another --out")
    assert [x.name for x in out.rglob("*") if x.is_file()] == []
    r = railfmu(["export-ssp", str(p), "--out", str(out)], tmp)
    assert r.returncode == 0, r.stderr
    import zipfile
    assert zipfile.ZipFile(target).testzip() is None and (out / "SystemStructure.ssd").is_file()
    assert zipfile.ZipFile(out.parent / "sw_ssp.ssp").testzip() is None
    assert [x.name for x in out.parent.rglob("*.part")] == []


def test_a_sweep_under_a_file_size_limit_keeps_every_summary(fmus, tmp_path, tmp):
    p = sweep_file(tmp_path / "scen", "duration = 200.0", stop=200.0)
    out = tmp_path / "out"
    r = railfmu(["sweep", str(p), "--out", str(out), "--workers", "2"], tmp, limit=LIMIT)
    assert r.returncode == 3, r.stderr
    runs = out / "sw" / "runs"
    assert one_line_error(r.stderr) == (f"2 of 2 runs could not write their files (first: {runs / 'run_0000.csv'}: "
                                        f"File too large); their summaries are in sweep.json, and --resume runs "
                                        f"them again")
    doc = json.loads((out / "sw" / "sweep.json").read_text())
    assert doc["runs"] == 2 and [x["status"] for x in doc["results"]] == ["ok", "ok"]
    z1, z2 = (x["metrics"]["peak_z"] for x in doc["results"])     # pga 1 and 2 m/s2: the record scales with it
    assert z1 > 0 and z2 == pytest.approx(2 * z1, rel=1e-12)
    assert list(runs.iterdir()) == []         # no cut CSV, no summary of a run without its CSV
    # --resume runs both again once the disk is fine
    assert railfmu(["sweep", str(p), "--out", str(out), "--resume"], tmp).returncode == 0
    assert sorted(x.name for x in runs.iterdir()) == ["run_0000.csv", "run_0000.json", "run_0001.csv",
                                                       "run_0001.json"]


# --------------------------------------------------------------------------- temporary folders
def test_sigterm_to_a_sweep_leaves_no_temporary_folder(fmus, tmp_path, tmp):
    p = sweep_file(tmp_path / "scen", "", stop=2000.0, values="[1.0, 2.0, 3.0, 4.0]")   # runs of several s
    out = tmp_path / "out"
    env = dict(os.environ, TMPDIR=str(tmp))
    proc = subprocess.Popen([sys.executable, "-m", "railfmu", "sweep", str(p), "--out", str(out), "--workers", "2"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    try:
        t_end = time.monotonic() + 60
        while time.monotonic() < t_end and len([d for d in tmp.iterdir() if d.name.startswith("railfmu-work-")]) < 2:
            time.sleep(0.05)
        assert len([d for d in tmp.iterdir() if d.name.startswith("railfmu-work-")]) == 2, list(tmp.iterdir())
        time.sleep(0.5)
        proc.send_signal(signal.SIGTERM)
        _, err = proc.communicate(timeout=60)
    finally:
        proc.kill()
    assert proc.returncode == 143, err
    assert "stopped by SIGTERM" in one_line_error(err)
    assert list(tmp.iterdir()) == []


def test_the_folders_of_a_killed_process_are_removed_by_the_next_run(fmus, tmp_path, tmp, capsys):
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True,
                          text=True).stdout.strip()
    for kind in ("work", "preload"):
        (tmp / f"railfmu-{kind}-{dead}-abc" / "bogie").mkdir(parents=True)
    mine = tmp / f"railfmu-work-{os.getpid()}-live"       # a live process's: kept
    mine.mkdir()
    kept = tmp / "railfmu-sw-results"                     # results kept elsewhere after a write fault: kept
    kept.mkdir()
    p = sweep_file(tmp_path / "scen", "")
    assert main(["run", str(p), "--out", str(tmp_path / "out")]) == 0, capsys.readouterr().err
    assert sorted(x.name for x in tmp.iterdir()) == sorted([mine.name, kept.name])


# --------------------------------------------------------------------------- a large grid starts at once
def test_a_million_run_grid_starts_at_once_and_stops_on_sigterm(fmus, tmp_path, tmp):
    values = str([round(0.5 + k * 1e-3, 4) for k in range(1000)])
    p = sweep_file(tmp_path / "scen", "", stop=0.02, values=values)
    p.write_text(p.read_text() + '\n[[sweep.axis]]\nname = "dt"\ntargets = ["quake.t_delay"]\nvalues = '
                 + str([k * 1e-3 for k in range(1000)]) + "\n")
    p.write_text(p.read_text().replace("t_delay = 0.0, ", ""))
    env = dict(os.environ, TMPDIR=str(tmp))
    t0 = time.monotonic()
    proc = subprocess.Popen([sys.executable, "-m", "railfmu", "sweep", str(p), "--out", str(tmp_path / "out")],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    try:
        runs = tmp_path / "out" / "sw" / "runs"
        while time.monotonic() - t0 < 60 and not (runs.exists() and any(runs.glob("*.json"))):
            time.sleep(0.05)
        started = time.monotonic() - t0
        proc.send_signal(signal.SIGTERM)
        _, err = proc.communicate(timeout=60)
    finally:
        proc.kill()
    assert started < 30, f"the first run was written {started:.1f} s after the start"
    assert proc.returncode == 143, err
    assert "/1000000 [" in err                       # the progress bar counts the whole grid
    msg = one_line_error(err)
    assert msg.startswith("sweep 'sw' stopped by SIGTERM: ") and "of 1000000 runs are complete" in msg


# --------------------------------------------------------------------------- the Dask path
distributed = pytest.importorskip("distributed")


@pytest.mark.parametrize("address, reason", [("nonsense://x", "ValueError"), ("tcp://127.0.0.1:9", "OSError")])
def test_a_bad_or_unreachable_scheduler_is_one_line(fmus, tmp_path, tmp, address, reason):
    p = sweep_file(tmp_path / "scen", "")
    t0 = time.monotonic()
    r = railfmu(["sweep", str(p), "--out", str(tmp_path / "out"), "--scheduler", address], tmp, timeout=120)
    assert time.monotonic() - t0 < 60
    assert r.returncode == 2, r.stderr
    msg = one_line_error(r.stderr)
    assert msg.startswith(f"--scheduler {address!r}: cannot connect to a Dask scheduler there ({reason}")
    assert msg.endswith("give the address the scheduler prints (tcp://host:8786) and check that it runs")


def test_a_scheduler_without_workers_stops_on_sigterm(fmus, tmp_path, tmp):
    p = sweep_file(tmp_path / "scen", "")
    with distributed.LocalCluster(n_workers=0, processes=False, protocol="tcp", dashboard_address=None) as cluster:
        env = dict(os.environ, TMPDIR=str(tmp))
        proc = subprocess.Popen([sys.executable, "-m", "railfmu", "sweep", str(p), "--out", str(tmp_path / "out"),
                                 "--scheduler", cluster.scheduler_address],
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
        try:
            err = ""
            t_end = time.monotonic() + 60
            while time.monotonic() < t_end:       # the sweep says it waits for workers
                line = proc.stderr.readline()
                err += line
                if "has no workers yet" in line or not line:
                    break
            assert "has no workers yet; waiting for some" in err, err
            t0 = time.monotonic()
            proc.send_signal(signal.SIGTERM)
            _, rest = proc.communicate(timeout=30)
            took = time.monotonic() - t0
        finally:
            proc.kill()
    assert proc.returncode == 143, err + rest
    assert took < 15, took
    assert one_line_error(rest).startswith("sweep 'sw' stopped by SIGTERM: 0 of 2 runs are complete")


def test_sigterm_to_a_dask_sweep_writes_no_run_after_the_summary(fmus, tmp_path, tmp, monkeypatch):
    # runs of several seconds: the Earthquake FMU stepped through Python, by the runner's Python loop
    monkeypatch.setenv("RAILFMU_NATIVE_STEP", "0")
    monkeypatch.setenv("RAILFMU_RUNNER_LOOP", "python")
    p = sweep_file(tmp_path / "scen", "", stop=3000.0)
    out = tmp_path / "out"
    # a worker thread of this process: a spawned worker process inherits this session's sys.path, and in the
    # whole suite it then failed to import railfmu ("No module named 'railfmu.fmu.build'")
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False, protocol="tcp",
                                  dashboard_address=None) as cluster:
        env = dict(os.environ, TMPDIR=str(tmp))
        proc = subprocess.Popen([sys.executable, "-m", "railfmu", "sweep", str(p), "--out", str(out),
                                 "--scheduler", cluster.scheduler_address],
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
        try:
            t_end = time.monotonic() + 120
            while time.monotonic() < t_end and not any(d.name.startswith("railfmu-work-") for d in tmp.iterdir()):
                time.sleep(0.05)
            assert any(d.name.startswith("railfmu-work-") for d in tmp.iterdir()), "no run started on the worker"
            time.sleep(0.5)
            t0 = time.monotonic()
            proc.send_signal(signal.SIGTERM)
            _, err = proc.communicate(timeout=60)
            took = time.monotonic() - t0
        finally:
            proc.kill()
        time.sleep(3.0)                                       # a run that went on would write now
        runs = sorted(x.name for x in (out / "sw" / "runs").iterdir()) if (out / "sw" / "runs").exists() else []
    assert proc.returncode == 143, err
    assert took < 15, took
    doc = json.loads((out / "sw" / "sweep.json").read_text())
    listed = sorted(f"{r['run_id']}.{ext}" for r in doc["results"] for ext in ("csv", "json"))
    assert runs == listed and doc["runs"] == 0, (runs, doc["runs"])
    assert not any(d.name.startswith("railfmu-work-") for d in tmp.iterdir())   # the worker's run ended

"""The sweep's forkserver preload (railfmu.cosim._preload): the FMUs' slave modules and compiled kernels are
loaded once for all workers, a bad preload never stops the server, the extraction folder is removed after
the sweep, and the results are those of the single-process sweep."""
from __future__ import annotations

import csv
import json
import os
import subprocess
import sys

import pytest

from fmuhelp import runner_fmus

from railfmu.cosim import sweep
from railfmu.cosim.results import write_atomically
from railfmu.cosim.scenario import SCENARIO_DIR, load_scenario

PROBE = """
import json, sys
import railfmu.cosim._preload
slaves = sorted(n for n in sys.modules if n.startswith(("Bogie12_", "TrackCurvature_")))
compiled = []
for n in slaves:
    for obj in vars(sys.modules[n]).values():
        mc = getattr(obj, "model_class", None) if isinstance(obj, type) else None
        if mc is not None and hasattr(mc, "KERNELS"):
            # the kernels an FMU calls: its outputs (initialisation) and the advance kernel (its first doStep);
            # the right-hand side and the RK4 loop alone it never calls
            used = (mc.KERNELS[1], mc.__dict__.get("_advance_kernel"))
            compiled.append([len(getattr(k, "signatures", [])) > 0 for k in used + mc.KERNELS[::2]])
print(json.dumps({"slaves": slaves, "compiled": compiled,
                  "bundles": sorted(n for n in sys.modules if n.startswith("railfmu_b") and "." not in n)}))
"""


@pytest.fixture()
def fmus(fmu_dir, fmu_names, monkeypatch):
    return runner_fmus(("Bogie12", "TrackCurvature"), fmu_dir, fmu_names, monkeypatch)


def probe(spec: dict) -> dict:
    env = dict(os.environ, RAILFMU_SWEEP_PRELOAD=json.dumps(spec))
    r = subprocess.run([sys.executable, "-c", PROBE], capture_output=True, text=True, env=env, timeout=300)
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout.strip().splitlines()[-1])


def test_the_preload_imports_the_slaves_and_loads_the_kernels(fmus, tmp_path):
    spec = {"dir": str(tmp_path), "fmus": [str(fmus / "Bogie12.fmu"), str(fmus / "TrackCurvature.fmu")]}
    probe(spec)        # fills the cache if these kernels were never compiled (compiling the native step
    got = probe(spec)  # compiles the RK4 kernel it calls; a load from the cache loads only what is called)
    assert [n.split("_")[0] for n in got["slaves"]] == ["Bogie12", "TrackCurvature"]
    # Bogie12's outputs and advance kernels are loaded, not its rhs and RK4 kernels; TrackCurvature has none
    assert got["compiled"] == [[True, True, False, False]]
    assert got["bundles"]                            # the bundled railfmu_b<hash> packages


def test_a_bad_preload_leaves_the_workers_to_load_everything(fmus, tmp_path):
    bad = tmp_path / "not_an.fmu"
    bad.write_text("not a zip file")
    assert probe({"dir": str(tmp_path), "fmus": [str(tmp_path / "missing.fmu")]})["slaves"] == []
    assert probe({"dir": str(tmp_path), "fmus": [str(bad)]})["slaves"] == []


def test_a_two_worker_sweep_gives_the_single_process_results_and_removes_its_folder(fmus, tmp_path):
    text = (SCENARIO_DIR / "fig4a_kpx.toml").read_text().replace("stop = 10.0", "stop = 2.0").replace(
        "from = 5.0, ", "")
    p = tmp_path / "sw.toml"
    p.write_text(text)
    tmp = tmp_path / "tmp"
    tmp.mkdir()
    env = dict(os.environ, TMPDIR=str(tmp))
    rows = {}
    for workers in ("1", "2"):
        out = tmp_path / f"out{workers}"
        r = subprocess.run([sys.executable, "-m", "railfmu", "sweep", str(p), "--reduced", "--workers", workers,
                            "--out", str(out)], capture_output=True, text=True, env=env, timeout=600)
        assert r.returncode == 0, r.stderr
        with open(out / "fig4a_kpx" / "sweep.csv") as fh:
            rows[workers] = list(csv.reader(fh))
    assert rows["1"] == rows["2"] and len(rows["2"]) > 2
    assert not [d for d in tmp.iterdir() if d.name.startswith("railfmu-preload-")]


def _report_modules(conn) -> None:
    """Run in a worker forked from the sweep's server: which FMU slave modules does it start with?"""
    conn.send(sorted(n for n in sys.modules if n.startswith(("Bogie12_", "TrackCurvature_"))))
    conn.close()


def test_the_workers_start_with_the_slaves_loaded_and_the_folder_goes_with_the_sweep(fmus, tmp_path, monkeypatch):
    monkeypatch.setenv("TMPDIR", str(tmp_path))
    import tempfile
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    sc = load_scenario("fig4a_kpx")
    jobs = sweep.jobs_for(sc, tmp_path / "out", reduced=True, fmu_dir=fmus)
    ctx = sweep._pool_context()
    d = sweep._announce_preload(jobs[0])
    try:
        assert d is not None and d.parent == tmp_path and json.loads(os.environ[sweep._PRELOAD_ENV])["dir"] == str(d)
        r, w = ctx.Pipe(duplex=False)
        p = ctx.Process(target=_report_modules, args=(w,))
        p.start()
        w.close()
        got = r.recv()
        p.join()
    finally:
        sweep._stop_forkserver()
        os.environ.pop(sweep._PRELOAD_ENV, None)
        import shutil
        shutil.rmtree(d, ignore_errors=True)
    assert [n.split("_")[0] for n in got] == ["Bogie12", "TrackCurvature"]


def test_a_summary_counts_for_a_dead_worker_only_if_this_sweep_wrote_it(tmp_path):
    """A worker that dies after writing its run loses nothing; a summary an earlier sweep left in the
    folder does not make a dead worker's run finished."""
    sc = load_scenario("fig4a_kpx")
    job = sweep.jobs_for(sc, tmp_path, reduced=True)[0]
    runs = tmp_path / "runs"
    runs.mkdir()
    summary = {"run_id": job.run_id, "point": job.point, "fingerprint": sweep.fingerprint(job), "status": "ok"}
    (runs / f"{job.run_id}.json").write_text(json.dumps(summary))
    before = sweep._stamp(job)                     # left by an earlier sweep
    assert sweep._persisted(job, before) is None
    write_atomically(runs / f"{job.run_id}.json", lambda fh: fh.write(json.dumps(summary)))  # this sweep's worker
    assert sweep._persisted(job, before) == summary
    assert sweep._persisted(job, None) == summary
    (runs / f"{job.run_id}.json").unlink()
    assert sweep._persisted(job, before) is None

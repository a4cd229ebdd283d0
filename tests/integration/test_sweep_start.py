"""What a sweep pays once instead of per run: FMUs unpacked once per process (each run still with FMU instances
of its own, and the results of runs that unpack afresh), and the workers' server started before the sweep's
own checks, ended with the sweep whatever ends it."""
from __future__ import annotations

import os

import numpy as np
import pytest

from fmuhelp import runner_fmus

from railfmu.cosim import master, sweep
from railfmu.cosim.scenario import load_scenario, parse_scenario
from railfmu.errors import ScenarioError

from test_sweep_runner_faults import sweep_file


@pytest.fixture()
def fmus(fmu_dir, fmu_names, monkeypatch):
    return runner_fmus(("Bogie12", "TrackCurvature"), fmu_dir, fmu_names, monkeypatch)


@pytest.fixture()
def tmp(tmp_path, monkeypatch):
    """A temporary folder of this test's own (the runs' and the preload's folders go there)."""
    import tempfile
    d = tmp_path / "tmp"
    d.mkdir()
    monkeypatch.setenv("TMPDIR", str(d))
    monkeypatch.setattr(tempfile, "tempdir", str(d))
    return d


def _short(stop: float = 0.5):
    sc = load_scenario("fig4a_kpx")
    raw = dict(sc.raw)
    raw["scenario"] = dict(raw["scenario"], stop=stop)
    return parse_scenario(raw, sc.path)


def test_runs_that_share_their_unpacked_fmus_give_the_results_of_runs_alone(fmus, tmp, monkeypatch):
    sc = _short()
    unpacks = []
    real = master._unpack
    monkeypatch.setattr(master, "_unpack", lambda *a: unpacks.append(a[0]) or real(*a))
    alone = [master.run_scenario(sc, overrides={"bogie.V": v}, fmu_dir=fmus) for v in (60.0, 90.0)]
    assert len(unpacks) == 4                               # two instances per run, each run unpacks its own
    unpacks.clear()
    shared = master.Unpacked()
    try:
        together = [master.run_scenario(sc, overrides={"bogie.V": v}, fmu_dir=fmus, unpacked=shared)
                    for v in (60.0, 90.0)]
        assert sorted(unpacks) == ["bogie", "track"]       # once, for the first run
        folders = [d for d in tmp.iterdir() if d.name.startswith("railfmu-work-")]
        assert len(folders) == 1
        bogie = fmus / "Bogie12.fmu"
        st = bogie.stat()
        os.utime(bogie, ns=(st.st_atime_ns, st.st_mtime_ns + 1_000_000_000))   # a rebuilt file is read afresh
        master.run_scenario(sc, overrides={"bogie.V": 60.0}, fmu_dir=fmus, unpacked=shared)
        assert sorted(unpacks) == ["bogie", "bogie", "track"]
    finally:
        shared.close()
    assert not [d for d in tmp.iterdir() if d.name.startswith("railfmu-work-")]
    for a, b in zip(alone, together):
        assert a.status == b.status == "ok"
        assert a.signals.keys() == b.signals.keys()
        for k in a.signals:
            np.testing.assert_array_equal(a.signals[k], b.signals[k])
    assert not np.array_equal(together[0].signals["bogie.y1"], together[1].signals["bogie.y1"])


def test_an_fmu_that_is_not_there_is_refused_as_without_the_cache(tmp_path):
    u = master.Unpacked()
    with pytest.raises(ScenarioError, match="cannot read"):
        u.described("x", tmp_path / "missing.fmu")
    u.close()


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    return True


def test_the_server_starts_before_the_check_and_goes_with_a_sweep_the_check_refuses(fmus, tmp, tmp_path,
                                                                                   monkeypatch):
    from multiprocessing import forkserver
    seen = {}

    def refuse(*a, **k):
        seen["pid"] = forkserver._forkserver._forkserver_pid
        seen["preload"] = [d for d in tmp.iterdir() if d.name.startswith("railfmu-preload-")]
        raise ScenarioError("refused by the test")
    monkeypatch.setattr(master, "check_scenario", refuse)
    with pytest.raises(ScenarioError, match="refused by the test"):
        sweep.run_sweep(load_scenario(str(sweep_file(tmp_path, stop=0.5))), tmp_path / "out", workers=2, fmu_dir=fmus,
                        progress=False)
    assert seen["pid"] and len(seen["preload"]) == 1       # started, with its preload folder, before the check
    assert forkserver._forkserver._forkserver_pid is None
    assert not _alive(seen["pid"])                          # ended and collected: not even a zombie is left
    assert not [d for d in tmp.iterdir() if d.name.startswith("railfmu-")]


def test_a_two_worker_sweep_ends_its_server_and_leaves_no_folder(fmus, tmp, tmp_path):
    from multiprocessing import forkserver
    res = sweep.run_sweep(load_scenario(str(sweep_file(tmp_path, stop=0.5))), tmp_path / "out", workers=2,
                          fmu_dir=fmus, progress=False)
    assert [r["status"] for r in res] == ["ok"] * 6
    assert forkserver._forkserver._forkserver_pid is None
    assert not [d for d in tmp.iterdir() if d.name.startswith("railfmu-")]

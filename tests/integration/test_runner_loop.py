"""The runner's stepping loop in C (railfmu/fmu/native/runner_loop.c) against its Python loop
(``RAILFMU_RUNNER_LOOP=python``): the same rows bit for bit under Jacobi and Gauss-Seidel, with and without
extrapolation, the same failure (status, time, message, rows kept), progress and stop on request."""
from __future__ import annotations

import copy

import numpy as np
import pytest

from fmuhelp import runner_fmus

from railfmu.cosim import master
from railfmu.cosim.master import Interrupted, run_scenario
from railfmu.cosim.scenario import load_scenario, parse_scenario


@pytest.fixture()
def fmus(fmu_dir, fmu_names, monkeypatch):
    d = runner_fmus(("Bogie12", "TrackCurvature", "Earthquake"), fmu_dir, fmu_names, monkeypatch)
    if master._c_loop() is None:
        pytest.skip("the C stepping loop cannot be compiled here")
    return d


def _raw(stop=0.6, **scenario) -> dict:
    raw = copy.deepcopy(dict(load_scenario("earthquake_curve").raw))
    raw["scenario"].update(stop=stop, **scenario)
    raw["fmus"]["quake"]["parameters"]["t_delay"] = 0.0
    raw["metrics"] = {}
    return raw


def _both(raw, monkeypatch, **kw):
    out = []
    for loop in ("python", "c"):
        monkeypatch.setenv("RAILFMU_RUNNER_LOOP", loop)
        marks: list[tuple[int, int]] = []
        r = run_scenario(parse_scenario(raw), progress=lambda d, n: marks.append((d, n)), **kw)
        out.append((r, marks))
    return out


@pytest.mark.parametrize("algorithm", ["gauss-seidel", "jacobi"])
@pytest.mark.parametrize("extrapolate", [False, True])
def test_the_c_loop_gives_the_python_loops_rows_and_progress(fmus, monkeypatch, algorithm, extrapolate):
    (py, py_marks), (c, c_marks) = _both(_raw(algorithm=algorithm, extrapolate=extrapolate), monkeypatch)
    assert py.status == c.status == "ok"
    assert np.array_equal(py.t, c.t) and py.signals.keys() == c.signals.keys()
    for k in py.signals:
        assert np.array_equal(py.signals[k], c.signals[k]), k
    assert np.abs(c.signals["bogie.y1"]).max() > 0 and np.abs(c.signals["quake.a_gy"]).max() > 0
    assert py_marks == c_marks and c_marks[-1] == (120, 120)


def test_a_failure_in_the_c_loop_is_the_python_loops(fmus, monkeypatch):
    raw = _raw(stop=2.0)
    raw["fmus"]["bogie"]["parameters"] = {"solver_step": 5e-3}       # RK4 beyond its stability limit: Discard
    (py, _), (c, _) = _both(raw, monkeypatch)
    assert py.status == c.status == "failed" and py.failed_at == c.failed_at and 0 < c.failed_at < 2.0
    assert py.message == c.message and "FMU instance 'bogie' returned Discard in the step from t = " in c.message
    assert len(py.t) == len(c.t) == int(round(c.failed_at / 0.005)) + 1
    for k in py.signals:
        assert np.array_equal(py.signals[k], c.signals[k]), k


def test_a_stop_request_ends_the_c_loop_between_chunks(fmus, monkeypatch):
    monkeypatch.setenv("RAILFMU_RUNNER_LOOP", "c")
    asked = []

    def stop() -> bool:
        asked.append(1)
        return len(asked) > 3

    r = run_scenario(parse_scenario(_raw(stop=1.0)), should_stop=stop, keep_on_stop=True)
    assert r.status == "stopped" and "stopped at t = " in r.message
    assert len(r.t) == 3 * 2 + 1 and np.all(np.isfinite(r.signals["bogie.y1"]))   # 3 chunks of N/100 steps
    asked.clear()
    with pytest.raises(Interrupted):
        run_scenario(parse_scenario(_raw(stop=1.0)), should_stop=stop)

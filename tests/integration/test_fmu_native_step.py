"""The native step: after its first doStep an FMU steps by the model's C function with no call into Python,
with the numbers of the Python path (bit for bit), and every refusal still gets today's status and message,
the FMU staying at its time."""
from __future__ import annotations

import math

import numpy as np
import pytest

from fmuhelp import Fmu, PythonCalls, slave_of

H = 0.005
DISCARD, ERROR = 2, 3
#: FMUs whose models have a native step (with numba), and the inputs their runs get
NATIVE = {"Bogie12": {"y1_0": 1e-3, "curvature": 1 / 3000.0, "a_gy": 0.4},
          "RollerRig": {"y1_0": 1e-3},
          "CarBody": {"pivot1_Fy": 2e3, "pivot1_Fz": 1.2e5, "pivot2_Fz": 1.2e5},
          "TrackCurvature": {"V": 70.0},
          "TrackIrregularity": {"V": 70.0},
          "Earthquake": {"t_delay": 0.0}}


def _record(f: Fmu) -> list[str]:
    return [n for n, v in f.vars.items() if v.type == "Real" and v.causality in ("output", "local")]


def _run(path, name, n, monkeypatch, native: str, start: dict):
    monkeypatch.setenv("RAILFMU_NATIVE_STEP", native)
    f = Fmu(path, f"{name}_{native}").init(**start)
    names = _record(f)
    steps_in_python = []
    rows = []
    for k in range(n):
        with PythonCalls() as calls:
            assert f.step(k * H, H) == 0, f.messages()
        steps_in_python.append(calls.names.count("_do_step"))
        rows.append(f.get(*names))
    compiled = getattr(slave_of(f).model, "compiled", True)
    f.close()
    return np.array(rows), steps_in_python, compiled


@pytest.mark.parametrize("name", sorted(NATIVE))
def test_after_the_first_step_no_python_runs_and_the_numbers_are_the_python_paths(fmu_dir, fmu_names, name,
                                                                                 monkeypatch):
    if name not in fmu_names:
        pytest.skip(f"{name} FMU not available")
    path = fmu_dir / f"{name}.fmu"
    py_rows, py_steps, compiled = _run(path, name, 40, monkeypatch, "0", NATIVE[name])
    c_rows, c_steps, _ = _run(path, name, 40, monkeypatch, "1", NATIVE[name])
    assert py_steps == [1] * 40
    if not compiled:
        pytest.skip("no numba here: no native step")
    assert c_steps == [1] + [0] * 39          # the first doStep goes to Python and asks for the native step
    assert np.array_equal(c_rows, py_rows), np.max(np.abs(c_rows - py_rows))
    assert not np.allclose(c_rows[0], c_rows[-1])     # the run moved: the comparison compares something


def _bogie(fmu_dir, fmu_names, instance):
    if "Bogie12" not in fmu_names:
        pytest.skip("Bogie12 FMU not available")
    f = Fmu(fmu_dir / "Bogie12.fmu", instance).init(y1_0=1e-3)
    f.run(5, H, ["y1"])
    if not getattr(slave_of(f).model, "compiled", False):
        f.close()
        pytest.skip("no numba here: no native step")
    with PythonCalls() as calls:
        assert f.step(5 * H, H) == 0
    assert "_do_step" not in calls.names      # the native step runs from here on
    return f


def test_refusals_after_native_steps_keep_their_status_message_and_time(fmu_dir, fmu_names):
    f = _bogie(fmu_dir, fmu_names, "native_refusals")
    t = 6 * H
    at_t = f.get("y1", "psi1", "QP_L1")
    f.set(V=math.nan)                                 # a non-finite input: Error, named
    assert f.step(t, H) == ERROR and f"input V = nan m/s at t = {t:g} s is not finite" in f.messages()
    f.log.clear()
    f.set(V=-2.0)                                     # out of the model's range: Discard, the FMU stays at t
    assert f.step(t, H) == DISCARD
    assert "input V = -2.0 m/s must be a finite speed > 0" in f.messages()
    assert f"the FMU stays at t = {t:g} s" in f.messages()
    assert f.get("y1", "psi1", "QP_L1") == at_t
    f.set(V=300 / 3.6)
    f.log.clear()
    assert f.step(t + H, H) == ERROR                  # not the FMU's time
    assert "refused: the FMU is at t = 0.03" in f.messages()
    assert f.step(t, H) == 0                          # retried from the same point
    with PythonCalls() as calls:
        assert f.step(t + H, H) == 0
    assert "_do_step" not in calls.names              # and native again after that step
    assert f.step(t + 2 * H, float("nan")) == ERROR and "step size nan s refused" in f.messages()
    f.close()


def test_a_diverging_native_step_is_the_python_paths_discard(fmu_dir, fmu_names):
    f = _bogie(fmu_dir, fmu_names, "native_diverge")
    f.set(a_gy=500.0)                                 # thrown off the track: the state leaves its limits
    k = 6
    while (st := f.step(k * H, H)) == 0 and k < 200:
        k += 1
    assert st == DISCARD and "diverged" in f.messages() and f"the FMU stays at t = {k * H:g} s" in f.messages()
    assert all(math.isfinite(v) for v in f.get("y1", "psi1"))
    f.close()


def test_any_other_call_into_the_slave_sends_the_next_step_to_python_once(fmu_dir, fmu_names):
    f = _bogie(fmu_dir, fmu_names, "native_other_calls")
    t = 6 * H
    for call in (lambda: f.get("m_w"),                                  # a parameter: the slave answers
                 lambda: f.slave.freeFMUstate(f.slave.getFMUstate())):   # the FMU-state functions
        call()
        counts = []
        for _ in range(2):
            with PythonCalls() as calls:
                assert f.step(t, H) == 0
            counts.append(calls.names.count("_do_step"))
            t += H
        assert counts == [1, 0]
    f.close()


def test_a_restored_state_is_where_native_steps_go_on_from(fmu_dir, fmu_names):
    f = _bogie(fmu_dir, fmu_names, "native_restore")
    saved = f.slave.getFMUstate()
    first = f.run(10, H, ["y1", "psi1"], n0=6)
    f.slave.setFMUstate(saved)
    again = f.run(10, H, ["y1", "psi1"], n0=6)
    assert np.array_equal(first, again)
    f.slave.freeFMUstate(saved)
    f.close()

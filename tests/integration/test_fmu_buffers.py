"""fmi2GetReal / fmi2SetReal of inputs, states and outputs served from the buffer the native layer shares with
the slave: no call into Python, the same values as the slave's own getters, and every other call on the
slave's methods with their refusals."""
from __future__ import annotations

import numpy as np
import pytest

from fmuhelp import Fmu, PythonCalls, slave_of

H = 0.005


def _reals(f: Fmu, causality: str) -> list[str]:
    return [n for n, v in f.vars.items() if v.type == "Real" and v.causality == causality]


def test_inputs_states_and_outputs_come_from_memory_after_initialisation(fmu_dir):
    f = Fmu(fmu_dir / "Oscillator.fmu", "mem").init(F=1.5)
    f.run(3, H, ["x"])
    served = _reals(f, "input") + _reals(f, "output")
    with PythonCalls() as calls:
        f.get(*served)
        f.set(F=0.5)
    assert "get_real" not in calls.names and "set_real" not in calls.names, calls.names
    with PythonCalls() as calls:         # a parameter is the slave's to answer: the probe does see that
        f.get("k")
    assert "get_real" in calls.names
    f.close()


def test_served_values_equal_the_slaves_own_through_steps_state_restore_and_reset(fmu_dir, fmu_names):
    for name in [n for n in ("Oscillator", "TrackCurvature", "Bogie12") if n in fmu_names + ["Oscillator"]]:
        f = Fmu(fmu_dir / f"{name}.fmu", f"same_{name}").init()
        slave = slave_of(f)
        names = _reals(f, "input") + _reals(f, "output")
        vrs = [f.vars[n].valueReference for n in names]

        def agree():
            assert f.slave.getReal(vrs) == slave.get_real(vrs), name

        agree()
        f.run(5, H, names[:1])
        agree()
        saved = f.slave.getFMUstate()
        f.run(5, H, names[:1], n0=5)
        agree()
        f.slave.setFMUstate(saved)            # restored in place: the native layer reads the restored values
        agree()
        f.slave.freeFMUstate(saved)
        slave = None                          # this test's reference to the old slave
        f.slave.reset()                       # a fresh slave, a fresh buffer
        f.init()
        slave = slave_of(f)
        f.run(2, H, names[:1])
        agree()
        f.close()


def test_an_input_set_from_memory_drives_the_step_and_is_kept_in_the_fmu_state(fmu_dir):
    a = Fmu(fmu_dir / "Oscillator.fmu", "set_a").init(F=2.0)
    ref = a.run(20, H, ["x", "v"])
    b = Fmu(fmu_dir / "Oscillator.fmu", "set_b").init()
    b.set(F=2.0)                              # after initialisation: the buffer path
    assert np.array_equal(b.run(20, H, ["x", "v"]), ref)
    state = slave_of(b)._get_fmu_state()
    assert state["u"][0] == 2.0 and state["u_explicit"] == [0]
    a.close(), b.close()


def test_what_the_buffer_does_not_serve_keeps_its_refusals(fmu_dir):
    f = Fmu(fmu_dir / "Oscillator.fmu", "refuse").init()
    f.run(2, H, ["x"])
    assert f.try_set(x=1.0) == 3                                   # an output
    assert "x is an output and cannot be set" in f.messages()
    with pytest.raises(Exception):
        f.slave.getReal([10_000])                                  # no such value reference
    assert "there is no Real variable with value reference 10000" in f.messages()
    assert f.try_set(F=float("nan")) == 0                          # stored; the step refuses it
    assert f.step(2 * H, H) == 3
    assert "input F = nan" in f.messages()
    f.set(F=0.0)
    f.slave.terminate()
    assert f.get("x") == [f.get("x")[0]]                           # terminated: getters still answer
    assert f.try_set(F=1.0) == 3                                   # but the state machine refuses a set
    assert "fmi2SetReal is not allowed in state terminated" in f.messages()
    f.slave.freeInstance()


@pytest.mark.parametrize("native", ["1", "0"])
def test_a_bogie12_step_is_one_call_of_the_compiled_kernel_and_its_refusals_stay(fmu_dir, fmu_names, native,
                                                                                monkeypatch):
    if "Bogie12" not in fmu_names:
        pytest.skip("Bogie12 model not available")
    monkeypatch.setenv("RAILFMU_NATIVE_STEP", native)
    f = Fmu(fmu_dir / "Bogie12.fmu", "kernel_step").init(y1_0=1e-3)
    f.run(2, H, ["y1"])
    with PythonCalls() as calls:
        assert f.step(2 * H, H) == 0
    compiled = slave_of(f).model.compiled
    if compiled and native == "1":     # the native step: the native layer calls the C function, no Python
        assert "do_step" not in calls.names, calls.names
    elif compiled:  # the advance-and-output kernel: no integrator, state check or output call in Python
        assert "advance_samples" in calls.names, calls.names
        assert not {"advance", "check_state", "outputs", "rk4_steps"} & set(calls.names), calls.names
    before = f.get("y1", "QP_L1")
    f.set(V=-1.0)                       # refused by the model's input check: Discard, the FMU stays
    assert f.step(3 * H, H) == 2
    assert "input V = -1.0 m/s must be a finite speed > 0" in f.messages()
    assert "the FMU stays at t = 0.015 s" in f.messages()
    assert f.get("y1", "QP_L1") == before
    f.set(V=300 / 3.6)
    assert f.step(3 * H, H) == 0        # retried from the same point
    f.close()
    # RK4 beyond its stability limit (2.5 ms): the divergence is the step-by-step path's Discard and message
    g = Fmu(fmu_dir / "Bogie12.fmu", "kernel_diverge").init(y1_0=1e-3, solver_step=5e-3)
    k = 0
    while (st := g.step(k * H, H)) == 0 and k < 400:
        k += 1
    assert st == 2 and 0 < k < 400
    assert "the simulation diverged at t = " in g.messages() and f"the FMU stays at t = {k * H:g} s" in g.messages()
    g.close()

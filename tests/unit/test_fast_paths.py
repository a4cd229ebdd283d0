"""The compiled kernels (railfmu.models._fast) against the plain-Python model code they transcribe.

The Python methods (``_rhs_python``, ``_outputs_python`` and the generic RK4 loop) are the
reference; the kernels must reproduce them to round-off: 1e-12 of the largest entry for a
right-hand side or an output vector, 1e-9 of the largest state over a 1 s trajectory (the only
difference in the arithmetic is the summation order of the suspension matrix-vector products).
Without numba (or with RAILFMU_JIT=0) the comparisons are skipped: the Python path is then the
only path, and the model tests exercise it.
"""
from __future__ import annotations

import itertools
import os
import subprocess
import sys

import numpy as np
import pytest

from railfmu.errors import ModelError
from railfmu.integrate import RK4, ModelRhs, simulate
from railfmu.models import _fast
from railfmu.models.bogie12 import Bogie12
from railfmu.models.roller_rig import RollerRig
from railfmu.models.track import TrackCurvature

jit = pytest.mark.skipif(not _fast.AVAILABLE, reason="numba is not installed (or RAILFMU_JIT=0)")

BOGIE_OPTIONS = dict(geometry=("G0", "G1", "G2"),
                     saturation=("per_wheel", "wheelset_average", "polach", "linear"),
                     normal_contact=("penalty", "constrained", "paper"),
                     yaw_curvature=("corrected", "paper"))
RIG_OPTIONS = dict(geometry=("G0", "G1", "G2"), saturation=("per_wheel", "wheelset_average", "off"),
                   on_rollers=("off", "on"), lateral_creepage=("roll_rate", "paper"))


def _combos(opts):
    return [dict(zip(opts, c)) for c in itertools.product(*opts.values())]


def _random_states(m, rng, n=4):
    half = len(m.STATES) // 2
    # positions up to ~1 cm / 10 mrad (past the flange clearance: flange, G2 jumps), rates up to ~0.1
    scale = np.r_[[4e-3] * half, [4e-2] * half]
    return [m.initial_state() + rng.normal(size=2 * half) * scale for _ in range(n)]


def _rel(a, b):
    return float(np.max(np.abs(a - b)) / max(np.max(np.abs(b)), 1e-300))


@jit
@pytest.mark.parametrize("kw", _combos(BOGIE_OPTIONS), ids=lambda kw: "-".join(kw.values()))
def test_bogie12_kernel_equals_python_rhs_and_outputs(kw):
    m = Bogie12(**kw)
    assert m._fast is not None
    rng = np.random.default_rng(12)
    u = m.default_inputs()
    u[3], u[4] = 0.7, -0.4     # earthquake accelerations in the loads
    for x in _random_states(m, rng):
        assert _rel(m.rhs(0.0, x, u), m._rhs_python(0.0, x, u)) < 1e-12
        assert _rel(m.outputs(0.0, x, u), m._outputs_python(0.0, x, u)) < 1e-12


@jit
@pytest.mark.parametrize("kw", _combos(RIG_OPTIONS), ids=lambda kw: "-".join(kw.values()))
def test_roller_rig_kernel_equals_python_rhs_and_outputs(kw):
    m = RollerRig(**kw)
    assert m._fast is not None
    rng = np.random.default_rng(7)
    u = m.default_inputs()
    for x in _random_states(m, rng):
        assert _rel(m.rhs(0.0, x, u), m._rhs_python(0.0, x, u)) < 1e-12
        assert _rel(m.outputs(0.0, x, u), m._outputs_python(0.0, x, u)) < 1e-12


def _python_trajectory(m, x0, t_end, inputs, h):
    u_fun = inputs if callable(inputs) else (lambda t: inputs)
    f = lambda t, x: m._rhs_python(t, x, np.asarray(u_fun(t), dtype=float))  # noqa: E731
    return RK4(h).advance(f, 0.0, x0, t_end)


@jit
def test_bogie12_fused_rk4_trajectory_matches_python_loop():
    # curve entry with a 1 mm lateral offset: flange contact, load transfer, saturation all active
    m = Bogie12()
    x0 = m.initial_state({"y1": 1e-3})
    u = m.default_inputs()
    xf = RK4(m.DEFAULT_STEP).advance(ModelRhs(m, u=u), 0.0, x0, 1.0)
    xp = _python_trajectory(m, x0, 1.0, u, m.DEFAULT_STEP)
    assert _rel(xf, xp) < 1e-9


@jit
def test_time_varying_inputs_go_through_the_kernel_at_the_stage_times():
    m = Bogie12()
    x0 = m.initial_state({"y1": 1e-3})
    base = m.default_inputs()

    def inputs(t):
        u = base.copy()
        u[3] = 0.8 * np.sin(2 * np.pi * 3.0 * t)   # 3 Hz lateral ground acceleration
        u[1] = base[1] * min(1.0, t / 0.2)          # curvature ramp
        return u

    xf = RK4(m.DEFAULT_STEP).advance(ModelRhs(m, inputs=inputs), 0.0, x0, 0.5)
    xp = _python_trajectory(m, x0, 0.5, inputs, m.DEFAULT_STEP)
    assert _rel(xf, xp) < 1e-9
    # and the held input differs from it (the test would not see a kernel that ignored U's rows)
    xh = RK4(m.DEFAULT_STEP).advance(ModelRhs(m, u=inputs(0.0)), 0.0, x0, 0.5)
    assert _rel(xh, xp) > 1e-3


@jit
def test_roller_rig_fused_rk4_trajectory_matches_python_loop():
    m = RollerRig(on_rollers="on")
    x0 = m.initial_state({"y1": 2e-3})
    u = np.array([1.6 * m.default_inputs()[0]])   # above the critical speed: a growing hunting cycle
    xf = RK4(5e-4).advance(ModelRhs(m, u=u), 0.0, x0, 1.0)
    xp = _python_trajectory(m, x0, 1.0, u, 5e-4)
    assert _rel(xf, xp) < 1e-9


@jit
def test_simulate_through_the_kernel_equals_the_python_path():
    m = Bogie12()
    r_fast = simulate(m, 0.3, x0=m.initial_state({"y1": 1e-3}))
    m._fast = None
    r_py = simulate(m, 0.3, x0=m.initial_state({"y1": 1e-3}))
    assert _rel(r_fast.x, r_py.x) < 1e-9
    assert _rel(r_fast.y, r_py.y) < 1e-9


@jit
def test_a_non_finite_state_falls_back_to_the_python_error():
    m = Bogie12()
    x = m.initial_state()
    x[0] = np.nan
    with pytest.raises(ModelError, match="is not a finite number") as fast_err:
        m.rhs(0.0, x, m.default_inputs())
    m._fast = None
    with pytest.raises(ModelError) as py_err:
        m.rhs(0.0, x, m.default_inputs())
    assert str(fast_err.value) == str(py_err.value)
    # the fused loop declines a diverging interval, and RK4 then takes the Python path
    m2 = Bogie12()
    x2 = m2.initial_state()
    x2[12] = 1e300
    assert m2.rk4_steps(x2, m2.default_inputs()[None, :], 0.0, 5e-4, 3) is None


@jit
def test_bad_inputs_are_refused_on_the_fast_paths_too():
    m = Bogie12()
    u = m.default_inputs()
    u[0] = -1.0
    with pytest.raises(ModelError, match=r"V = -1.0 m/s must be a finite speed > 0"):
        m.rhs(0.0, m.initial_state(), u)
    with pytest.raises(ModelError, match=r"V = -1.0 m/s must be a finite speed > 0"):
        RK4(5e-4).advance(ModelRhs(m, u=u), 0.0, m.initial_state(), 0.01)
    r = RollerRig()
    with pytest.raises(ModelError, match=r"speed V = nan m/s must be finite and > 0"):
        RK4(5e-4).advance(ModelRhs(r, u=[np.nan]), 0.0, r.initial_state(), 0.01)


def test_model_rhs_is_the_model_and_models_without_a_kernel_use_the_generic_loop():
    tr = TrackCurvature()
    u = tr.default_inputs()
    x0 = tr.initial_state()
    f = ModelRhs(tr, u=u)
    assert np.array_equal(f(0.0, x0), tr.rhs(0.0, x0, u))
    x_a = RK4(1e-3).advance(f, 0.0, x0, 0.1)
    x_b = RK4(1e-3).advance(lambda t, x: tr.rhs(t, x, u), 0.0, x0, 0.1)
    assert np.array_equal(x_a, x_b)
    with pytest.raises(ModelError, match="exactly one of"):
        ModelRhs(tr)


def test_the_environment_switch_disables_the_kernels():
    env = dict(os.environ, RAILFMU_JIT="0")
    out = subprocess.run([sys.executable, "-c", "from railfmu.models import _fast; from railfmu.models.bogie12 "
                          "import Bogie12; print(_fast.AVAILABLE, Bogie12()._fast is None)"],
                         env=env, capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == ["False", "True"]

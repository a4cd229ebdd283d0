"""The models' native steps (``native_step``: the doStep as a C function, :mod:`railfmu.models._fast`) called
through ctypes as the native layer calls them, against the Python-side numbers they replace
(``advance_samples``, ``RK4.advance`` + ``outputs``), their input bounds against the models' own input checks,
and the interpolation kernels against numpy and bisect."""
from __future__ import annotations

import bisect
import ctypes
import math

import numpy as np
import pytest

from railfmu import jit as railfmu_jit
from railfmu.errors import ModelError
from railfmu.integrate import RK4, ModelRhs
from railfmu.models.base import MAX_SPEED
from railfmu.models.bogie12 import Bogie12
from railfmu.models.carbody import CarBody
from railfmu.models.earthquake import Earthquake, record_at
from railfmu.models.roller_rig import RollerRig
from railfmu.models.irregularity import TrackIrregularity
from railfmu.models.track import Layout, TrackCurvature

jit = pytest.mark.skipif(not railfmu_jit.AVAILABLE, reason="numba is not installed (or RAILFMU_JIT=0)")
_CFUNC = ctypes.CFUNCTYPE(ctypes.c_int, *([ctypes.c_void_p] * 5), ctypes.c_double, ctypes.c_double)


class Host:
    """A model's native step with the buffer of an FMU ([inputs | declared states | outputs | flags | time])."""

    def __init__(self, m, u, x0, h):
        # the FMU's declared states are the class's (an option may add states to an instance: flexible track)
        self.nu, self.nx, self.ny = len(u), len(type(m).STATES), len(m.OUTPUTS)
        self.buf = np.zeros(2 * self.nu + self.nx + self.ny + 1)
        self.buf[:self.nu] = u
        self.xs = np.array(x0, dtype=float) if len(x0) else np.zeros(1)
        self.step = m.native_step(h, len(self.buf), self.nu, self.nx, self.ny)
        assert self.step is not None
        self.fn = _CFUNC(self.step.address)

    def __call__(self, t, h) -> int:
        return self.fn(self.buf.ctypes.data, self.xs.ctypes.data, *self.step.pointers(), t, h)

    @property
    def y(self):
        return self.buf[self.nu + self.nx:self.nu + self.nx + self.ny]


def _against_advance_samples(m, u, n=30, H=0.005):
    x0 = m.initial_state()
    x0[0] = 1e-3
    host = Host(m, u, x0, 5e-4)
    x = x0.copy()
    X, Y = np.empty((1, len(x))), np.empty((1, len(m.OUTPUTS)))
    for k in range(n):
        t = k * H
        assert m.advance_samples(x, u, np.array([t, t + H]), 5e-4, X, Y) == 1
        x = X[0].copy()
        assert host(t, H) == 0
        assert np.array_equal(host.xs, x) and np.array_equal(host.y, Y[0])
        assert np.array_equal(host.buf[host.nu:host.nu + host.nx], x[:host.nx])
    assert np.abs(x - x0).max() > 0
    return host


@jit
@pytest.mark.parametrize("make", [
    lambda: Bogie12(),
    lambda: Bogie12(track="flexible"),
    lambda: RollerRig(),
    lambda: RollerRig(on_rollers="on"),
    lambda: CarBody()], ids=["bogie12", "bogie12_flexible", "rig_track", "rig_rollers", "carbody"])
def test_the_native_step_gives_the_advance_kernels_numbers_bit_for_bit(make):
    m = make()
    u = m.default_inputs()
    if isinstance(m, Bogie12):
        u[1], u[3] = 1 / 2500.0, 0.3          # curvature, lateral ground acceleration
    if isinstance(m, CarBody):
        u[m.input_names().index("pivot1_Fz")] = 1.2e5
    _against_advance_samples(m, u)


@jit
def test_a_declined_native_step_writes_nothing():
    m = Bogie12()
    u = m.default_inputs()
    host = _against_advance_samples(m, u, n=3)
    for where, value, code in ((host.buf, -1.0, 1),     # V out of the model's range: the input bounds decline
                               (host.xs, 5.0, 2)):      # y1 far beyond its limit: the state check declines
        kept = where[0]
        where[0] = value
        before = (host.buf.copy(), host.xs.copy())
        assert host(0.015, 0.005) == code
        assert np.array_equal(host.buf, before[0]) and np.array_equal(host.xs, before[1])
        where[0] = kept
    assert host(0.015, 0.005) == 0


def _accepted(m, u) -> bool:
    try:
        m._check_fast_inputs(np.array(u, dtype=float))
        return True
    except ModelError:
        return False


@pytest.mark.parametrize("m", [Bogie12(), RollerRig(), RollerRig(on_rollers="on"), CarBody()],
                         ids=["bogie12", "rig_track", "rig_rollers", "carbody"])
def test_the_input_bounds_accept_exactly_what_the_models_input_check_accepts(m):
    rng = np.random.default_rng(3)
    speeds = [-1.0, 0.0, -0.0, 5e-324, 1e-9, 83.3, MAX_SPEED, np.nextafter(MAX_SPEED, np.inf), 400.0]
    counts = {len(m.INPUTS), 1, 5, 21, 3}
    for nu in sorted(counts):
        bounds = m.native_input_bounds(nu)
        if bounds is None:          # no native step for this count: the check refuses it, whatever the values
            assert not _accepted(m, [83.3] + [0.0] * (nu - 1)), nu
            continue
        lo, hi = bounds
        for V in speeds:
            for other in (0.0, 1e-3, -2.0):
                u = np.concatenate([[V], rng.uniform(-1, 1, nu - 1) * other if other else np.zeros(nu - 1)])
                inside = bool(np.all((lo <= u) & (u <= hi)))
                assert inside == _accepted(m, u), (nu, V, other)


@jit
def test_the_earthquake_and_track_steps_give_the_python_paths_numbers():
    q = Earthquake()
    host = Host(q, np.zeros(0), np.zeros(0), 0.0)
    moved = 0
    for k in range(0, 4000, 7):
        t = k * 0.005
        assert host(t, 0.005) == 0
        assert np.array_equal(host.y, q.outputs(t + 0.005, np.zeros(0), np.zeros(0))), t
        moved += bool(host.y.any())
    assert moved > 100                          # most of the 20 s are inside the record
    c = TrackCurvature()
    rk4 = RK4(c.DEFAULT_STEP)
    host = Host(c, np.array([70.0]), np.array([0.0]), rk4.h)
    x = np.array([0.0])
    for k in range(5000):
        t = k * 0.005
        x = rk4.advance(ModelRhs(c, u=[70.0]), t, x, t + 0.005)
        assert host(t, 0.005) == 0
        assert host.xs[0] == x[0] and np.array_equal(host.y, c.outputs(t, x, [70.0])), t
    assert 1300.0 < x[0] < 1800.0              # the run went through the whole curve (five pieces of 0-1500 m)


@jit
@pytest.mark.parametrize("spectrum", ["german_low", "none"])
def test_the_irregularity_step_gives_the_python_paths_numbers(spectrum):
    from railfmu.parameters.track_irregularity import track_irregularity_default
    m = TrackIrregularity(track_irregularity_default().with_overrides(L_ramp=30.0), spectrum=spectrum)
    rk4 = RK4(m.DEFAULT_STEP)
    x0 = np.array([-5.0])                      # from before the track's start: the run-in ramp is crossed
    host = Host(m, np.array([80.0]), x0, rk4.h)
    x = x0.copy()
    for k in range(3000):
        t = k * 0.005
        x = rk4.advance(ModelRhs(m, u=[80.0]), t, x, t + 0.005)
        assert host(t, 0.005) == 0
        assert host.xs[0] == x[0] and np.array_equal(host.y, m.outputs(t, x, [80.0])), t
    assert np.abs(host.y).max() > 0 if spectrum != "none" else not host.y.any()


def test_record_interpolation_is_numpys():
    q = Earthquake()
    rng = np.random.default_rng(1)
    taus = np.concatenate([rng.uniform(q.t_rec[0], q.t_rec[-1], 3000), q.t_rec[::40], [q.t_rec[-1]]])
    for tau in taus:
        for a in q.a_rec:
            assert record_at(tau, q.t_rec, a) == np.interp(tau, q.t_rec, a)


def _bisect_at(s_pts, k_pts, c_pts, s):
    """The layout's value by bisect (the definition: linear between break points, held outside)."""
    if s < s_pts[0]:
        return k_pts[0], c_pts[0]
    if s >= s_pts[-1]:
        return k_pts[-1], c_pts[-1]
    i = bisect.bisect_right(s_pts, s) - 1
    w = (s - s_pts[i]) / (s_pts[i + 1] - s_pts[i])
    return k_pts[i] + w * (k_pts[i + 1] - k_pts[i]), c_pts[i] + w * (c_pts[i + 1] - c_pts[i])


def test_the_layout_lookup_is_bisects_with_steps_held_from_their_position():
    s_pts, k_pts, c_pts = [0.0, 100.0, 100.0, 250.0, 400.0], [0.0, 0.0, 1e-3, 1e-3, 0.0], [0.0, 0.0, 0.1, 0.1, 0.0]
    lay = Layout(s_pts, k_pts, c_pts, allow_jumps=True)
    rng = np.random.default_rng(2)
    for s in np.concatenate([rng.uniform(-50, 450, 2000), s_pts, [math.nextafter(100.0, 0)]]):
        assert lay.at(float(s)) == _bisect_at(s_pts, k_pts, c_pts, float(s)), s
    assert lay.at(100.0) == (1e-3, 0.1)        # at the step: the later value

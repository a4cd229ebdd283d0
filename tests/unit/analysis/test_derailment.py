"""Derailment criteria against closed forms: Nadal from flange equilibrium, RMS of a sine,
sliding means of linear and periodic signals, crossing times of a triangle pulse."""
import math

import numpy as np
import pytest

from railfmu.analysis.derailment import (EN14363_WINDOW, MIN_DURATION_JNR, QP_LIMIT_JNR, duration_rule,
                                         nadal_limit, qp, rms, sliding_mean_distance, window_stats)
from railfmu.errors import ModelError


def test_qp_scalar_and_array():
    assert qp(2e4, 5e4) == pytest.approx(0.4)
    assert isinstance(qp(2e4, 5e4), float)
    out = qp([1e4, -2e4], [5e4, 4e4])
    assert out == pytest.approx([0.2, -0.5])
    lifted = qp([1e4, 3e3], [0.0, 3e4], on_lift="nan")
    assert math.isnan(lifted[0]) and lifted[1] == pytest.approx(0.1)


def test_nadal_from_flange_equilibrium():
    # Flange contact at angle delta, normal force N, limiting friction mu*N opposing the climb:
    #   Q = N sin(delta) - mu N cos(delta),   P = N cos(delta) + mu N sin(delta).
    for deg in (60.0, 65.0, 69.0, 70.0, 75.0):
        d = math.radians(deg)
        for mu in (0.0, 0.1, 0.2, 0.3, 0.5):
            Q = math.sin(d) - mu * math.cos(d)
            P = math.cos(d) + mu * math.sin(d)
            assert nadal_limit(d, mu) == pytest.approx(Q / P, rel=1e-12)
    assert nadal_limit(math.radians(70.0), 0.2) == pytest.approx(1.64, abs=0.005)   # model_spec.md 1.9
    assert nadal_limit(1.204, 0.0) == pytest.approx(math.tan(1.204))


def test_rms_and_window_stats():
    t = np.arange(0.0, 10.0, 0.005)
    x = 0.3 * np.sin(2 * math.pi * 2.0 * t)           # whole periods in every half
    assert rms(x) == pytest.approx(0.3 / math.sqrt(2), rel=1e-9)
    assert rms([-0.5, -0.5]) == 0.5
    y = np.where(t < 5.0, 0.1, 0.4 + x)                # steady part in the second half
    w = window_stats(t, y, 5.0)
    assert w.n == np.count_nonzero(t >= 5.0)
    assert w.mean == pytest.approx(0.4, abs=1e-9)
    assert w.rms == pytest.approx(math.sqrt(0.4 ** 2 + 0.3 ** 2 / 2), rel=1e-6)
    assert w.max == pytest.approx(0.7, abs=1e-6) and w.max_abs == w.max
    full = window_stats(t, y, 0.0)
    assert full.n == t.size and full.rms < w.rms


def test_sliding_mean_closed_forms():
    s = np.sort(np.random.default_rng(1).uniform(0.0, 50.0, 3000))   # uneven sampling
    s[0], s[-1] = 0.0, 50.0
    ends, m = sliding_mean_distance(s, np.full_like(s, 0.7))
    assert np.allclose(m, 0.7) and ends[0] >= EN14363_WINDOW
    ends, m = sliding_mean_distance(s, 0.02 * s)           # linear: mean over [e - L, e] = 0.02 (e - L/2)
    assert np.allclose(m, 0.02 * (ends - 1.0), rtol=0, atol=1e-12)
    # a wave of wavelength L averages to zero over any window of length L (exact for a fine sampling)
    s2 = np.linspace(0.0, 40.0, 40001)
    ends, m = sliding_mean_distance(s2, np.sin(2 * math.pi * s2 / 2.0))
    assert np.max(np.abs(m)) < 1e-6
    ends, m = sliding_mean_distance(s2, np.sin(2 * math.pi * s2 / 8.0), length=4.0)
    # mean of sin over half a wavelength ending at e: (cos(k(e-L)) - cos(k e))/(k L)
    k = 2 * math.pi / 8.0
    assert np.allclose(m, (np.cos(k * (ends - 4.0)) - np.cos(k * ends)) / (k * 4.0), atol=1e-8)


def test_duration_rule_triangle_pulses():
    t = np.arange(0.0, 2.0, 0.001)
    # two triangular peaks of height 1.2: half-width 0.05 s (time above 0.8 is 0.05*2*(0.4/1.2) = 0.0333 s)
    # and half-width 0.2 s (time above 0.8: 0.1333 s)
    def tri(t0, hw):
        return np.clip(1.2 * (1 - np.abs(t - t0) / hw), 0.0, None)
    x = tri(0.5, 0.05) + tri(1.4, 0.2)
    r = duration_rule(t, x)
    assert len(r.intervals) == 2
    (a0, b0), (a1, b1) = r.intervals
    assert (a0, b0) == pytest.approx((0.5 - 0.05 / 3, 0.5 + 0.05 / 3), abs=1e-9)
    assert (a1, b1) == pytest.approx((1.4 - 0.2 / 3, 1.4 + 0.2 / 3), abs=1e-9)
    assert r.exceeded and r.counted == (r.intervals[1],)
    assert r.longest == pytest.approx(0.4 / 3, abs=1e-9)
    short_only = duration_rule(t, tri(0.5, 0.05), QP_LIMIT_JNR, MIN_DURATION_JNR)
    assert not short_only.exceeded and len(short_only.intervals) == 1
    # exceedance running to the end of the record is closed there
    r2 = duration_rule(t, np.full_like(t, 1.0))
    assert r2.intervals == ((0.0, float(t[-1])),) and r2.exceeded


def test_errors():
    with pytest.raises(ModelError, match=r"qp: P = -10.0 N is negative; a wheel load must be >= 0"):
        qp(1.0, -10.0)
    with pytest.raises(ModelError, match=r"qp: P = 0.0 N is zero \(the wheel has lifted\) so Q/P is undefined; "
                                         r"pass on_lift='nan'"):
        qp(1.0, 0.0)
    with pytest.raises(ModelError, match=r"qp: Q = 'nan at index 1' N contains a non-finite value"):
        qp([1.0, float("nan")], [1.0, 1.0])
    with pytest.raises(ModelError, match=r"nadal_limit: delta = 2.3 rad is outside \(0, pi/2\)"):
        nadal_limit(2.3, 0.2)
    with pytest.raises(ModelError, match=r"nadal_limit: mu = -0.1 is not a finite friction coefficient >= 0"):
        nadal_limit(1.2, -0.1)
    with pytest.raises(ModelError, match=r"sliding_mean_distance: s = '1.0 after 2.0' m is not strictly increasing"):
        sliding_mean_distance([0.0, 2.0, 1.0, 3.0], [0.0, 0.0, 0.0, 0.0])
    with pytest.raises(ModelError, match=r"sliding_mean_distance: s\[-1\] - s\[0\] = 1.0 m is shorter than the window"):
        sliding_mean_distance([0.0, 1.0], [0.0, 0.0])
    with pytest.raises(ModelError, match=r"window_stats: t_from = 1.2 s leaves no sample in the window "
                                         r"\(record 0.0..2.0 s\)"):
        window_stats([0.0, 1.0, 2.0], [0.0, 0.0, 0.0], 1.2, 1.8)
    with pytest.raises(ModelError, match=r"window_stats: t_from, t_to = \(20.0, 1.0\) s do not bound a window"):
        window_stats([0.0, 1.0], [0.0, 0.0], 20.0)
    with pytest.raises(ModelError, match=r"duration_rule: min_duration = -1.0 s is not a finite duration >= 0"):
        duration_rule([0.0, 1.0], [0.0, 1.0], 0.8, -1.0)

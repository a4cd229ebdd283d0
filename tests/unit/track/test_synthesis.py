"""Synthesis: the realisation's spectrum (Welch) and variance against the target, reproducibility,
the interpolated values and slopes against the directly summed harmonics."""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.signal import welch

from railfmu.errors import ModelError
from railfmu.models.irregularity import profile_at
from railfmu.track.spectra import SPECTRUM_NAMES, spectra, spectrum
from railfmu.track.synthesis import Profile, harmonics, synthesise

ALL = [(n, ch) for n in SPECTRUM_NAMES for ch in spectra(n)]
DS = 0.25


def _octaves(lmin: float, lmax: float):
    o, top = 2 * math.pi / lmax, 2 * math.pi / lmin
    while 2 * o <= top * (1 + 1e-12):
        yield o, 2 * o
        o *= 2


@pytest.mark.parametrize("name,channel", ALL)
def test_variance_equals_the_band_integral(name, channel):
    sp = spectrum(name, channel)
    x, _ = synthesise(sp, 3.0, 70.0, 10000.0, DS, np.random.default_rng(5))
    assert np.var(x) == pytest.approx(sp.wavelength_band_variance(3.0, 70.0), rel=1e-9)
    assert abs(np.mean(x)) < 1e-12


@pytest.mark.parametrize("name", SPECTRUM_NAMES)
@pytest.mark.parametrize("seed", [1, 2])
def test_welch_spectrum_within_10_percent_per_octave(name, seed):
    """Welch (Hann, 2 km segments, half overlap) on 40 km; the power of each whole octave inside 3-70 m."""
    for channel, sp in spectra(name).items():
        x, _ = synthesise(sp, 3.0, 70.0, 40000.0, DS, np.random.default_rng(seed))
        f, p_f = welch(x, fs=1 / DS, nperseg=8192)       # one-sided, m^2/(cycle/m)
        om, p_om = 2 * math.pi * f, p_f / (2 * math.pi)  # m^2/(rad/m)
        d_om = om[1] - om[0]
        n_oct = 0
        for o1, o2 in _octaves(3.0, 70.0):
            m = (om >= o1) & (om < o2)
            est = p_om[m].sum() * d_om
            assert est == pytest.approx(sp.band_variance(o1, o2), rel=0.10), (channel, o1, o2)
            n_oct += 1
        assert n_oct == 4


def test_other_band_is_honoured():
    """A user band of 1-25 m: no power outside it, the band's variance inside."""
    sp = spectrum("fra5", "alignment")
    x, _ = synthesise(sp, 1.0, 25.0, 10000.0, 0.1, np.random.default_rng(3))
    X = np.abs(np.fft.rfft(x)) ** 2
    om = 2 * math.pi * np.fft.rfftfreq(x.size, 0.1)
    outside = (om < 2 * math.pi / 25 - 2 * math.pi / 10000) | (om > 2 * math.pi / 1 + 2 * math.pi / 10000)
    assert X[outside].sum() < 1e-20 * X.sum()
    assert np.var(x) == pytest.approx(sp.wavelength_band_variance(1.0, 25.0), rel=1e-9)


def test_same_seed_same_track_other_seed_other_track():
    sp = spectrum("german_high", "level")
    a, da = synthesise(sp, 3.0, 70.0, 5000.0, DS, np.random.default_rng(7))
    b, db = synthesise(sp, 3.0, 70.0, 5000.0, DS, np.random.default_rng(7))
    c, _ = synthesise(sp, 3.0, 70.0, 5000.0, DS, np.random.default_rng(8))
    assert np.array_equal(a, b) and np.array_equal(da, db)
    assert abs(np.corrcoef(a, c)[0, 1]) < 0.1
    assert np.var(c) == pytest.approx(np.var(a), rel=1e-9)   # same spectrum, another realisation


def test_grid_and_interpolation_equal_the_directly_summed_harmonics():
    """x(s) = sum a_k cos(Omega_k s + phi_k) summed directly at off-grid points, and its derivative."""
    sp = spectrum("fra4", "alignment")
    length = 2000.0
    x, dx = synthesise(sp, 3.0, 70.0, length, DS, np.random.default_rng(11))
    k, a = harmonics(sp, 3.0, 70.0, length)
    phi = np.random.default_rng(11).uniform(0, 2 * math.pi, k.size)
    om = 2 * math.pi * k / length
    direct = lambda s: (a * np.cos(np.outer(s, om) + phi)).sum(axis=1)
    direct_d = lambda s: (-a * om * np.sin(np.outer(s, om) + phi)).sum(axis=1)
    grid = np.arange(0, 400) * DS
    assert np.max(np.abs(x[:400] - direct(grid))) < 1e-12 * np.abs(x).max() * 1e3
    assert np.max(np.abs(dx[:400] - direct_d(grid))) < 1e-9 * np.abs(dx).max()
    prof = Profile(np.arange(x.size) * DS, x[None], dx[None], period=length)
    s = np.random.default_rng(0).uniform(0, length, 300)
    v, d = prof.at(s)
    sd = math.sqrt(sp.wavelength_band_variance(3, 70))
    # Hermite error ~ (Omega_max ds)^4/384 of the shortest-wavelength amplitude: far below 1e-4 sd
    assert np.max(np.abs(v[0] - direct(s))) < 1e-4 * sd
    assert np.max(np.abs(d[0] - direct_d(s))) < 1e-3 * np.std(dx)
    # periodic: one period further is the same track, and negative positions wrap
    v2, _ = prof.at(s + length)
    v3, _ = prof.at(s - length)
    assert np.allclose(v2, v, rtol=0, atol=1e-12) and np.allclose(v3, v, rtol=0, atol=1e-12)  # mod round-off only


def test_amplitudes_are_gaussian():
    x, _ = synthesise(spectrum("german_low", "alignment"), 3.0, 70.0, 40000.0, DS, np.random.default_rng(2))
    z = (x - x.mean()) / x.std()
    assert abs(np.mean(z ** 3)) < 0.1 and abs(np.mean(z ** 4) - 3.0) < 0.2


def test_bad_grids_and_bands_are_refused_with_the_fix():
    sp = spectrum("german_low", "level")
    rng = np.random.default_rng(0)
    with pytest.raises(ModelError, match=r"grid step ds = 0.5 m is too coarse for lambda_min = 3.0 m.*use ds <= 0.375 m"):
        synthesise(sp, 3.0, 70.0, 1000.0, 0.5, rng)
    with pytest.raises(ModelError, match="lambda_max = 70.0 m is longer than the synthesised track"):
        synthesise(sp, 3.0, 70.0, 50.0, 0.25, rng)
    with pytest.raises(ModelError, match="holds only"):
        synthesise(sp, 3.0, 3.2, 200.0, 0.25, rng)
    with pytest.raises(ModelError, match="not a whole number of grid steps"):
        synthesise(sp, 3.0, 70.0, 1000.1, 0.25, rng)


def test_a_profile_without_period_refuses_positions_outside_its_data():
    p = Profile([0.0, 1.0, 2.0], np.zeros((1, 3)), np.zeros((1, 3)), what="irregularity file 'x.csv'")
    with pytest.raises(ModelError, match=r"irregularity file 'x.csv': position s = 2.5 m is outside the data, 0 m to 2 m"):
        p.at([1.0, 2.5])


def _at_point(prof, p):
    """The model's one-position lookup (railfmu.models.irregularity.profile_at) of ``prof`` at ``p``."""
    val, der = np.empty(prof.v.shape[0]), np.empty(prof.v.shape[0])
    if not profile_at(float(p), float(prof.s[0]), float(prof.period or 0.0), prof.uniform, prof.s,
                      prof.values_by_position, prof.slopes_by_position, val, der):
        prof.at([p])
    return val, der


def test_scalar_path_equals_the_vectorised_interpolation():
    """The model's one-position lookup against Profile.at, periodic uniform and measured grids."""
    sp = spectrum("german_low", "alignment")
    x, dx = synthesise(sp, 3.0, 70.0, 1000.0, DS, np.random.default_rng(4))
    per = Profile(np.arange(x.size) * DS, np.vstack([x, -x]), np.vstack([dx, -dx]), period=1000.0)
    s_nu = np.cumsum(np.random.default_rng(1).uniform(0.1, 0.9, 300))
    meas = Profile(s_nu, np.vstack([np.sin(s_nu), np.cos(s_nu)]), np.vstack([np.cos(s_nu), -np.sin(s_nu)]))
    for prof, pos in ((per, np.random.default_rng(2).uniform(-1500, 2500, 200)),
                      (meas, np.random.default_rng(3).uniform(s_nu[0], s_nu[-1], 200))):
        v, d = prof.at(pos)
        pv = np.array([_at_point(prof, p)[0] for p in pos]).T
        pd = np.array([_at_point(prof, p)[1] for p in pos]).T
        assert np.allclose(pv, v, rtol=0, atol=1e-15) and np.allclose(pd, d, rtol=0, atol=1e-13)
    with pytest.raises(ModelError, match="is outside the data"):
        _at_point(meas, s_nu[-1] + 1.0)

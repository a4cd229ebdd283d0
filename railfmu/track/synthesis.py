"""Seeded synthesis of track irregularity from a one-sided spectrum, and its evaluation at any position.

Method (sum of harmonics with random phases)
--------------------------------------------
A track of length ``L`` sampled every ``ds`` (``N = L/ds`` points) carries the harmonics
``Omega_k = k dOmega``, ``dOmega = 2 pi / L``, whose wavelengths lie in the chosen band
``[lambda_min, lambda_max]``::

    x(s) = sum_k a_k cos(Omega_k s + phi_k),   phi_k uniform on [0, 2 pi), independent,
    a_k^2 / 2 = integral of S over [Omega_k - dOmega/2, Omega_k + dOmega/2] clipped to the band.

Each harmonic carries exactly the variance of its cell of the spectrum, so the variance of a
realisation over one period equals the band integral of ``S`` (in closed form,
:meth:`~railfmu.track.spectra.Spectrum.band_variance`) to round-off, and the expected
periodogram follows ``S`` cell by cell; with many harmonics the sum is Gaussian (central limit).
The sum is evaluated on the grid by one inverse FFT, its slope ``dx/ds`` by a second
(coefficients times ``i Omega_k``), and the realisation repeats with period ``L``. Between grid
points a cubic Hermite interpolant on the exact values and slopes gives the channel and its
slope at any position, which is what makes the grid independent of the vehicle's speed: the
relative interpolation error at the shortest wavelength is about ``(Omega_max ds)^4 / 384``.

The phases come from ``numpy.random.default_rng(seed)``, one independent stream per channel
(``SeedSequence(seed).spawn``), so the same seed gives the same track on every machine and a
channel's realisation does not change when another channel is switched off.

References
----------
M. Shinozuka, C.-M. Jan, "Digital simulation of random processes and its applications",
J. Sound Vib. 25 (1972) 111-128 (sum of cosines with random phases; its ergodicity and the
Gaussian limit).
"""
from __future__ import annotations

import math
from typing import Sequence

import numpy as np

from ..errors import ModelError
from .spectra import Spectrum

#: Fewest harmonics a band may hold: fewer would not be a random process worth the name.
MIN_HARMONICS = 16
#: Points per shortest wavelength the grid must have at least (the interpolation error is then < 3e-4).
MIN_POINTS_PER_WAVELENGTH = 8.0
#: Most points of a synthesis grid (``L_track / ds``): each costs about 100 bytes over the four channels
#: (values, slopes and the FFT's work arrays), so 1e7 points take about 1 GB.
MAX_GRID_POINTS = 10_000_000


def _antiderivative(spec: Spectrum, omega: np.ndarray) -> np.ndarray:
    """``F(Omega)`` with ``F' = S``, vectorised (see :meth:`Spectrum.band_variance`)."""
    out = np.zeros_like(omega, dtype=float)
    for qi, r in spec._residues():
        if qi == 0.0:
            out -= r / omega
        else:
            p = math.sqrt(qi)
            out += r * np.arctan(omega / p) / p
    return spec.C * out


def harmonics(spec: Spectrum, lambda_min: float, lambda_max: float, length: float) -> tuple[np.ndarray, np.ndarray]:
    """Indices ``k`` and amplitudes ``a_k`` [m] of the harmonics ``Omega_k = 2 pi k / length`` of the band."""
    if not (0 < lambda_min < lambda_max):
        raise ModelError(f"wavelength band: lambda_min = {lambda_min!r} m must be > 0 and below "
                         f"lambda_max = {lambda_max!r} m")
    if lambda_max > length:
        raise ModelError(f"lambda_max = {lambda_max!r} m is longer than the synthesised track L_track = {length!r} m; "
                         "make the track longer than the longest wavelength")
    d = 2 * math.pi / length
    o1, o2 = 2 * math.pi / lambda_max, 2 * math.pi / lambda_min
    k = np.arange(max(1, math.ceil(o1 / d - 0.5)), math.floor(o2 / d + 0.5) + 1)
    if k.size < MIN_HARMONICS:
        raise ModelError(f"the band {lambda_min:g}-{lambda_max:g} m holds only {k.size} harmonics of a "
                         f"{length:g} m track (at least {MIN_HARMONICS} needed); make L_track longer or the band wider")
    lo = np.clip((k - 0.5) * d, o1, o2)
    hi = np.clip((k + 0.5) * d, o1, o2)
    var = _antiderivative(spec, hi) - _antiderivative(spec, lo)
    return k, np.sqrt(2.0 * np.maximum(var, 0.0))


def synthesise(spec: Spectrum, lambda_min: float, lambda_max: float, length: float, ds: float,
               rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """One realisation of ``spec`` on the grid ``s_j = j ds``, ``j = 0 .. N-1``.

    Returns
    -------
    x, dxds : ndarray
        The irregularity [m] and its slope [m/m] at the grid points.
    """
    n = int(round(length / ds))
    if n > MAX_GRID_POINTS:
        raise ModelError(f"L_track = {length!r} m with ds = {ds!r} m makes a grid of {n:.3g} points (at most "
                         f"{MAX_GRID_POINTS:g}); give ds >= {length / MAX_GRID_POINTS:.3g} m or a shorter L_track")
    if abs(n * ds - length) > 1e-9 * length:
        raise ModelError(f"L_track = {length!r} m is not a whole number of grid steps ds = {ds!r} m; "
                         f"use L_track = {n * ds:g} m or another ds")
    if lambda_min < MIN_POINTS_PER_WAVELENGTH * ds:
        raise ModelError(f"grid step ds = {ds!r} m is too coarse for lambda_min = {lambda_min!r} m: at least "
                         f"{MIN_POINTS_PER_WAVELENGTH:g} points per shortest wavelength are needed; "
                         f"use ds <= {lambda_min / MIN_POINTS_PER_WAVELENGTH:g} m")
    k, a = harmonics(spec, lambda_min, lambda_max, length)
    phi = rng.uniform(0.0, 2 * math.pi, k.size)
    X = np.zeros(n // 2 + 1, dtype=complex)
    X[k] = 0.5 * n * a * np.exp(1j * phi)
    x = np.fft.irfft(X, n=n)
    dX = X * (1j * 2 * math.pi / length * np.arange(X.size))
    dxds = np.fft.irfft(dX, n=n)
    return x, dxds


class Profile:
    """Channels and slopes tabulated along the track, interpolated by cubic Hermite polynomials.

    Parameters
    ----------
    s : array, shape (N,)
        Strictly increasing positions [m].
    values, slopes : array, shape (C, N)
        Each channel [m] and its slope d/ds [m/m] at ``s``.
    period : float or None
        With a period ``L`` the profile repeats (positions are taken modulo ``L``; ``s`` must
        start at 0 and its last step ends at ``L``); without one, positions outside
        ``[s[0], s[-1]]`` are refused.
    """

    def __init__(self, s: Sequence[float], values: np.ndarray, slopes: np.ndarray, period: float | None = None,
                 what: str = "irregularity profile"):
        s = np.asarray(s, dtype=float)
        values = np.atleast_2d(np.asarray(values, dtype=float))
        slopes = np.atleast_2d(np.asarray(slopes, dtype=float))
        if values.shape != slopes.shape or values.shape[1] != s.size or s.size < 2:
            raise ModelError(f"{what}: positions, values and slopes do not fit together "
                             f"({s.size}, {values.shape}, {slopes.shape})")
        if not np.all(np.diff(s) > 0):
            raise ModelError(f"{what}: positions must increase strictly")
        self.what = what
        self.period = period
        if period is not None:
            s = np.append(s, s[0] + period)
            values = np.concatenate([values, values[:, :1]], axis=1)
            slopes = np.concatenate([slopes, slopes[:, :1]], axis=1)
        self.s, self.v, self.m = s, values, slopes
        self.h = np.diff(s)
        # for the one-position-at-a-time lookup of the model (railfmu.models.irregularity.profile_at): the
        # grid's step if uniform (else 0) and the values and slopes with one row per position
        self.uniform = float(self.h[0]) if np.allclose(self.h, self.h[0], rtol=1e-12, atol=0) else 0.0
        self.values_by_position = np.ascontiguousarray(values.T)
        self.slopes_by_position = np.ascontiguousarray(slopes.T)

    def at(self, pos) -> tuple[np.ndarray, np.ndarray]:
        """Values [m] and slopes [m/m] at the positions ``pos`` [m]: two arrays of shape (C, len(pos))."""
        p = np.atleast_1d(np.asarray(pos, dtype=float))
        if self.period is not None:
            p = self.s[0] + np.mod(p - self.s[0], self.period)
        elif np.any((p < self.s[0]) | (p > self.s[-1])):
            bad = p[(p < self.s[0]) | (p > self.s[-1])][0]
            raise ModelError(f"{self.what}: position s = {bad:g} m is outside the data, "
                             f"{self.s[0]:g} m to {self.s[-1]:g} m; start the run further into the file "
                             "(initial position s_0, keeping s_0 - L_wb inside too) or give a longer file")
        j = np.clip(np.searchsorted(self.s, p, side="right") - 1, 0, self.s.size - 2)
        h = self.h[j]
        t = (p - self.s[j]) / h
        y0, y1 = self.v[:, j], self.v[:, j + 1]
        m0, m1 = self.m[:, j] * h, self.m[:, j + 1] * h
        t2, t3 = t * t, t * t * t
        val = (2 * t3 - 3 * t2 + 1) * y0 + (t3 - 2 * t2 + t) * m0 + (3 * t2 - 2 * t3) * y1 + (t3 - t2) * m1
        der = ((6 * t2 - 6 * t) * (y0 - y1) + (3 * t2 - 4 * t + 1) * m0 + (3 * t2 - 2 * t) * m1) / h
        return val, der

"""Equivalent conicity from a rolling-radius-difference function.

Two linearisations of ``Delta_r(y) = r_L(y) - r_R(y)`` [m]:

* :func:`equivalent_conicity_ls`: Anyakwo et al. (2012) eq. (8), the
  least-squares slope of ``Delta_r/2`` over ``-dy <= y <= dy``::

      lam_e(dy) = 3/(4 dy^3) * integral_{-dy}^{dy} y * Delta_r(y) dy

* :func:`equivalent_conicity_harmonic`: the harmonic (describing-function)
  linearisation for a hunting amplitude ``A``::

      lam_e(A) = 1/(pi A) * integral_0^{2 pi} Delta_r(A sin th)/2 * sin th dth

Both return ``lam`` exactly for a pure cone, ``Delta_r = 2 lam y``.

The integrals are evaluated with composite Gauss-Legendre quadrature on equal
panels, which copes with the kinks and jumps of piecewise profiles (G1, G2)
to a relative accuracy far below the uncertainty of any profile.

References
----------
A. Anyakwo, C. Pislaru, A. Ball, F. Gu, Proc. CEARC'12 (2012) 51-56, eq. (8);
model_spec.md 0.5.

EN 15302:2008, Railway applications - Method for determining the equivalent
conicity (harmonic linearisation, Klingel wavelength).
"""
from __future__ import annotations

import math
from typing import Callable

import numpy as np

from ._checks import bad, positive

# Gauss-Legendre nodes and weights on [-1, 1] (8 points per panel).
_GL_X, _GL_W = np.polynomial.legendre.leggauss(8)


def _panels(f: Callable[[float], float], lo: float, hi: float, n_panels: int, func: str) -> float:
    edges = np.linspace(lo, hi, n_panels + 1)
    half = 0.5 * (edges[1:] - edges[:-1])
    mid = 0.5 * (edges[1:] + edges[:-1])
    xs = (mid[:, None] + half[:, None] * _GL_X[None, :]).ravel()
    vals = np.fromiter((f(float(x)) for x in xs), dtype=float, count=xs.size)
    if not np.all(np.isfinite(vals)):
        bad_x = float(xs[~np.isfinite(vals)][0])
        raise bad(func, "delta_r_func(y)", f"non-finite at y = {bad_x!r}", "m", "is not finite",
                  "check the geometry over the whole amplitude range")
    return float(np.sum((vals.reshape(n_panels, -1) * _GL_W[None, :]) * half[:, None]))


def equivalent_conicity_ls(delta_r_func: Callable[[float], float], dy: float, n_panels: int = 256) -> float:
    """Equivalent conicity as the least-squares slope (Anyakwo eq. 8).

    Parameters
    ----------
    delta_r_func : callable
        ``y -> r_L(y) - r_R(y)`` [m] for a lateral shift ``y`` [m]
        (e.g. :func:`railfmu.contact.geometry.delta_r_function`).
    dy : float
        Half-width of the fitting interval [m], > 0.
    n_panels : int
        Quadrature panels (8 Gauss points each).

    Returns
    -------
    float
        ``lam_e`` [rad].

    References
    ----------
    Anyakwo et al. (2012), eq. (8) (reconstructed, model_spec.md 0.5).
    """
    dy = positive("equivalent_conicity_ls", "dy", dy, "m")
    integral = _panels(lambda y: y * delta_r_func(y), -dy, dy, int(n_panels), "equivalent_conicity_ls")
    return 3.0 * integral / (4.0 * dy ** 3)


def equivalent_conicity_harmonic(delta_r_func: Callable[[float], float], amplitude: float,
                                 n_panels: int = 256) -> float:
    """Equivalent conicity by harmonic linearisation at a hunting amplitude.

    Parameters
    ----------
    delta_r_func : callable
        ``y -> r_L(y) - r_R(y)`` [m].
    amplitude : float
        Amplitude ``A`` of the lateral motion [m], > 0.
    n_panels : int
        Quadrature panels over one period.

    Returns
    -------
    float
        ``lam_e(A)`` [rad]: the first Fourier coefficient of ``Delta_r(A sin th)/2``
        divided by ``A``.

    References
    ----------
    EN 15302:2008; model_spec.md 0.5.
    """
    A = positive("equivalent_conicity_harmonic", "amplitude", amplitude, "m")
    integral = _panels(lambda th: 0.5 * delta_r_func(A * math.sin(th)) * math.sin(th), 0.0, 2.0 * math.pi,
                       int(n_panels), "equivalent_conicity_harmonic")
    return integral / (math.pi * A)


__all__ = ["equivalent_conicity_ls", "equivalent_conicity_harmonic"]

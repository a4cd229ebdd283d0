"""Hertz contact of wheel and rail (or wheel and roller): the contact ellipse.

Two identical elastic bodies (Young's modulus ``E``, Poisson ratio ``nu``)
pressed together by ``N`` touch on an ellipse whose semi-axes follow from the
curvature sums (model_spec.md 0.3)::

    A = (1/r_wheel + 1/R_roller)/2                  rolling direction
    B = (1/R_rail_crown + 1/R_wheel_transverse)/2   lateral (negative R for a concave wheel)

With ``k = (short semi-axis)/(long semi-axis)`` and ``e^2 = 1 - k^2`` the shape
solves::

    (larger of A, B)/(smaller of A, B) = ((1/k^2) E(e) - K(e)) / (K(e) - E(e))

(``K``, ``E`` complete elliptic integrals of the first and second kind), and
the size is::

    long = m*c,  short = n*c,  m^3 = 2 E(e)/(pi k^2),  n = k*m,
    c = (3 N (1 - nu^2) / (2 E (A + B)))^(1/3)

The long axis lies in the direction of the SMALLER curvature sum: ``a`` (rolling
direction) is the long one when ``A < B``. The classical coefficients ``m, n``
are tabulated against ``theta = arccos(|B - A|/(A + B))``; :func:`hertz_mn`
computes them from the same elliptic integrals instead of a table lookup.

References
----------
H. Hertz, "Ueber die Beruehrung fester elastischer Koerper", J. reine angew.
Math. 92 (1882) 156-171.

K. L. Johnson, Contact Mechanics, Cambridge University Press (1985), section 4.2.

V. K. Garg, R. V. Dukkipati, Dynamics of Railway Vehicle Systems (1984), ch. 5
(table of m, n against theta).
"""
from __future__ import annotations

import math
from typing import NamedTuple

from ._checks import bad, finite, positive

#: Young's modulus of wheel and rail steel [Pa] (model_spec.md 0.3).
E_STEEL = 2.1e11
#: Poisson's ratio of wheel and rail steel [-] for the Hertz solution (model_spec.md 0.3).
NU_STEEL = 0.28

_INF = math.inf


def _ratio_of_k(k: float) -> float:
    """Curvature-sum ratio (>= 1) that produces the ellipse axis ratio ``k`` in (0, 1)."""
    from scipy.special import ellipe, ellipk   # imported on use: a model that needs no ellipse loads no scipy
    m = 1.0 - k * k
    K = ellipk(m)
    E = ellipe(m)
    return (E / (k * k) - K) / (K - E)


def axis_ratio(curvature_ratio: float) -> float:
    """Ellipse axis ratio ``k = short/long`` in (0, 1] for a curvature-sum ratio ``>= 1``.

    Parameters
    ----------
    curvature_ratio : float
        ``max(A, B)/min(A, B)`` [-].

    References
    ----------
    Johnson (1985), eqs. (4.39)-(4.40).
    """
    R = float(curvature_ratio)
    if not (R >= 1.0) or R == _INF:
        raise bad("axis_ratio", "curvature_ratio", R, "1", "is not a finite number >= 1",
                  "pass max(A, B)/min(A, B) of the two curvature sums")
    if R - 1.0 < 1e-12:
        return 1.0
    # _ratio_of_k decreases from +inf (k -> 0) to 1 (k -> 1); bracket and solve.
    lo, hi = 1e-8, 1.0 - 1e-12
    if _ratio_of_k(lo) < R:
        raise bad("axis_ratio", "curvature_ratio", R, "1", "is too large (ellipse narrower than 1e-8)",
                  "check the radii: such a contact is a line contact, not Hertzian")
    if _ratio_of_k(hi) > R:
        return hi
    from scipy.optimize import brentq
    return brentq(lambda k: _ratio_of_k(k) - R, lo, hi, xtol=1e-15, rtol=1e-15, maxiter=200)


def _mn_of_k(k: float) -> tuple[float, float]:
    if k >= 1.0:
        return 1.0, 1.0
    from scipy.special import ellipe
    E = ellipe(1.0 - k * k)
    m = (2.0 * E / (math.pi * k * k)) ** (1.0 / 3.0)
    return m, k * m


def hertz_mn(theta_rad: float) -> tuple[float, float]:
    """Hertz's coefficients ``(m, n)`` at the auxiliary angle ``theta`` [rad].

    ``cos(theta) = |B - A|/(A + B)``; the long semi-axis is ``m*c`` and the
    short ``n*c`` (see the module docstring). Solved with complete elliptic
    integrals (``scipy.special.ellipk``, ``ellipe``).

    Parameters
    ----------
    theta_rad : float
        Angle in (0, pi/2] [rad]; ``pi/2`` is the circular contact (m = n = 1).

    Returns
    -------
    (m, n) : tuple of float

    References
    ----------
    Hertz (1882); Johnson (1985) section 4.2; Garg & Dukkipati (1984) ch. 5.
    """
    th = finite("hertz_mn", "theta_rad", theta_rad, "rad")
    if not (0.0 < th <= 0.5 * math.pi + 1e-12):
        raise bad("hertz_mn", "theta_rad", th, "rad", "is outside (0, pi/2]",
                  "pass theta = arccos(|B - A|/(A + B)) in rad")
    c = math.cos(min(th, 0.5 * math.pi))
    ratio = (1.0 + c) / (1.0 - c)
    return _mn_of_k(axis_ratio(ratio))


class HertzEllipse(NamedTuple):
    """Semi-axes ``a`` (rolling direction) and ``b`` (lateral) [m] of the contact ellipse."""

    a: float
    b: float


def hertz_ellipse(N: float, r_wheel: float, R_wheel_transverse: float = _INF, R_rail_crown: float = _INF,
                  R_roller: float = _INF, E: float = E_STEEL, nu: float = NU_STEEL) -> HertzEllipse:
    """Semi-axes of the Hertz contact ellipse of a wheel on a rail (or on a roller).

    Parameters
    ----------
    N : float
        Normal load [N], > 0.
    r_wheel : float
        Wheel rolling radius [m], > 0.
    R_wheel_transverse : float
        Transverse radius of the wheel profile at the contact [m]; ``inf`` for
        a cone, negative for a concave (hollow) profile.
    R_rail_crown : float
        Rail-head crown radius [m], > 0 (``inf`` for a flat head).
    R_roller : float
        Radius of a rig roller [m], > 0; ``inf`` on track.
    E : float
        Young's modulus of both bodies [Pa], > 0.
    nu : float
        Poisson's ratio of both bodies [-], in [0, 0.5).

    Returns
    -------
    HertzEllipse
        ``(a, b)`` [m]: ``a`` in the rolling direction, ``b`` lateral.

    Raises
    ------
    ModelError
        For NaN, a non-positive load or radius (other than a concave wheel),
        or curvatures that do not make a convex contact (``A + B <= 0`` or a
        lateral curvature sum ``B <= 0``).

    References
    ----------
    Hertz (1882); Johnson (1985) section 4.2; model_spec.md 0.3.
    """
    func = "hertz_ellipse"
    N = positive(func, "N", N, "N")
    r_wheel = positive(func, "r_wheel", r_wheel, "m")
    R_rail_crown = positive(func, "R_rail_crown", R_rail_crown, "m", allow_inf=True)
    R_roller = positive(func, "R_roller", R_roller, "m", allow_inf=True)
    E = positive(func, "E", E, "Pa")
    nu = finite(func, "nu", nu, "1")
    if not (0.0 <= nu < 0.5):
        raise bad(func, "nu", nu, "1", "is outside [0, 0.5)", "pass Poisson's ratio of steel (0.28)")
    try:
        Rwt = float(R_wheel_transverse)
    except (TypeError, ValueError):
        raise bad(func, "R_wheel_transverse", R_wheel_transverse, "m", "is not a number",
                  "pass a radius in m (inf for a cone, negative for a concave profile)") from None
    if Rwt != Rwt or Rwt == 0.0:
        raise bad(func, "R_wheel_transverse", Rwt, "m", "is NaN or zero",
                  "pass a radius in m (inf for a cone, negative for a concave profile)")
    A = 0.5 * (1.0 / r_wheel + 1.0 / R_roller)
    B = 0.5 * (1.0 / R_rail_crown + 1.0 / Rwt)
    if not (B > 0.0):
        raise bad(func, "R_wheel_transverse", Rwt, "m",
                  f"makes the lateral curvature sum B = {B!r} 1/m non-positive (conformal contact)",
                  "the hollow wheel radius must be larger in magnitude than the rail crown radius")
    c = (3.0 * N * (1.0 - nu * nu) / (2.0 * E * (A + B))) ** (1.0 / 3.0)
    if A < B:
        m, n = _mn_of_k(axis_ratio(B / A))
        return HertzEllipse(m * c, n * c)
    m, n = _mn_of_k(axis_ratio(A / B))
    return HertzEllipse(n * c, m * c)


def shear_modulus(E: float = E_STEEL, nu: float = NU_STEEL) -> float:
    """``G = E/(2(1 + nu))`` [Pa]."""
    E = positive("shear_modulus", "E", E, "Pa")
    nu = finite("shear_modulus", "nu", nu, "1")
    return E / (2.0 * (1.0 + nu))


__all__ = ["E_STEEL", "NU_STEEL", "axis_ratio", "hertz_mn", "HertzEllipse", "hertz_ellipse", "shear_modulus"]

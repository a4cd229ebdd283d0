"""Non-linear saturation of the linear (Kalker) creep forces.

Three laws behind one interface. Each takes the linear creep forces of one wheel
in contact-plane axes, the normal-force magnitude and the friction coefficient,
and returns the saturated forces and the reduction factor ``alpha``::

    law(Fx, Fy, Mz, N, mu, **ctx) -> (Fx_sat, Fy_sat, Mz_sat, alpha)

``Fx, Fy`` [N] are the linear longitudinal and lateral creep forces, ``Mz``
[N.m] the linear spin moment, ``N`` [N] the normal-force magnitude (>= 0) and
``mu`` [-] the friction coefficient. A wheel with ``N <= 0`` has lifted: it
carries no creep force and ``alpha = 0`` (the value, not an error, because
penalty contact can legitimately report zero or slightly negative load during
wheel lift).

* ``heuristic``: Johnson-Vermeulen cubic as used by Shen, Hedrick & Elkins
  (1983) and by Cheng et al. (2012), eqs. (9), (14), (15). Per wheel
  (:func:`saturate_heuristic`) or with one factor per wheelset at the mean
  ``beta`` of its two wheels (:func:`saturate_heuristic_pair`, Cheng's choice).
* ``polach``: Polach (1999), the closed-form Coulomb-limited law for the
  translational creep force (:func:`polach`).
* ``she``: Shen, Hedrick & Elkins (1983) as DTU's DYTSI applies it
  (:func:`shen_hedrick_elkins`): the same cubic on the resultant of the
  longitudinal and lateral forces (the lateral one with its spin part
  ``f12*xi_sp``), and no spin moment (DYTSI's ``WheelSetComponent::SHE``
  returns the two tangential forces only).

The per-wheel functions are plain ``math``/float code: they sit inside the
models' right-hand sides.

References
----------
Z. Y. Shen, J. K. Hedrick, J. A. Elkins, "A comparison of alternative creep
force models for rail vehicle dynamic analysis", Proc. 8th IAVSD Symposium,
Vehicle System Dynamics 12 (1983) 79-82.

C.-H. Cheng, C.-T. Chen, S.-C. Yang, "Derailment analysis of high-speed railway
vehicle bogies", Applied Mechanics and Materials 110-116 (2012) 186-195,
eqs. (9), (14), (15).

O. Polach, "A fast wheel-rail forces calculation computer code", Vehicle
System Dynamics 33 Suppl. (1999) 728-739.

D. Bigoni et al., DYTSI (DYnamics Train SImulation), DTU 2011-2014, LGPL-3,
``src/GeneralModel/WheelSetComponent.cpp``, ``WheelSetComponent::SHE``
(repository daniele-bigoni/dytsi, commit 303a111).
"""
from __future__ import annotations

import math
from enum import IntEnum
from typing import Callable, Protocol

from ..jit import kernel, python
from ._checks import bad

#: ``beta`` above which the heuristic law is fully saturated (Cheng eq. 14).
BETA_SATURATION = 3.0

_INF = math.inf
_isfinite = math.isfinite


# ---------------------------------------------------------------- the laws, once (plain float kernels)
@kernel(inline=True)
def heuristic_ratio(beta):
    """The heuristic law's ratio ``alpha(beta)``, no checks (see :func:`heuristic_alpha`)."""
    if beta <= BETA_SATURATION:
        return 1.0 - beta / 3.0 + beta * beta / 27.0
    return 1.0 / beta


@kernel(inline=True)
def heuristic_law(Fx, Fy, Mz, N, mu):
    """Heuristic saturation of one wheel, no checks (see :func:`saturate_heuristic`)."""
    if N <= 0.0:
        return 0.0, 0.0, 0.0, 0.0
    alpha = heuristic_ratio(math.sqrt(Fx * Fx + Fy * Fy) / (mu * N))
    return alpha * Fx, alpha * Fy, alpha * Mz, alpha


@kernel
def heuristic_pair_law(FxL, FyL, MzL, NL, FxR, FyR, MzR, NR, mu):
    """Wheelset-averaged heuristic saturation, no checks (see :func:`saturate_heuristic_pair`)."""
    liftL = NL <= 0.0
    liftR = NR <= 0.0
    if liftL and liftR:
        return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    if liftL:
        FxR, FyR, MzR, aR = heuristic_law(FxR, FyR, MzR, NR, mu)
        return 0.0, 0.0, 0.0, FxR, FyR, MzR, 0.0, aR
    if liftR:
        FxL, FyL, MzL, aL = heuristic_law(FxL, FyL, MzL, NL, mu)
        return FxL, FyL, MzL, 0.0, 0.0, 0.0, aL, 0.0
    a = heuristic_ratio(0.5 * (math.sqrt(FxL * FxL + FyL * FyL) / (mu * NL)
                               + math.sqrt(FxR * FxR + FyR * FyR) / (mu * NR)))
    return a * FxL, a * FyL, a * MzL, a * FxR, a * FyR, a * MzR, a, a


@kernel
def polach_alpha(beta):
    """Polach's ratio ``alpha(beta)``, no checks (see :func:`polach_ratio`)."""
    eps = 0.25 * math.pi * beta
    if eps < 1e-4:
        # series of (eps/(1+eps^2) + atan(eps))/(2 eps): 1 - (2/3) eps^2 + O(eps^4)
        return 1.0 - (2.0 / 3.0) * eps * eps
    return (eps / (1.0 + eps * eps) + math.atan(eps)) / (2.0 * eps)


@kernel
def polach_law(Fx, Fy, Mz, N, mu):
    """Polach saturation of one wheel, no checks (see :func:`polach`)."""
    if N <= 0.0:
        return 0.0, 0.0, 0.0, 0.0
    alpha = polach_alpha(math.sqrt(Fx * Fx + Fy * Fy) / (mu * N))
    return alpha * Fx, alpha * Fy, alpha * Mz, alpha


@kernel
def she_law(Fx, Fy, Mz, N, mu):
    """Shen-Hedrick-Elkins saturation of one wheel as DYTSI applies it, no checks (see
    :func:`shen_hedrick_elkins`): the spin moment is dropped."""
    if N <= 0.0:
        return 0.0, 0.0, 0.0, 0.0
    alpha = heuristic_ratio(math.sqrt(Fx * Fx + Fy * Fy) / (mu * N))
    return alpha * Fx, alpha * Fy, 0.0, alpha


class SaturationCode(IntEnum):
    """Code of a saturation law in a model's parameter record (field ``sat``)."""

    HEURISTIC = 0            #: :func:`saturate_heuristic` on each wheel
    HEURISTIC_WHEELSET = 1   #: :func:`saturate_heuristic_pair` (Cheng's wheelset average)
    POLACH = 2               #: :func:`polach` on each wheel
    LINEAR = 3               #: no saturation (alpha = 1)
    SHE = 4                  #: :func:`shen_hedrick_elkins` on each wheel (no spin moment)


@kernel(inline=True)
def saturate_wheelset(law, FxL, FyL, MzL, NL, FxR, FyR, MzR, NR, mu):
    """Both wheels of a wheelset saturated by the law with code ``law`` (:class:`SaturationCode`).

    Returns ``(FxL, FyL, MzL, FxR, FyR, MzR, alphaL, alphaR)``.
    """
    if law == SaturationCode.HEURISTIC:
        FxL, FyL, MzL, aL = heuristic_law(FxL, FyL, MzL, NL, mu)
        FxR, FyR, MzR, aR = heuristic_law(FxR, FyR, MzR, NR, mu)
        return FxL, FyL, MzL, FxR, FyR, MzR, aL, aR
    if law == SaturationCode.HEURISTIC_WHEELSET:
        return heuristic_pair_law(FxL, FyL, MzL, NL, FxR, FyR, MzR, NR, mu)
    if law == SaturationCode.POLACH:
        FxL, FyL, MzL, aL = polach_law(FxL, FyL, MzL, NL, mu)
        FxR, FyR, MzR, aR = polach_law(FxR, FyR, MzR, NR, mu)
        return FxL, FyL, MzL, FxR, FyR, MzR, aL, aR
    if law == SaturationCode.SHE:
        FxL, FyL, MzL, aL = she_law(FxL, FyL, MzL, NL, mu)
        FxR, FyR, MzR, aR = she_law(FxR, FyR, MzR, NR, mu)
        return FxL, FyL, MzL, FxR, FyR, MzR, aL, aR
    return FxL, FyL, MzL, FxR, FyR, MzR, 1.0, 1.0


_heuristic_ratio = python(heuristic_ratio)
_heuristic_law = python(heuristic_law)
_heuristic_pair_law = python(heuristic_pair_law)
_polach_alpha = python(polach_alpha)
_polach_law = python(polach_law)
_she_law = python(she_law)


def heuristic_alpha(beta: float) -> float:
    """Reduction factor of the heuristic saturation law (Cheng eq. 14).

    Parameters
    ----------
    beta : float
        Ratio of the linear tangential force magnitude to the Coulomb limit,
        ``sqrt(Fx^2 + Fy^2)/(mu*N)`` [-], ``>= 0``.

    Returns
    -------
    float
        ``alpha = 1 - beta/3 + beta^2/27`` for ``beta <= 3`` (that is
        ``(1/beta)(beta - beta^2/3 + beta^3/27)``, continued to 1 at 0) and
        ``1/beta`` above. ``alpha*beta = 1 - (1 - beta/3)^3 <= 1`` below 3, so
        the saturated force never exceeds ``mu*N``; ``alpha*beta`` is C1 at 3.

    References
    ----------
    Cheng et al. (2012), eq. (14); Shen, Hedrick & Elkins (1983).
    """
    if not (beta >= 0.0):  # also catches NaN
        raise bad("heuristic_alpha", "beta", beta, "1", "is negative or NaN; it must be >= 0",
                  "pass beta = |F_linear|/(mu*N) >= 0")
    return _heuristic_ratio(float(beta))


def _check_forces(func: str, Fx: float, Fy: float, Mz: float, N: float, mu: float) -> None:
    s = Fx + Fy + Mz + N
    if s - s != 0.0 or not (mu > 0.0) or mu == _INF:   # x - x is 0.0 for every finite x, NaN otherwise
        _diagnose(func, Fx, Fy, Mz, N, mu)


def _diagnose(func: str, Fx: float, Fy: float, Mz: float, N: float, mu: float) -> None:
    if not (_isfinite(Fx) and _isfinite(Fy) and _isfinite(Mz)):
        for name, v, u in (("Fx", Fx, "N"), ("Fy", Fy, "N"), ("Mz", Mz, "N.m")):
            if not _isfinite(v):
                raise bad(func, name, v, u, "is not a finite number",
                          "check the creepages (V > 0?) and the creep coefficients")
    if not _isfinite(N):
        raise bad(func, "N", N, "N", "is not a finite number", "pass the wheel's normal-force magnitude in N")
    if not (mu > 0.0) or mu == _INF:
        raise bad(func, "mu", mu, "1", "is not a finite friction coefficient > 0",
                  "pass mu > 0 (use a large finite mu for the linear limit)")


def saturate_heuristic(Fx: float, Fy: float, Mz: float, N: float, mu: float,
                       **ctx: object) -> tuple[float, float, float, float]:
    """Heuristic saturation of one wheel's linear creep forces (Cheng eqs. 9, 14, 15).

    Parameters
    ----------
    Fx, Fy : float
        Linear longitudinal and lateral creep forces [N] (contact-plane axes).
    Mz : float
        Linear spin moment [N.m].
    N : float
        Normal-force magnitude [N]; ``N <= 0`` means the wheel has lifted.
    mu : float
        Friction coefficient [-], ``> 0``.
    **ctx
        Ignored; accepted so that every law has the same signature.

    Returns
    -------
    (Fx, Fy, Mz, alpha) : tuple of float
        Saturated forces [N, N, N.m] and the factor ``alpha`` [-] that scaled
        all three; ``(0, 0, 0, 0)`` for a lifted wheel.

    Raises
    ------
    ModelError
        For a NaN or infinite force, a NaN normal force, or ``mu <= 0``.

    References
    ----------
    Cheng et al. (2012), eqs. (9a-c), (14), (15); Shen, Hedrick & Elkins (1983).
    """
    _check_forces("saturate_heuristic", Fx, Fy, Mz, N, mu)
    return _heuristic_law(Fx, Fy, Mz, N, mu)


def saturate_heuristic_pair(FxL: float, FyL: float, MzL: float, NL: float,
                            FxR: float, FyR: float, MzR: float, NR: float, mu: float
                            ) -> tuple[float, float, float, float, float, float, float, float]:
    """Wheelset-averaged heuristic saturation (Cheng's choice, model_spec.md 0.4).

    Both wheels are scaled by ``alpha(beta_i)`` with ``beta_i = (beta_L + beta_R)/2``.
    A lifted wheel (``N <= 0``) carries no force and gets ``alpha = 0``; the
    other wheel is then saturated on its own ``beta`` (an average with a wheel
    that has no Coulomb limit is undefined).

    Parameters
    ----------
    FxL, FyL, MzL, NL : float
        Left wheel: linear creep forces [N], spin moment [N.m], normal force [N].
    FxR, FyR, MzR, NR : float
        Right wheel, likewise.
    mu : float
        Friction coefficient [-], ``> 0``.

    Returns
    -------
    (FxL, FyL, MzL, FxR, FyR, MzR, alphaL, alphaR) : tuple of float
        Saturated forces and moments and the factors applied to each wheel
        (equal unless a wheel has lifted).

    Notes
    -----
    Under load transfer the wheel with the larger ``beta`` can exceed
    ``mu*N`` with this variant; that is why the per-wheel law is the default
    of the models (model_spec.md 0.4).

    References
    ----------
    Cheng et al. (2012), eqs. (14), (15); Lee & Cheng, J. Vib. Acoust. 127 (2005) 324.
    """
    _check_forces("saturate_heuristic_pair", FxL, FyL, MzL, NL, mu)
    _check_forces("saturate_heuristic_pair", FxR, FyR, MzR, NR, mu)
    return _heuristic_pair_law(FxL, FyL, MzL, NL, FxR, FyR, MzR, NR, mu)


def polach_ratio(beta: float) -> float:
    """Polach's (1999) ratio of the saturated to the linear force, as a function of ``beta``.

    With the gradient of tangential stress ``eps`` of Polach (1999) written
    through the linear (Kalker) force, ``eps = (pi/4)*beta``, the law
    ``F = (2 mu N/pi) (eps/(1 + eps^2) + arctan(eps))`` becomes
    ``F = alpha*F_linear`` with ``alpha = (2/(pi*beta)) (eps/(1+eps^2) + arctan eps)``.

    Parameters
    ----------
    beta : float
        ``|F_linear|/(mu*N)`` [-], ``>= 0``.

    Returns
    -------
    float
        ``alpha`` in (0, 1]; 1 at ``beta = 0``; ``alpha*beta < 1`` for every beta.

    References
    ----------
    O. Polach, Vehicle System Dynamics 33 Suppl. (1999) 728-739, eqs. (9)-(13).
    """
    if not (beta >= 0.0):
        raise bad("polach_ratio", "beta", beta, "1", "is negative or NaN; it must be >= 0",
                  "pass beta = |F_linear|/(mu*N) >= 0")
    return _polach_alpha(beta)


def polach(Fx: float, Fy: float, Mz: float, N: float, mu: float,
           **ctx: object) -> tuple[float, float, float, float]:
    """Polach (1999) saturation of one wheel's linear creep forces.

    The tangential force keeps the direction of the linear force and its
    magnitude follows Polach's closed form (see :func:`polach_ratio`); the spin
    moment is scaled by the same factor. Arguments, result and errors as
    :func:`saturate_heuristic` (forces in N, moment in N.m, ``N <= 0`` a lifted wheel).

    Notes
    -----
    Polach writes the combined creepage with the Kalker coefficients,
    ``c_jj = sqrt((C11 xi_x/xi)^2 + (C22 xi_y/xi)^2)``, so that
    ``G*a*b*c_jj*xi = |F_linear|`` when the spin is zero; this function takes
    that identity as its definition of ``eps``. Polach's separate lateral spin
    force term (``F_yS``, his eqs. 16-19) needs the creepages and the ellipse
    themselves, which this interface does not carry: spin enters through the
    linear lateral force ``f12*xi_sp`` instead, exactly as in the heuristic law.
    The 2005 extension with reduction factors ``k_A, k_S`` is not included.

    References
    ----------
    O. Polach, "A fast wheel-rail forces calculation computer code", Vehicle
    System Dynamics 33 Suppl. (1999) 728-739.
    """
    _check_forces("polach", Fx, Fy, Mz, N, mu)
    return _polach_law(Fx, Fy, Mz, N, mu)


def shen_hedrick_elkins(Fx: float, Fy: float, Mz: float, N: float, mu: float,
                        **ctx: object) -> tuple[float, float, float, float]:
    """Shen-Hedrick-Elkins (1983) saturation of one wheel, as DTU's DYTSI applies it.

    The resultant ``F = sqrt(Fx^2 + Fy^2)`` of the linear (Kalker) forces is saturated by the cubic of
    Johnson and Vermeulen, ``F_sat = mu N (beta - beta^2/3 + beta^3/27)`` with ``beta = F/(mu N)`` for
    ``beta < 3`` and ``mu N`` above, and both forces keep their direction (``alpha = F_sat/F``). The
    spin creepage acts through the lateral force (``Fy`` holds ``-f12*xi_sp``); the spin moment is not
    carried: ``Mz`` is returned 0 whatever its linear value, as in DYTSI, whose creep-force routine
    returns the two tangential forces only. Arguments, result and errors as :func:`saturate_heuristic`
    (forces in N, moment in N.m, ``N <= 0`` a lifted wheel).

    Notes
    -----
    The forces are those of :func:`saturate_heuristic` (one cubic, Cheng's eq. 14 is this law); the
    law differs from it only in the spin moment, which matters where ``f22`` or ``f12`` are large
    (a wide contact patch) and is what a car modelled in DYTSI was run with.

    References
    ----------
    Z. Y. Shen, J. K. Hedrick, J. A. Elkins, Vehicle System Dynamics 12 (1983) 79-82; DYTSI,
    ``src/GeneralModel/WheelSetComponent.cpp``, ``WheelSetComponent::SHE`` (daniele-bigoni/dytsi).
    """
    _check_forces("shen_hedrick_elkins", Fx, Fy, Mz, N, mu)
    return _she_law(Fx, Fy, Mz, N, mu)


def linear(Fx: float, Fy: float, Mz: float, N: float, mu: float,
           **ctx: object) -> tuple[float, float, float, float]:
    """No saturation: the linear forces unchanged, ``alpha = 1`` (the Kalker limit, checked inputs)."""
    _check_forces("linear", Fx, Fy, Mz, N, mu)
    return Fx, Fy, Mz, 1.0


class SaturationLaw(Protocol):
    """The common interface: ``law(Fx, Fy, Mz, N, mu, **ctx) -> (Fx, Fy, Mz, alpha)``."""

    def __call__(self, Fx: float, Fy: float, Mz: float, N: float, mu: float,
                 **ctx: object) -> tuple[float, float, float, float]: ...


#: The per-wheel saturation laws by name. (Read-only by convention; use
#: :func:`get_saturation_law` to look one up with a helpful error.)
SATURATION_LAWS: dict[str, Callable[..., tuple[float, float, float, float]]] = {
    "heuristic": saturate_heuristic,
    "polach": polach,
    "she": shen_hedrick_elkins,
    "linear": linear,
}
# the code of each law's kernel in saturate_wheelset, which the models' compiled right-hand sides call
saturate_heuristic.kernel_code = SaturationCode.HEURISTIC   # type: ignore[attr-defined]
polach.kernel_code = SaturationCode.POLACH                  # type: ignore[attr-defined]
linear.kernel_code = SaturationCode.LINEAR                  # type: ignore[attr-defined]
shen_hedrick_elkins.kernel_code = SaturationCode.SHE        # type: ignore[attr-defined]


#: Kernel code (:class:`SaturationCode`) of each law by name: the per-wheel laws of
#: :data:`SATURATION_LAWS`, the wheelset-averaged heuristic and ``linear``. Models map their
#: ``saturation`` option to these names and carry the code into their compiled right-hand side.
SATURATION_CODES: dict[str, SaturationCode] = {
    **{name: law.kernel_code for name, law in SATURATION_LAWS.items()},   # type: ignore[attr-defined]
    "heuristic_wheelset": SaturationCode.HEURISTIC_WHEELSET,
}


def saturation_code(name: str) -> SaturationCode:
    """The kernel code of the saturation law called ``name`` (a key of :data:`SATURATION_CODES`).

    Raises
    ------
    ModelError
        For an unknown name; the message lists the valid ones.
    """
    return _law("saturation_code", SATURATION_CODES, name)


def get_saturation_law(name: str) -> Callable[..., tuple[float, float, float, float]]:
    """The per-wheel saturation law called ``name``.

    Raises
    ------
    ModelError
        For an unknown name; the message lists the valid ones.
    """
    return _law("get_saturation_law", SATURATION_LAWS, name)


def _law(func: str, table: dict, name: str):
    try:
        return table[name]
    except (KeyError, TypeError):
        raise bad(func, "name", name, "", "is not a saturation law",
                  f"choose one of {', '.join(repr(k) for k in table)}") from None


__all__ = ["BETA_SATURATION", "heuristic_alpha", "saturate_heuristic", "saturate_heuristic_pair",
           "polach_ratio", "polach", "linear", "SaturationLaw", "SATURATION_LAWS", "get_saturation_law",
           "SaturationCode", "SATURATION_CODES", "saturation_code", "saturate_wheelset",
           "heuristic_law", "heuristic_pair_law", "polach_law", "polach_alpha", "shen_hedrick_elkins", "she_law"]

"""Wheel-rail contact geometry as functions of the wheelset's lateral shift.

Every geometry object answers, for a lateral shift ``y`` [m] of the wheelset
relative to the track (``y > 0`` towards the LEFT rail, model_spec.md 0.1):

* ``contact(y) -> (r_L, r_R, delta_L, delta_R)``: rolling radii [m] of the
  left and right wheel and their contact angles [rad]. The contact angle is
  the inclination of the contact plane to the axle, positive when the normal
  on the wheel points towards the track centre (both wheels have positive
  angles at ``y = 0`` on coned wheels);
* ``roll(y) -> phi``: kinematic wheelset roll [rad] (left side up positive);
* ``flange_force(y) -> F``: an extra lateral force [N] on the wheelset from a
  flange spring (G1 only; 0 for the others).

Classes (model_spec.md 0.5):

* :class:`ConeKnifeEdge` (G0): cones on knife-edge rails.
* :class:`ConeFlangeSpring` (G1): G0 plus a dead-band flange spring, with an
  optional smoothed kink.
* :class:`PiecewiseProfile` (G2): tread, steep flange root and flange,
  standing in for the P8/BS110A tables of Anyakwo et al.
* :class:`TabulatedProfile`: general wheel and rail profiles given as point
  tables; the contact point is found by a search (G0 and G2 are special cases).

``contact``, ``roll`` and ``flange_force`` of G0/G1/G2 are plain float code
for use inside right-hand sides.

References
----------
V. K. Garg, R. V. Dukkipati, Dynamics of Railway Vehicle Systems, Academic
Press (1984), ch. 4 (wheel-rail geometry).

A. Anyakwo, C. Pislaru, A. Ball, F. Gu, "Dynamic simulation of a roller rig",
Proc. CEARC'12, Univ. Huddersfield (2012) 51-56, section 3 and eq. (7).
"""
from __future__ import annotations

import math
from typing import Protocol

from ._checks import bad, finite, nonnegative, positive

_isfinite = math.isfinite


def _check_y(cls: str, y: float) -> None:
    if not _isfinite(y):
        raise bad(f"{cls}.contact", "y", y, "m", "is not a finite number",
                  "pass the wheelset's lateral shift in m (a NaN usually means the integration diverged)")


class ContactGeometry(Protocol):
    """What every geometry provides."""

    a_half: float

    def contact(self, y: float) -> tuple[float, float, float, float]: ...

    def roll(self, y: float) -> float: ...

    def flange_force(self, y: float) -> float: ...


class ConeKnifeEdge:
    """G0: coned wheels on knife-edge rails (Cheng's geometry; Anyakwo eq. 7).

    ``r_L = r0 + lam*y``, ``r_R = r0 - lam*y``, ``delta_L = delta_R = lam``
    (first order in the cone angle, as model_spec.md 0.5 writes it).

    Parameters
    ----------
    r0 : float
        Nominal rolling radius [m], > 0.
    lam : float
        Conicity (cone angle of the tread) [rad], >= 0.
    a_half : float
        Half the lateral distance between the two contact points [m], > 0.

    References
    ----------
    Anyakwo et al. (2012), eq. (7); model_spec.md 0.5 (G0).
    """

    __slots__ = ("r0", "lam", "a_half")

    def __init__(self, r0: float, lam: float, a_half: float):
        cls = type(self).__name__
        self.r0 = positive(cls, "r0", r0, "m")
        self.lam = nonnegative(cls, "lam", lam, "rad")
        self.a_half = positive(cls, "a_half", a_half, "m")
        if self.lam >= 1.0:
            raise bad(cls, "lam", lam, "rad", "is >= 1; a tread cone is a few hundredths",
                      "pass the cone angle in rad (e.g. 0.05)")

    def contact(self, y: float) -> tuple[float, float, float, float]:
        """Rolling radii [m] and contact angles [rad] ``(r_L, r_R, delta_L, delta_R)`` at shift ``y`` [m]."""
        if not _isfinite(y):
            _check_y(type(self).__name__, y)
        d = self.lam * y
        return self.r0 + d, self.r0 - d, self.lam, self.lam

    def roll(self, y: float) -> float:
        """Kinematic roll ``(r_L - r_R)/(2*a_half) = lam*y/a_half`` [rad]."""
        if not _isfinite(y):
            _check_y(type(self).__name__, y)
        return self.lam * y / self.a_half

    def flange_force(self, y: float) -> float:
        """No flange: 0 N."""
        return 0.0

    def __repr__(self) -> str:
        return f"{type(self).__name__}(r0={self.r0!r}, lam={self.lam!r}, a_half={self.a_half!r})"


class ConeFlangeSpring(ConeKnifeEdge):
    """G1: G0 tread geometry plus a lateral flange spring with dead band ``d_f``.

    Exact form (``eps = 0``)::

        F_fl(y) = -k_f*(y - d_f)  for y >  d_f,   -k_f*(y + d_f)  for y < -d_f,   0 otherwise

    Smoothed form (``eps > 0``), odd and C-infinity in ``y``::

        F_fl(y) = -k_f*(s(y - d_f) - s(-y - d_f)),   s(u) = (u + sqrt(u^2 + eps^2))/2

    which tends to the exact form as ``eps -> 0`` and differs from it by at
    most ``k_f*eps/2`` (at ``|y| = d_f``). (model_spec.md suggests
    ``s(|y| - d_f)*sign(y)``, which has a small jump of ``k_f*eps^2/(2 d_f)``
    at ``y = 0``; the difference of two ramps has none.)

    Parameters
    ----------
    r0, lam, a_half : float
        As :class:`ConeKnifeEdge`.
    d_f : float
        Flange clearance [m], > 0.
    k_f : float
        Flange contact stiffness [N/m], >= 0.
    eps : float
        Smoothing length [m], >= 0; 0 gives the exact kink.

    References
    ----------
    model_spec.md 0.5 (G1); N. K. Cooperrider, "The hunting behavior of
    conventional railway trucks", J. Eng. Ind. 94 (1972) 752-762 (flange spring).
    """

    __slots__ = ("d_f", "k_f", "eps")

    def __init__(self, r0: float, lam: float, a_half: float, d_f: float, k_f: float, eps: float = 0.0):
        super().__init__(r0, lam, a_half)
        cls = type(self).__name__
        self.d_f = positive(cls, "d_f", d_f, "m")
        self.k_f = nonnegative(cls, "k_f", k_f, "N/m")
        self.eps = nonnegative(cls, "eps", eps, "m")

    def flange_force(self, y: float) -> float:
        """Lateral flange force on the wheelset [N] at shift ``y`` [m] (towards the track centre)."""
        if not _isfinite(y):
            _check_y(type(self).__name__, y)
        d = self.d_f
        e = self.eps
        if e == 0.0:
            if y > d:
                return -self.k_f * (y - d)
            if y < -d:
                return -self.k_f * (y + d)
            return 0.0
        u1 = y - d
        u2 = -y - d
        e2 = e * e
        return -0.5 * self.k_f * (u1 + math.sqrt(u1 * u1 + e2) - u2 - math.sqrt(u2 * u2 + e2))

    def in_flange_contact(self, y: float) -> bool:
        """True when ``|y|`` exceeds the clearance ``d_f``."""
        return abs(y) > self.d_f

    def __repr__(self) -> str:
        return (f"{type(self).__name__}(r0={self.r0!r}, lam={self.lam!r}, a_half={self.a_half!r}, "
                f"d_f={self.d_f!r}, k_f={self.k_f!r}, eps={self.eps!r})")


class PiecewiseProfile:
    """G2: piecewise-linear profile functions (tread, flange root, flange).

    For the wheel considered, with ``u`` its lateral displacement towards its
    own flange (``u = +y`` left, ``u = -y`` right)::

        u <= d1          r - r0 = lam_e*u                                   delta = lam_e
        d1 < u <= d2     r - r0 = lam_e*u + lam_r*(u - d1)                  delta = atan(lam_e + lam_r)
        u > d2           r - r0 = lam_e*d2 + lam_r*(d2 - d1) + tan(delta_f)*(u - d2)   delta = delta_f

    ``r`` is continuous; ``delta`` jumps at ``d1`` and at ``d2`` (the contact
    jump to the flange). There is no flange spring: the flange reaction comes
    from the normal force acting at the steep contact angle.

    Parameters
    ----------
    r0 : float
        Nominal rolling radius [m].
    lam_e : float
        Tread conicity [rad].
    a_half : float
        Half the contact-point spacing [m].
    d1 : float
        Shift at which the flange root is reached [m] (5.5 mm, Anyakwo section 3).
    d2 : float
        Shift at which the contact jumps to the flange [m] (7 mm), > d1.
    lam_r : float
        Slope added at the flange root [-] (1.0-1.5).
    delta_f : float
        Flange contact angle [rad] (69 deg = 1.204 rad), in (0, pi/2).

    References
    ----------
    Anyakwo et al. (2012), section 3; model_spec.md 0.5 (G2) and A-10.
    """

    __slots__ = ("r0", "lam_e", "a_half", "d1", "d2", "lam_r", "delta_f",
                 "_tan_f", "_r_d2", "_delta_root")

    def __init__(self, r0: float, lam_e: float, a_half: float, d1: float, d2: float,
                 lam_r: float, delta_f: float):
        cls = type(self).__name__
        self.r0 = positive(cls, "r0", r0, "m")
        self.lam_e = nonnegative(cls, "lam_e", lam_e, "rad")
        self.a_half = positive(cls, "a_half", a_half, "m")
        self.d1 = positive(cls, "d1", d1, "m")
        self.d2 = positive(cls, "d2", d2, "m")
        self.lam_r = nonnegative(cls, "lam_r", lam_r, "1")
        self.delta_f = positive(cls, "delta_f", delta_f, "rad")
        if self.d2 <= self.d1:
            raise bad(cls, "d2", d2, "m", f"is not larger than d1 = {self.d1!r} m",
                      "the contact jump to the flange (d2) must come after the flange-root onset (d1)")
        if self.delta_f >= 0.5 * math.pi:
            raise bad(cls, "delta_f", delta_f, "rad", "is >= pi/2",
                      "pass the flange angle in rad (69 deg = 1.204 rad; not 2.3 rad, model_spec.md A-10)")
        self._tan_f = math.tan(self.delta_f)
        self._r_d2 = self.lam_e * self.d2 + self.lam_r * (self.d2 - self.d1)
        self._delta_root = math.atan(self.lam_e + self.lam_r)

    def wheel(self, u: float) -> tuple[float, float]:
        """``(r - r0, delta)`` [m, rad] of one wheel displaced by ``u`` [m] towards its flange."""
        if u <= self.d1:
            return self.lam_e * u, self.lam_e
        if u <= self.d2:
            return self.lam_e * u + self.lam_r * (u - self.d1), self._delta_root
        return self._r_d2 + self._tan_f * (u - self.d2), self.delta_f

    def contact(self, y: float) -> tuple[float, float, float, float]:
        """Rolling radii [m] and contact angles [rad] ``(r_L, r_R, delta_L, delta_R)`` at shift ``y`` [m]."""
        if not _isfinite(y):
            _check_y(type(self).__name__, y)
        dL, deL = self.wheel(y)
        dR, deR = self.wheel(-y)
        return self.r0 + dL, self.r0 + dR, deL, deR

    def roll(self, y: float) -> float:
        """Kinematic roll ``(r_L - r_R)/(2*a_half)`` [rad]."""
        if not _isfinite(y):
            _check_y(type(self).__name__, y)
        return (self.wheel(y)[0] - self.wheel(-y)[0]) / (2.0 * self.a_half)

    def flange_force(self, y: float) -> float:
        """No flange spring in G2: 0 N (the flange acts through the contact angle)."""
        return 0.0

    def __repr__(self) -> str:
        return (f"{type(self).__name__}(r0={self.r0!r}, lam_e={self.lam_e!r}, a_half={self.a_half!r}, "
                f"d1={self.d1!r}, d2={self.d2!r}, lam_r={self.lam_r!r}, delta_f={self.delta_f!r})")


def delta_r_function(geometry: ContactGeometry):
    """The rolling-radius difference ``y -> r_L(y) - r_R(y)`` [m] of a geometry."""
    def delta_r(y: float) -> float:
        rL, rR, _, _ = geometry.contact(y)
        return rL - rR
    return delta_r

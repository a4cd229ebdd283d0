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

The arithmetic of G0/G1/G2 is written once, in the kernels at the end of the
class definitions (:func:`cone_contact`, :func:`piecewise_wheel`,
:func:`flange_spring_force`, :func:`wheelset_geometry`, :func:`flange_force_of`, and their forms
:func:`wheelset_geometry_lr`, :func:`flange_force_lr` with one shift per rail for track irregularity, and :func:`table_wheel`,
:func:`wheelset_rise_lr` for a tabulated geometry),
which the models' right-hand sides call (compiled by :mod:`railfmu.jit`) and the
checking methods of the classes call as plain Python. ``kernel_fields()`` of a
geometry gives the values a model copies into its parameter record.

References
----------
V. K. Garg, R. V. Dukkipati, Dynamics of Railway Vehicle Systems, Academic
Press (1984), ch. 4 (wheel-rail geometry).

A. Anyakwo, C. Pislaru, A. Ball, F. Gu, "Dynamic simulation of a roller rig",
Proc. CEARC'12, Univ. Huddersfield (2012) 51-56, section 3 and eq. (7).
"""
from __future__ import annotations

import bisect
import math
from enum import IntEnum
from typing import Protocol

from ..jit import kernel, python
from ._checks import bad, nonnegative, positive

_isfinite = math.isfinite


def _check_y(cls: str, y: float) -> None:
    if not _isfinite(y):
        raise bad(f"{cls}.contact", "y", y, "m", "is not a finite number",
                  "pass the wheelset's lateral shift in m (a NaN usually means the integration diverged)")


class GeometryKind(IntEnum):
    """Code of a geometry in a parameter record (field ``geo``)."""

    CONE = 0             #: G0, :class:`ConeKnifeEdge`
    FLANGE_SPRING = 1    #: G1, :class:`ConeFlangeSpring`
    PIECEWISE = 2        #: G2, :class:`PiecewiseProfile`
    TABLE = 3            #: a wheel table: :class:`TabulatedProfile`, or the rigid-wheelset S1002/60E1 table
                         #: (:class:`~railfmu.contact.contact_table.WheelsetTable`)


#: Room for the points of a wheel table in a parameter record (:func:`table_wheel`).
NTAB = 1024


#: Fields a parameter record carries for :func:`wheelset_geometry` and :func:`flange_force_of` (SI):
#: kind, nominal radius, tread conicity, flange clearance, flange stiffness and smoothing, the G2
#: profile (root onset, flange jump, root slope, flange angle) and three values derived from it,
#: and the wheel table of :func:`table_wheel` (its length, first shift and step, and against the
#: shift the rolling-radius rise, the contact angle and the axle-end rise).
GEOMETRY_FIELDS: tuple[tuple[str, object], ...] = (
    ("geo", int), ("r0", float), ("lam", float), ("d_f", float), ("k_f", float), ("eps_f", float),
    ("d1", float), ("d2", float), ("lam_r", float), ("delta_f", float), ("tan_f", float), ("r_d2", float),
    ("delta_root", float), ("tab_n", int), ("tab_lo", float), ("tab_step", float), ("tab_dr", (float, NTAB)),
    ("tab_delta", (float, NTAB)), ("tab_rise", (float, NTAB)))
#: The table fields of a geometry without a wheel table.
NO_TABLE: dict[str, object] = dict(tab_n=0, tab_lo=0.0, tab_step=0.0, tab_dr=(), tab_delta=(), tab_rise=())


def table_fields(r0: float, lo: float, step: float, dr, delta, rise) -> dict[str, object]:
    """The :data:`GEOMETRY_FIELDS` values of a wheel table (kind TABLE): radius ``r0`` [m], first shift
    ``lo`` and step ``step`` [m], and against the shift the rolling-radius rise ``dr`` [m], the contact
    angle ``delta`` [rad] and the axle-end rise ``rise`` [m] (:func:`table_wheel`); the closed-form
    fields are 0."""
    return dict(geo=GeometryKind.TABLE, r0=r0, lam=0.0, d_f=0.0, k_f=0.0, eps_f=0.0, d1=0.0, d2=0.0, lam_r=0.0,
                delta_f=0.0, tan_f=0.0, r_d2=0.0, delta_root=0.0, tab_n=len(dr), tab_lo=lo, tab_step=step,
                tab_dr=tuple(dr), tab_delta=tuple(delta), tab_rise=tuple(rise))


@kernel
def cone_contact(r0, lam, y):
    """G0/G1 ``(r_L, r_R, delta_L, delta_R)`` [m, m, rad, rad] at shift ``y`` [m] (no checks)."""
    d = lam * y
    return r0 + d, r0 - d, lam, lam


@kernel
def piecewise_wheel(u, lam_e, d1, d2, lam_r, tan_f, r_d2, delta_root, delta_f):
    """G2 ``(r - r0, delta)`` of one wheel displaced by ``u`` [m] towards its flange (no checks)."""
    if u <= d1:
        return lam_e * u, lam_e
    if u <= d2:
        return lam_e * u + lam_r * (u - d1), delta_root
    return r_d2 + tan_f * (u - d2), delta_f


@kernel(inline=True)
def flange_spring_force_lr(yL, yR, d_f, k_f, eps):
    """G1 lateral flange force [N] with the left wheel shifted by ``yL`` towards its rail and the right
    wheel by ``yR`` (each the wheelset's shift relative to that rail, + to the left) [m]; the two differ
    when the gauge differs from nominal. Exact kink for ``eps = 0``; no checks."""
    if eps == 0.0:
        if yL > d_f:
            return -k_f * (yL - d_f)
        if yR < -d_f:
            return -k_f * (yR + d_f)
        return 0.0
    u1 = yL - d_f
    u2 = -yR - d_f
    e2 = eps * eps
    return -0.5 * k_f * (u1 + math.sqrt(u1 * u1 + e2) - u2 - math.sqrt(u2 * u2 + e2))


@kernel
def flange_spring_force(y, d_f, k_f, eps):
    """G1 lateral flange force [N] at shift ``y`` [m] (exact kink for ``eps = 0``; no checks)."""
    return flange_spring_force_lr(y, y, d_f, k_f, eps)


@kernel
def g2_wheel(g, u):
    """:func:`piecewise_wheel` with the profile read from record ``g`` (:data:`GEOMETRY_FIELDS`)."""
    return piecewise_wheel(u, g.lam, g.d1, g.d2, g.lam_r, g.tan_f, g.r_d2, g.delta_root, g.delta_f)


@kernel
def table_wheel(g, d):
    """``(r - r0, delta, h)`` of one wheel displaced by ``d`` [m] towards its flange, read from the wheel
    table of record ``g`` (:data:`GEOMETRY_FIELDS`): the rolling-radius rise [m], the contact angle
    [rad] and the rise of the axle end [m] (``r - r0`` plus the height of the contact on the rail).

    Linear between the table's points. Outside the table the two rises continue along the end
    segment and the angle keeps its end value (no checks; the models' state limits bound ``d``).
    """
    x = (d - g.tab_lo) / g.tab_step
    last = g.tab_n - 1
    if x >= last:
        i = last - 1
    elif x >= 0.0:
        i = int(x)
    else:           # before the table, or a NaN shift (which then gives NaN, as on the other geometries)
        i = 0
    t = x - i
    tc = 0.0 if t < 0.0 else (1.0 if t > 1.0 else t)
    dr0, h0, de0 = g.tab_dr[i], g.tab_rise[i], g.tab_delta[i]
    return (dr0 + t * (g.tab_dr[i + 1] - dr0), de0 + tc * (g.tab_delta[i + 1] - de0),
            h0 + t * (g.tab_rise[i + 1] - h0))


@kernel
def wheelset_rise_lr(g, yL, yR):
    """Rise [m] of the left and the right axle end of a wheelset at the per-rail shifts ``yL``, ``yR``
    of :func:`wheelset_geometry_lr`: on the table geometry the wheels' heights over profiled rails, on
    the others (knife-edge rails) ``r - r0``."""
    if g.geo == GeometryKind.TABLE:
        return table_wheel(g, yL)[2], table_wheel(g, -yR)[2]
    rL, rR, _, _ = wheelset_geometry_lr(g, yL, yR)
    return rL - g.r0, rR - g.r0


@kernel(inline=True)
def wheelset_geometry_lr(g, yL, yR):
    """``(r_L, r_R, delta_L, delta_R)`` of the geometry in record ``g`` with the wheelset shifted by
    ``yL`` [m] relative to the left rail and by ``yR`` relative to the right rail (+ to the left).

    ``yL = y - y_track - g/2`` and ``yR = y - y_track + g/2`` for a wheelset at ``y`` on a track of
    alignment ``y_track`` and gauge widening ``g`` (each rail moves out by ``g/2``); on nominal track
    both are ``y`` and this is :func:`wheelset_geometry`.
    """
    if g.geo == GeometryKind.PIECEWISE:
        dL, deL = g2_wheel(g, yL)
        dR, deR = g2_wheel(g, -yR)
        return g.r0 + dL, g.r0 + dR, deL, deR
    if g.geo == GeometryKind.TABLE:
        dL, deL, _ = table_wheel(g, yL)
        dR, deR, _ = table_wheel(g, -yR)
        return g.r0 + dL, g.r0 + dR, deL, deR
    lam = g.lam
    return g.r0 + lam * yL, g.r0 - lam * yR, lam, lam


@kernel
def wheelset_geometry(g, y):
    """``(r_L, r_R, delta_L, delta_R)`` of the geometry in record ``g`` at shift ``y`` [m]."""
    return wheelset_geometry_lr(g, y, y)


@kernel
def flange_force_of(g, y):
    """Flange-spring force [N] of the geometry in record ``g`` at shift ``y`` (0 unless G1)."""
    return flange_force_lr(g, y, y)


@kernel(inline=True)
def flange_force_lr(g, yL, yR):
    """Flange-spring force [N] of the geometry in record ``g`` with the per-rail shifts ``yL``, ``yR``
    of :func:`wheelset_geometry_lr` (0 unless G1)."""
    if g.geo != GeometryKind.FLANGE_SPRING:
        return 0.0
    return flange_spring_force_lr(yL, yR, g.d_f, g.k_f, g.eps_f)


_cone_contact = python(cone_contact)
_piecewise_wheel = python(piecewise_wheel)
_flange_spring_force = python(flange_spring_force)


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
        return _cone_contact(self.r0, self.lam, y)

    def kernel_fields(self) -> dict[str, float]:
        """The :data:`GEOMETRY_FIELDS` values of this geometry (SI), for a model's parameter record."""
        return dict(geo=GeometryKind.CONE, r0=self.r0, lam=self.lam, d_f=0.0, k_f=0.0, eps_f=0.0,
                    d1=0.0, d2=0.0, lam_r=0.0, delta_f=0.0, tan_f=0.0, r_d2=0.0, delta_root=0.0, **NO_TABLE)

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
        return _flange_spring_force(y, self.d_f, self.k_f, self.eps)

    def kernel_fields(self) -> dict[str, float]:
        """The :data:`GEOMETRY_FIELDS` values of this geometry (SI), for a model's parameter record."""
        return dict(super().kernel_fields(), geo=GeometryKind.FLANGE_SPRING, d_f=self.d_f, k_f=self.k_f,
                    eps_f=self.eps)

    def in_flange_contact(self, y: float) -> bool:
        """True when ``|y|`` exceeds the clearance ``d_f``."""
        return abs(y) > self.d_f

    def __repr__(self) -> str:
        return (f"{type(self).__name__}(r0={self.r0!r}, lam={self.lam!r}, a_half={self.a_half!r}, "
                f"d_f={self.d_f!r}, k_f={self.k_f!r}, eps={self.eps!r})")


class _ProfileWithoutSpring:
    """Roll and flange force of a profile geometry: the flange acts through the contact angle.

    A subclass gives ``_rise(d)``, the axle-end rise [m] of a wheel displaced by ``d`` towards its
    flange (``r - r0`` on knife-edge rails).
    """

    __slots__ = ()

    def roll(self, y: float) -> float:
        """Kinematic roll ``(h(y) - h(-y))/(2*a_half)`` [rad] (``(r_L - r_R)/(2*a_half)`` on knife edges)."""
        if not _isfinite(y):
            _check_y(type(self).__name__, y)
        return (self._rise(y) - self._rise(-y)) / (2.0 * self.a_half)

    def flange_force(self, y: float) -> float:
        """No flange spring: 0 N (the flange acts through the contact angle)."""
        return 0.0


class PiecewiseProfile(_ProfileWithoutSpring):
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
        return _piecewise_wheel(u, self.lam_e, self.d1, self.d2, self.lam_r, self._tan_f, self._r_d2,
                                self._delta_root, self.delta_f)

    def kernel_fields(self) -> dict[str, float]:
        """The :data:`GEOMETRY_FIELDS` values of this geometry (SI), for a model's parameter record."""
        return dict(geo=GeometryKind.PIECEWISE, r0=self.r0, lam=self.lam_e, d_f=0.0, k_f=0.0, eps_f=0.0,
                    d1=self.d1, d2=self.d2, lam_r=self.lam_r, delta_f=self.delta_f, tan_f=self._tan_f,
                    r_d2=self._r_d2, delta_root=self._delta_root, **NO_TABLE)

    def contact(self, y: float) -> tuple[float, float, float, float]:
        """Rolling radii [m] and contact angles [rad] ``(r_L, r_R, delta_L, delta_R)`` at shift ``y`` [m]."""
        if not _isfinite(y):
            _check_y(type(self).__name__, y)
        dL, deL = self.wheel(y)
        dR, deR = self.wheel(-y)
        return self.r0 + dL, self.r0 + dR, deL, deR

    def _rise(self, d: float) -> float:
        return self.wheel(d)[0]

    def __repr__(self) -> str:
        return (f"{type(self).__name__}(r0={self.r0!r}, lam_e={self.lam_e!r}, a_half={self.a_half!r}, "
                f"d1={self.d1!r}, d2={self.d2!r}, lam_r={self.lam_r!r}, delta_f={self.delta_f!r})")


class TabulatedProfile(_ProfileWithoutSpring):
    """General wheel and rail profiles given as point tables; the contact point is searched.

    Coordinates, the same for both sides (the track and the wheelset are
    symmetric; the right wheel and rail are the mirror images of the left):

    * wheel: points ``(u, dr)`` [m], ``u`` the lateral coordinate on the wheel
      measured from the tape circle, positive towards the flange (towards the
      track centre), ``dr = r(u) - r0`` the rolling-radius rise. Linear between
      points; ``u`` strictly increasing.
    * rail: points ``(v, z)`` [m], ``v`` the lateral coordinate on the rail
      head from its nominal contact point, positive towards the gauge side
      (track centre), ``z`` the height of the rail surface (up positive).
      A single point is a knife edge.

    A wheelset shift ``y`` moves the left wheel by ``d = +y`` and the right
    by ``d = -y`` towards its flange; the rail point ``v`` then lies under the
    wheel point ``u = v + d``. With the wheels rigid and the axle held level
    per wheel, the wheel rests where the gap closes first::

        h(d) = max over v of  dr(v + d) + z(v)        (rise of that wheel's axle end)

    and the contact point ``v*`` is the maximiser. The rolling radius is
    ``r0 + dr(u*)`` and the contact angle ``atan(dr'(u*))`` (equal to the
    rail slope ``-atan(z'(v*))`` where both are smooth; on a knife edge the
    wheel slope is the only one there is; at a wheel vertex the segment on the
    tread side is taken). A global maximum that changes branch is a contact
    jump (e.g. tread to flange) and appears as such.

    ``roll(y) = (h(y) - h(-y))/(2 a_half)`` reduces to ``(r_L - r_R)/(2 a_half)``
    on knife-edge rails.

    Knife-edge rails are evaluated exactly at each call (a bisection in the
    wheel table). Profiled rails are searched once, on construction, for
    ``|y| <= y_max`` at steps of ``dy`` (a dense sampling of the rail and a
    parabolic refinement of the maximum), and ``contact(y)`` interpolates that
    table linearly, so a contact jump is spread over one step ``dy``.

    Parameters
    ----------
    wheel_pts : sequence of (float, float)
        Wheel profile ``(u, r - r0)`` [m].
    rail_pts : sequence of (float, float)
        Rail-head profile ``(v, z)`` [m]; one point for a knife edge.
    a_half : float
        Half the lateral distance between the nominal contact points [m].
    r0 : float
        Nominal rolling radius [m].
    y_max : float, optional
        Largest shift tabulated for profiled rails [m] (default: 15 mm).
    dy : float, optional
        Step of the table [m] (default 0.05 mm).
    n_search : int, optional
        Rail samples of the contact search (default 4001).

    Notes
    -----
    The tilt of the profiles by the wheelset roll itself (first order in
    ``phi`` times the profile slope) is neglected, as is the yaw of the
    wheelset: the contact search is the classical two-dimensional one.

    References
    ----------
    Garg & Dukkipati (1984), ch. 4; EN 15302:2008 (rolling-radius difference
    from measured profiles).
    """

    __slots__ = ("a_half", "r0", "_wu", "_wr", "_knife", "_y_max", "_dy", "_tab_r", "_tab_d", "_tab_h",
                 "_tab_v")

    def __init__(self, wheel_pts, rail_pts, a_half: float, r0: float, *, y_max: float = 0.015,
                 dy: float = 5e-5, n_search: int = 4001):
        import numpy as np
        cls = type(self).__name__
        self.a_half = positive(cls, "a_half", a_half, "m")
        self.r0 = positive(cls, "r0", r0, "m")
        wu, wr = self._table(cls, "wheel_pts", wheel_pts, 2)
        rv, rz = self._table(cls, "rail_pts", rail_pts, 1)
        if max(abs(x) for x in wr) >= self.r0:
            raise bad(cls, "wheel_pts", "max |r - r0|", "m", f"reaches r0 = {self.r0!r} m",
                      "give the wheel profile as the rolling-radius rise r - r0, not as r")
        self._wu = wu
        self._wr = wr
        self._knife = len(rv) == 1
        if self._knife:
            if rv[0] != 0.0 or rz[0] != 0.0:
                raise bad(cls, "rail_pts", list(zip(rv, rz)), "m", "is a knife edge away from (0, 0)",
                          "place the knife-edge rail at v = 0, z = 0 (shift the wheel table instead)")
            self._tab_r = self._tab_d = self._tab_h = self._tab_v = ()
            self._y_max = self._dy = 0.0
            return
        self._y_max = positive(cls, "y_max", y_max, "m")
        self._dy = positive(cls, "dy", dy, "m")
        n = int(round(2 * self._y_max / self._dy)) + 1
        if n > 20001 or n_search > 20001 or n_search < 101:
            raise bad(cls, "y_max/dy", n, "", "asks for an unreasonable table",
                      "use at most 20001 table steps and 101-20001 rail samples")
        ds = np.linspace(-self._y_max, self._y_max, n)
        vs = np.union1d(np.linspace(rv[0], rv[-1], int(n_search)), np.asarray(rv))
        zs = np.interp(vs, rv, rz)
        wu_a, wr_a = np.asarray(wu), np.asarray(wr)
        tab_r, tab_d, tab_h, tab_v = [], [], [], []
        for d in ds:
            u = vs + d
            inside = (u >= wu_a[0]) & (u <= wu_a[-1])
            if not inside.any():
                raise bad(cls, "y_max", self._y_max, "m", f"moves the rail (shift {d:g} m) off the wheel table",
                          "extend wheel_pts laterally or reduce y_max")
            F = np.where(inside, np.interp(u, wu_a, wr_a) + zs, -np.inf)
            j = int(np.argmax(F))
            v_star, h = vs[j], F[j]
            if 0 < j < len(vs) - 1 and np.isfinite(F[j - 1]) and np.isfinite(F[j + 1]):
                f0, f1, f2 = F[j - 1], F[j], F[j + 1]
                den = f0 - 2 * f1 + f2
                h0, h1 = vs[j] - vs[j - 1], vs[j + 1] - vs[j]
                if den < 0 and abs(h0 - h1) < 1e-9 * h0:
                    t = 0.5 * (f0 - f2) / den            # vertex of the parabola, in steps
                    v_star = vs[j] + t * h0
                    h = f1 - 0.25 * (f0 - f2) * t
            u_star = v_star + d
            tab_v.append(float(v_star))
            tab_h.append(float(h))
            dr, slope = self._wheel_at(u_star)
            tab_r.append(self.r0 + dr)
            tab_d.append(math.atan(slope))
        self._tab_r, self._tab_d, self._tab_h, self._tab_v = tuple(tab_r), tuple(tab_d), tuple(tab_h), tuple(tab_v)

    @staticmethod
    def _table(cls: str, name: str, pts, n_min: int) -> tuple[tuple[float, ...], tuple[float, ...]]:
        try:
            rows = [(float(p[0]), float(p[1])) for p in pts]
        except (TypeError, ValueError, IndexError):
            raise bad(cls, name, pts, "m", "is not a sequence of (lateral, height) pairs",
                      "pass [(u0, h0), (u1, h1), ...] in m") from None
        if len(rows) < n_min:
            raise bad(cls, name, len(rows), "", f"points are too few (need at least {n_min})",
                      "pass more profile points")
        for x, h in rows:
            if not (math.isfinite(x) and math.isfinite(h)):
                raise bad(cls, name, (x, h), "m", "contains a non-finite point", "pass finite coordinates in m")
        xs = tuple(r[0] for r in rows)
        if any(b <= a for a, b in zip(xs, xs[1:])):
            raise bad(cls, name, xs, "m", "lateral coordinates are not strictly increasing",
                      "sort the points by their lateral coordinate and drop duplicates")
        return xs, tuple(r[1] for r in rows)

    def _wheel_at(self, u: float) -> tuple[float, float]:
        """``(r - r0, slope)`` of the wheel table at ``u`` (tread-side segment at a vertex)."""
        wu, wr = self._wu, self._wr
        if u < wu[0] or u > wu[-1]:
            raise bad(type(self).__name__ + ".contact", "u", u, "m",
                      f"falls outside the wheel table [{wu[0]!r}, {wu[-1]!r}] m",
                      "extend wheel_pts laterally or keep the shift smaller")
        i = bisect.bisect_left(wu, u) - 1
        if i < 0:
            i = 0
        s = (wr[i + 1] - wr[i]) / (wu[i + 1] - wu[i])
        return wr[i] + s * (u - wu[i]), s

    def _lookup(self, d: float) -> tuple[float, float, float]:
        if self._knife:
            dr, s = self._wheel_at(d)
            return self.r0 + dr, math.atan(s), dr
        x = (d + self._y_max) / self._dy
        if x < -1e-9 or x > len(self._tab_r) - 1 + 1e-9:
            raise bad(type(self).__name__ + ".contact", "y", d, "m", f"is outside the table |y| <= {self._y_max!r} m",
                      "build the profile with a larger y_max")
        i = min(max(int(x), 0), len(self._tab_r) - 2)
        t = x - i
        tr, td, th = self._tab_r, self._tab_d, self._tab_h
        return (tr[i] + t * (tr[i + 1] - tr[i]), td[i] + t * (td[i + 1] - td[i]), th[i] + t * (th[i + 1] - th[i]))

    def contact(self, y: float) -> tuple[float, float, float, float]:
        """Rolling radii [m] and contact angles [rad] ``(r_L, r_R, delta_L, delta_R)`` at shift ``y`` [m]."""
        if not _isfinite(y):
            _check_y(type(self).__name__, y)
        rL, dL, _ = self._lookup(y)
        rR, dR, _ = self._lookup(-y)
        return rL, rR, dL, dR

    def _rise(self, d: float) -> float:
        return self._lookup(d)[2]

    def kernel_fields(self) -> dict[str, object]:
        """The :data:`GEOMETRY_FIELDS` values of this geometry (SI), for a model's parameter record: its
        contact search as a wheel table of at most :data:`NTAB` points (:func:`table_wheel`).

        On profiled rails that is the table built on construction; on a knife edge the wheel table is
        sampled at the finest uniform step that fits (so a vertex is rounded over one step). The
        axle-end rise is counted from the centred wheelset (0 at ``y = 0``).
        """
        if self._knife:
            lo, hi = self._wu[0], self._wu[-1]
            n = NTAB
        else:
            lo, hi = -self._y_max, self._y_max
            n = len(self._tab_r)
            if n > NTAB:
                raise bad(type(self).__name__, "y_max/dy", n, "", f"gives a table of more than {NTAB} points",
                          "use a larger dy or a smaller y_max for a model's geometry")
        step = (hi - lo) / (n - 1)
        if self._knife:
            rows = [self._lookup(lo + k * step) for k in range(n - 1)] + [self._lookup(hi)]
        else:
            rows = list(zip(self._tab_r, self._tab_d, self._tab_h))
        h0 = self._lookup(0.0)[2]       # the rise is counted from the centred wheelset
        return table_fields(self.r0, lo, step, [r[0] - self.r0 for r in rows], [r[1] for r in rows],
                            [r[2] - h0 for r in rows])

    def rail_contact_position(self, y: float) -> float:
        """Lateral position ``v*`` [m] of the left wheel's contact on its rail head (0 on a knife edge)."""
        if self._knife:
            return 0.0
        x = (y + self._y_max) / self._dy
        i = min(max(int(x), 0), len(self._tab_v) - 2)
        t = x - i
        return self._tab_v[i] + t * (self._tab_v[i + 1] - self._tab_v[i])

    @classmethod
    def cone_knife_edge(cls, r0: float, lam: float, a_half: float, u_max: float = 0.05) -> "TabulatedProfile":
        """G0 written as tables: a straight tread of slope ``lam`` on a knife-edge rail."""
        return cls([(-u_max, -lam * u_max), (u_max, lam * u_max)], [(0.0, 0.0)], a_half, r0)

    @classmethod
    def piecewise(cls, g2: "PiecewiseProfile", u_max: float = 0.05) -> "TabulatedProfile":
        """G2 written as tables: the profile's vertices on a knife-edge rail."""
        us = (-u_max, g2.d1, g2.d2, u_max)
        return cls([(u, g2.wheel(u)[0]) for u in us], [(0.0, 0.0)], g2.a_half, g2.r0)


def delta_r_function(geometry: ContactGeometry):
    """The rolling-radius difference ``y -> r_L(y) - r_R(y)`` [m] of a geometry."""
    def delta_r(y: float) -> float:
        rL, rR, _, _ = geometry.contact(y)
        return rL - rR
    return delta_r

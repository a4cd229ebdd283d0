"""The contact table of a wheelset on a track with standard profiles, and the EN 15302 equivalent conicity.

Two contact searches
--------------------
* :func:`standard_geometry` builds the library's :class:`~railfmu.contact.geometry.TabulatedProfile`
  from the S1002 wheel and the inclined 60E1 rail (:mod:`railfmu.contact.profiles`): the geometry
  a vehicle model uses. Its search treats each wheel on its rail separately and neglects the
  tilt of the profiles by the wheelset roll.
* :func:`rigid_wheelset_contact` is an independent search in track coordinates: the rigid
  wheelset (both wheels on one axle, left and right profiles placed and mirrored explicitly) is
  shifted by ``y``, and its roll ``phi`` and height are solved so that both wheels touch their
  rails (the vertical gap of each wheel's profile over its rail closes). It is the classical
  two-dimensional rigid contact of EN 15302 and serves as the reference of the first.

The table (:class:`ContactTable`) holds, against the lateral shift ``y`` (> 0 to the left), the
rolling radii and their difference ``Delta r = r_L - r_R``, the contact angles (against the axle),
the roll, and the lateral contact positions on the wheels (from the tape circle, > 0 towards the
flange) and on the rails (from the track centre line); the jump to flange contact shows as a jump.

Equivalent conicity (EN 15302, the nonlinear method)
----------------------------------------------------
The kinematic (Klingel) motion of a wheelset with the rolling-radius difference ``Delta r(y)``,
``d^2y/dx^2 = -Delta r(y) / (2 e0 r0)``, is integrated for an amplitude ``A``: with
``U(y) = integral_0^y Delta r / (2 e0 r0)`` its wavelength is
``lambda(A) = 2 integral_{-A}^{A} dy / sqrt(2 (U(A) - U(y)))``, and the equivalent conicity is
the cone angle with the same wavelength, ``tan gamma_e = e0 r0 (2 pi / lambda)^2``
(:func:`equivalent_conicity_en15302`). ``2 e0`` is the distance of the contact points (1.5 m)
and ``r0`` the nominal rolling radius.

References
----------
EN 15302:2008+A1:2010, *Railway applications - Method for determining the equivalent conicity*
(the nonlinear method: wavelength of the kinematic oscillation, Klingel's formula).
W. Klingel, "Uber den Lauf der Eisenbahnwagen auf gerader Bahn", Organ fur die Fortschritte
des Eisenbahnwesens 38 (1883) 113-123.
O. Polach, "Characteristic parameters of nonlinear wheel/rail contact geometry", Vehicle
System Dynamics 48 Suppl. (2010) 19-36.
"""
from __future__ import annotations

import hashlib
import math
import os
import tempfile
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Callable

import numpy as np

from ..jit import RecordType, python
from ._checks import bad, positive
from .geometry import GEOMETRY_FIELDS, TabulatedProfile, table_fields, wheelset_geometry_lr, wheelset_rise_lr
from .profiles import FLANGE_BACK_SPACING, GAUGE, INCLINATIONS, TAPE_FROM_BACK, InclinedRail, inclined_rail, \
    s1002, s1002_slope, tabulated_rail, wheel_s1002

#: Nominal rolling radius of the S1002 wheel railfmu assumes [m]: a new 920 mm wheel.
R0_DEFAULT = 0.46
#: Half the distance of the tape circles [m]: (1360 + 2 x 70)/2 mm.
E0 = 0.5 * FLANGE_BACK_SPACING + TAPE_FROM_BACK


def _inclination(inclination) -> float:
    if isinstance(inclination, str):
        if inclination not in INCLINATIONS:
            raise bad("standard_geometry", "inclination", inclination, "", "is not a shipped rail inclination",
                      f"use one of {', '.join(INCLINATIONS)} or a number")
        return INCLINATIONS[inclination]
    return float(inclination)


def standard_geometry(inclination="1:40", gauge: float = GAUGE, r0: float = R0_DEFAULT, *, y_max: float = 0.012,
                      dy: float = 5e-5, scale: float = 1.0) -> TabulatedProfile:
    """S1002 on 60E1 at ``inclination`` and ``gauge`` [m], as the library's TabulatedProfile.

    ``scale`` (> 0) shrinks both profiles, the gauge, the flange-back spacing and the table's range
    and step by that factor (a geometrically similar scale model, e.g. 0.2 on a 1/5 rig); ``gauge``
    and ``r0`` are the full-size values, the geometry's radius is ``scale * r0``.
    """
    s = positive("standard_geometry", "scale", scale, "1")
    rail = inclined_rail(_inclination(inclination), gauge)
    return TabulatedProfile(wheel_s1002() * s, tabulated_rail(rail, E0) * s, E0 * s, r0 * s, y_max=y_max * s,
                            dy=dy * s, n_search=8001)


#: The standard pairings a model's ``geometry`` option can name, and their rail inclinations.
MODEL_GEOMETRIES: dict[str, str] = {"S1002-60E1-1:40": "1:40", "S1002-60E1-1:20": "1:20"}
#: Shifts [m] a model's table covers at full size (|y| up to the flange tip region), its step [m],
#: and the wheel sampling of its rigid-wheelset search [m].
MODEL_Y_MAX = 0.02
MODEL_DY = 5e-5
MODEL_DU = 5e-5


#: Contact angle [rad] that marks the table's jump onto the flange flank (:attr:`WheelsetTable.flange_onset`):
#: 45 deg, between the largest angle of the S1002 flange root before the jump (24 deg at 6.0 mm, 32 deg
#: just before the jump at 6.3 mm on 1:40 rails) and the flank's 70 deg just after it.
FLANK_ANGLE = 0.25 * math.pi


def _cache_file(name: str, r0: float) -> Path | None:
    """Where the rigid-wheelset columns of ``name`` at radius ``r0`` are kept between processes, keyed
    by the sources they come from (``$RAILFMU_CACHE_DIR``, default ``~/.cache/railfmu``); None if
    there is no such place."""
    try:
        here = Path(__file__).resolve().parent
        h = hashlib.sha256()
        for f in ("contact_table.py", "profiles.py"):
            h.update((here / f).read_bytes())
        h.update(repr((name, float(r0), MODEL_Y_MAX, MODEL_DY, MODEL_DU, np.__version__)).encode())
        root = Path(os.environ.get("RAILFMU_CACHE_DIR") or Path.home() / ".cache" / "railfmu")
        return root / "contact" / f"table-{h.hexdigest()[:24]}.npy"
    except (OSError, RuntimeError):     # (RuntimeError: no home directory)
        return None


def rigid_columns(name: str, r0: float) -> np.ndarray:
    """The rigid-wheelset search of the pairing ``name`` (:data:`MODEL_GEOMETRIES`, nominal 1435 mm
    gauge, 1360 mm flange-back spacing) for wheels of radius ``r0`` [m], as rows ``y``, ``r_L``,
    ``delta_L``, ``roll``, ``z`` against ``y`` over ``|y| <= MODEL_Y_MAX`` (SI; about a second to
    compute, kept in a cache file between processes)."""
    if name not in MODEL_GEOMETRIES:
        raise bad("rigid_columns", "name", name, "", "is not a standard wheel-rail pairing",
                  f"use one of {', '.join(MODEL_GEOMETRIES)}")
    path = _cache_file(name, r0)
    n = int(round(2 * MODEL_Y_MAX / MODEL_DY)) + 1
    ys = np.linspace(-MODEL_Y_MAX, MODEL_Y_MAX, n)
    if path is not None:
        try:
            cols = np.load(path, allow_pickle=False)
            if cols.shape == (5, n) and np.all(np.isfinite(cols)) and np.array_equal(cols[0], ys):
                return cols
        except Exception:  # noqa: BLE001 - missing, unreadable, truncated or foreign: compute it again
            pass
    w = RigidWheelset(MODEL_GEOMETRIES[name], GAUGE, r0, du=MODEL_DU)
    rows = [w.contact(float(y)) for y in ys]
    cols = np.array([[c.y, c.r_L, c.delta_L, c.roll, c.z] for c in rows]).T
    if path is not None:
        tmp = None
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            fd, tmp = tempfile.mkstemp(dir=path.parent, suffix=".npy.part")
            with os.fdopen(fd, "wb") as fh:
                np.save(fh, cols)
            os.chmod(tmp, 0o644)
            os.replace(tmp, path)
            tmp = None
        except OSError:
            pass        # no cache then: the next process computes the table again
        finally:
            if tmp is not None:
                try:
                    os.unlink(tmp)
                except OSError:
                    pass
    return cols


_TABLE_RECORD = RecordType("WheelsetTableRecord", GEOMETRY_FIELDS)


class WheelTable:
    """A model's geometry read from a wheel table (kind TABLE): the rolling-radius rise, the contact angle
    and the axle-end rise of one wheel against its shift towards its flange, on a uniform grid, mirrored for
    the other wheel (:func:`~railfmu.contact.geometry.table_wheel`). The tables of the standard pairings
    (:class:`WheelsetTable`) and externally computed tables
    (:class:`~railfmu.contact.external_table.ExternalTableGeometry`) are both of this kind."""

    r0: float
    a_half: float
    #: Shift [m] from which the contact is on the flange flank (the table's jump onto it; the end of the
    #: table if it has none).
    flange_onset: float

    def _set_table(self, lo: float, step: float, dr, delta, rise) -> None:
        """The table's fields: shifts ``lo + k step`` [m], rolling-radius rise ``dr`` [m] over ``r0``, contact
        angle ``delta`` [rad] and axle-end rise ``rise`` [m] (0 centred)."""
        from .geometry import NTAB
        n = len(dr)
        if n > NTAB:
            raise bad(type(self).__name__, "table", n, "points", f"exceed the record's room of {NTAB}",
                      "use a coarser step or a smaller range of shifts")
        self._fields = table_fields(self.r0, float(lo), float(step), dr, delta, rise)
        self._row = _TABLE_RECORD.row(self._fields)
        y = lo + step * np.arange(n)
        past = np.flatnonzero((y >= 0.0) & (np.asarray(delta) > FLANK_ANGLE))
        self.flange_onset = float(y[past[0]]) if len(past) else float(y[-1])

    def kernel_fields(self) -> dict[str, object]:
        """The :data:`~railfmu.contact.geometry.GEOMETRY_FIELDS` values of this geometry (SI)."""
        return dict(self._fields)

    def contact(self, y: float) -> tuple[float, float, float, float]:
        """Rolling radii [m] and contact angles [rad] ``(r_L, r_R, delta_L, delta_R)`` at shift ``y`` [m]
        (the kernel :func:`~railfmu.contact.geometry.wheelset_geometry_lr`, run as Python)."""
        return python(wheelset_geometry_lr)(self._row, float(y), float(y))

    def rise(self, y: float) -> tuple[float, float]:
        """Rise [m] of the left and the right axle end at shift ``y`` (0 centred)."""
        return python(wheelset_rise_lr)(self._row, float(y), float(y))

    def roll(self, y: float) -> float:
        """Kinematic roll [rad] at shift ``y`` (left side up > 0)."""
        hL, hR = self.rise(y)
        return (hL - hR) / (2.0 * self.a_half)

    def flange_force(self, y: float) -> float:
        """No flange spring: 0 N (the flange acts through the contact angle)."""
        return 0.0


class WheelsetTable(WheelTable):
    """A standard pairing's rigid-wheelset contact table as a model's geometry (kind TABLE).

    The rigid wheelset's search (:class:`RigidWheelset`: both wheels on one axle, the roll solved so
    that both touch, the profiles tilted with it) is tabulated against the shift ``y`` and read per
    wheel: the left wheel displaced by ``d`` towards its flange has the rolling radius, contact angle
    and axle-end rise of the table at ``y = d``, the right wheel (the mirror image) those at
    ``y = -d`` (:func:`~railfmu.contact.geometry.table_wheel`). The axle-end rise is
    ``h(d) = z(d) + a_half*roll(d)`` with ``z`` the axle centre's height over its centred value, so
    that on nominal track a model's kinematic bounce ``(h_L + h_R)/2`` and roll
    ``(h_L - h_R)/(2 a_half)`` are the search's own. When the rails move apart (gauge irregularity)
    each wheel reads the table at its own shift: the pairing's contact at nominal gauge, shifted.

    Parameters
    ----------
    name : str
        A key of :data:`MODEL_GEOMETRIES`.
    r0 : float
        The model's nominal wheel radius [m] (the search runs at ``r0 / scale``).
    a_half : float
        The model's half lateral contact spacing [m], with which it turns rises into roll.
    scale : float
        Geometric scale of the profiles (1 full size, 0.2 a 1/5 model): lengths of the full-size
        table times ``scale``, angles and roll unchanged.
    """

    def __init__(self, name: str, r0: float, a_half: float, scale: float = 1.0):
        s = positive("WheelsetTable", "scale", scale, "1")
        self.r0 = positive("WheelsetTable", "r0", r0, "m")
        self.a_half = positive("WheelsetTable", "a_half", a_half, "m")
        self.name, self.scale = name, s
        y, r_L, delta_L, roll, z = rigid_columns(name, round(self.r0 / s, 12))   # (one cache file per size)
        i0 = int(np.argmin(np.abs(y)))
        h = (z - z[i0]) * s + self.a_half * roll
        n = len(y)
        self._set_table(float(y[0] * s), float((y[-1] - y[0]) * s / (n - 1)), (r_L - self.r0 / s) * s, delta_L, h)

    def __repr__(self) -> str:
        return f"WheelsetTable({self.name!r}, r0={self.r0!r}, a_half={self.a_half!r}, scale={self.scale!r})"


@lru_cache(maxsize=16)
def model_geometry(name: str, r0: float, a_half: float, scale: float = 1.0) -> WheelsetTable:
    """The standard pairing ``name`` (:data:`MODEL_GEOMETRIES`) as the geometry of a model with wheel
    radius ``r0`` and half contact spacing ``a_half`` [m] at the geometric ``scale``."""
    if name not in MODEL_GEOMETRIES:
        raise bad("model_geometry", "name", name, "", "is not a standard wheel-rail pairing",
                  f"use one of {', '.join(MODEL_GEOMETRIES)}")
    return WheelsetTable(name, r0, a_half, scale)


@dataclass(frozen=True)
class RigidContact:
    """Contact of the rigid wheelset at one lateral shift (SI)."""

    y: float
    roll: float            #: wheelset roll [rad], left side up > 0
    r_L: float
    r_R: float             #: rolling radii [m]
    delta_L: float
    delta_R: float         #: contact angles against the axle [rad], > 0 when the normal points to the centre
    u_L: float
    u_R: float             #: contact positions on the wheels, from the tape circle, > 0 towards the flange [m]
    Y_L: float
    Y_R: float             #: lateral contact positions in the track, from the centre line, > 0 to the left [m]
    z: float = 0.0         #: height of the axle centre above the tops of the rails [m]


class RigidWheelset:
    """S1002 wheels on an axle (tape circles ``2 E0`` apart) over two inclined 60E1 rails, mirrored.

    The wheel is sampled every ``du`` [m]; the closest approach to the rail is refined between the
    samples by a parabola, and the radius and slope there are the S1002 functions' own.
    """

    def __init__(self, inclination="1:40", gauge: float = GAUGE, r0: float = R0_DEFAULT, du: float = 1e-5):
        self.r0 = positive("RigidWheelset", "r0", r0, "m")
        self.rail: InclinedRail = inclined_rail(_inclination(inclination), gauge)
        S = np.arange(60.0, -70.0, -du * 1e3)
        self.u = -S * 1e-3
        self.dr = s1002(S) * 1e-3
        self.z = -(self.r0 + self.dr)
        self.p = E0 - self.u                  # lateral position of the left wheel point on the axle

    def _gap_offset(self, y: float, phi: float, side: int) -> tuple[float, float, float]:
        """min over the wheel of (point height - rail height) with the axle centre at height 0, and the
        wheel coordinate ``u`` and the track position ``Y`` of that point."""
        p = side * self.p
        c, s = math.cos(phi), math.sin(phi)
        Y = y + p * c - self.z * s
        Zw = p * s + self.z * c
        Yr = side * self.rail.Y
        Zr = self.rail.Z
        if side < 0:
            Yr, Zr = Yr[::-1], Zr[::-1]
        inside = (Y >= Yr[0]) & (Y <= Yr[-1])
        g = np.full_like(Y, np.inf)
        g[inside] = Zw[inside] - np.interp(Y[inside], Yr, Zr)
        k = int(np.argmin(g))
        gk, uk, Yk = float(g[k]), float(self.u[k]), float(Y[k])
        if 0 < k < len(g) - 1 and math.isfinite(g[k - 1]) and math.isfinite(g[k + 1]):
            g0, g2 = float(g[k - 1]), float(g[k + 1])
            den = g0 - 2.0 * gk + g2
            if den > 0.0:
                t = 0.5 * (g0 - g2) / den                  # vertex of the parabola, in samples
                gk -= 0.25 * (g0 - g2) * t
                uk += t * (float(self.u[k + 1]) - uk) if t >= 0 else t * (uk - float(self.u[k - 1]))
                Yk += t * (float(Y[k + 1]) - Yk) if t >= 0 else t * (Yk - float(Y[k - 1]))
        return gk, uk, Yk

    def contact(self, y: float) -> RigidContact:
        """Solve the roll so that both wheels touch; the contact quantities at shift ``y`` [m]."""
        from scipy.optimize import brentq

        def f(phi: float) -> float:
            return self._gap_offset(y, phi, +1)[0] - self._gap_offset(y, phi, -1)[0]

        lo, hi = -0.03, 0.03
        if f(lo) * f(hi) > 0:
            raise bad("RigidWheelset.contact", "y", y, "m", "gives no roll that lets both wheels touch",
                      "keep the shift within the flangeway clearance plus the flange height")
        phi = brentq(f, lo, hi, xtol=1e-12)
        gL, uL, YL = self._gap_offset(y, phi, +1)
        _, uR, YR = self._gap_offset(y, phi, -1)
        SL, SR = -uL * 1e3, -uR * 1e3
        return RigidContact(y, phi, self.r0 + float(s1002(SL)) * 1e-3, self.r0 + float(s1002(SR)) * 1e-3,
                            math.atan(-float(s1002_slope(SL))), math.atan(-float(s1002_slope(SR))), uL, uR, YL, YR,
                            -gL)


@dataclass(frozen=True)
class ContactTable:
    """Contact quantities against the lateral shift ``y`` [m] (arrays of one length, SI)."""

    y: np.ndarray
    r_L: np.ndarray
    r_R: np.ndarray
    delta_L: np.ndarray
    delta_R: np.ndarray
    roll: np.ndarray
    u_L: np.ndarray
    u_R: np.ndarray
    Y_L: np.ndarray
    Y_R: np.ndarray
    source: str

    @property
    def delta_r(self) -> np.ndarray:
        """Rolling-radius difference ``r_L - r_R`` [m]."""
        return self.r_L - self.r_R

    def delta_r_function(self) -> Callable[[float], float]:
        """``y -> Delta r`` [m], linear between the table's points."""
        y, d = self.y, self.delta_r
        return lambda q: float(np.interp(q, y, d))


def rigid_table(wheelset: RigidWheelset, y) -> ContactTable:
    """The table of the rigid-wheelset search at the shifts ``y`` [m]."""
    rows = [wheelset.contact(float(v)) for v in np.asarray(y, dtype=float)]

    def col(name: str) -> np.ndarray:
        return np.array([getattr(r, name) for r in rows])

    return ContactTable(col("y"), col("r_L"), col("r_R"), col("delta_L"), col("delta_R"), col("roll"), col("u_L"),
                        col("u_R"), col("Y_L"), col("Y_R"), "rigid wheelset search (railfmu.contact.contact_table)")


def tabulated_table(geometry: TabulatedProfile, y) -> ContactTable:
    """The table of the library geometry (:class:`TabulatedProfile`) at the shifts ``y`` [m]."""
    y = np.asarray(y, dtype=float)
    c = np.array([geometry.contact(float(v)) for v in y])
    roll = np.array([geometry.roll(float(v)) for v in y])
    vL = np.array([geometry.rail_contact_position(float(v)) for v in y])
    vR = np.array([geometry.rail_contact_position(float(-v)) for v in y])
    e0 = geometry.a_half
    return ContactTable(y, c[:, 0], c[:, 1], c[:, 2], c[:, 3], roll, vL + y, vR - y, e0 - vL, -(e0 - vR),
                        "TabulatedProfile (railfmu.contact.geometry)")


def equivalent_conicity_en15302(delta_r_func: Callable[[float], float], amplitude: float, r0: float = R0_DEFAULT,
                                e0: float = E0, n: int = 4000) -> float:
    """Equivalent conicity ``tan gamma_e`` [-] at the amplitude ``A`` [m] by the wavelength of the
    kinematic oscillation (EN 15302 nonlinear method).

    ``Delta r`` is taken as its odd part ``(Delta r(y) - Delta r(-y))/2`` (a symmetric wheelset on a
    symmetric track). The wavelength integral is evaluated with ``y = A sin(theta)``, which removes
    its end-point singularity, by the midpoint rule on ``n`` points; ``U`` by the trapezoidal rule on
    a grid of ``4 n`` points.
    """
    A = positive("equivalent_conicity_en15302", "amplitude", amplitude, "m")
    r0 = positive("equivalent_conicity_en15302", "r0", r0, "m")
    e0 = positive("equivalent_conicity_en15302", "e0", e0, "m")
    yy = np.linspace(0.0, A, 4 * n + 1)
    dr = np.array([0.5 * (delta_r_func(float(v)) - delta_r_func(float(-v))) for v in yy])
    if not np.all(np.isfinite(dr)):
        raise bad("equivalent_conicity_en15302", "delta_r_func", "non-finite", "m", "is not finite on [-A, A]",
                  "check the geometry over the whole amplitude")
    U = np.concatenate([[0.0], np.cumsum(0.5 * (dr[1:] + dr[:-1]) * np.diff(yy))]) / (2 * e0 * r0)
    if U[-1] <= 0:
        raise bad("equivalent_conicity_en15302", "Delta r", "not restoring", "m",
                  "does not grow with y, so the wheelset does not oscillate", "check the profiles and their sides")
    th = (np.arange(n) + 0.5) * (0.5 * math.pi / n)
    ys = A * np.sin(th)
    diff = U[-1] - np.interp(ys, yy, U)
    quarter = np.sum(A * np.cos(th) / np.sqrt(2 * np.maximum(diff, 1e-300))) * (0.5 * math.pi / n)
    lam = 4.0 * quarter
    return e0 * r0 * (2 * math.pi / lam) ** 2


__all__ = ["R0_DEFAULT", "E0", "FLANK_ANGLE", "MODEL_GEOMETRIES", "MODEL_DU", "MODEL_DY", "MODEL_Y_MAX", "WheelTable",
           "WheelsetTable", "model_geometry",
           "rigid_columns", "standard_geometry", "RigidWheelset", "RigidContact", "ContactTable",
           "rigid_table", "tabulated_table", "equivalent_conicity_en15302"]

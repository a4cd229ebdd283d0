"""Track layout as a signal source: curvature and cant along the distance travelled.

The layout is a sequence of straight, transition and circular pieces. In a
clothoid transition the curvature grows linearly with distance (that is what
makes it a clothoid), and the cant is run out linearly along the same length,
so both are piecewise-linear functions of the arc position ``s``. The model
integrates ``ds/dt = V`` and outputs ``kappa(s)`` and ``phi_se(s)``.

Sign convention (``shared/model_spec.md`` 0.1): a curve whose centre is on the
right (the left rail is the outer, high rail) has ``kappa > 0`` and
``phi_se > 0``; a left-hand curve has both negative.

References
----------
V. K. Garg, R. V. Dukkipati, *Dynamics of Railway Vehicle Systems*, Academic
Press (1984), ch. 6 (curving; transitions with linear curvature and cant).
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import ClassVar, Sequence

import numpy as np

from .. import jit
from ..datafile import Column, read_table
from ..errors import ModelError
from ..parameters import ParameterSet
from ..units import kmh
from . import _fast
from .base import FileParameter, Model, Option, Var

#: Largest |curvature| a layout file may give [1/m] (a 1 m radius: far beyond any track).
MAX_FILE_CURVATURE = 1.0
#: Largest |cant angle| a layout file may give [rad] (about 0.25 rad = 360 mm on standard gauge: none larger exists).
MAX_FILE_CANT = 0.25


#: The columns of a layout file, in the order of a file without a header.
LAYOUT_COLUMNS = (Column("s", "m", "a length"), Column("curvature", "1/m", "a curvature (1/length)"),
                  Column("cant", "rad", "an angle"))


def _default_layout() -> ParameterSet:
    from ..parameters.track_layout import track_layout_default
    return track_layout_default()


@jit.kernel
def layout_at(s, table):
    """Curvature [1/m] and cant [rad] at ``s`` [m] of a layout ``table`` (rows: break-point positions,
    curvatures, cants): linear between break points, held before the first and from the last; at a
    repeated position (a step) the later value holds from there."""
    n = table.shape[1]
    if s < table[0, 0]:
        return table[1, 0], table[2, 0]
    if s >= table[0, n - 1]:
        return table[1, n - 1], table[2, n - 1]
    lo = _fast.bisect_right(table[0], s) - 1      # the last break point at or before s
    w = (s - table[0, lo]) / (table[0, lo + 1] - table[0, lo])
    return (table[1, lo] + w * (table[1, lo + 1] - table[1, lo]),
            table[2, lo] + w * (table[2, lo + 1] - table[2, lo]))


@jit.kernel
def native_step_kernel(buf, xs, meta, data, prm, t, h):
    """TrackCurvature's native step (:mod:`._fast`, "the compiled doStep"): ``ds/dt = V`` by the arithmetic of
    ``railfmu.integrate.RK4(data[0]).advance`` (exact for a held V), the state check, the outputs at the new s.
    data: the RK4 step [s], the limit of |s| [m], then the layout table (3 rows of ``meta[M_MATS]`` points)."""
    nu = meta[_fast.M_NU]
    n = meta[_fast.M_MATS]
    s = _fast.rk4_distance(xs[0], buf[0], t, h, data[0])
    if not (math.isfinite(s) and abs(s) <= data[1]):
        return 2
    k, c = layout_at(s, data[2:2 + 3 * n].reshape((3, n)))
    if not (math.isfinite(k) and math.isfinite(c)):
        return 3
    xs[0] = s
    buf[nu] = s
    buf[nu + 1] = k
    buf[nu + 2] = c
    return 0


class Layout:
    """A piecewise-linear curvature and cant profile along the arc position.

    Parameters
    ----------
    s : sequence of float
        Strictly increasing arc positions of the break points [m]; with
        ``allow_jumps`` two equal positions make a step (the later value holds from there).
    curvature, cant : sequence of float
        Signed curvature [1/m] and cant angle [rad] at the break points. Between
        break points both vary linearly; before the first and after the last
        they are held.
    """

    def __init__(self, s: Sequence[float], curvature: Sequence[float], cant: Sequence[float], *,
                 allow_jumps: bool = False):
        self.s = [float(v) for v in s]
        self.k = [float(v) for v in curvature]
        self.c = [float(v) for v in cant]
        if not (len(self.s) == len(self.k) == len(self.c)) or not self.s:
            raise ModelError("track layout: s, curvature and cant need the same, non-zero number of points")
        for name, arr in (("s", self.s), ("curvature", self.k), ("cant", self.c)):
            bad = [v for v in arr if not math.isfinite(v)]
            if bad:
                raise ModelError(f"track layout: {name} contains the non-finite value {bad[0]!r}; "
                                 "give finite numbers")
        for a, b in zip(self.s, self.s[1:]):
            if not (b > a or (allow_jumps and b == a)):
                raise ModelError(f"track layout: arc positions must increase strictly, but s = {b!r} m "
                                 f"follows s = {a!r} m; sort the rows or remove duplicates")
        self.table = np.array([self.s, self.k, self.c], dtype=float)

    def at(self, s: float) -> tuple[float, float]:
        """Curvature [1/m] and cant [rad] at arc position ``s`` [m]."""
        k, c = layout_at(float(s), self.table)
        return float(k), float(c)

    @classmethod
    def from_parameters(cls, ps: ParameterSet, direction: str) -> "Layout":
        """Tangent, clothoid, circular curve, clothoid, tangent from the ``track_layout`` fields."""
        sign = 1.0 if direction == "right" else -1.0
        k = sign / ps["R"]
        c = sign * ps["phi_c"]
        s1 = ps["L_tan"]
        s2 = s1 + ps["L_tr1"]
        s3 = s2 + ps["L_circ"]
        s4 = s3 + ps["L_tr2"]
        pts = [(0.0, 0.0, 0.0), (s1, 0.0, 0.0), (s2, k, c), (s3, k, c), (s4, 0.0, 0.0)]
        # a zero-length piece gives two break points at one position: a step in curvature and cant
        out: list[tuple[float, float, float]] = []
        for p in pts:
            if not out or p != out[-1]:
                out.append(p)
        if len(out) == 1:
            out.append((out[0][0] + 1.0, out[0][1], out[0][2]))
        return cls([p[0] for p in out], [p[1] for p in out], [p[2] for p in out], allow_jumps=True)

    @classmethod
    def from_csv(cls, path: str | Path) -> "Layout":
        """Read a layout file (:func:`railfmu.datafile.read_table`): columns ``s, curvature, cant``.

        A header ``s [km], curvature [1/km], cant [mrad]`` gives the units (converted to m, 1/m, rad); a
        column without a unit, or a file without a header, is in m, 1/m and rad.
        """
        where = f"track layout file {str(path)!r}"
        d = read_table(path, "track layout file", LAYOUT_COLUMNS, units_required=False,
                       hint="give an existing CSV file with columns s [m], curvature [1/m], cant [rad]")
        s, k, c = d["s"], d["curvature"], d["cant"]
        for i in range(len(s)):
            if abs(k[i]) > MAX_FILE_CURVATURE:
                raise ModelError(f"{where}: curvature {k[i]!r} 1/m at s = {s[i]!r} m exceeds "
                                 f"{MAX_FILE_CURVATURE} 1/m; curvature is 1/R in 1/m, not R")
            if abs(c[i]) > MAX_FILE_CANT:
                raise ModelError(f"{where}: cant {c[i]!r} rad at s = {s[i]!r} m exceeds "
                                 f"{MAX_FILE_CANT} rad; cant is an angle in rad")
        return cls(s, k, c)


class TrackCurvature(Model):
    """Track curvature and cant along the distance travelled at speed ``V``.

    The layout comes from the parameters (tangent ``L_tan``, clothoid ``L_tr1``,
    circular curve ``L_circ`` of radius ``R`` and cant ``phi_c``, clothoid
    ``L_tr2``, then tangent) or, when ``layout_file`` names a CSV file, from its
    rows ``s, curvature, cant`` (signed as given; ``direction`` then does not apply).
    """

    name: ClassVar[str] = "TrackCurvature"
    STATES = (Var("s", "m", "arc position along the track (distance travelled)"),)
    INPUTS = (Var("V", "m/s", "forward speed (default 300 km/h, the top of Cheng's range)", start=kmh(300.0)),)
    OUTPUTS = (
        Var("curvature", "1/m", "signed track curvature 1/R at s (> 0: curve centre on the right)",
            feedthrough=False),
        Var("cant", "rad", "signed cant angle at s (> 0: left rail raised)", feedthrough=False),
    )
    OPTIONS = (Option("direction", "side of the curve centre for the parametric layout", ("right", "left"),
                      "right"),)
    FILES: ClassVar[tuple[FileParameter, ...]] = (
        FileParameter("layout_file", "CSV layout (s [m], curvature [1/m], cant [rad]); empty: use the parameters"),
    )
    default_parameter_set = "track_layout"
    #: Internal step [s]: ds/dt = V with V held over a communication step is integrated exactly by RK4 at
    #: any step, so one step per communication step (up to 1 s) loses nothing.
    DEFAULT_STEP: ClassVar[float] = 1.0

    def __init__(self, params: ParameterSet | str | None = None, *, layout_file: str = "", **options: str):
        if params is None:
            params = _default_layout()
        self.layout_file = str(layout_file or "")
        super().__init__(params, **options)

    def setup(self) -> None:
        if self.layout_file:
            self.layout = Layout.from_csv(self.layout_file)
        else:
            self.layout = Layout.from_parameters(self.params, self.options["direction"])
        self._out = np.zeros(2)

    def rhs(self, t: float, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        """``ds/dt = V`` [m/s]."""
        return np.array([u[0]])

    def outputs(self, t: float, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        """Curvature [1/m] and cant [rad] at ``s = x[0]``."""
        k, c = self.layout.at(float(x[0]))
        return np.array([k, c])

    def native_step(self, h: float, nbuf: int, nu: int, nx: int, ny: int) -> _fast.NativeStep | None:
        """This model's doStep as a C function (:mod:`._fast`, "the compiled doStep"), RK4 of step ``h`` [s]."""
        cf = _fast.native_cfunc("track_TrackCurvature", native_step_kernel, None)
        if cf is None or (nu, nx, ny) != (1, 1, 2):
            return None
        table = self.layout.table
        meta, data = _fast.native_arrays(nbuf, 1, nu, nx, ny, [[h, self._limits[0]], table], [table.shape[1]])
        return _fast.NativeStep(cf, meta, data, np.zeros(1))

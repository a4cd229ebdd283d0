"""Track irregularity as a signal source: alignment, level, cross-level and gauge at each wheelset.

The model integrates ``ds/dt = V`` like :class:`~railfmu.models.track.TrackCurvature`; the
leading wheelset is at ``s``, the trailing one a wheelbase behind, at ``s - L_wb``, so the
trailing wheelset sees what the leading one saw ``L_wb / V`` earlier, whatever the speed
history. Outputs per wheelset: the four channels [m] and their rates ``V d/ds`` [m/s], which the
creepages need.

The irregularity is either synthesised from a published spectrum (:mod:`railfmu.track.spectra`,
:mod:`railfmu.track.synthesis`: seeded sum of harmonics over the band ``lambda_min ..
lambda_max``, repeating every ``L_track``), or read from a measured CSV file
(:mod:`railfmu.track.measured`), or switched off (``spectrum = none``: all outputs exactly 0).

Signs (``shared/model_spec.md`` 0.1): alignment > 0 to the left, level > 0 up, cross-level > 0
when the left rail is higher, gauge > 0 wider than nominal. Conventions and units of the
spectra: :mod:`railfmu.parameters.track_irregularity`.
"""
from __future__ import annotations

import math
from typing import ClassVar

import numpy as np

from .. import jit
from ..errors import ModelError
from ..parameters import ParameterSet
from ..track.measured import measured_profile   # at import, so that an FMU bundles the data-file reader too
from ..track.spectra import CHANNELS, SPECTRUM_NAMES, spectra, verification_note
from ..track.synthesis import Profile, synthesise
from ..units import kmh
from . import _fast
from .base import FileParameter, Model, Option, Var

_DESC = {"alignment": "lateral alignment of the track centre line (> 0 to the left)",
         "level": "vertical level of the track centre line (> 0 up)",
         "cross_level": "cross-level: height of the left rail above the right rail",
         "gauge": "gauge deviation from nominal (> 0 wider)"}
_WS = {1: "leading wheelset (at s)", 2: "trailing wheelset (at s - L_wb)"}


def _outputs() -> tuple[Var, ...]:
    out = []
    for w in (1, 2):
        for ch in CHANNELS:
            out.append(Var(f"{ch}{w}", "m", f"{_DESC[ch]}, at the {_WS[w]}", feedthrough=False))
        for ch in CHANNELS:
            out.append(Var(f"{ch}_rate{w}", "m/s", f"rate V*d/ds of the {ch.replace('_', '-')} at the {_WS[w]}"))
    return tuple(out)


def _default_set() -> ParameterSet:
    from ..parameters.track_irregularity import track_irregularity_default
    return track_irregularity_default()


@jit.kernel
def profile_at(p, s0, period, uniform, grid, rv, rm, val, der):
    """Values [m] and slopes [m/m] of every channel of a :class:`~railfmu.track.synthesis.Profile` at ``p`` [m]
    into ``val`` and ``der``: the cubic Hermite interpolation of ``Profile.at``, one position at a time. ``grid``:
    the positions (``uniform`` their step if equally spaced, else 0), ``rv``, ``rm``: values and slopes per
    position (rows) and channel; ``period`` > 0 repeats the profile. False (nothing written) when ``p`` is
    outside a profile without a period."""
    n = grid.shape[0]
    if period > 0.0:
        p = s0 + (p - s0) % period
    elif not (s0 <= p <= grid[n - 1]):
        return False
    if uniform > 0.0:
        h = uniform
        j = min(max(int((p - s0) / h), 0), n - 2)
        t = (p - (s0 + j * h)) / h
    else:
        j = min(max(_fast.bisect_right(grid, p) - 1, 0), n - 2)
        h = grid[j + 1] - grid[j]
        t = (p - grid[j]) / h
    t2 = t * t
    t3 = t2 * t
    a0 = 2.0 * t3 - 3.0 * t2 + 1.0
    a1 = 3.0 * t2 - 2.0 * t3
    b0 = (t3 - 2.0 * t2 + t) * h
    b1 = (t3 - t2) * h
    d0 = (6.0 * t2 - 6.0 * t) / h
    d1 = 3.0 * t2 - 4.0 * t + 1.0
    d2 = 3.0 * t2 - 2.0 * t
    for c in range(rv.shape[1]):
        y0 = rv[j, c]
        y1 = rv[j + 1, c]
        m0 = rm[j, c]
        m1 = rm[j + 1, c]
        val[c] = a0 * y0 + b0 * m0 + a1 * y1 + b1 * m1
        der[c] = d0 * (y0 - y1) + d1 * m0 + d2 * m1
    return True


@jit.kernel
def irregularity_outputs(s, V, l_wb, l_ramp, scale, s0, period, uniform, grid, rv, rm, out):
    """TrackIrregularity's outputs into ``out``: per wheelset (at ``s`` and ``s - l_wb`` [m]) the scaled
    channels [m], then their rates ``V d/ds`` [m/s], ramped in over ``l_ramp`` [m] (weight
    ``(1 - cos(pi s/l_ramp))/2``). Returns 0, or the wheelset (1, 2) whose position is outside the data."""
    nc = rv.shape[1]
    val = np.empty(nc)
    der = np.empty(nc)
    for w in range(2):
        pos = s if w == 0 else s - l_wb
        if not profile_at(pos, s0, period, uniform, grid, rv, rm, val, der):
            return w + 1
        if l_ramp > 0.0 and pos < l_ramp:
            if pos <= 0.0:
                wt, dw = 0.0, 0.0
            else:
                a = math.pi / l_ramp
                wt, dw = 0.5 * (1.0 - math.cos(a * pos)), 0.5 * a * math.sin(a * pos)
            for c in range(nc):
                der[c] = wt * der[c] + dw * val[c]
                val[c] = wt * val[c]
        for c in range(nc):
            out[2 * nc * w + c] = scale[c] * val[c]
            out[2 * nc * w + nc + c] = scale[c] * V * der[c]
    return 0


@jit.kernel
def native_step_kernel(buf, xs, meta, data, prm, t, h):
    """TrackIrregularity's native step (:mod:`._fast`, "the compiled doStep"): ``ds/dt = V`` as
    :func:`._fast.rk4_distance`, the state check, the outputs at the new s. data: the RK4 step [s], the limit
    of |s| [m], L_wb [m], L_ramp [m], the period [m] (0: none), the grid's uniform step [m] (0: none), the
    channels' scales, then the grid (``meta[M_MATS]`` positions) and the values and slopes (positions x
    ``meta[M_MATS + 1]`` channels each); no grid: every output is 0."""
    nu = meta[_fast.M_NU]
    n = meta[_fast.M_MATS]
    nc = meta[_fast.M_MATS + 1]
    s = _fast.rk4_distance(xs[0], buf[0], t, h, data[0])
    if not (math.isfinite(s) and abs(s) <= data[1]):
        return 2
    out = np.zeros(4 * nc)
    if n > 0:
        g = 6 + nc
        if irregularity_outputs(s, buf[0], data[2], data[3], data[6:6 + nc], data[g], data[4], data[5],
                                data[g:g + n], data[g + n:g + n + n * nc].reshape((n, nc)),
                                data[g + n + n * nc:g + n + 2 * n * nc].reshape((n, nc)), out) != 0:
            return 3
    for i in range(4 * nc):
        if not math.isfinite(out[i]):
            return 3
    xs[0] = s
    buf[nu] = s
    for i in range(4 * nc):
        buf[nu + 1 + i] = out[i]
    return 0


class TrackIrregularity(Model):
    """Track irregularity (alignment, level, cross-level, gauge) at the leading and trailing wheelset.

    The source is the option ``spectrum`` (a published spectrum, or ``none``) unless
    ``irregularity_file`` names a measured CSV file, which then takes precedence.
    """

    name: ClassVar[str] = "TrackIrregularity"
    STATES = (Var("s", "m", "arc position of the leading wheelset along the track (distance travelled)"),)
    INPUTS = (Var("V", "m/s", "forward speed (default 300 km/h, the top of Cheng's range)", start=kmh(300.0)),)
    OUTPUTS = _outputs()
    OPTIONS = (Option("spectrum", f"spectrum of the synthesised irregularity (railfmu.track.spectra; "
                                  f"{verification_note()})", SPECTRUM_NAMES + ("none",), "german_low"),)
    FILES: ClassVar[tuple[FileParameter, ...]] = (
        FileParameter("irregularity_file", "measured irregularity CSV (header 's [m], alignment [mm], level [mm], "
                                           "cross_level [mm], gauge [mm]', any subset of the channels); empty: "
                                           "synthesise from the option spectrum"),
    )
    default_parameter_set = "track_irregularity"
    #: Internal step [s]: ds/dt = V with V held over a communication step is integrated exactly by RK4.
    DEFAULT_STEP: ClassVar[float] = 1.0

    def __init__(self, params: ParameterSet | str | None = None, *, irregularity_file: str = "", **options: str):
        if params is None:
            params = _default_set()
        self.irregularity_file = str(irregularity_file or "")
        super().__init__(params, **options)

    def setup(self) -> None:
        ps = self.params
        self.L_wb = ps["L_wb"]
        self.L_ramp = ps["L_ramp"]
        self.scale = [ps[f"scale_{ch}"] for ch in CHANNELS]
        self._scale = np.array(self.scale, dtype=float)
        self.profile: Profile | None = None
        if self.irregularity_file:
            self.profile = measured_profile(self.irregularity_file)
        elif self.options["spectrum"] != "none":
            self.profile = self.synthesise(ps, self.options["spectrum"])
        self._zeros = np.zeros(len(self.OUTPUTS))

    @staticmethod
    def synthesise(ps: ParameterSet, name: str) -> Profile:
        """The realisation of spectrum family ``name`` that the parameters ``ps`` define."""
        seed = ps["seed"]   # a whole number: the parameter set refuses any other
        lmin, lmax, length, ds = ps["lambda_min"], ps["lambda_max"], ps["L_track"], ps["ds"]
        if not lmin < lmax:
            raise ModelError(f"track irregularity: lambda_min = {lmin!r} m must be below lambda_max = {lmax!r} m")
        fam = spectra(name)
        streams = np.random.SeedSequence(int(seed)).spawn(len(CHANNELS))
        n = int(round(length / ds))
        values = np.zeros((len(CHANNELS), n))
        slopes = np.zeros((len(CHANNELS), n))
        for c, ch in enumerate(CHANNELS):
            if ch in fam:
                values[c], slopes[c] = synthesise(fam[ch], lmin, lmax, length, ds, np.random.default_rng(streams[c]))
        return Profile(np.arange(n) * ds, values, slopes, period=n * ds, what=f"synthesised track ({name})")

    def rhs(self, t: float, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        """``ds/dt = V`` [m/s]."""
        return np.array([u[0]])

    def outputs(self, t: float, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        """Per wheelset: the four channels [m], then their rates ``V d/ds`` [m/s]."""
        if self.profile is None:
            return self._zeros.copy()
        s = float(x[0])
        out = np.empty(len(self.OUTPUTS))
        bad = irregularity_outputs(s, float(u[0]), self.L_wb, self.L_ramp, self._scale, *self._grid(), out)
        if bad:
            self.profile.at([s - (bad - 1) * self.L_wb])      # raises with the message
        return out

    def _grid(self) -> tuple:
        """The profile's arguments of :func:`profile_at`: start, period (0: none), uniform step (0: none),
        positions, values and slopes (rows: positions)."""
        p = self.profile
        return (float(p.s[0]), float(p.period or 0.0), p.uniform, p.s, p.values_by_position,
                p.slopes_by_position)

    def native_step(self, h: float, nbuf: int, nu: int, nx: int, ny: int) -> _fast.NativeStep | None:
        """This model's doStep as a C function (:mod:`._fast`, "the compiled doStep"), RK4 of step ``h`` [s]."""
        cf = _fast.native_cfunc("irregularity_TrackIrregularity", native_step_kernel, None)
        nc = len(CHANNELS)
        if cf is None or (nu, nx, ny) != (1, 1, 4 * nc):
            return None
        head = [h, self._limits[0], self.L_wb, self.L_ramp]
        if self.profile is None:
            n, parts = 0, [head + [0.0, 0.0] + [0.0] * nc]
        else:
            s0, period, uniform, grid, rv, rm = self._grid()
            n, parts = len(grid), [head + [period, uniform] + list(self._scale), grid, rv, rm]
        meta, data = _fast.native_arrays(nbuf, 1, nu, nx, ny, parts, [n, nc])
        return _fast.NativeStep(cf, meta, data, np.zeros(1))

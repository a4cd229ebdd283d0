"""Ground acceleration as a signal source: a scaled record or a synthetic Kanai-Tajimi motion.

The model has no states; its outputs ``a_gy(t)``, ``a_gz(t)`` are the ground
acceleration, in the track frame, at the time asked for (so at each
communication point of an FMU), interpolated linearly between the record's
samples. Before the start delay and after the record's end the ground is at rest.

Sources of the motion, in order of precedence:

* ``record_file``: a PEER NGA ``.AT2`` file (one component, in g; used as
  ``a_y``; ``record_file_z`` may name a second ``.AT2`` file for ``a_z``) or a
  CSV file with columns ``time [s], a_y [m/s2][, a_z [m/s2]]``;
* no file: a synthetic record. Unit white noise, sampled every ``dt_gen`` and
  held over each sample, drives the Kanai-Tajimi ground filter
  ``xf'' + 2 zeta_g omega_g xf' + omega_g^2 xf = -w``; the ground acceleration
  ``a = -(2 zeta_g omega_g xf' + omega_g^2 xf)`` is multiplied by the envelope
  ``(t/t_rise)^2`` (build-up), ``1`` (strong motion, up to ``t_strong``),
  ``exp(-c_decay (t - t_strong))`` (decay). The vertical component is an
  independent realisation. The generator is seeded, so a record is reproducible.

With ``scaling = pga`` the lateral peak is scaled to ``pga`` (the vertical
component by the same factor for a file; to ``vh_ratio*pga`` for the synthetic
record); ``scaling = record`` keeps a file's amplitudes (the synthetic record is
always scaled, its white-noise intensity having no physical meaning).

References
----------
K. Kanai (1957); H. Tajimi (1960): the filtered white-noise ground model.
P. C. Jennings, G. W. Housner, N. C. Tsai (1968): the amplitude envelope.
PEER NGA database file format (``.AT2``: four header lines, the fourth with
``NPTS`` and ``DT``, then accelerations in g).
"""
from __future__ import annotations

import math
import re
from pathlib import Path
from typing import ClassVar

import numpy as np

from .. import jit
from ..datafile import Column, read_lines, read_table
from ..errors import ModelError, ParameterError
from ..parameters import ParameterSet
from ..parameters.earthquake import MAX_SYNTHETIC_SAMPLES
from ..units import G_ACC
from . import _fast
from .base import Model, Option, Var
from .base import FileParameter

_NPTS_RE = re.compile(r"NPTS\s*=\s*(\d+)", re.IGNORECASE)
_DT_RE = re.compile(r"DT\s*=\s*([0-9.eE+-]+)", re.IGNORECASE)
_UNITS_RE = re.compile(r"UNITS\s+OF\s+(\S+)")
#: Acceleration units of AT2 headers and their factors to m/s2.
_AT2_UNITS = {"G": G_ACC, "CM/S/S": 0.01, "CM/SEC/SEC": 0.01, "CM/S2": 0.01, "CM/SEC2": 0.01, "GAL": 0.01,
              "M/S/S": 1.0, "M/SEC/SEC": 1.0, "M/S2": 1.0}
#: The columns of a CSV record, in the order of a file without a header.
RECORD_COLUMNS = (Column("time", "s", "a time"), Column("a_y", "m/s2", "an acceleration"),
                  Column("a_z", "m/s2", "an acceleration", required=False))
_HINT = "give an existing PEER .AT2 or CSV file"


def _default_earthquake() -> ParameterSet:
    from ..parameters.earthquake import earthquake_default
    return earthquake_default()


def read_at2(path: str | Path) -> tuple[np.ndarray, np.ndarray]:
    """Read a PEER NGA ``.AT2`` acceleration file.

    Returns
    -------
    t : ndarray
        Sample times [s], from 0 at interval ``DT``.
    a : ndarray
        Acceleration [m/s2]. The header's third line must describe an acceleration ("ACCELERATION TIME
        SERIES IN UNITS OF G"); g is converted with :data:`railfmu.units.G_ACC`, cm/s2 and m/s2 are read
        too. A velocity or displacement record is refused.
    """
    p = Path(path)
    lines = read_lines(p, "earthquake record", hint=_HINT)
    if len(lines) < 5:
        raise ModelError(f"earthquake record {str(p)!r} is too short for a PEER .AT2 file "
                         "(four header lines, then data)")
    kind = " ".join(lines[:3]).upper()
    if "ACCELERATION" not in kind or "VELOCITY" in kind or "DISPLACEMENT" in kind:
        what = "velocity" if "VELOCITY" in kind else "displacement" if "DISPLACEMENT" in kind else "no acceleration"
        raise ModelError(f"earthquake record {str(p)!r}: its header ({lines[2].strip()!r}) describes {what}, "
                         "not acceleration; give a PEER acceleration record (.AT2, 'ACCELERATION TIME SERIES "
                         "IN UNITS OF G')")
    m_u = _UNITS_RE.search(kind)
    unit = m_u.group(1).rstrip(".,") if m_u else None
    if unit not in _AT2_UNITS:
        raise ModelError(f"earthquake record {str(p)!r}: its header ({lines[2].strip()!r}) gives the units as "
                         f"{unit!r}; railfmu reads {', '.join(sorted(_AT2_UNITS))} (after 'UNITS OF')")
    factor = _AT2_UNITS[unit]
    head = lines[3]
    m_n, m_dt = _NPTS_RE.search(head), _DT_RE.search(head)
    if m_n and m_dt:
        npts, dt = int(m_n.group(1)), float(m_dt.group(1))
    else:  # old NGA layout: "npts dt NPTS, DT"
        nums = re.findall(r"[0-9.eE+-]+", head)
        try:
            npts, dt = int(float(nums[0])), float(nums[1])
        except (IndexError, ValueError):
            raise ModelError(f"earthquake record {str(p)!r}: line 4 {head!r} gives no NPTS and DT") from None
    if not (npts > 1 and dt > 0 and math.isfinite(dt)):
        raise ModelError(f"earthquake record {str(p)!r}: NPTS = {npts} and DT = {dt} s must be > 1 and > 0")
    vals: list[float] = []
    for ln in lines[4:]:
        for tok in ln.replace(",", " ").split():
            try:
                vals.append(float(tok))
            except ValueError:
                raise ModelError(f"earthquake record {str(p)!r}: {tok!r} is not a number") from None
    if len(vals) < npts:
        raise ModelError(f"earthquake record {str(p)!r} announces NPTS = {npts} but holds {len(vals)} values")
    a = np.asarray(vals[:npts]) * factor
    if not np.all(np.isfinite(a)):
        raise ModelError(f"earthquake record {str(p)!r} holds non-finite accelerations")
    return dt * np.arange(npts), a


def read_csv_record(path: str | Path) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Read a CSV record (:func:`railfmu.datafile.read_table`): columns ``time, a_y[, a_z]``.

    A header ``time [s], a_y [g], a_z [cm/s2]`` gives the units (converted to s and m/s2; a velocity or a
    displacement is refused); a column without a unit, or a file without a header, is in s and m/s2.
    """
    d = read_table(path, "earthquake record", RECORD_COLUMNS, units_required=False, increasing="time",
                   min_rows=2, hint=_HINT)
    t = d["time"]
    return t, d["a_y"], d.get("a_z", np.zeros(len(t)))


def kanai_tajimi(n: int, dt: float, omega_g: float, zeta_g: float, rng: np.random.Generator) -> np.ndarray:
    """Kanai-Tajimi ground acceleration at ``n`` samples ``k*dt`` for unit white noise held per sample.

    The filter is discretised exactly for a piecewise-constant input (zero-order hold).
    """
    A = np.array([[0.0, 1.0], [-omega_g ** 2, -2.0 * zeta_g * omega_g]])
    B = np.array([0.0, -1.0])
    from scipy.linalg import expm   # here, not at the top: a recorded earthquake needs no scipy
    Ad = expm(A * dt)
    Bd = np.linalg.solve(A, (Ad - np.eye(2)) @ B)
    w = rng.standard_normal(n)
    z = np.zeros(2)
    out = np.empty(n)
    c = np.array([-omega_g ** 2, -2.0 * zeta_g * omega_g])
    for k in range(n):
        out[k] = c @ z
        z = Ad @ z + Bd * w[k]
    return out


def envelope(t: np.ndarray, t_rise: float, t_strong: float, c_decay: float) -> np.ndarray:
    """Jennings-Housner-Tsai amplitude envelope (1 on the strong-motion plateau)."""
    return np.where(t < t_rise, (t / t_rise) ** 2,
                    np.where(t <= t_strong, 1.0, np.exp(-c_decay * (t - t_strong))))


@jit.kernel
def record_at(tau, t_rec, a):
    """``numpy.interp(tau, t_rec, a)`` for one ``tau`` inside ``[t_rec[0], t_rec[-1]]`` (numpy's arithmetic:
    the value at a sample time, else ``slope*(tau - t_j) + a_j``)."""
    n = t_rec.shape[0]
    if tau >= t_rec[n - 1]:
        return a[n - 1]
    lo = _fast.bisect_right(t_rec, tau) - 1
    if t_rec[lo] == tau:
        return a[lo]
    slope = (a[lo + 1] - a[lo]) / (t_rec[lo + 1] - t_rec[lo])
    v = slope * (tau - t_rec[lo]) + a[lo]
    if math.isnan(v):
        v = slope * (tau - t_rec[lo + 1]) + a[lo + 1]
        if math.isnan(v) and a[lo] == a[lo + 1]:
            v = a[lo]
    return v


@jit.kernel
def ground_acceleration(t, delay, t_rec, a_y, a_z):
    """``(a_gy, a_gz)`` [m/s2] at time ``t`` [s] of a record ``t_rec``, ``a_y``, ``a_z`` that starts ``delay`` [s]
    late: 0 outside the record."""
    tau = t - delay
    if tau < t_rec[0] or tau > t_rec[t_rec.shape[0] - 1]:
        return 0.0, 0.0
    return record_at(tau, t_rec, a_y), record_at(tau, t_rec, a_z)


@jit.kernel
def native_step_kernel(buf, xs, meta, data, prm, t, h):
    """Earthquake's native step (:mod:`._fast`, "the compiled doStep"): the outputs at ``t + h``. data: the delay
    [s], then the record's times, lateral and vertical accelerations (``meta[M_MATS]`` samples each)."""
    n = meta[_fast.M_MATS]
    ay, az = ground_acceleration(t + h, data[0], data[1:1 + n], data[1 + n:1 + 2 * n], data[1 + 2 * n:1 + 3 * n])
    if not (math.isfinite(ay) and math.isfinite(az)):
        return 3
    off = meta[_fast.M_NU] + meta[_fast.M_NX]
    buf[off] = ay
    buf[off + 1] = az
    return 0


class Earthquake(Model):
    """Ground acceleration ``a_gy``, ``a_gz`` [m/s2] from a record file or a synthetic Kanai-Tajimi motion."""

    name: ClassVar[str] = "Earthquake"
    STATES = ()
    INPUTS = ()
    OUTPUTS = (
        Var("a_gy", "m/s2", "lateral ground acceleration in the track frame (+y to the left)", feedthrough=False),
        Var("a_gz", "m/s2", "vertical ground acceleration in the track frame (+z up)", feedthrough=False),
    )
    OPTIONS = (Option("scaling", "pga: scale the lateral peak to pga; record: keep a file's amplitudes",
                      ("pga", "record"), "pga"),)
    FILES: ClassVar[tuple[FileParameter, ...]] = (
        FileParameter("record_file", "ground-motion record: PEER .AT2 (in g, lateral) or CSV "
                                     "time [s], a_y [m/s2][, a_z [m/s2]]; empty: synthetic Kanai-Tajimi motion"),
        FileParameter("record_file_z", "optional second PEER .AT2 file with the vertical component"),
    )
    default_parameter_set = "earthquake"

    def __init__(self, params: ParameterSet | str | None = None, *, record_file: str = "",
                 record_file_z: str = "", **options: str):
        if params is None:
            params = _default_earthquake()
        self.record_file = str(record_file or "")
        self.record_file_z = str(record_file_z or "")
        super().__init__(params, **options)

    def setup(self) -> None:
        p = self.params
        if p["t_strong"] < p["t_rise"]:
            raise ParameterError(f"earthquake: t_strong = {p['t_strong']!r} s must be >= t_rise = "
                                 f"{p['t_rise']!r} s (the plateau follows the build-up)")
        if p["seed"] != int(p["seed"]):
            raise ParameterError(f"earthquake: seed = {p['seed']!r} must be an integer")
        scale_to_pga = self.options["scaling"] == "pga"
        if self.record_file_z and not self.record_file:
            raise ParameterError(f"earthquake: record_file_z = {self.record_file_z!r} is given without "
                                 f"record_file; give the lateral record as record_file too, or drop record_file_z")
        if self.record_file:
            if self.record_file.lower().endswith(".at2"):
                t, ay = read_at2(self.record_file)
                az = np.zeros(len(t))
            else:
                t, ay, az = read_csv_record(self.record_file)
            if self.record_file_z:
                tz, az_raw = read_at2(self.record_file_z)
                az = np.interp(t, tz, az_raw, left=0.0, right=0.0)
            peak = float(np.max(np.abs(ay)))
            if scale_to_pga:
                if peak == 0.0:
                    raise ModelError(f"earthquake record {self.record_file!r} has no lateral motion; "
                                     "it cannot be scaled to pga (use scaling = record)")
                f = p["pga"] / peak
                ay, az = ay * f, az * f
        else:
            dt = p["dt_gen"]
            if p["duration"] / dt > MAX_SYNTHETIC_SAMPLES:
                raise ParameterError(f"earthquake: duration = {p['duration']!r} s with dt_gen = {dt!r} s makes "
                                     f"{p['duration'] / dt:.3g} samples of the synthetic record (at most "
                                     f"{MAX_SYNTHETIC_SAMPLES:g}); give dt_gen >= "
                                     f"{p['duration'] / MAX_SYNTHETIC_SAMPLES:.3g} s or a shorter duration")
            n = int(math.floor(p["duration"] / dt + 1e-9)) + 1
            t = dt * np.arange(n)
            rng = np.random.default_rng(int(p["seed"]))
            env = envelope(t, p["t_rise"], p["t_strong"], p["c_decay"])
            ay = kanai_tajimi(n, dt, p["omega_g"], p["zeta_g"], rng) * env
            az = kanai_tajimi(n, dt, p["omega_g"], p["zeta_g"], rng) * env
            ay *= p["pga"] / float(np.max(np.abs(ay)))
            az *= p["vh_ratio"] * p["pga"] / float(np.max(np.abs(az)))
        self.t_rec = np.asarray(t, dtype=float)
        self.a_rec = np.vstack([ay, az]).astype(float)
        self._t_delay = p["t_delay"]

    def acceleration(self, t: float) -> tuple[float, float]:
        """Ground acceleration ``(a_gy, a_gz)`` [m/s2] at time ``t`` [s]."""
        ay, az = ground_acceleration(float(t), self._t_delay, self.t_rec, self.a_rec[0], self.a_rec[1])
        return float(ay), float(az)

    def rhs(self, t: float, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        """No states."""
        return np.zeros(0)

    def outputs(self, t: float, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        """``[a_gy, a_gz]`` at ``t`` [m/s2]."""
        return np.array(self.acceleration(t))

    def native_step(self, h: float, nbuf: int, nu: int, nx: int, ny: int) -> _fast.NativeStep | None:
        """This model's doStep as a C function (:mod:`._fast`, "the compiled doStep"); ``h`` is not used."""
        cf = _fast.native_cfunc("earthquake_Earthquake", native_step_kernel, None)
        if cf is None or (nu, nx, ny) != (0, 0, 2):
            return None
        meta, data = _fast.native_arrays(nbuf, 0, nu, nx, ny, [[self._t_delay], self.t_rec, self.a_rec],
                                         [len(self.t_rec)])
        return _fast.NativeStep(cf, meta, data, np.zeros(1))

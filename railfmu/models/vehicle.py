"""The whole vehicle in one piece: a car body on two 12-DOF bogies, one state vector, one right-hand side.

It is what the co-simulation of a CarBody FMU and two Bogie12 FMUs computes, integrated together: the
same kernels (:func:`railfmu.models.bogie12.rhs_into` for each bogie with its ``body_*`` port filled
from :func:`railfmu.models.carbody.pivot_motion`, the port loads of
:func:`railfmu.models.bogie12.port_forces`, and the car body's
:func:`railfmu.models.carbody.body_accelerations`), so that the co-simulation can be measured against
it and nothing is written twice. The bogies run with ``car_body_load = "port"``: the car body's weight
reaches the wheels through the suspension, and the bogies' ``W_ext`` is the static share of car body and
frame on each wheelset, ``(m_t + m_c/2) g / 2`` (:func:`vehicle_w_ext`).

States, positions first and then their rates like every model's: the car body's 5 (``yc`` ...
``thetac``), the front bogie's 12 and the rear bogie's 12 (Bogie12's names prefixed ``front_`` and
``rear_``), then the 29 rates in the same order (the kernels keep each body's states together;
:class:`Vehicle` maps between the two). Inputs: ``V``, ``curvature``, ``cant``, ``a_gy``,
``a_gz`` at the car body's centre, each bogie's own ``curvature`` and ``cant`` (prefixed: on a transition
the front bogie is ``l_c`` ahead of the centre and the rear one ``l_c`` behind, as the FMU composition's
three TrackCurvature instances give them; :func:`track_inputs` makes these inputs from a layout), and the
track irregularity at the four wheelsets (Bogie12's inputs, prefixed). Given only the first five inputs,
the bogies take the centre's curvature and cant and perfect track. Outputs: both bogies' outputs
(prefixed) and the car body's. On flexible track (option ``track``) both bogies' track masses follow the 58
states (Bogie12's ``TRACK_STATES``, prefixed: the 16 positions, then the 16 rates).
"""
from __future__ import annotations

from typing import ClassVar, Mapping

import numpy as np

from .. import jit
from ..errors import ModelError
from ..parameters import ParameterSet, get_parameter_set
from ..units import G_ACC
from . import _fast
from ._fast import scratch
from .base import Model, Var
from .bogie12 import FRAME_TRAVEL_UNDER_CAR_BODY, NU_BASE, NU_IRR, NU_PORT, NU_TRACK, NWORK as BOGIE_NWORK, Bogie12
from .bogie12 import NX_TRACK, TRACK_STATES
from .bogie12 import outputs_kernel as bogie_outputs
from .bogie12 import port_forces
from .bogie12 import rhs_into as bogie_rhs_into
from .carbody import NOUT as CARBODY_NOUT, CarBody, body_accelerations, floor_accelerations, pivot_motion

NX_C = 10
NX_B = 24
NU_B = NU_TRACK + NU_PORT
NWORK = 1
BOGIE_NOUT = len(Bogie12.OUTPUTS)


def track_inputs(v: "Vehicle", layout, V: float, s0: float = 0.0):
    """``u(t)`` for :func:`railfmu.integrate.simulate`: the vehicle at speed ``V`` [m/s] on ``layout`` (a
    :class:`railfmu.models.track.Layout`), its front bogie at arc position ``s0 + V t`` [m], the car body's
    centre ``l_c`` and the rear bogie ``2 l_c`` behind; perfect track, no earthquake."""
    l_c = v.carbody_params["l_c"]
    u0 = np.zeros(len(v.INPUTS))
    u0[0] = V

    def u(t: float) -> np.ndarray:
        s = s0 + V * t
        out = u0.copy()
        out[1], out[2] = layout.at(s - l_c)
        out[5], out[6] = layout.at(s)
        out[7], out[8] = layout.at(s - 2.0 * l_c)
        return out
    return u


def vehicle_w_ext(bogie: ParameterSet, carbody: ParameterSet) -> float:
    """Static load [N] on each wheelset above its primary suspension: half a bogie's frame and a quarter of the
    car body, ``(m_t + m_c/2) g / 2`` (the bogies' ``W_ext`` in the vehicle)."""
    return 0.5 * (bogie["m_t"] + 0.5 * carbody["m_c"]) * G_ACC


#: The vehicle's inputs: the running inputs at the car body's centre, each bogie's curvature and cant, then the
#: track irregularity at the front bogie's two wheelsets and at the rear bogie's.
NU_TRACK_V = NU_BASE + 4


@jit.kernel
def _bogie_inputs(u, j, xc, pc, ub):
    """Bogie ``j``'s input row: the vehicle's running inputs with the bogie's own curvature and cant, its
    wheelsets' irregularity, the car body's motion at its pivot."""
    for i in range(NU_BASE):
        ub[i] = u[i]
    if len(u) > NU_BASE:
        ub[1] = u[NU_BASE + 2 * j]
        ub[2] = u[NU_BASE + 2 * j + 1]
        for i in range(2 * NU_IRR):
            ub[NU_BASE + i] = u[NU_TRACK_V + 2 * NU_IRR * j + i]
    else:
        for i in range(2 * NU_IRR):
            ub[NU_BASE + i] = 0.0
    pivot_motion(xc, u[1], pc, j, ub, NU_TRACK)


@jit.kernel
def bogie_states(pb):
    """States of one bogie in the kernels' vector: 24, or 40 on flexible track (its track masses')."""
    return NX_B + NX_TRACK if pb[0].track != 0 else NX_B


@jit.kernel
def rhs_into(x, u, prm, mats, det, out, work):
    """dx/dt of the 58 states (90 on flexible track) into ``out``. ``prm = (bogie record, car-body record)``,
    ``mats = (the bogie's matrices, the car body's)``."""
    pb = prm[0]
    pc = prm[1][0]
    mb = mats[0]
    nxb = bogie_states(pb)
    xc = scratch(NX_C)
    for i in range(NX_C):
        xc[i] = x[i]
    ub = scratch(NU_B)
    xb = scratch(NX_B + NX_TRACK)
    ob = scratch(NX_B + NX_TRACK)
    bw = scratch(BOGIE_NWORK)
    f = scratch(8)
    for j in range(2):
        _bogie_inputs(u, j, xc, pc, ub)
        o = NX_C + nxb * j
        for i in range(nxb):
            xb[i] = x[o + i]
        bogie_rhs_into(xb, ub, pb, mb, det, ob, bw)
        for i in range(nxb):
            out[o + i] = ob[i]
        port_forces(xb, ub, pb[0], mb[6], mb[7], f, 4 * j)
    for i in range(5):
        out[i] = xc[5 + i]
    body_accelerations(xc, u[0], u[1], u[2], u[3], u[4], f, 0, pc, out, 5)
    return 0.0


@jit.kernel
def outputs_kernel(x, u, prm, mats):
    """Both bogies' outputs (Bogie12's order), then the car body's (CarBody's order)."""
    pb = prm[0]
    pc = prm[1][0]
    mb = mats[0]
    y = np.empty(2 * BOGIE_NOUT + CARBODY_NOUT)
    xc = np.empty(NX_C)
    for i in range(NX_C):
        xc[i] = x[i]
    ub = np.empty(NU_B)
    nxb = bogie_states(pb)
    xb = np.empty(nxb)
    for j in range(2):
        _bogie_inputs(u, j, xc, pc, ub)
        for i in range(nxb):
            xb[i] = x[NX_C + nxb * j + i]
        yb = bogie_outputs(xb, ub, pb, mb)
        for i in range(BOGIE_NOUT):
            y[BOGIE_NOUT * j + i] = yb[i]
        pivot_motion(xc, u[1], pc, j, y, 2 * BOGIE_NOUT + 8 * j)
    acc = np.empty(len(x))
    rhs_into(x, u, prm, mats, np.empty(0), acc, np.empty(NWORK))
    floor_accelerations(xc, acc, 5, pc, y, 2 * BOGIE_NOUT + 16)
    return y


rhs_kernel, rk4_kernel = _fast.model_kernels("vehicle", rhs_into, NWORK)


def _prefixed(prefix: str, vs, what: str) -> list[Var]:
    return [Var(f"{prefix}_{v.name}", v.unit, f"{what}: {v.description}", v.start, v.feedthrough) for v in vs]


class Vehicle(_fast.CompiledKernels, Model):
    """A car body on two Cheng (2012) bogies, integrated in one piece (the reference of the FMU composition).

    Parameters
    ----------
    params : ParameterSet or str
        The bogies' set (both bogies alike; default ``cheng2012``); its ``W_ext`` is replaced by
        :func:`vehicle_w_ext`.
    carbody : ParameterSet or str
        The car body's set (default :attr:`CarBody.default_parameter_set`).
    contact_table_file : str
        Bogie12's contact table file (with ``geometry = "table_file"``).
    **options
        Bogie12's options (``normal_contact``, ``saturation``, ``geometry``, ``yaw_curvature``, ``track``);
        ``car_body_load`` is ``"port"``. On ``track = "flexible"`` both bogies' track masses (Bogie12's
        ``TRACK_STATES``, prefixed) follow the 58 states: their 16 positions, then their 16 rates.
    """

    name: ClassVar[str] = "vehicle"
    KERNELS = (rhs_kernel, outputs_kernel, rk4_kernel)
    default_parameter_set: ClassVar[str] = "cheng2012"
    DEFAULT_STEP: ClassVar[float] = Bogie12.DEFAULT_STEP
    OPTIONS = tuple(o for o in Bogie12.OPTIONS if o.name != "car_body_load")
    STATES: ClassVar[tuple[Var, ...]] = tuple(
        list(CarBody.STATES[:5]) + _prefixed("front", Bogie12.STATES[:12], "front bogie")
        + _prefixed("rear", Bogie12.STATES[:12], "rear bogie") + list(CarBody.STATES[5:])
        + _prefixed("front", Bogie12.STATES[12:], "front bogie") + _prefixed("rear", Bogie12.STATES[12:], "rear bogie"))
    INPUTS: ClassVar[tuple[Var, ...]] = tuple(
        [Var(v.name, v.unit, v.description + (" at the car body's centre" if v.name in ("curvature", "cant") else ""),
             v.start) for v in Bogie12.INPUTS[:NU_BASE]]
        + _prefixed("front", Bogie12.INPUTS[1:3], "at the front bogie's centre")
        + _prefixed("rear", Bogie12.INPUTS[1:3], "at the rear bogie's centre")
        + _prefixed("front", Bogie12.INPUTS[NU_BASE:NU_TRACK], "front bogie")
        + _prefixed("rear", Bogie12.INPUTS[NU_BASE:NU_TRACK], "rear bogie"))
    OUTPUTS: ClassVar[tuple[Var, ...]] = tuple(
        _prefixed("front", Bogie12.OUTPUTS, "front bogie") + _prefixed("rear", Bogie12.OUTPUTS, "rear bogie")
        + list(CarBody.OUTPUTS))
    #: Bogie12's limits under a car body (its frames' lateral travel FRAME_TRAVEL_UNDER_CAR_BODY) and CarBody's.
    STATE_LIMITS: ClassVar[Mapping[str, float]] = {
        **CarBody.STATE_LIMITS, **{f"{s}_{k}": (FRAME_TRAVEL_UNDER_CAR_BODY if k == "yt" else v)
                                   for s in ("front", "rear")
                                   for k, v in Bogie12.STATE_LIMITS.items()}}

    FILES = Bogie12.FILES

    def __init__(self, params: ParameterSet | str | None = None, carbody: ParameterSet | str | None = None,
                 *, contact_table_file: str = "", **options: str):
        if isinstance(carbody, str) or carbody is None:
            carbody = get_parameter_set(carbody or CarBody.default_parameter_set)
        self.carbody_params = carbody
        self.contact_table_file = str(contact_table_file or "")
        super().__init__(params, **options)

    def setup(self) -> None:
        w_ext = vehicle_w_ext(self.params, self.carbody_params)
        self.bogie_params = self.params.with_overrides({"W_ext": w_ext}, source="derived: vehicle_w_ext")
        self.bogie = Bogie12(self.bogie_params, car_body_load="port", contact_table_file=self.contact_table_file,
                             **self.options)
        self.carbody = CarBody(self.carbody_params)
        self.W_ext = w_ext
        # the start values of the curvature and cant inputs are the bogie set's (Cheng's 6250 m curve)
        b0 = {v.name: v.start for v in self.bogie.INPUTS[:NU_BASE]}
        start = {n: b0[n.rpartition("_")[2] if n.startswith(("front_", "rear_")) else n]
                 for n in ("curvature", "cant", "front_curvature", "front_cant", "rear_curvature", "rear_cant")}
        self.INPUTS = tuple(Var(v.name, v.unit, v.description, start.get(v.name, v.start), v.feedthrough)
                            for v in type(self).INPUTS)
        b, c = self.bogie, self.carbody
        self._py_args = (((b._row,), (c._row,)), (b._py_args[1], c._py_args[1]))
        self._fast = ((b._fast[0], c._fast[0]), (b._fast[1], c._fast[1])) if b._fast is not None else None
        # state order: the kernels keep [car body q, qd][front x][rear x]; STATES lists positions first
        nxb = NX_B + (NX_TRACK if self.options["track"] == "flexible" else 0)
        f, r = NX_C, NX_C + nxb
        perm = (list(range(5)) + list(range(f, f + 12)) + list(range(r, r + 12)) + list(range(5, 10))
                + list(range(f + 12, f + 24)) + list(range(r + 12, r + 24)))
        if nxb > NX_B:
            # on flexible track the bogies' track masses follow: both bogies' positions, then their rates
            h = NX_TRACK // 2
            perm += (list(range(f + NX_B, f + NX_B + h)) + list(range(r + NX_B, r + NX_B + h))
                     + list(range(f + NX_B + h, f + nxb)) + list(range(r + NX_B + h, r + nxb)))
            h_states = len(TRACK_STATES) // 2
            self.STATES = type(self).STATES + tuple(
                _prefixed("front", TRACK_STATES[:h_states], "front bogie")
                + _prefixed("rear", TRACK_STATES[:h_states], "rear bogie")
                + _prefixed("front", TRACK_STATES[h_states:], "front bogie")
                + _prefixed("rear", TRACK_STATES[h_states:], "rear bogie"))
            self._limits = np.array([self.STATE_LIMITS.get(v.name, np.inf) for v in self.STATES])
            self.DEFAULT_STEP = self.bogie.DEFAULT_STEP      # the flexible track's step
        self._perm = np.array(perm)

    # the public state vector lists all positions first (q, then dq/dt, like every model); the kernels keep
    # each body's states together
    def _to_kernel(self, x: np.ndarray) -> np.ndarray:
        k = np.empty(len(self._perm))
        k[self._perm] = x
        return k

    def _from_kernel(self, k: np.ndarray) -> np.ndarray:
        return np.asarray(k)[self._perm]

    def _check_fast_inputs(self, u) -> None:
        n = len(u)
        if n != NU_BASE and n != len(self.INPUTS):
            raise ModelError(f"{self.name}: {n} inputs given; give the {NU_BASE} running inputs or all "
                             f"{len(self.INPUTS)} ({', '.join(self.input_names())})")
        self.bogie._check_inputs(np.asarray(u[:NU_BASE], dtype=float))
        self._require_finite_inputs(u)

    def rhs(self, t: float, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        return self._from_kernel(self._evaluate(0, t, self._to_kernel(np.asarray(x, dtype=float)), u))

    def outputs(self, t: float, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        return self._evaluate(1, t, self._to_kernel(np.asarray(x, dtype=float)), u)

    def rk4_steps(self, x0, U, t0, dt, n):
        x = super().rk4_steps(self._to_kernel(np.asarray(x0, dtype=float)), U, t0, dt, n)
        return None if x is None else self._from_kernel(x)


__all__ = ["Vehicle", "track_inputs", "vehicle_w_ext"]

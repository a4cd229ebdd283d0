"""A rigid car body on two bogies: lateral, vertical, roll, yaw and pitch, loaded through its pivots.

Degrees of freedom (track-following axes of ``model_spec.md`` 0.1 at the car body's centre: ``x``
forward, ``y`` to the left, ``z`` up; all measured from static equilibrium): lateral ``yc``, vertical
``zc``, roll ``phic`` (+ left side up), yaw ``psic`` (+ nose left, from the track tangent at the car
centre) and pitch ``thetac`` (+ nose down: right-handed about ``+y``). 10 states ``[q, dq/dt]``.

The car body rests on two pivots, the points of the car body above the bogie centres
(``x = +l_c`` front, ``-l_c`` rear) at the height of the secondary suspension, ``h_c`` below the
centre of gravity. Each bogie's secondary suspension lives in that bogie (its Bogie12 ``body_*``
port): the car body gives the bogie its motion at the pivot, in that bogie's track axes, and takes back
the force and moments the suspension puts on it there (``pivot<i>_Fy``, ``_Fz``, ``_Mx``, ``_Mz``).
The motion at pivot ``i`` (``x_i = +-l_c``), by the kinematics of a rigid body and the curve:

* lateral ``yc + x_i psic + h_c phic + kappa x_i^2/2`` (the versine: the track centre line at ``x_i``
  lies ``kappa x_i^2/2`` to the right of the car centre's tangent), vertical ``zc - x_i thetac``, roll
  ``phic``, yaw ``psic + x_i kappa`` (the bogie's track tangent is turned by ``-x_i kappa``);

and the loads on the car body are the transposed map (virtual work), so that what the bogie's
suspension gives and what the car body takes are one force: lateral ``sum F_y``, vertical ``sum F_z``,
roll ``sum (M_x + h_c F_y)``, yaw ``sum (M_z + x_i F_y)``, pitch ``-sum x_i F_z``.

Body loads, as on the bogie's bodies (spec 0.2): the quasi-static curving and earthquake accelerations
``a_lat = V^2 kappa - g phi_se - a_gy`` (lateral, on the mass) and ``a_ver - g`` with
``a_ver = g + V^2 kappa phi_se + a_gz`` (vertical); the weight, carried by the secondary springs at the
pivots ``h_c`` below the centre of gravity, tips the rolled or pitched body further:
``m_c a_ver h_c phic`` in roll and ``m_c a_ver h_c thetac`` in pitch (the static spring forces acting
on the displaced pivots). Weight itself is carried about the static equilibrium: at rest on perfect
track every load is zero.

Simplifications, named: one curvature and cant for the whole car body (its centre's), which is exact
on constant curves and tangent track and first order through transitions; the small turn ``x_i kappa``
between the car body's and a bogie's track axes is not applied to the pivot forces (the port forces
have no longitudinal component); the secondary suspension's lateral force acts horizontally at the
pivot height.

References
----------
A. H. Wickens, Fundamentals of Rail Vehicle Dynamics, Swets & Zeitlinger (2003), ch. 1 and 7 (car
body on its secondary suspension, the rigid-body modes).
S. Iwnicki (ed.), Handbook of Railway Vehicle Dynamics, CRC Press (2006), ch. 6 and 10.
"""
from __future__ import annotations

from typing import ClassVar, Mapping

import numpy as np

from .. import jit
from ..errors import ModelError, ParameterError
from ..units import G_ACC
from . import _fast
from .base import MAX_SPEED, Model, Var

_DOF = (("yc", "m", "lateral displacement of the car body's centre of gravity (+ left)"),
        ("zc", "m", "vertical displacement of the car body's centre of gravity from static equilibrium (+ up)"),
        ("phic", "rad", "roll of the car body (+ left side up)"),
        ("psic", "rad", "yaw of the car body relative to the track tangent at its centre (+ nose left)"),
        ("thetac", "rad", "pitch of the car body (+ nose down)"))
_RATE_UNIT = {"m": "m/s", "rad": "rad/s"}
_PIVOT = (("y", "m", "lateral displacement (+ left) of the car body at the pivot, from the track centre line there"),
          ("z", "m", "vertical displacement (+ up) of the car body at the pivot from static equilibrium"),
          ("phi", "rad", "roll of the car body (+ left side up)"),
          ("psi", "rad", "yaw of the car body relative to the track tangent at the bogie's centre (+ nose left)"))
_LOADS = (("Fy", "N", "lateral force (+ left)"), ("Fz", "N", "vertical force (+ up)"),
          ("Mx", "N.m", "roll moment (+ left side up)"), ("Mz", "N.m", "yaw moment (+ nose left)"))
_PIVOTS = (("1", "front"), ("2", "rear"))
_FLOOR = (("1", "above the front bogie"), ("0", "at the centre"), ("2", "above the rear bogie"))

#: Inputs before the pivot loads (V, curvature, cant, a_gy, a_gz), as Bogie12's.
NU_BASE = 5
#: The parameter record of the kernels (SI): mass ``m``, roll, pitch and yaw inertias ``i_x``, ``i_y``,
#: ``i_z``, centre-of-gravity height above the pivots ``h``, pivot semi-spacing ``l``, height of the
#: centre of gravity above the floor ``h_f`` and the floor points' distance from the centre ``l_f``.
RECORD = jit.RecordType("CarBodyRecord", (("m", float), ("i_x", float), ("i_y", float), ("i_z", float),
                                          ("h", float), ("l", float), ("h_f", float), ("l_f", float)))
NWORK = 1
#: Outputs: the motion at the two pivots (8 each), then lateral and vertical floor accelerations.
NOUT = 16 + 6


@jit.kernel
def pivot_motion(x, kap, p, j, out, o):
    """The car body's motion at pivot ``j`` (0 front, 1 rear) into ``out[o:o + 8]``: lateral, vertical,
    roll, yaw [m, m, rad, rad] in that bogie's track axes, then their rates (``x`` the 10 states)."""
    xi = p.l if j == 0 else -p.l
    h = p.h
    out[o] = x[0] + xi * x[3] + h * x[2] + 0.5 * kap * xi * xi
    out[o + 1] = x[1] - xi * x[4]
    out[o + 2] = x[2]
    out[o + 3] = x[3] + xi * kap
    out[o + 4] = x[5] + xi * x[8] + h * x[7]
    out[o + 5] = x[6] - xi * x[9]
    out[o + 6] = x[7]
    out[o + 7] = x[8]


@jit.kernel
def body_accelerations(x, V, kap, cant, agy, agz, f, o, p, out, oo):
    """The car body's accelerations ``(yc, zc, phic, psic, thetac)''`` [m/s^2, rad/s^2] into
    ``out[oo:oo + 5]`` under the pivot loads ``f[o:o + 8]`` (front ``Fy, Fz, Mx, Mz``, then rear)."""
    a_lat = V * V * kap - G_ACC * cant - agy
    a_ver = G_ACC + V * V * kap * cant + agz
    m, h, l = p.m, p.h, p.l
    Fy1, Fz1, Mx1, Mz1 = f[o], f[o + 1], f[o + 2], f[o + 3]
    Fy2, Fz2, Mx2, Mz2 = f[o + 4], f[o + 5], f[o + 6], f[o + 7]
    out[oo] = (Fy1 + Fy2 + m * a_lat) / m
    out[oo + 1] = (Fz1 + Fz2 - m * (a_ver - G_ACC)) / m
    out[oo + 2] = (Mx1 + Mx2 + h * (Fy1 + Fy2) + m * a_ver * h * x[2]) / p.i_x
    out[oo + 3] = (Mz1 + Mz2 + l * (Fy1 - Fy2)) / p.i_z
    out[oo + 4] = (-l * (Fz1 - Fz2) + m * a_ver * h * x[4]) / p.i_y


@jit.kernel
def rhs_into(x, u, prm, mats, det, out, work):
    """dx/dt of the 10 states into ``out`` (``u``: V, curvature, cant, a_gy, a_gz, then the pivot loads)."""
    p = prm[0]
    for i in range(5):
        out[i] = x[5 + i]
    body_accelerations(x, u[0], u[1], u[2], u[3], u[4], u, NU_BASE, p, out, 5)
    return 0.0


@jit.kernel
def floor_accelerations(x, acc, oa, p, out, o):
    """Lateral and vertical accelerations [m/s^2] of the floor points above the front bogie, at the centre and
    above the rear bogie (``x = l_f, 0, -l_f``, ``h_f`` below the centre of gravity) into ``out[o:o + 6]``,
    from the body's accelerations ``acc[oa:oa + 5]``: track-following axes, without the quasi-static
    lateral acceleration of the curve."""
    for k in range(3):
        xf = p.l_f if k == 0 else (0.0 if k == 1 else -p.l_f)
        out[o + 2 * k] = acc[oa] + xf * acc[oa + 3] + p.h_f * acc[oa + 2]
        out[o + 2 * k + 1] = acc[oa + 1] - xf * acc[oa + 4]


@jit.kernel
def outputs_kernel(x, u, prm, mats):
    """The outputs in ``CarBody.OUTPUTS`` order."""
    p = prm[0]
    y = np.empty(NOUT)
    pivot_motion(x, u[1], p, 0, y, 0)
    pivot_motion(x, u[1], p, 1, y, 8)
    acc = np.empty(10)
    rhs_into(x, u, prm, mats, np.empty(0), acc, np.empty(NWORK))
    floor_accelerations(x, acc, 5, p, y, 16)
    return y


rhs_kernel, rk4_kernel = _fast.model_kernels("carbody", rhs_into, NWORK)


def _inputs() -> tuple[Var, ...]:
    out = [Var("V", "m/s", "forward speed (> 0)", start=300.0 / 3.6),
           Var("curvature", "1/m", "track curvature 1/R at the car body's centre (+ = curve to the right)", start=0.0),
           Var("cant", "rad", "cant angle at the car body's centre (+ = left rail higher)", start=0.0),
           Var("a_gy", "m/s2", "lateral ground (earthquake) acceleration in track axes (+y)", start=0.0),
           Var("a_gz", "m/s2", "vertical ground (earthquake) acceleration in track axes (+z)", start=0.0)]
    for i, b in _PIVOTS:
        out += [Var(f"pivot{i}_{n}", u, f"{d} of the {b} bogie's secondary suspension on the car body at its pivot "
                                        f"(the {b} Bogie12's body_{n} output)", start=0.0) for n, u, d in _LOADS]
    return tuple(out)


def _outputs() -> tuple[Var, ...]:
    out = []
    for i, b in _PIVOTS:
        out += [Var(f"pivot{i}_{n}", u, f"{d} at the {b} pivot (the {b} Bogie12's body_{n} input)")
                for n, u, d in _PIVOT]
        out += [Var(f"pivot{i}_{n}_dot", _RATE_UNIT[u], f"rate of pivot{i}_{n} (the {b} Bogie12's body_{n}_dot input)")
                for n, u, _ in _PIVOT]
    for k, where in _FLOOR:
        out.append(Var(f"ay_floor{k}", "m/s2", f"lateral acceleration of the floor {where} (track-following axes, "
                                               "without the curve's quasi-static part)"))
        out.append(Var(f"az_floor{k}", "m/s2", f"vertical acceleration of the floor {where}"))
    return tuple(out)


class CarBody(_fast.CompiledKernels, Model):
    """A rigid car body (lateral, vertical, roll, yaw, pitch) on two bogies' secondary suspensions.

    Inputs (SI): ``V``, ``curvature``, ``cant``, ``a_gy``, ``a_gz`` as Bogie12's, and the loads of the two
    bogies' secondary suspensions at the pivots (their ``body_*`` outputs). Outputs: the car body's motion
    at each pivot (the bogies' ``body_*`` inputs) and the floor accelerations above the bogies and at the
    centre. Parameters: a car-body set (``railfmu.parameters.carbody``).
    """

    name: ClassVar[str] = "carbody"
    KERNELS = (rhs_kernel, outputs_kernel, rk4_kernel)
    default_parameter_set: ClassVar[str] = "carbody_mpe2019"
    #: Default fixed RK4 step [s]: the car body's own modes are below 2 Hz; the step follows the bogie's.
    DEFAULT_STEP: ClassVar[float] = 5.0e-4

    STATES: ClassVar[tuple[Var, ...]] = tuple(
        [Var(n, u, d) for n, u, d in _DOF] + [Var(f"{n}_dot", _RATE_UNIT[u], f"rate of {n}") for n, u, _ in _DOF])
    INPUTS: ClassVar[tuple[Var, ...]] = _inputs()
    OUTPUTS: ClassVar[tuple[Var, ...]] = _outputs()
    #: Beyond these the car body has left its suspension's travel by far (its bump stops are a few cm away).
    STATE_LIMITS: ClassVar[Mapping[str, float]] = {
        **{n: 0.5 for n in ("yc", "zc")}, **{n: 0.2 for n in ("phic", "psic", "thetac")},
        **{f"{n}_dot": 5.0 for n in ("yc", "zc")}, **{f"{n}_dot": 5.0 for n in ("phic", "psic", "thetac")}}

    NEED: ClassVar[tuple[str, ...]] = ("m_c", "I_cx", "I_cy", "I_cz", "h_c", "l_c", "h_floor", "l_floor")

    def setup(self) -> None:
        p = self.params
        missing = [k for k in self.NEED if k not in p]
        if missing:
            raise ParameterError(f"model {self.name!r}: parameter set {p.name!r} lacks {', '.join(missing)}; "
                                 f"use a car-body set such as {self.default_parameter_set!r}")
        v = {k: p[k] for k in self.NEED}
        self.m_c = v["m_c"]
        self._row = RECORD.row(dict(m=v["m_c"], i_x=v["I_cx"], i_y=v["I_cy"], i_z=v["I_cz"], h=v["h_c"],
                                    l=v["l_c"], h_f=v["h_floor"], l_f=v["l_floor"]))
        self._set_kernel_args(RECORD, self._row, np.zeros(1))

    def native_input_bounds(self, nu: int):
        return _fast.speed_bounds(nu, MAX_SPEED) if nu == len(self.INPUTS) else None

    def _check_fast_inputs(self, u) -> None:
        V = float(u[0])
        if not 0.0 < V <= MAX_SPEED:
            raise ModelError(f"{self.name}: input V = {V!r} m/s must be a finite speed > 0 and at most "
                             f"{MAX_SPEED:g} m/s; give V in (0, {MAX_SPEED:g}] m/s")
        if len(u) != len(self.INPUTS):
            raise ModelError(f"{self.name}: {len(u)} inputs given; give all {len(self.INPUTS)} "
                             f"({', '.join(self.input_names())})")
        self._require_finite_inputs(u)


__all__ = ["CarBody"]

"""The 12-DOF high-speed bogie of Cheng, Chen & Yang (2012) on curved, canted track.

Degrees of freedom: lateral ``y``, vertical ``z``, roll ``phi`` and yaw ``psi``
of the front wheelset (1), the rear wheelset (2) and the bogie frame (t), in
the track-following frame of ``model_spec.md`` 0.1 (``x`` forward, ``y`` to the
left = towards the outer rail, ``z`` up; ``z`` measured from static
equilibrium). 24 states ``[q, dq/dt]``.

Structure of the right-hand side
--------------------------------
* Suspension: every primary and secondary spring and damper is one
  :class:`~railfmu.models.suspension.Element`; the assembled ``K`` and ``C``
  apply each element's force with opposite signs to the two bodies it joins
  (Newton's third law by construction; this also restores the terms the paper
  drops from its eq. 17c). The curve enters the primary suspension as imposed
  deflections: the yaw of each wheelset's local track tangent, ``-x_i*kappa``,
  and the versine ``x_i^2*kappa/2`` (``yaw_curvature = "corrected"``, spec 1.7);
  ``"paper"`` drops both, as the paper's eq. (16d) does.
* Wheel-rail contact per wheel in plain float arithmetic: rolling radius and
  contact angle from the geometry (G0 cone on knife edge, G1 plus flange
  spring, G2 piecewise profile), normal force by penalty (N-B), constraint
  (N-A) or the paper's constant load (N-P) (spec 0.6), creepages of eqs.
  (10)-(11), Kalker's linear forces, saturation (per wheel by default), and the
  transformation to track axes of eqs. (12)-(13).
* Body loads: the quasi-static curving and earthquake accelerations
  ``a_lat = V^2*kappa - g*phi_se - a_gy`` and ``a_ver = g + V^2*kappa*phi_se + a_gz``
  (spec 0.2) on every body and on the external load ``W_ext`` (applied to the
  wheelsets at height ``h``, spec C-15), and the wheelset gyroscopic moments.

Track irregularity (inputs ``alignment<w>``, ``level<w>``, ``cross_level<w>``, ``gauge<w>`` and
their rates per wheelset ``w``, the outputs of the TrackIrregularity FMU; all 0 = perfect track,
bit-identical to the model without them). The rails move, the frame of reference does not:
the contact geometry sees the wheelset's shift relative to each rail, ``y - y_a -+ g/2``
(:func:`rail_relative`), so the rolling radii, contact angles, flange force and the lateral
arms of the contact forces follow the alignment and the gauge; the rails' heights
``z_l +- c/2`` raise the penetration of the penalty contact (N-B) and, under N-A, the slaved
bounce and roll (roll by ``c/(2a)``); the N-P constant loads do not see them. The rates enter
through the penetration rate of the contact damping (``c_c``), and under N-A through the slaved
roll rate in the lateral creepage's ``r*phid`` term. The lateral creepage itself keeps
``(yd - V psi)/V``: written relative to a rail at ``y_a`` heading ``y_a'``, ``(yd - V y_a')/V -
(psi - y_a')`` is the same quantity, since the rails stand still.

Flexible track (option ``track = "flexible"``, docs/track.md): under each wheel a moving track mass per
rail, laterally and vertically, on the track's stiffness and damping (:func:`track_mass_rates`, 16 more
states after the 24). The contact then acts between the wheel and the displaced rail (:func:`rails_at`: the
shift relative to the rail falls by its lateral deflection, its height rises by its vertical one, the lateral
creepage is relative to the rail's lateral velocity), and each track mass takes the opposite of its wheel's
lateral and vertical contact force. Off (the default), nothing of it is computed.

Departures from the spec's first-order text, each exact where the spec is
linearised and equal to it to first order: creep-force and spin-moment
directions use ``cos``/``sin`` of the contact-plane angle ``delta + phi``
(needed for the 69 deg flange of G2); the spin creepage uses
``sin(delta)/r0``; the wheel spin is eliminated quasi-statically,
``Omega = 2V/(r_L + r_R)`` (which is ``V/r0`` exactly for G0/G1, and removes
the spurious net longitudinal creep of G2 in flange contact, spec 2.5); the
weight part of the external-load roll moment carries ``a_ver/g``. The
longitudinal normal-force component and the exact longitudinal contact
position on a yawed cone are neglected (spec 1.6: yaw terms of order
``W0*a*lam*psi``, about 0.1 % of the primary yaw stiffness).

References
----------
Y.-C. Cheng, C.-K. Chen, C.-J. Yang, "Derailment analysis of high-speed railway
vehicle bogies", Applied Mechanics and Materials 110-116 (2012) 186-195,
eqs. (1)-(22).

S.-Y. Lee, Y.-C. Cheng, "Hunting stability analysis of high-speed railway
vehicle trucks on tangent tracks", J. Sound Vib. 282 (2005) 881-898 (the
10-DOF model the paper builds on).

V. K. Garg, R. V. Dukkipati, Dynamics of Railway Vehicle Systems, Academic
Press (1984), ch. 5-6 (normal forces, creepages, gyroscopic terms).

``shared/model_spec.md`` sections 0 and 1 (reconstruction and resolutions).
"""
from __future__ import annotations

import math
from dataclasses import replace
from enum import IntEnum
from typing import ClassVar, Mapping

import numpy as np

from .. import jit
from ..contact.contact_table import MODEL_GEOMETRIES, WheelTable, model_geometry
from ..contact.external_table import ExternalTableGeometry
from ..contact.geometry import (GEOMETRY_FIELDS, ConeFlangeSpring, ConeKnifeEdge, GeometryKind, PiecewiseProfile,
                                flange_force_lr, wheelset_geometry_lr, wheelset_rise_lr)
from ..contact.kalker import kalker_forces
from ..contact.saturation import SaturationCode, saturate_wheelset, saturation_code
from ..errors import ModelError, ParameterError
from ..parameters import ParameterSet
from ..units import G_ACC
from . import _fast
from .base import GEOMETRY_OPTION, MAX_SPEED, TABLE_FILE_GEOMETRY, FileParameter, Model, Option, Var
from .suspension import Element, assemble, imposed_force_matrix

# ---------------------------------------------------------------- variable tables
_DOF_KINDS = (("y", "m", "lateral displacement of the {body} (+ towards the left/outer rail)"),
              ("z", "m", "vertical displacement of the {body} from static equilibrium (+ up)"),
              ("phi", "rad", "roll of the {body} (+ left side up)"),
              ("psi", "rad", "yaw of the {body} relative to {tangent} (+ nose left)"))
_BODIES = (("1", "front wheelset", "its local track tangent"), ("2", "rear wheelset", "its local track tangent"),
           ("t", "bogie frame", "the track tangent at its centre"))
#: (name, unit, description) of the 12 degrees of freedom, in state order.
_DOF = tuple((kind + suffix, unit, text.format(body=body, tangent=tangent))
             for suffix, body, tangent in _BODIES for kind, unit, text in _DOF_KINDS)
_RATE_UNIT = {"m": "m/s", "rad": "rad/s"}

_WHEELS = ("L1", "R1", "L2", "R2")
_WHEEL_TEXT = {"L1": "front-left (outer)", "R1": "front-right (inner)",
               "L2": "rear-left (outer)", "R2": "rear-right (inner)"}


def _outputs() -> tuple[Var, ...]:
    out: list[Var] = []
    for w in _WHEELS:
        out.append(Var(f"QP_{w}", "1", f"derailment quotient Q/P of the {_WHEEL_TEXT[w]} wheel: lateral rail "
                                       "force on the wheel towards the track centre over its vertical load "
                                       "(Cheng eq. 22, sign of model_spec.md 1.9)"))
    out.append(Var("QP_signed_L1", "1", "front-left Q/P in the paper's literal sign (lateral force along +y over P)"))
    for w in _WHEELS:
        out.append(Var(f"P_{w}", "N", f"vertical wheel load of the {_WHEEL_TEXT[w]} wheel (normal + creep, track axes)"))
    for w in _WHEELS:
        out.append(Var(f"Q_{w}", "N", f"lateral rail force on the {_WHEEL_TEXT[w]} wheel towards the track "
                                      "centre (normal + creep + flange)"))
    for w in _WHEELS:
        out.append(Var(f"Fy_{w}", "N", f"lateral creep force on the {_WHEEL_TEXT[w]} wheel (track axes, +y)"))
    for w in _WHEELS:
        out.append(Var(f"Fx_{w}", "N", f"longitudinal creep force on the {_WHEEL_TEXT[w]} wheel (track axes)"))
    for w in _WHEELS:
        out.append(Var(f"alpha_{w}", "1", f"creep saturation factor of the {_WHEEL_TEXT[w]} wheel (1 = linear)"))
    for w in _WHEELS:
        out.append(Var(f"flange_{w}", "1", f"1 when the {_WHEEL_TEXT[w]} wheel is past the flange clearance, else 0"))
    out.append(Var("F_flange_1", "N", "lateral flange force on the front wheelset (G1), +y"))
    out.append(Var("F_flange_2", "N", "lateral flange force on the rear wheelset (G1), +y"))
    out.append(Var("a_lat", "m/s2", "lateral track-frame acceleration load V^2*kappa - g*cant - a_gy (+ outward)"))
    for i, ws in ((1, "front"), (2, "rear")):
        out.append(Var(f"SumY_{i}", "N", f"track-shift force of the {ws} wheelset, EN 14363 Sum Y = Y_L - Y_R with "
                                         "each wheel's Y (output Q_<wheel>) towards the track centre: the "
                                         "wheelset's lateral force on the track, + to the left (Prud'homme)"))
    out.append(Var("ay_t", "m/s2", "lateral acceleration of the bogie frame at its centre (track-following "
                                   "axes, the d2yt/dt2 of the equations of motion)"))
    out.append(Var("ay_t1", "m/s2", "lateral acceleration of the bogie frame above the front wheelset "
                                    "(yt + L1*psit), the EN 14363 running-stability signal"))
    out.append(Var("ay_t2", "m/s2", "lateral acceleration of the bogie frame above the rear wheelset (yt - L1*psit)"))
    for w in _WHEELS:
        out.append(Var(f"delta_{w}", "rad", f"contact-plane angle of the {_WHEEL_TEXT[w]} wheel to the track "
                                            "plane (contact angle plus wheelset roll), for Nadal's limit"))
    for n, u, d in _PORT_FORCES:
        out.append(Var(f"body_{n}", u, f"{d} the secondary suspension puts on the car body at this bogie's pivot "
                                       "(track axes; the CarBody FMU's pivot<i>_" + n + " input)"))
    for w in _WHEELS:
        out.append(Var(f"rail_y_{w}", "m", f"lateral deflection (+ left) of the rail under the {_WHEEL_TEXT[w]} "
                                           "wheel, the moving track mass's (0 on rigid track)", feedthrough=False))
        out.append(Var(f"rail_z_{w}", "m", f"vertical deflection (+ up) of the rail under the {_WHEEL_TEXT[w]} "
                                           "wheel from its static deflection, the moving track mass's (0 on rigid "
                                           "track)", feedthrough=False))
    return tuple(out)


#: The states of the flexible track's moving masses (``track = "flexible"``), after Bogie12's 24.
_TRACK_STATES = tuple(
    [Var(f"{k}r_{w}", "m", f"{'lateral (+ left)' if k == 'y' else 'vertical (+ up, from the static deflection)'} "
                           f"displacement of the moving track mass under the {_WHEEL_TEXT[w]} wheel")
     for w in _WHEELS for k in ("y", "z")])
TRACK_STATES = _TRACK_STATES + tuple(Var(f"{v.name}_dot", "m/s", f"rate of {v.name}") for v in _TRACK_STATES)
#: Largest |displacement| [m] and |rate| [m/s] of a track mass that is still elastic track: 20 mm, ten times the
#: static deflection of a soft track under a 100 kN wheel.
TRACK_STATE_LIMITS = {**{v.name: 0.02 for v in _TRACK_STATES}, **{f"{v.name}_dot": 5.0 for v in _TRACK_STATES}}
#: RK4 step [s] an instance on flexible track recommends (its ``DEFAULT_STEP``; the FMU steps at it when the
#: importer leaves ``solver_step`` alone): the wheel on the vertical track mass through the contact stiffness is a
#: 360 Hz mode (-60 +- 2263i 1/s at 250 km/h, against the rigid track's 213 Hz), and in flange contact on the
#: S1002 table the lateral track mass against the contact's lateral stiffness k_c tan^2(delta) is near 1.6 kHz,
#: beyond RK4's stability at 0.5 ms and 0.25 ms (measured: the runs diverge); at 0.1 ms a 2 s run stays
#: within 2e-5 (y1) and 1.3e-4 (Q/P) of a 25 us reference on G1 at 300 km/h, 2.3e-3 and 1.4e-2 on S1002 at
#: 180 km/h in flange contact (docs/track.md, "Flexible track").
FLEXIBLE_TRACK_STEP = 1.0e-4
#: The fields of the moving track masses in a parameter set (railfmu.parameters.track_zhai2004).
TRACK_FIELDS = ("m_ry", "k_ry", "c_ry", "m_rz", "k_rz", "c_rz")


#: The car-body port: the car body's motion at the pivot (inputs) and the secondary suspension's loads on it
#: (outputs), in the bogie's track axes.
_PORT_MOTION = (("y", "m", "lateral displacement (+ left) of the car body at this bogie's pivot (the point of the "
                           "car body above the bogie centre, at the secondary suspension's height), from the track "
                           "centre line there"),
                ("z", "m", "vertical displacement (+ up) of the car body at this bogie's pivot from static "
                           "equilibrium (bounce and the pitch's share)"),
                ("phi", "rad", "roll of the car body (+ left side up)"),
                ("psi", "rad", "yaw of the car body relative to the track tangent at this bogie's centre (+ nose left)"))
_PORT_FORCES = (("Fy", "N", "lateral force (+ left)"), ("Fz", "N", "vertical force (+ up)"),
                ("Mx", "N.m", "roll moment (+ left side up)"), ("Mz", "N.m", "yaw moment (+ nose left)"))


def _port_inputs() -> tuple[Var, ...]:
    """The car body's motion at the pivot (CarBody's pivot<i>_* outputs; all 0: Cheng's car body fixed to the
    track frame)."""
    out = [Var(f"body_{n}", u, d + "; 0 = Cheng's car body fixed to the track", start=0.0) for n, u, d in _PORT_MOTION]
    out += [Var(f"body_{n}_dot", _RATE_UNIT[u], f"rate of body_{n}", start=0.0) for n, u, _ in _PORT_MOTION]
    return tuple(out)


_IRR_TEXT = (("alignment", "m", "lateral alignment of the track centre line (> 0 to the left)"),
             ("level", "m", "vertical level of the track centre line (> 0 up)"),
             ("cross_level", "m", "cross-level: height of the left rail above the right rail (> 0 left high)"),
             ("gauge", "m", "gauge deviation from nominal (> 0 wider; each rail moves out by half of it)"))


def _irregularity_inputs() -> tuple[Var, ...]:
    """Track irregularity at each wheelset (TrackIrregularity's outputs; 0 = perfect track)."""
    out = []
    for w, ws in ((1, "front"), (2, "rear")):
        out += [Var(f"{n}{w}", u, f"track irregularity at the {ws} wheelset: {d}", start=0.0)
                for n, u, d in _IRR_TEXT]
        out += [Var(f"{n}_rate{w}", "m/s", f"rate V*d/ds of the {n.replace('_', '-')} at the {ws} wheelset",
                    start=0.0) for n, _, _ in _IRR_TEXT]
    return tuple(out)


#: The track under the wheels, in Bogie12 and the Vehicle (docs/track.md, "Flexible track").
TRACK_OPTION = Option("track", "the track under the wheels: rigid (the rails move only by the irregularity "
                               "inputs) or flexible (a moving track mass per rail under each wheel, laterally "
                               "and vertically, on the track's stiffness and damping: parameters m_ry ... c_rz, "
                               "16 more states)", ("rigid", "flexible"), "rigid")


# ---------------------------------------------------------------- the right-hand side, once
class NormalContact(IntEnum):
    """Code of the normal-contact option in the parameter record (field ``normal``, spec 0.6)."""

    PENALTY = 0       #: N-B
    CONSTRAINED = 1   #: N-A
    PAPER = 2         #: N-P


#: The parameter record of the kernels: the geometry (:data:`~railfmu.contact.geometry.GEOMETRY_FIELDS`,
#: ``d_f`` the set's flange clearance for every geometry) and, in SI: half contact spacing ``a``,
#: static wheel load ``n0``, wheelset load ``w0``, the wheelset's vertical load under the vertical
#: acceleration ``a_ver``, ``w_fix + w_var*a_ver/g``, external-load moment arm times load ``h_wext``,
#: laterally loaded mass ``m_load``, frame mass ``m_t``, Kalker coefficients, friction, wheel spin
#: inertia ``i_wy``, penalty stiffness and damping, the normal-contact and saturation codes, the
#: half wheelbase ``l1`` (for the frame acceleration above each wheelset), the clearance ``d_bs`` and
#: stiffness ``k_bs`` of the secondary lateral bump stops (``k_bs = 0``: none, Cheng's bogie), and the track:
#: ``track`` 0 rigid, 1 flexible, with the moving track mass of each rail, laterally ``m_ry``, ``k_ry``,
#: ``c_ry`` and vertically ``m_rz``, ``k_rz``, ``c_rz`` (:func:`track_mass_rates`); the non-zero entries of the
#: suspension's 12 x 12 ``K`` and ``C`` (``sus_*``, :func:`suspension_pattern`); on the cones G0 and G1, whose
#: contact angle is ``lam`` at every shift, the spin creepage's term ``sin(lam)/r0`` [1/m] (``cone_spin``, 0 on
#: the other geometries).
RECORD = jit.RecordType("Bogie12Record", GEOMETRY_FIELDS + (
    ("a", float), ("n0", float), ("w0", float), ("w_fix", float), ("w_var", float), ("h_wext", float),
    ("m_load", float), ("m_t", float),
    ("f11", float), ("f12", float), ("f22", float), ("f33", float), ("mu", float), ("i_wy", float),
    ("k_c", float), ("c_c", float), ("normal", int), ("sat", int), ("l1", float), ("d_bs", float),
    ("k_bs", float), ("track", int), ("m_ry", float), ("k_ry", float), ("c_ry", float), ("m_rz", float),
    ("k_rz", float), ("c_rz", float), ("cone_spin", float), ("sus_kp", (int, 13)), ("sus_kc", (int, 144)),
    ("sus_kv", (float, 144)), ("sus_cp", (int, 13)), ("sus_cc", (int, 144)), ("sus_cv", (float, 144))))
#: Detail entries per wheelset written by :func:`wheelset_loads`.
NDET = 17
#: Scratch floats of one right-hand-side evaluation: 40 for the coordinates, rates and loads, then room for
#: the per-wheel details the flexible track needs when the caller asks for none (``det`` shorter than 2 NDET).
NWORK = 40 + 2 * NDET
#: Inputs before the track irregularity (V, curvature, cant, a_gy, a_gz), and the irregularity
#: inputs per wheelset (alignment, level, cross-level, gauge and their four rates).
NU_BASE = 5
NU_IRR = 8
#: Inputs up to the car-body port, and the port: the car body's lateral, vertical, roll and yaw at this
#: bogie's pivot and their four rates (:data:`PORT_INPUTS`).
NU_TRACK = NU_BASE + 2 * NU_IRR
NU_PORT = 8
#: Coordinates of the secondary suspension: the 12 of the bogie, then the car body's 4 at the pivot.
NQ_PORT = 12 + 4
#: Largest lateral travel of the frame [m] that is still physical when a car body's load comes through the port
#: (``car_body_load = "port"``): the frame stands off the wheelsets by the primary springs' deflection as well
#: (at 500 km/h on Cheng's uncanted 6250 m curve, 14 t of car body on 4 K_py: 28 mm beyond the wheelsets).
FRAME_TRAVEL_UNDER_CAR_BODY = 0.1
#: Optional parameters [m], 0 when a set lacks them: the secondary lateral element's height above the frame's
#: CG (``h_sy_t``) and above the pivot on the car body (``h_sy_c``); the vertical elements stay at the frame's CG
#: and the pivot (docs/decisions.md, "The Cooperrider car").
SECONDARY_LATERAL_HEIGHTS = ("h_sy_t", "h_sy_c")
#: States of the 12-DOF bogie, and the states the flexible track adds after them: the lateral and vertical
#: displacements of the moving track masses under the four wheels (``yr_L1, zr_L1, yr_R1, zr_R1`` of the
#: front wheelset, then the rear), then their 8 rates.
NX = 24
NX_TRACK = 16
#: Outputs without the track masses' displacements, and with them.
NOUT_BASE = 45
NOUT = NOUT_BASE + 8
#: Finite-difference step of :func:`kinematic` [m].
KIN_STEP = 1e-7


@jit.kernel
def kinematic(p, yL, yR):
    """Kinematic bounce and roll of a wheelset relative to its rails, and their derivatives d/dy.

    ``yL``, ``yR`` [m] are its shifts relative to the left and the right rail
    (:func:`~railfmu.contact.geometry.wheelset_geometry_lr`; both ``y`` on nominal track). On knife-edge
    rails the axle ends rise by ``r - r0``; on the profiled rails of the table geometry by the
    table's rise (:func:`~railfmu.contact.geometry.wheelset_rise_lr`).
    """
    a, r0 = p.a, p.r0
    if p.geo == GeometryKind.TABLE:
        h = KIN_STEP
        hL, hR = wheelset_rise_lr(p, yL, yR)
        hLp, hRp = wheelset_rise_lr(p, yL + h, yR + h)
        hLm, hRm = wheelset_rise_lr(p, yL - h, yR - h)
        return (0.5 * (hL + hR), (hL - hR) / (2.0 * a), ((hLp + hRp) - (hLm + hRm)) / (4.0 * h),
                ((hLp - hRp) - (hLm - hRm)) / (4.0 * h * a))
    rL, rR, _, _ = wheelset_geometry_lr(p, yL, yR)
    h = KIN_STEP
    rLp, rRp, _, _ = wheelset_geometry_lr(p, yL + h, yR + h)
    rLm, rRm, _, _ = wheelset_geometry_lr(p, yL - h, yR - h)
    z = 0.5 * (rL + rR) - r0
    phi = (rL - rR) / (2.0 * a)
    dz = ((rLp + rRp) - (rLm + rRm)) / (4.0 * h)
    dphi = ((rLp - rRp) - (rLm - rRm)) / (4.0 * h * a)
    return z, phi, dz, dphi


@jit.kernel(inline=True)
def running_terms(p, V, a_lat, a_ver):
    """The terms of :func:`wheelset_loads` that are the same for both wheelsets, computed once per right-hand
    side: ``1/V`` [s/m], the gyroscopic factor ``i_wy V/r0`` [N.m.s], ``a_lat/g`` and ``a_ver/g`` [-] and the
    wheelset's vertical load under ``a_ver``, ``w_fix + w_var a_ver/g`` [N]."""
    return 1.0 / V, p.i_wy * V / p.r0, a_lat / G_ACC, a_ver / G_ACC, p.w_fix + p.w_var * a_ver / G_ACC


@jit.kernel(inline=True)
def wheelset_loads(p, y, z, phi, psi, yd, zd, phid, psid, Fsz, Msx, V, kap, a_lat, run, yL, yR, zrL, zrR,
                   ydL, ydR, zrLd, zrRd, vrL, vrR, det, o):
    """Contact, external and gyroscopic generalised forces ``(Fy, Fz, Mx, Mz)`` on one wheelset.

    Track axes, [N, N, N.m, N.m]. ``run`` holds the terms of the speed and the accelerations that the two
    wheelsets share (:func:`running_terms` of ``V``, ``a_lat`` and ``a_ver``). ``Fsz``, ``Msx`` (primary
    vertical force and roll moment on the
    wheelset) are needed only by the constrained normal contact. The track irregularity enters
    as the wheelset's lateral shifts relative to the left and the right rail, ``yL``, ``yR`` [m],
    the heights of the two rails at the contacts, ``zrL``, ``zrR`` [m], and their rates ``ydL``,
    ``ydR``, ``zrLd``, ``zrRd`` [m/s] (on nominal track ``yL = yR = y``, ``ydL = ydR = yd`` and the
    heights are 0; see :func:`rail_relative`); ``vrL``, ``vrR`` [m/s] are the lateral velocities of the
    rails' material (the moving track masses; 0 on rigid track), which the lateral creepages are relative
    to (:func:`rails_at`). When ``det`` has room, its entries
    ``o .. o + NDET - 1`` receive ``(Q_L, Q_R, P_L, P_R, Fy_L, Fy_R, Fx_L, Fx_R, alpha_L, alpha_R,
    flange_L, flange_R, F_flange, N_Lz, N_Rz, delta_L + phi, delta_R - phi)``.
    """
    a, r0 = p.a, p.r0
    inv_v, gyro, g_lat, g_ver, W_dyn = run
    rL, rR, dL, dR = wheelset_geometry_lr(p, yL, yR)
    Ffl = flange_force_lr(p, yL, yR)
    FflL = Ffl if Ffl < 0.0 else 0.0
    FflR = Ffl if Ffl > 0.0 else 0.0

    # contact-plane angles and trigonometry
    eL = dL + phi
    eR = dR - phi
    cL, sL, tL = math.cos(eL), math.sin(eL), math.tan(eL)
    cR, sR, tR = math.cos(eR), math.sin(eR), math.tan(eR)

    # creepages (eqs. 10-11), spin eliminated quasi-statically: Omega = 2V/(rL + rR)
    spin = 2.0 / (rL + rR)
    xi_xL = 1.0 + a * kap - rL * spin - a * psid * inv_v
    xi_xR = 1.0 - a * kap - rR * spin + a * psid * inv_v
    vy = yd - V * psi
    xi_yL = (vy - vrL + rL * phid) * inv_v
    xi_yR = (vy - vrR + rR * phid) * inv_v
    om = (psid - V * kap) * inv_v
    if p.geo == GeometryKind.CONE or p.geo == GeometryKind.FLANGE_SPRING:
        sdL = sdR = p.cone_spin     # the cones' contact angle is lam at every shift
    else:
        sdL = math.sin(dL) / r0
        sdR = math.sin(dR) / r0
    xi_sL = om - sdL
    xi_sR = om + sdR
    FxL, FyL, MzL = kalker_forces(xi_xL, xi_yL, xi_sL, p.f33, p.f11, p.f12, p.f22)
    FxR, FyR, MzR = kalker_forces(xi_xR, xi_yR, xi_sR, p.f33, p.f11, p.f12, p.f22)

    Mgx = gyro * (psid - V * kap)
    Mgz = -gyro * phid
    Mex = -p.h_wext * (g_lat - g_ver * phi)

    mode = p.normal
    n_iter = 1
    if mode == NormalContact.PENALTY:
        kc, cc = p.k_c, p.c_c
        # penetration: the wheel's rolling circle below the rail head (on profiled rails the axle
        # end's rise over them), raised by the rail's height
        if p.geo == GeometryKind.TABLE:
            hL, hR = wheelset_rise_lr(p, yL, yR)
        else:
            hL = rL - r0
            hR = rR - r0
        pL = hL - z - a * phi + zrL
        pR = hR - z + a * phi + zrR
        NLz = p.n0 + kc * pL
        NRz = p.n0 + kc * pR
        if cc != 0.0:
            # d(rL - r0)/dy = dz + a*dphi at yL, d(rR - r0)/dy = dz - a*dphi at yR
            _, _, dzk, dpk = kinematic(p, yL, yL)
            NLz += cc * ((dzk + a * dpk) * ydL - zd - a * phid + zrLd)
            if yR != yL:
                _, _, dzk, dpk = kinematic(p, yR, yR)
            NRz += cc * ((dzk - a * dpk) * ydR - zd + a * phid + zrRd)
        if NLz < 0.0:
            NLz = 0.0
        if NRz < 0.0:
            NRz = 0.0
    elif mode == NormalContact.PAPER:
        NLz = NRz = 0.5 * W_dyn
    else:
        NLz = NRz = 0.5 * W_dyn
        n_iter = 1 if p.sat == SaturationCode.LINEAR else 3

    sxL = syL = smL = aL = 0.0
    sxR = syR = smR = aR = 0.0
    FnLx = FnLy = FnLz = FnRx = FnRy = FnRz = 0.0
    MnLx = MnRx = MnLz = MnRz = 0.0
    for _ in range(n_iter):
        sxL, syL, smL, sxR, syR, smR, aL, aR = saturate_wheelset(p.sat, FxL, FyL, MzL, NLz / cL,
                                                                 FxR, FyR, MzR, NRz / cR, p.mu)
        # track axes (eqs. 12-13, with exact contact-plane trigonometry)
        FnLx = sxL - syL * cL * psi
        FnLy = sxL * psi + syL * cL
        FnLz = syL * sL
        FnRx = sxR - syR * cR * psi
        FnRy = sxR * psi + syR * cR
        FnRz = -syR * sR
        MnLx = smL * sL * psi
        MnRx = -smR * sR * psi
        MnLz = smL * cL
        MnRz = smR * cR
        if mode != NormalContact.CONSTRAINED:
            break
        # N-A: vertical and roll equilibrium (zdd = phidd = 0) for NLz, NRz
        rest = (Mgx + (a - yL) * FnLz + (-a - yR) * FnRz + rL * (FnLy + FflL) + rR * (FnRy + FflR)
                + MnLx + MnRx + Mex + Msx)
        Sz = W_dyn - Fsz - FnLz - FnRz
        a11, a12 = 1.0, 1.0
        a21 = (a - yL) - rL * tL
        a22 = (-a - yR) + rR * tR
        dt_ = a11 * a22 - a12 * a21
        NLz = (Sz * a22 - a12 * (-rest)) / dt_
        NRz = (a11 * (-rest) - a21 * Sz) / dt_
        if NLz < 0.0:
            NLz = 0.0
        if NRz < 0.0:
            NRz = 0.0

    NLy = -NLz * tL
    NRy = NRz * tR
    QyL = FnLy + NLy + FflL
    QyR = FnRy + NRy + FflR
    PL = FnLz + NLz
    PR = FnRz + NRz
    Fy = QyL + QyR + p.m_load * a_lat
    Fz = PL + PR - W_dyn
    # lateral arms from the wheelset centre to the contacts on the (displaced) rails
    Mx = Mgx + (a - yL) * PL + (-a - yR) * PR + rL * QyL + rR * QyR + MnLx + MnRx + Mex
    Mz = Mgz - a * psi * QyL + a * psi * QyR - (a - yL) * FnLx + (a + yR) * FnRx + MnLz + MnRz
    if len(det) >= o + NDET:
        d = p.d_f
        det[o + 0] = QyL
        det[o + 1] = QyR
        det[o + 2] = PL
        det[o + 3] = PR
        det[o + 4] = FnLy
        det[o + 5] = FnRy
        det[o + 6] = FnLx
        det[o + 7] = FnRx
        det[o + 8] = aL
        det[o + 9] = aR
        det[o + 10] = 1.0 if yL > d else 0.0
        det[o + 11] = 1.0 if -yR > d else 0.0
        det[o + 12] = Ffl
        det[o + 13] = NLz
        det[o + 14] = NRz
        det[o + 15] = eL
        det[o + 16] = eR
    return Fy, Fz, Mx, Mz


@jit.kernel(inline=True)
def rail_relative(u, j, y, yd):
    """Wheelset ``j`` (0 front, 1 rear) at ``y`` [m], ``yd`` [m/s] relative to its two rails.

    Reads the track irregularity of wheelset ``j`` from the inputs ``u`` (alignment ``y_a``, level
    ``z_l``, cross-level ``c``, gauge widening ``g`` [m] and their rates [m/s]; absent: nominal
    track) and returns ``(yL, yR, zrL, zrR, ydL, ydR, zrLd, zrRd)``: the shifts relative to the left
    and the right rail ``y - y_a -+ g/2`` (each rail moves out by ``g/2``), the rail heights
    ``z_l +- c/2`` at the two contacts (``c`` is the left rail's height above the right), and
    their rates.
    """
    if len(u) <= NU_BASE:
        return y, y, 0.0, 0.0, yd, yd, 0.0, 0.0
    b = NU_BASE + NU_IRR * j
    al, lv, cl, ga = u[b], u[b + 1], u[b + 2], u[b + 3]
    alr, lvr, clr, gar = u[b + 4], u[b + 5], u[b + 6], u[b + 7]
    return (y - al - 0.5 * ga, y - al + 0.5 * ga, lv + 0.5 * cl, lv - 0.5 * cl,
            yd - alr - 0.5 * gar, yd - alr + 0.5 * gar, lvr + 0.5 * clr, lvr - 0.5 * clr)


@jit.kernel(inline=True)
def rails_at(p, u, x, j, y, yd):
    """Wheelset ``j`` at ``y`` [m], ``yd`` [m/s] relative to its two rails, on rigid or flexible track.

    :func:`rail_relative`'s ``(yL, yR, zrL, zrR, ydL, ydR, zrLd, zrRd)``, followed by the lateral
    velocities of the rails' material ``(vrL, vrR)`` [m/s]. On flexible track (``p.track``) each rail
    stands where its moving track mass has carried it, the lateral displacement ``yr`` and the vertical
    ``zr`` of the states ``x[NX:]`` (:data:`NX_TRACK`): the wheelset's shift relative to the rail falls by
    ``yr``, the rail's height rises by ``zr``, and their rates likewise. On rigid track the values are
    :func:`rail_relative`'s, to the bit, and the rails' velocities 0.
    """
    yL, yR, zrL, zrR, ydL, ydR, zrLd, zrRd = rail_relative(u, j, y, yd)
    if p.track == 0:
        return yL, yR, zrL, zrR, ydL, ydR, zrLd, zrRd, 0.0, 0.0
    b = NX + 4 * j
    r = b + NX_TRACK // 2
    vrL = x[r]
    vrR = x[r + 2]
    return (yL - x[b], yR - x[b + 2], zrL + x[b + 1], zrR + x[b + 3], ydL - vrL, ydR - vrR, zrLd + x[r + 1],
            zrRd + x[r + 3], vrL, vrR)


@jit.kernel
def track_mass_rates(p, x, det, cant, agy, agz, out):
    """d/dt of the moving track masses' states into ``out[NX:]`` (flexible track).

    Under each wheel a mass ``m_ry`` laterally and ``m_rz`` vertically on the track's stiffness and damping
    to the ground (``k_ry``, ``c_ry``, ``k_rz``, ``c_rz``), loaded by the opposite of the wheel-rail force on
    the wheel (Newton's third law): the lateral ``-Q`` and the vertical ``-(P - n0)``, the displacements being
    measured from the rails' static deflection under the static wheel load ``n0``. ``det`` holds the
    per-wheel forces of both wheelsets (:func:`wheelset_loads`). The ground's lateral and vertical
    acceleration (``a_gy``, ``a_gz``, an earthquake) and the cant's share of gravity act on the masses, whose
    supports stand on the ground: no curving acceleration, since the track does not travel with the vehicle.
    """
    a_y = -G_ACC * cant - agy
    h = NX_TRACK // 2
    for j in range(2):
        o = NDET * j
        b = NX + 4 * j
        for s in range(2):
            iy = b + 2 * s
            iz = iy + 1
            Q = det[o + s]
            P = det[o + 2 + s]
            out[iy] = x[iy + h]
            out[iz] = x[iz + h]
            out[iy + h] = (-p.k_ry * x[iy] - p.c_ry * x[iy + h] - Q) / p.m_ry + a_y
            out[iz + h] = (-p.k_rz * x[iz] - p.c_rz * x[iz + h] - (P - p.n0)) / p.m_rz - agz


@jit.kernel(inline=True)
def port_loads(u, KB, CB, Q):
    """The secondary suspension's loads from the car body's motion at the pivot, ``Q -= KB up + CB up_dot``.

    ``up``, ``up_dot`` are the port inputs (:data:`PORT_INPUTS`); absent or all 0 (a car body fixed to
    the track frame, Cheng's model) they leave ``Q`` untouched, to the bit.
    """
    if len(u) < NU_TRACK + NU_PORT:
        return
    b = NU_TRACK
    moving = False
    for j in range(NU_PORT):
        if u[b + j] != 0.0:
            moving = True
    if not moving:
        return
    for i in range(12):
        s = 0.0
        for j in range(4):
            s += KB[i, j] * u[b + j] + CB[i, j] * u[b + 4 + j]
        Q[i] -= s


@jit.kernel
def bump_stop(p, yt, u):
    """Lateral force [N, + left] of the secondary lateral bump stops on the frame at lateral position ``yt`` [m]:
    ``k_bs`` per metre of the frame's lateral travel relative to the car body at the pivot beyond the
    clearance ``d_bs`` (0 inside it, and always 0 when ``k_bs = 0``)."""
    if p.k_bs == 0.0:
        return 0.0
    d = yt - u[NU_TRACK] if len(u) >= NU_TRACK + NU_PORT else yt
    e = abs(d) - p.d_bs
    if e <= 0.0:
        return 0.0
    return -p.k_bs * e if d > 0.0 else p.k_bs * e


@jit.kernel
def port_forces(x, u, p, KP, CP, out, o):
    """Force and moments of the secondary suspension on the car body at the pivot into ``out[o:o + 4]``:
    ``(Fy, Fz, Mx, Mz)`` [N, N, N.m, N.m], track axes, ``-(KP [q; up] + CP [q_dot; up_dot])`` and the
    bump stops' reaction: the port rows of the same elements whose bogie rows load the frame (Newton's
    third law by construction)."""
    port = len(u) >= NU_TRACK + NU_PORT
    for k in range(4):
        s = 0.0
        for j in range(12):
            s += KP[k, j] * x[j] + CP[k, j] * x[12 + j]
        if port:
            for j in range(4):
                s += KP[k, 12 + j] * u[NU_TRACK + j] + CP[k, 12 + j] * u[NU_TRACK + 4 + j]
        out[o + k] = -s
    if p.k_bs != 0.0:
        out[o] -= bump_stop(p, x[8], u)


def _suspension_loads_numpy(p, K, C, q0k, q, qd, kap, Q):
    r = -(K @ q) - (C @ qd)
    if kap != 0.0:
        r += kap * np.asarray(q0k)
    Q[:] = r.tolist()


@jit.kernel(python_form=_suspension_loads_numpy, inline=True)
def suspension_loads(p, K, C, q0k, q, qd, kap, Q):
    """Generalised suspension and curve loads ``Q = -K q - C qd + kap*q0k`` into ``Q`` (12 entries).

    Compiled, each row sums over the non-zero entries of ``K`` and ``C`` only, which the record ``p`` holds
    row by row (:func:`suspension_pattern`; 54 of the 288 with Cheng's bogie), in column order: the same sums,
    to the bit, as over all 12 columns, since a zero entry adds an exact 0 to a finite partial sum (which is
    never -0). ``K`` and ``C`` are what the NumPy form of the Python path multiplies.
    """
    kp, kc, kv, cp, cc, cv = p.sus_kp, p.sus_kc, p.sus_kv, p.sus_cp, p.sus_cc, p.sus_cv
    for i in range(12):
        s1 = 0.0
        for k in range(kp[i], kp[i + 1]):
            s1 += kv[k] * q[kc[k]]
        s2 = 0.0
        for k in range(cp[i], cp[i + 1]):
            s2 += cv[k] * qd[cc[k]]
        Q[i] = -s1 - s2
    if kap != 0.0:
        for i in range(12):
            Q[i] += kap * q0k[i]


def suspension_pattern(K: np.ndarray, C: np.ndarray) -> dict[str, tuple]:
    """The record fields of :func:`suspension_loads` for the 12 x 12 matrices ``K`` and ``C``: for each, the row
    pointers (``sus_kp``, ``sus_cp``: row ``i``'s entries are ``ptr[i] .. ptr[i + 1] - 1``), the columns
    (``sus_kc``, ``sus_cc``) and the values (``sus_kv``, ``sus_cv``) of the non-zero entries, row by row."""
    out: dict[str, tuple] = {}
    for name, M in (("k", K), ("c", C)):
        rows = [np.flatnonzero(M[i]).tolist() for i in range(12)]
        out[f"sus_{name}p"] = tuple(np.cumsum([0] + [len(r) for r in rows]).tolist())
        out[f"sus_{name}c"] = tuple(j for r in rows for j in r)
        out[f"sus_{name}v"] = tuple(float(M[i, j]) for i, r in enumerate(rows) for j in r)
    return out


@jit.kernel
def rhs_into(x, u, prm, mats, det, out, work):
    """dx/dt of the 24 states (40 on flexible track: :data:`NX_TRACK`) into ``out``; returns ``a_lat``.
    ``mats = (K, C, q0k, inv_mass, KB, CB, KP, CP)``: the suspension matrices of the bogie, the curve's imposed
    loads, the inverse masses, and the secondary suspension's blocks bogie-to-port (``KB``, ``CB``, 12 x 4) and
    port rows (``KP``, ``CP``, 4 x 16).

    ``work`` is scratch space of NWORK floats (no allocation per call); ``det`` receives the
    details of both wheelsets (entries 0 and NDET on) when it has 2*NDET entries.
    """
    p = prm[0]
    K, C, q0k, inv_mass, KB, CB = mats[0], mats[1], mats[2], mats[3], mats[4], mats[5]
    V, kap, cant, agy, agz = u[0], u[1], u[2], u[3], u[4]
    a_lat = V * V * kap - G_ACC * cant - agy
    a_ver = G_ACC + V * V * kap * cant + agz
    q = work[0:12]
    qd = work[12:24]
    Q = work[24:36]
    kin = work[36:40]
    for i in range(12):
        q[i] = x[i]
        qd[i] = x[12 + i]
    constrained = p.normal == NormalContact.CONSTRAINED
    if constrained:
        # slaved wheelset bounce and roll: the kinematic values of the shifts relative to the rails,
        # on the rails' mean height and roll
        inv_2a = 0.5 / p.a
        for j in range(2):
            o = 4 * j
            yL, yR, zrL, zrR, ydL, ydR, zrLd, zrRd, _, _ = rails_at(p, u, x, j, q[o], qd[o])
            zk, pk, dzk, dpk = kinematic(p, yL, yR)
            q[o + 1] = zk + 0.5 * (zrL + zrR)
            q[o + 2] = pk + (zrL - zrR) * inv_2a
            ydm = 0.5 * (ydL + ydR)
            ydh = 0.5 * (ydL - ydR)
            qd[o + 1] = dzk * ydm + p.a * dpk * ydh + 0.5 * (zrLd + zrRd)
            qd[o + 2] = dpk * ydm + dzk * ydh / p.a + (zrLd - zrRd) * inv_2a
            kin[2 * j] = dzk
            kin[2 * j + 1] = dpk
    suspension_loads(p, K, C, q0k, q, qd, kap, Q)
    port_loads(u, KB, CB, Q)
    if p.k_bs != 0.0:
        Q[8] += bump_stop(p, q[8], u)
    Q[8] += p.m_t * a_lat
    Q[9] -= p.m_t * (a_ver - G_ACC)
    flexible = p.track != 0
    run = running_terms(p, V, a_lat, a_ver)
    dd = det
    if flexible and len(det) < 2 * NDET:
        dd = work[40:40 + 2 * NDET]     # the track masses need the per-wheel forces
    for j in range(2):
        o = 4 * j
        yL, yR, zrL, zrR, ydL, ydR, zrLd, zrRd, vrL, vrR = rails_at(p, u, x, j, q[o], qd[o])
        Fy, Fz, Mx, Mz = wheelset_loads(p, q[o], q[o + 1], q[o + 2], q[o + 3], qd[o], qd[o + 1], qd[o + 2],
                                        qd[o + 3], Q[o + 1], Q[o + 2], V, kap, a_lat, run, yL, yR, zrL, zrR,
                                        ydL, ydR, zrLd, zrRd, vrL, vrR, dd, NDET * j)
        Q[o] += Fy
        Q[o + 1] += Fz
        Q[o + 2] += Mx
        Q[o + 3] += Mz
    for i in range(12):
        out[i] = qd[i]
        out[12 + i] = Q[i] * inv_mass[i]
    if constrained:
        for j in range(2):
            o = 4 * j
            out[12 + o + 1] = kin[2 * j] * out[12 + o]
            out[12 + o + 2] = kin[2 * j + 1] * out[12 + o]
    if flexible:
        track_mass_rates(p, x, dd, cant, agy, agz, out)
    return a_lat


@jit.kernel
def details(x, u, prm, mats):
    """The per-wheelset details of :func:`wheelset_loads` (2*NDET entries) followed by ``a_lat`` and the
    frame's lateral acceleration at its centre and above the front and the rear wheelset [m/s^2]."""
    out = np.empty(len(x))
    det = np.empty(2 * NDET + 4)
    det[2 * NDET] = rhs_into(x, u, prm, mats, det, out, _fast.scratch(NWORK))
    l1 = prm[0].l1
    det[2 * NDET + 1] = out[20]
    det[2 * NDET + 2] = out[20] + l1 * out[23]
    det[2 * NDET + 3] = out[20] - l1 * out[23]
    return det


@jit.kernel
def outputs_kernel(x, u, prm, mats):
    """The NOUT outputs in ``Bogie12.OUTPUTS`` order."""
    det = details(x, u, prm, mats)
    y = np.empty(NOUT)
    n = NDET
    Q1L, Q1R, P1L, P1R = det[0], det[1], det[2], det[3]
    Q2L, Q2R, P2L, P2R = det[n], det[n + 1], det[n + 2], det[n + 3]
    # Q towards the track centre: -y on the left wheel, +y on the right wheel; 0 for a lifted wheel
    y[0] = -Q1L / P1L if P1L > 0.0 else 0.0
    y[1] = Q1R / P1R if P1R > 0.0 else 0.0
    y[2] = -Q2L / P2L if P2L > 0.0 else 0.0
    y[3] = Q2R / P2R if P2R > 0.0 else 0.0
    y[4] = Q1L / P1L if P1L > 0.0 else 0.0
    y[5], y[6], y[7], y[8] = P1L, P1R, P2L, P2R
    y[9], y[10], y[11], y[12] = -Q1L, Q1R, -Q2L, Q2R
    y[13], y[14], y[15], y[16] = det[4], det[5], det[n + 4], det[n + 5]
    y[17], y[18], y[19], y[20] = det[6], det[7], det[n + 6], det[n + 7]
    y[21], y[22], y[23], y[24] = det[8], det[9], det[n + 8], det[n + 9]
    y[25], y[26], y[27], y[28] = det[10], det[11], det[n + 10], det[n + 11]
    y[29], y[30] = det[12], det[n + 12]
    y[31] = det[2 * n]
    # track-shift force (EN 14363 Sum Y = Y_L - Y_R, each Y towards the track centre)
    y[32] = -Q1L - Q1R
    y[33] = -Q2L - Q2R
    y[34], y[35], y[36] = det[2 * n + 1], det[2 * n + 2], det[2 * n + 3]
    y[37], y[38], y[39], y[40] = det[15], det[16], det[n + 15], det[n + 16]
    port_forces(x, u, prm[0], mats[6], mats[7], y, 41)
    for i in range(NOUT - NOUT_BASE):
        y[NOUT_BASE + i] = x[NX + i] if prm[0].track != 0 else 0.0
    return y


#: (position, rate) input pairs of the irregularity, continued along the rate over a held step
HELD_RATES = (tuple((NU_BASE + NU_IRR * j + c, NU_BASE + NU_IRR * j + 4 + c) for j in range(2) for c in range(4))
              + tuple((NU_TRACK + c, NU_TRACK + 4 + c) for c in range(4)))
rhs_kernel, rk4_kernel = _fast.model_kernels("bogie12", rhs_into, NWORK, HELD_RATES)


class Bogie12(_fast.CompiledKernels, Model):
    """Cheng (2012) 12-DOF bogie: two wheelsets and a frame on curved, canted track.

    Inputs (SI): ``V`` forward speed, ``curvature`` ``1/R`` (+ = curve to the
    right, left rail outer), ``cant`` angle, ``a_gy``, ``a_gz`` ground (earthquake)
    accelerations in track axes. Parameters: set ``cheng2012`` (or any set with
    the same fields).

    Options
    -------
    normal_contact : ``"penalty"`` (N-B, default), ``"constrained"`` (N-A), ``"paper"`` (N-P)
    saturation : ``"per_wheel"`` (default), ``"wheelset_average"`` (Cheng), ``"polach"``, ``"she"``
        (Shen-Hedrick-Elkins as DYTSI applies it: no spin moment), ``"linear"``
    geometry : ``"G1"`` (default), ``"G0"``, ``"G2"``, ``"S1002-60E1-1:40"``, ``"S1002-60E1-1:20"``,
        ``"table_file"`` (the contact table file ``contact_table_file``, railfmu.contact.external_table)
    yaw_curvature : ``"corrected"`` (default), ``"paper"``
    car_body_load : ``"wheelsets"`` (default), ``"port"``
    track : ``"rigid"`` (default), ``"flexible"``: a moving track mass per rail under each wheel
    (:func:`track_mass_rates`); the instance then has 40 states, the 24 and :data:`TRACK_STATES` after them

    Notes
    -----
    Under ``normal_contact = "constrained"`` the wheelset ``z`` and ``phi`` are
    slaved to the kinematic values of the geometry (``z = (r_L + r_R)/2 - r0``,
    ``phi = (r_L - r_R)/(2a)``); their states are carried (so the state vector
    keeps 24 entries) and integrate the kinematic rates, but the forces use the
    kinematic values. The two normal forces come from the wheelset's vertical
    and roll equations with ``zdd = phidd = 0`` (spec 0.6 N-A), iterated three
    times against the load-dependent saturation.

    Under ``geometry = "G2"`` the flange-root onset ``d1`` is the set's flange
    clearance ``d_f``, so that G1 and G2 start flange contact at the same shift;
    the set's ``d2`` must then exceed ``d_f``.

    The two S1002 options run the contact table of the S1002 wheel on the inclined
    60E1 rail at 1435 mm gauge and 1360 mm flange-back spacing
    (:func:`railfmu.contact.contact_table.model_geometry`, for the set's ``r0``):
    rolling radii, contact angles and the axle-end rise against the shift relative
    to each rail, with the jump to the flange; ``lam``, ``d_f``, ``k_f`` and ``eps_f``
    are then not used; a wheel counts as in flange contact (``flange_*``) beyond the
    table's jump onto the flank (``WheelsetTable.flange_onset``, 6.3 mm at 1:40).
    The contact points stay at ``+-a`` laterally: the moment arms do not follow the
    contact's travel across the profiles (at most 36 mm in flange contact).

    References
    ----------
    Cheng, Chen & Yang (2012), eqs. (1)-(22); ``shared/model_spec.md`` 0-1.
    """

    name: ClassVar[str] = "bogie12"
    #: the kernels (right-hand side, outputs, RK4 loop), run by :class:`._fast.CompiledKernels`
    KERNELS = (rhs_kernel, outputs_kernel, rk4_kernel)
    #: saturation option -> law of :data:`railfmu.contact.saturation.SATURATION_CODES`
    SATURATION_LAW_OF_OPTION: ClassVar[Mapping[str, str]] = {
        "per_wheel": "heuristic", "wheelset_average": "heuristic_wheelset", "polach": "polach",
        "she": "she", "linear": "linear"}
    default_parameter_set: ClassVar[str] = "cheng2012"

    #: Default fixed RK4 step [s], chosen by measurement (docs/validation_cheng.md,
    #: "Time step"): RK4 diverges at 2.5 ms and above (frame yaw root -1140 1/s,
    #: wheel-rail contact roots -36 +- 1338i 1/s); over 3 s of curve entry at
    #: 300 km/h, 0.5 ms stays within 3e-4 (y1) and 3e-3 (Q/P) of a 0.25 ms
    #: reference, while 1 ms errs by 4e-3 in y1 and 3e-2 in Q/P, whose
    #: 213 Hz contact-mode content RK4 resolves only with omega*h < ~0.7.
    DEFAULT_STEP: ClassVar[float] = 5.0e-4

    STATES: ClassVar[tuple[Var, ...]] = tuple(
        [Var(n, u, d) for n, u, d in _DOF]
        + [Var(f"{n}_dot", _RATE_UNIT[u], f"rate of {n}") for n, u, _ in _DOF])

    INPUTS: ClassVar[tuple[Var, ...]] = (
        Var("V", "m/s", "forward speed of the bogie (> 0)", start=300.0 / 3.6),
        Var("curvature", "1/m", "track curvature 1/R (+ = curve to the right; the left rail is outer)",
            start=1.0 / 6250.0),
        Var("cant", "rad", "cant (superelevation) angle of the track (+ = left/outer rail higher)", start=0.0),
        Var("a_gy", "m/s2", "lateral ground (earthquake) acceleration in track axes (+y)", start=0.0),
        Var("a_gz", "m/s2", "vertical ground (earthquake) acceleration in track axes (+z)", start=0.0),
    ) + _irregularity_inputs() + _port_inputs()

    OUTPUTS: ClassVar[tuple[Var, ...]] = _outputs()
    #: each irregularity position continues along its rate over a held communication step (a
    #: first-order hold: the rail height reaches the penalty contact continuous, not as a staircase)
    HELD_RATES: ClassVar[tuple[tuple[int, int], ...]] = HELD_RATES

    OPTIONS: ClassVar[tuple[Option, ...]] = (
        Option("normal_contact", "wheel normal forces: penalty (N-B), constrained (N-A) or paper-literal "
                                 "constant loads (N-P), model_spec.md 0.6",
               ("penalty", "constrained", "paper"), "penalty"),
        Option("saturation", "creep saturation: heuristic per wheel, heuristic wheelset-averaged (Cheng), "
                             "Polach per wheel, none (linear creep), or Shen-Hedrick-Elkins per wheel without spin "
                             "moment (as DYTSI)",
               ("per_wheel", "wheelset_average", "polach", "linear", "she"), "per_wheel"),
        Option(GEOMETRY_OPTION.name, GEOMETRY_OPTION.description + ", or an externally computed contact table "
               "read from the file contact_table_file (table_file, docs/contact.md)",
               GEOMETRY_OPTION.choices + (TABLE_FILE_GEOMETRY,), GEOMETRY_OPTION.default),
        Option("yaw_curvature", "curvature in the primary yaw and lateral deflections: corrected "
                                "(local track tangent and versine, model_spec.md 1.7) or paper-literal (none)",
               ("corrected", "paper"), "corrected"),
        Option("car_body_load", "where the car body's load acts: on the wheelsets, W_ext at height h with its "
                                "curving and earthquake loads (Cheng's car body fixed to the track, model_spec.md "
                                "C-15), or through the port, the secondary suspension to a moving car body (the "
                                "CarBody FMU; W_ext then only preloads the wheels)",
               ("wheelsets", "port"), "wheelsets"),
        TRACK_OPTION,
    )

    FILES: ClassVar[tuple[FileParameter, ...]] = (
        FileParameter("contact_table_file", "externally computed wheel-rail contact table (CSV, docs/contact.md "
                                            "'External contact tables'); used with geometry = table_file"),
    )

    def __init__(self, params: ParameterSet | str | None = None, *, contact_table_file: str = "", **options: str):
        self.contact_table_file = str(contact_table_file or "")
        super().__init__(params, **options)

    #: Beyond these the bogie has left the rails (|y| of 50 mm is past the flange on any
    #: profile) or the integration is diverging; used by check_state.
    STATE_LIMITS: ClassVar[Mapping[str, float]] = {
        **{n: 0.05 for n in ("y1", "y2", "yt", "z1", "z2", "zt")},
        **{n: 0.2 for n in ("phi1", "phi2", "phit", "psi1", "psi2", "psit")},
        **{f"{n}_dot": 5.0 for n in ("y1", "y2", "yt", "z1", "z2", "zt")},
        **{f"{n}_dot": 20.0 for n in ("phi1", "phi2", "phit", "psi1", "psi2", "psit")},
        **TRACK_STATE_LIMITS,   # the states of the flexible track (TRACK_STATES), when the option adds them
    }

    # ------------------------------------------------------------------ setup
    def setup(self) -> None:
        p = self.params
        flexible = self._setup_track()
        need = ("m_w", "m_t", "I_wx", "I_wy", "I_wz", "I_tx", "I_tz", "r0", "a", "lam", "b1", "b2", "b3",
                "L1", "L2", "h", "h_T", "K_px", "K_py", "K_pz", "C_px", "C_py", "C_pz", "K_sx", "K_sy",
                "K_sz", "C_sx", "C_sy", "C_sz", "f11", "f12", "f22", "f33", "W_ext", "mu", "R", "phi_se",
                "d_f", "k_f", "eps_f", "k_c", "c_c", "d_bs", "k_bs")
        missing = [k for k in need if k not in p]
        if missing:
            raise ParameterError(f"model {self.name!r}: parameter set {p.name!r} lacks {', '.join(missing)}; "
                                 f"use 'cheng2012' or a set derived from it")
        v = {k: p[k] for k in need}
        # optional: the secondary lateral element's heights (0, at the frame's CG and the pivot, unless set)
        v.update({k: p[k] if k in p else 0.0 for k in SECONDARY_LATERAL_HEIGHTS})
        self._v = v
        self.m_w, self.m_t = v["m_w"], v["m_t"]
        self.r0, self.a, self.lam = v["r0"], v["a"], v["lam"]
        self.W_ext = v["W_ext"]
        self.W0 = v["W_ext"] + v["m_w"] * G_ACC
        self.N0 = 0.5 * self.W0
        self.mass = np.array([v["m_w"], v["m_w"], v["I_wx"], v["I_wz"]] * 2 + [v["m_t"], v["m_t"], v["I_tx"], v["I_tz"]])
        self._inv_mass = 1.0 / self.mass

        # geometry
        g = self.options["geometry"]
        if g == "G0":
            self.geometry = ConeKnifeEdge(v["r0"], v["lam"], v["a"])
        elif g == "G1":
            self.geometry = ConeFlangeSpring(v["r0"], v["lam"], v["a"], v["d_f"], v["k_f"], v["eps_f"])
        elif g in MODEL_GEOMETRIES:
            self.geometry = model_geometry(g, v["r0"], v["a"])
        elif g == TABLE_FILE_GEOMETRY:
            if not self.contact_table_file:
                raise ParameterError(f"model {self.name!r}: geometry 'table_file' needs the contact table file; "
                                     f"give contact_table_file (a CSV of docs/contact.md, e.g. "
                                     f"railfmu.contact.external_table.DYTSI_TABLE)")
            self.geometry = ExternalTableGeometry(self.contact_table_file, v["r0"], v["a"])
        else:
            for k in ("d2", "lam_r", "delta_f"):
                if k not in p:
                    raise ParameterError(f"model {self.name!r}: geometry 'G2' needs parameter {k!r}, "
                                         f"which set {p.name!r} lacks")
            if not p["d2"] > v["d_f"]:
                raise ParameterError(
                    f"model {self.name!r}: geometry 'G2' puts the flange-root onset at d_f = {v['d_f']:g} m, "
                    f"but the flange jump d2 = {p['d2']:g} m is not beyond it; override d2 > d_f "
                    f"(e.g. d2 = d_f + 1.5e-3 m, the 5.5 -> 7 mm root width of Anyakwo section 3)")
            self.geometry = PiecewiseProfile(v["r0"], v["lam"], v["a"], v["d_f"], p["d2"], p["lam_r"],
                                             p["delta_f"])
        # flange contact (the flange_* outputs): beyond the clearance, or beyond the table's jump onto the flank
        self._d_flange = self.geometry.flange_onset if isinstance(self.geometry, WheelTable) else v["d_f"]

        # saturation
        if self.contact_table_file and g != TABLE_FILE_GEOMETRY:
            raise ParameterError(f"model {self.name!r}: contact_table_file = {self.contact_table_file!r} is given but "
                                 f"geometry = {g!r}; set geometry = 'table_file' or drop the file")
        self._sat_mode = self.options["saturation"]
        self._normal = self.options["normal_contact"]

        # suspension
        self.elements = self._elements()
        # the secondary elements end on the car body's 4 port coordinates (12..15); the bogie's own block
        # is the 12 x 12 corner, the port columns load the frame, the port rows are the car body's loads
        K16, C16 = assemble(self.elements, NQ_PORT)
        self.K_port, self.C_port = K16, C16
        K, C = K16[:12, :12].copy(), C16[:12, :12].copy()
        self.K, self.C = K, C
        B = imposed_force_matrix(self.elements, NQ_PORT)[:12].copy()
        d0 = np.array([e.d0_per_curvature for e in self.elements])
        if self.options["yaw_curvature"] == "paper":
            d0[:] = 0.0
        self._q0_per_kappa = B @ d0
        # secondary-only matrices (frame to a car body fixed to the track), for diagnostics
        sec = [e for e in self.elements if e.stage == "secondary"]
        K_sec, C_sec = assemble(sec, NQ_PORT)
        self.K_sec, self.C_sec = K_sec[:12, :12].copy(), C_sec[:12, :12].copy()
        on_wheelsets = self.options["car_body_load"] == "wheelsets"
        if not on_wheelsets:
            # under a car body's lateral load the frame stands off the wheelsets by the primary springs'
            # deflection too (railfmu.models.vehicle.Vehicle.STATE_LIMITS)
            self._limits[self.state_names().index("yt")] = FRAME_TRAVEL_UNDER_CAR_BODY

        # input start values of this parameter set
        self.INPUTS = tuple(replace(iv, start=(1.0 / v["R"] if iv.name == "curvature" else
                                               v["phi_se"] if iv.name == "cant" else iv.start))
                            for iv in type(self).INPUTS)
        fields = self.geometry.kernel_fields()
        cone = fields["geo"] in (GeometryKind.CONE, GeometryKind.FLANGE_SPRING)
        self._row = RECORD.row(dict(
            fields, cone_spin=math.sin(fields["lam"]) / fields["r0"] if cone else 0.0, d_f=self._d_flange, a=self.a, n0=self.N0, w0=self.W0,
            w_fix=0.0 if on_wheelsets else self.W_ext, w_var=self.W0 if on_wheelsets else v["m_w"] * G_ACC,
            h_wext=self.h_Wext if on_wheelsets else 0.0, m_load=self.m_load if on_wheelsets else v["m_w"],
            m_t=self.m_t, f11=v["f11"], f12=v["f12"], f22=v["f22"],
            f33=v["f33"], mu=v["mu"], i_wy=v["I_wy"], k_c=v["k_c"], c_c=v["c_c"], l1=v["L1"], d_bs=v["d_bs"],
            k_bs=0.0 if on_wheelsets else v["k_bs"], track=int(flexible),
            **{k: (p[k] if flexible else 0.0) for k in TRACK_FIELDS},
            normal=("penalty", "constrained", "paper").index(self._normal),
            sat=saturation_code(self.SATURATION_LAW_OF_OPTION[self._sat_mode]), **suspension_pattern(K, C)))
        self._set_kernel_args(RECORD, self._row, self.K, self.C, self._q0_per_kappa, self._inv_mass,
                              K16[:12, 12:], C16[:12, 12:], K16[12:, :], C16[12:, :])

    def _setup_track(self) -> bool:
        """The track option: on flexible track the instance's states gain the track masses' (TRACK_STATES) and
        the set must give their fields (TRACK_FIELDS). Returns True for flexible track."""
        if self.options["track"] != "flexible":
            return False
        missing = [k for k in TRACK_FIELDS if k not in self.params]
        if missing:
            raise ParameterError(f"model {self.name!r}: track = 'flexible' needs the moving track masses' "
                                 f"{', '.join(missing)}, which set {self.params.name!r} lacks; add them (e.g. "
                                 f"railfmu.parameters.track_zhai2004.fields()) or use track = 'rigid'")
        self.STATES = type(self).STATES + TRACK_STATES
        self.DEFAULT_STEP = FLEXIBLE_TRACK_STEP
        self._limits = np.concatenate([self._limits, [self.STATE_LIMITS[v.name] for v in TRACK_STATES]])
        return True

    def _elements(self) -> list[Element]:
        v = self._v
        el: list[Element] = []
        YT, ZT, PT, ST = 8, 9, 10, 11
        for i, sx in ((1, 1.0), (2, -1.0)):
            o = 4 * (i - 1)
            y, z, ph, ps = o, o + 1, o + 2, o + 3
            x_i = sx * v["L1"]
            for side, s in (("left", 1.0), ("right", -1.0)):
                # one lateral spring and damper per side (K_py, C_py are per side, as in RollerRig); the
                # curve imposes the versine on the spring: local track centre at -kappa*x_i^2/2
                el.append(Element(f"primary lateral spring {side} {i}", v["K_py"], 0.0,
                                  {y: 1.0, YT: -1.0, ST: -sx * v["L1"], PT: -v["h_T"]},
                                  d0_per_curvature=0.5 * x_i * x_i, stage="primary"))
                el.append(Element(f"primary lateral damper {side} {i}", 0.0, v["C_py"],
                                  {y: 1.0, YT: -1.0, ST: -sx * v["L2"], PT: -v["h_T"]}, stage="primary"))
            for side, s in (("left", 1.0), ("right", -1.0)):
                el.append(Element(f"primary vertical {side} {i}", v["K_pz"], v["C_pz"],
                                  {z: 1.0, ph: s * v["b1"], ZT: -1.0, PT: -s * v["b1"]}, stage="primary"))
                # longitudinal deflection at y = s*b1 under yaw: dx = -s*b1*psi; the curve yaws the
                # local tangent by -x_i*kappa
                el.append(Element(f"primary longitudinal {side} {i}", v["K_px"], v["C_px"],
                                  {ps: -s * v["b1"], ST: s * v["b1"]}, d0_per_curvature=-s * v["b1"] * x_i,
                                  stage="primary"))
        # secondary: frame to the car body's port coordinates at the pivot (lateral, vertical, roll, yaw)
        CY, CZ, CP, CS = 12, 13, 14, 15
        # the lateral element's ends h_sy_t above the frame's CG and h_sy_c above the pivot: a point h above a
        # body's reference moves laterally by -h times its roll (the roll convention of h_T and of CarBody's port)
        lateral = {YT: 1.0, CY: -1.0}
        if v["h_sy_t"]:
            lateral[PT] = -v["h_sy_t"]
        if v["h_sy_c"]:
            lateral[CP] = v["h_sy_c"]
        el.append(Element("secondary lateral", 2 * v["K_sy"], 2 * v["C_sy"], lateral, stage="secondary"))
        for side, s in (("left", 1.0), ("right", -1.0)):
            el.append(Element(f"secondary vertical spring {side}", v["K_sz"], 0.0,
                              {ZT: 1.0, PT: s * v["b2"], CZ: -1.0, CP: -s * v["b2"]}, stage="secondary"))
            el.append(Element(f"secondary vertical damper {side}", 0.0, v["C_sz"],
                              {ZT: 1.0, PT: s * v["b3"], CZ: -1.0, CP: -s * v["b3"]}, stage="secondary"))
            el.append(Element(f"secondary longitudinal spring {side}", v["K_sx"], 0.0,
                              {ST: -s * v["b2"], CS: s * v["b2"]}, stage="secondary"))
            el.append(Element(f"secondary longitudinal damper {side}", 0.0, v["C_sx"],
                              {ST: -s * v["b3"], CS: s * v["b3"]}, stage="secondary"))
        return el

    # ------------------------------------------------------------------ initial state
    def initial_state(self, overrides: Mapping[str, float] | None = None) -> np.ndarray:
        """As :meth:`Model.initial_state`; under ``normal_contact = "constrained"`` the wheelset
        ``z``, ``phi`` and their rates are set to the kinematic values of the initial ``y``."""
        x = super().initial_state(overrides)
        if self._normal == "constrained":
            for o in (0, 4):
                zk, pk, dzk, dpk = self._kinematic(x[o])
                x[o + 1], x[o + 2] = zk, pk
                x[12 + o + 1], x[12 + o + 2] = dzk * x[12 + o], dpk * x[12 + o]
        return x

    def _kinematic(self, y: float) -> tuple[float, float, float, float]:
        """Kinematic bounce and roll of a wheelset at shift ``y`` and their derivatives d/dy."""
        return jit.python(kinematic)(self._row, float(y), float(y))

    # ------------------------------------------------------------------ right-hand side
    def _check_fast_inputs(self, u) -> None:
        self._check_inputs(u)

    def native_input_bounds(self, nu: int):
        return _fast.speed_bounds(nu, MAX_SPEED) if nu in (NU_BASE, NU_TRACK, NU_TRACK + NU_PORT) else None

    def _check_inputs(self, u: np.ndarray) -> None:
        V = float(u[0])
        if not 0.0 < V <= MAX_SPEED:
            raise ModelError(f"{self.name}: input V = {V!r} m/s must be a finite speed > 0 and at most "
                             f"{MAX_SPEED:g} m/s (the creepages divide by V; {MAX_SPEED * 3.6:g} km/h is above the "
                             f"rail speed record); give V in (0, {MAX_SPEED:g}] m/s")
        n = len(u)
        if n != NU_BASE and n != NU_TRACK and n != NU_TRACK + NU_PORT:
            raise ModelError(f"{self.name}: {n} inputs given; give the {NU_BASE} running inputs "
                             f"(V, curvature, cant, a_gy, a_gz), those and the {2 * NU_IRR} of the track "
                             f"irregularity ({NU_TRACK}), or all {NU_TRACK + NU_PORT} "
                             f"({', '.join(self.input_names())})")
        self._require_finite_inputs(u)

    @property
    def h_Wext(self) -> float:
        return self._v["h"] * self.W_ext

    @property
    def m_load(self) -> float:
        """Mass whose lateral inertia load each wheelset carries: ``W_ext/g + m_w`` [kg]."""
        return self.W_ext / G_ACC + self.m_w

    def forces(self, t: float, x: np.ndarray, u: np.ndarray) -> dict[str, float]:
        """Diagnostic breakdown of the lateral and vertical forces [N] (for checks and reports).

        Keys: ``Fy_contact_1/2`` (creep + normal + flange, on each wheelset), ``Fz_contact_1/2``,
        ``Fy_secondary``, ``Fz_secondary`` (on the frame, from the fixed car body),
        ``N_L1`` ... ``N_R2`` (vertical normal-force components).
        """
        self._check_inputs(u)
        x = np.asarray(x, dtype=float)
        if self._fast is not None:
            det = details(x, np.asarray(u, dtype=float), *self._fast)
        else:
            det = jit.python(details)(x.tolist(), np.asarray(u, dtype=float).tolist(), *self._py_args)
        q = x[:12]
        Qsec = -(self.K_sec @ q) - (self.C_sec @ x[12:24])
        out = {"Fy_secondary": float(Qsec[8]), "Fz_secondary": float(Qsec[9])}
        for ws, o in ((1, 0), (2, NDET)):
            out[f"Fy_contact_{ws}"] = float(det[o] + det[o + 1])
            out[f"Fz_contact_{ws}"] = float(det[o + 2] + det[o + 3])
            out[f"N_L{ws}"] = float(det[o + 13])
            out[f"N_R{ws}"] = float(det[o + 14])
        return out


__all__ = ["Bogie12"]

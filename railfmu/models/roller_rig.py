"""The Anyakwo et al. (2012) bogie: two wheelsets and a frame in lateral and yaw, on track or on rollers.

Six degrees of freedom (lateral ``y`` and yaw ``psi`` of the front wheelset 1 at
``x = +b``, the rear wheelset 2 at ``x = -b`` and the bogie frame ``b``), twelve
states. The equations are those of the paper (eqs. 1-6, 12-15) with its errors
corrected as in ``model_spec.md`` section 2.3:

* the primary suspension acts with opposite signs on wheelset and frame (it is
  assembled from :class:`~railfmu.models.suspension.Element` s, so Newton's third
  law holds by construction), the frame yaw sees the *difference* of the two
  lateral suspension forces, eq. (13) damps with ``C_py``;
* the wheelset yaw equations carry the suspension yaw moment and the spin creep
  moments the paper leaves out.

Contact (per wheel, through :mod:`railfmu.contact`): conical tread geometry with
a flange spring (G1, default), without it (G0), or the piecewise profile G2;
Kalker's linear creep forces; heuristic saturation per wheel. Wheel roll is
kinematic, ``phi = (r_L - r_R)/(2 l0)``, and both wheels carry the static vertical
load ``N0`` (no roll DOF, no load transfer).

On track, the inputs ``alignment<w>``, ``gauge<w>`` and their rates per wheelset (the
TrackIrregularity FMU's outputs; 0 = perfect track, bit-identical to the model without them)
move the rails: the geometry sees the wheelset's shift relative to each rail, ``y - y_a -+ g/2``,
and the kinematic roll rate in the lateral creepage the relative velocity ``yd - y_a'V``. Level
and cross-level are not inputs (no vertical or roll degree of freedom); on rollers the inputs
must stay 0.

Running conditions (option ``on_rollers``): on tangent track, or on a roller rig
with the first-order roller corrections of ``model_spec.md`` section 2.6 (contact
point shifted towards the roller crown line, destabilising yaw moment of the
tilted normal forces, spin creepage factor ``1 + r0/R_R``, contact ellipse from
the roller curvature). On rollers the input ``V`` is the roller surface speed.
As ``R_R -> inf`` every roller term reduces exactly to the track form.

References
----------
A. Anyakwo, C. Pislaru, A. Ball, F. Gu, "Dynamic simulation of a roller rig",
Proc. CEARC'12, University of Huddersfield (2012) 51-56.
N. Jaschinski, H. Chollet, S. Iwnicki, A. Wickens, J. von Wuerzen, "The
application of roller rigs to railway vehicle dynamics", Vehicle System Dynamics
31 (1999) 345-392.
P. Allen, S. Iwnicki, "The critical speed of a railway vehicle on a roller rig",
Proc. IMechE F 215 (2001) 55-64.
V. K. Garg, R. V. Dukkipati, Dynamics of Railway Vehicle Systems, Academic Press
(1984), ch. 5-6 (creepages, normal forces).
"""
from __future__ import annotations

import math
from typing import ClassVar, Mapping

import numpy as np

from .. import jit
from ..contact.contact_table import MODEL_GEOMETRIES, model_geometry
from ..contact.geometry import (GEOMETRY_FIELDS, ConeFlangeSpring, ConeKnifeEdge, GeometryKind, PiecewiseProfile,
                                flange_force_lr, g2_wheel, wheelset_geometry_lr, wheelset_rise_lr)
from ..contact.profiles import GAUGE
from ..contact.kalker import kalker_forces
from ..contact.patch import roller_ellipse_ratio
from ..contact.saturation import saturate_wheelset, saturation_code
from ..errors import ModelError
from ..parameters import ParameterSet
from . import _fast
from .base import GEOMETRY_OPTION, MAX_SPEED, Model, Option, Var
from .suspension import Element, assemble

#: Full-scale nominal wheel radius [m] of Anyakwo Table 1; the default speed scales with r0 / this.
R0_FULL_SCALE = 0.5
#: Default speed [m/s] of the full-scale bogie (below its hunting speed); scaled by r0 / R0_FULL_SCALE.
V_START_FULL_SCALE = 30.0
#: Lateral step [m] of the central difference that gives the roll slope d(phi)/dy of the G2 profile.
ROLL_SLOPE_STEP = 1.0e-6

# Generalised coordinates (positions) in state order; the velocities follow in the same order.
_Q = ("y1", "y2", "psi1", "psi2", "yb", "psib")
_IY = (0, 1)      # index of y_i
_IPSI = (2, 3)    # index of psi_i
_IYB, _IPSIB = 4, 5


# ---------------------------------------------------------------- the right-hand side, once
#: The parameter record of the kernels: the geometry (:data:`~railfmu.contact.geometry.GEOMETRY_FIELDS`,
#: ``d_f`` the set's flange clearance for every geometry) and, in SI: half contact spacing ``l0``,
#: wheel load ``n0``, friction ``mu``, the roller factors (spin creepage ``spin``, contact-point
#: shift ``xc``, normal-tilt moment coefficient ``mn``; 1, 1, 0 on track), the Kalker coefficients,
#: the roll slope of the cone geometries ``slope`` [rad/m], the difference step of the G2 roll slope
#: ``hslope`` [m], the saturation code and the lateral-creepage switch (1: with the roll rate).
RECORD = jit.RecordType("RollerRigRecord", GEOMETRY_FIELDS + (
    ("l0", float), ("n0", float), ("mu", float), ("spin", float), ("xc", float), ("mn", float),
    ("f33", float), ("f11", float), ("f12", float), ("f22", float), ("slope", float), ("hslope", float),
    ("sat", int), ("roll_rate", int)))
#: Outputs per wheelset (RollerRig.OUTPUTS).
NOUT = 14
#: Track-irregularity inputs per wheelset after ``V``: alignment, gauge and their rates (on track only).
NU_IRR = 4


@jit.kernel
def roll_slope_of(p, y):
    """``d(phi)/dy`` [rad/m] of the kinematic roll at shift ``y``: constant on cones, a central
    difference of step ``p.hslope`` on the G2 profile and on the table geometry."""
    h = p.hslope
    if p.geo == GeometryKind.TABLE:
        hLp, hRp = wheelset_rise_lr(p, y + h, y + h)
        hLm, hRm = wheelset_rise_lr(p, y - h, y - h)
        return ((hLp - hRp) - (hLm - hRm)) / (4.0 * h * p.l0)
    if p.geo != GeometryKind.PIECEWISE:
        return p.slope
    rp = (g2_wheel(p, y + h)[0] - g2_wheel(p, -(y + h))[0]) / (2.0 * p.l0)
    rm = (g2_wheel(p, y - h)[0] - g2_wheel(p, -(y - h))[0]) / (2.0 * p.l0)
    return (rp - rm) / (2.0 * h)


@jit.kernel
def rail_relative(u, j, y, yd):
    """Wheelset ``j`` (0 front, 1 rear) at ``y`` [m], ``yd`` [m/s] relative to its rails on track.

    Reads wheelset ``j``'s alignment ``y_a``, gauge widening ``g`` [m] and their rates [m/s] from
    the inputs ``u`` (absent: nominal track) and returns ``(yL, yR, ym, ydm)``: the shifts relative to
    the left and the right rail ``y - y_a -+ g/2``, their mean ``y - y_a`` and its rate.
    """
    if len(u) <= 1:
        return y, y, y, yd
    b = 1 + NU_IRR * j
    al, ga, alr = u[b], u[b + 1], u[b + 2]
    yL = y - al - 0.5 * ga
    yR = y - al + 0.5 * ga
    return yL, yR, 0.5 * (yL + yR), yd - alr


@jit.kernel
def wheelset_loads(p, y, psi, yd, psid, V, u, j, out, o):
    """Lateral force [N] and yaw moment [N.m] of the contact on wheelset ``j`` at ``y``, ``psi``.

    The track irregularity in the inputs ``u`` (:func:`rail_relative`) moves the rails: the
    geometry sees the wheelset's shifts relative to them, and the kinematic roll rate in the
    lateral creepage follows the relative lateral velocity. When ``out`` has room, its entries
    ``o .. o + NOUT - 1`` receive the wheelset's outputs in ``RollerRig.OUTPUTS`` order.
    """
    r0, l0, N0 = p.r0, p.l0, p.n0
    yL, yR, ym, ydm = rail_relative(u, j, y, yd)
    rL, rR, dL, dR = wheelset_geometry_lr(p, yL, yR)
    if p.geo == GeometryKind.TABLE:
        hL, hR = wheelset_rise_lr(p, yL, yR)
        phi = (hL - hR) / (2.0 * l0)
    else:
        phi = (rL - rR) / (2.0 * l0)
    phid = roll_slope_of(p, ym) * ydm
    NyL = -N0 * math.tan(dL + phi)
    NyR = N0 * math.tan(dR - phi)
    Ffl = flange_force_lr(p, yL, yR)
    if ym > 0.0:
        NyLt, NyRt = NyL + Ffl, NyR
    else:
        NyLt, NyRt = NyL, NyR + Ffl
    NL = math.hypot(N0, NyLt)
    NR = math.hypot(N0, NyRt)
    # creepages
    s = rL + rR
    yaw_x = l0 * psid / V
    xxL = -(rL - rR) / s - yaw_x
    xxR = (rL - rR) / s + yaw_x
    vy = yd + r0 * phid if p.roll_rate == 1 else yd
    xy = vy / V - psi
    sp = p.spin / r0
    spL = psid / V - math.sin(dL) * sp
    spR = psid / V + math.sin(dR) * sp
    # Kalker linear forces, contact-plane axes, then saturation
    FxL, FyL, MzL = kalker_forces(xxL, xy, spL, p.f33, p.f11, p.f12, p.f22)
    FxR, FyR, MzR = kalker_forces(xxR, xy, spR, p.f33, p.f11, p.f12, p.f22)
    FxL, FyL, MzL, FxR, FyR, MzR, aL, aR = saturate_wheelset(p.sat, FxL, FyL, MzL, NL, FxR, FyR, MzR, NR, p.mu)
    xc = l0 * psi * p.xc
    Fy = FyL + FyR + NyLt + NyRt
    Mz = -l0 * (FxL - FxR) + xc * (FyR + NyRt) - xc * (FyL + NyLt) + MzL + MzR + p.mn * psi
    if out.shape[0] >= o + NOUT:
        out[o + 0], out[o + 1], out[o + 2], out[o + 3], out[o + 4] = FxL, FyL, MzL, aL, NyL
        out[o + 5], out[o + 6], out[o + 7], out[o + 8], out[o + 9] = FxR, FyR, MzR, aR, NyR
        out[o + 10] = Ffl
        out[o + 11] = 1.0 if (yL > p.d_f or -yR > p.d_f) else 0.0
        out[o + 12] = Fy
        out[o + 13] = Mz
    return Fy, Mz


def _suspension_accelerations_numpy(KC, x, out):
    out[:6] = x[6:]
    out[6:] = -(KC @ np.asarray(x))


@jit.kernel(python_form=_suspension_accelerations_numpy)
def suspension_accelerations(KC, x, out):
    """Rates and suspension accelerations: ``out[:6] = x[6:]``, ``out[6:] = -KC x`` (``KC = [K C]/m``)."""
    for i in range(6):
        s = 0.0
        for j in range(12):
            s += KC[i, j] * x[j]
        out[6 + i] = -s
        out[i] = x[6 + i]


@jit.kernel
def rhs_into(x, u, prm, mats, det, out, work):
    """dx/dt of the 12 states into ``out`` (returns 0.0); ``mats = (KC, inv_mass)`` with
    ``KC = [K C]/m`` row-wise. ``work`` is unused; ``det`` as in :func:`wheelset_loads`."""
    p = prm[0]
    KC, inv_mass = mats
    V = u[0]
    Fy1, Mz1 = wheelset_loads(p, x[0], x[2], x[6], x[8], V, u, 0, det, 0)
    Fy2, Mz2 = wheelset_loads(p, x[1], x[3], x[7], x[9], V, u, 1, det, NOUT)
    suspension_accelerations(KC, x, out)
    out[6] += Fy1 * inv_mass[0]
    out[7] += Fy2 * inv_mass[1]
    out[8] += Mz1 * inv_mass[2]
    out[9] += Mz2 * inv_mass[3]
    return 0.0


@jit.kernel
def outputs_kernel(x, u, prm, mats):
    """The 28 outputs in ``RollerRig.OUTPUTS`` order."""
    p = prm[0]
    y = np.empty(2 * NOUT)
    wheelset_loads(p, x[0], x[2], x[6], x[8], u[0], u, 0, y, 0)
    wheelset_loads(p, x[1], x[3], x[7], x[9], u[0], u, 1, y, NOUT)
    return y


#: (position, rate) input pairs (alignment, gauge), continued along the rate over a held step
HELD_RATES = tuple((1 + NU_IRR * j + c, 1 + NU_IRR * j + 2 + c) for j in range(2) for c in range(2))
rhs_kernel, rk4_kernel = _fast.model_kernels("roller_rig", rhs_into, 1, HELD_RATES)


def _state_vars() -> tuple[Var, ...]:
    desc = {"y1": "lateral displacement of the front wheelset (+ to the left)",
            "y2": "lateral displacement of the rear wheelset",
            "psi1": "yaw angle of the front wheelset (+ nose left)",
            "psi2": "yaw angle of the rear wheelset",
            "yb": "lateral displacement of the bogie frame",
            "psib": "yaw angle of the bogie frame"}
    pos = [Var(n, "m" if n.startswith("y") else "rad", desc[n]) for n in _Q]
    vel = [Var(f"{n}_dot", "m/s" if n.startswith("y") else "rad/s", f"rate of {n}") for n in _Q]
    return tuple(pos + vel)


def _output_vars() -> tuple[Var, ...]:
    out: list[Var] = []
    for i in (1, 2):
        for s, side in (("L", "left"), ("R", "right")):
            w = f"{side} wheel of wheelset {i}"
            out += [Var(f"Fx_{s}{i}", "N", f"longitudinal creep force, {w} (saturated)"),
                    Var(f"Fy_{s}{i}", "N", f"lateral creep force, {w} (saturated)"),
                    Var(f"Mz_{s}{i}", "N.m", f"spin creep moment, {w} (saturated)"),
                    Var(f"alpha_{s}{i}", "1", f"saturation factor of the creep forces, {w}"),
                    Var(f"Ny_{s}{i}", "N", f"lateral component of the tread normal force, {w}",
                        feedthrough=False)]
        out += [Var(f"F_fl{i}", "N", f"lateral flange force on wheelset {i} (G1)", feedthrough=False),
                Var(f"flange{i}", "1", f"1 when wheelset {i} is beyond the flange clearance d_f, else 0",
                    feedthrough=False),
                Var(f"Fy_c{i}", "N", f"total lateral contact force on wheelset {i} (creep + normal + flange)"),
                Var(f"Mz_c{i}", "N.m", f"total contact yaw moment on wheelset {i} about its centre")]
    return tuple(out)


class RollerRig(_fast.CompiledKernels, Model):
    """Anyakwo bogie on tangent track or on a roller rig (12 states, input ``V``).

    Parameters
    ----------
    params : ParameterSet or str, optional
        ``anyakwo2012_full`` (default), ``anyakwo2012_rig`` or a set made by
        :func:`railfmu.parameters.scaling_rig.scale_rig`.
    R_roller : float, optional
        Roller radius [m] used on rollers instead of the set's ``R_roller``;
        ``math.inf`` is accepted and is the track limit (test T12).
    **options : str
        ``on_rollers`` (``off``/``on``), ``geometry`` (``G1``/``G0``/``G2``/``S1002-60E1-1:40``/
        ``S1002-60E1-1:20``; the standard profiles drawn at the set's ``profile_gauge``),
        ``saturation`` (``per_wheel``/``wheelset_average``/``off``),
        ``lateral_creepage`` (``roll_rate``/``paper``), ``roller_ellipse`` (``off``/``on``).

    Notes
    -----
    Per wheelset ``i`` and wheel ``j`` (left L at ``+l0``, right R at ``-l0``),
    with rolling radii ``r_j(y)`` and contact angles ``delta_j(y)`` from the
    geometry, roll ``phi = (r_L - r_R)/(2 l0)`` (on the profiled rails of the S1002 table the
    difference of the axle-end rises instead of ``r_L - r_R``):

    * creepages (the wheel spin is eliminated quasi-statically, ``Omega = 2V/(r_L + r_R)``;
      for the cone ``r_L + r_R = 2 r0`` and this is the spec's ``-(r_j - r0)/r0``)::

          xi_xL = -(r_L - r_R)/(r_L + r_R) - l0*psid/V        xi_xR = -xi_xL (with +l0*psid/V)
          xi_y  = (yd + r0*phid)/V - psi       (lateral_creepage = roll_rate; paper: yd/V - psi)
          xi_spL = psid/V - s_R*sin(delta_L)/r0   xi_spR = psid/V + s_R*sin(delta_R)/r0

      with the spin factor ``s_R = 1 + r0/R_R`` (1 on track);
    * tread normal forces ``N_yL = -N0*tan(delta_L + phi)``, ``N_yR = +N0*tan(delta_R - phi)``;
      the G1 flange force is added to the flanging wheel's; the normal-force magnitude
      for saturation is ``hypot(N0, N_yj)``;
    * contact yaw moment ``-l0*(F_xL - F_xR) + x_cR*(F_yR + N_yR) + x_cL*(F_yL + N_yL)
      + M_zL + M_zR + M_N`` with ``x_cL = -x_cR = -l0*psi*R_R/(r0 + R_R)`` and the
      roller normal-tilt moment ``M_N = 2*N0*l0^2*psi/(r0 + R_R)`` (0 on track).

    The first-order gravitational lateral stiffness of G0/G1 that follows is
    ``K_g = 2*N0*lam_e/(l0*cos(lam_e)^2)`` per wheelset (``2*N0*lam_e/l0`` to first
    order in the cone angle).
    """

    name: ClassVar[str] = "roller_rig"
    #: the kernels (right-hand side, outputs, RK4 loop), run by :class:`._fast.CompiledKernels`
    KERNELS = (rhs_kernel, outputs_kernel, rk4_kernel)
    #: saturation option -> law of :data:`railfmu.contact.saturation.SATURATION_CODES`
    SATURATION_LAW_OF_OPTION: ClassVar[Mapping[str, str]] = {
        "per_wheel": "heuristic", "wheelset_average": "heuristic_wheelset", "off": "linear"}
    STATES: ClassVar[tuple[Var, ...]] = _state_vars()
    INPUTS: ClassVar[tuple[Var, ...]] = (
        Var("V", "m/s", "forward speed on track; roller surface speed on rollers (> 0). The start value "
                        f"is {V_START_FULL_SCALE:g} m/s times r0/{R0_FULL_SCALE:g} m", V_START_FULL_SCALE),
    ) + tuple(Var(f"{n}{w}", un, f"track irregularity at the {ws} wheelset (on track only; 0 on rollers): {d}")
              for w, ws in ((1, "front"), (2, "rear"))
              for n, un, d in (("alignment", "m", "lateral alignment of the track centre line (> 0 to the left)"),
                               ("gauge", "m", "gauge deviation from nominal (> 0 wider; each rail moves out by "
                                              "half of it)"),
                               ("alignment_rate", "m/s", "rate V*d/ds of the alignment"),
                               ("gauge_rate", "m/s", "rate V*d/ds of the gauge deviation")))
    OUTPUTS: ClassVar[tuple[Var, ...]] = _output_vars()
    #: alignment and gauge continue along their rates over a held communication step (first-order hold)
    HELD_RATES: ClassVar[tuple[tuple[int, int], ...]] = HELD_RATES
    OPTIONS: ClassVar[tuple[Option, ...]] = (
        Option("on_rollers", "run on a roller rig (roller radius R_roller) instead of tangent track",
               ("off", "on"), "off"),
        GEOMETRY_OPTION,
        Option("saturation", "creep-force saturation: heuristic law per wheel, with the wheelset-averaged "
                             "factor (Cheng), or none (linear Kalker)",
               ("per_wheel", "wheelset_average", "off"), "per_wheel"),
        Option("lateral_creepage", "lateral creepage: with the kinematic roll-rate term r0*phid "
                                   "(model_spec.md 2.5) or paper-literal yd/V - psi",
               ("roll_rate", "paper"), "roll_rate"),
        Option("roller_ellipse", "on rollers, recompute the contact ellipse (and so the Kalker "
                                 "coefficients) with the roller's rolling-direction curvature",
               ("off", "on"), "on"),
    )
    default_parameter_set: ClassVar[str] = "anyakwo2012_full"
    STATE_LIMITS: ClassVar[Mapping[str, float]] = {"y1": 0.05, "y2": 0.05, "yb": 0.2,
                                                   "psi1": 0.5, "psi2": 0.5, "psib": 0.5}

    def __init__(self, params: ParameterSet | str | None = None, *, R_roller: float | None = None,
                 **options: str):
        if R_roller is not None:
            try:
                rr = float(R_roller)
            except (TypeError, ValueError):
                raise ModelError(f"roller radius R_roller = {R_roller!r} is not a number; give metres > 0 "
                                 "(math.inf for the track limit)") from None
            if not rr > 0:
                raise ModelError(f"roller radius R_roller = {rr!r} m must be > 0 (math.inf for the track limit)")
        self._R_roller_override = R_roller
        super().__init__(params, **options)

    # ------------------------------------------------------------------ setup
    def setup(self) -> None:
        p = self.params
        need = ("m", "m_b", "I_w", "I_b", "K_py", "K_px", "C_py", "C_px", "b", "r0", "l0", "d", "lam_e",
                "N0", "mu", "f33", "f11", "f12", "f22", "d_f", "k_f", "eps_f", "R_roller", "R_crown",
                "G_mod", "d2", "lam_r", "delta_f")
        for k in need:
            p.field(k)  # ParameterError naming the missing field and the nearest ones
        o = self.options
        self.r0 = r0 = p["r0"]
        self.l0 = l0 = p["l0"]
        self.N0 = N0 = p["N0"]
        self.mu = p["mu"]
        lam = p["lam_e"]
        geo = o["geometry"]
        if geo == "G0":
            self.geometry = ConeKnifeEdge(r0, lam, l0)
            self._roll_slope = lam / l0
        elif geo == "G1":
            self.geometry = ConeFlangeSpring(r0, lam, l0, p["d_f"], p["k_f"], eps=p["eps_f"])
            self._roll_slope = lam / l0
        elif geo in MODEL_GEOMETRIES:
            p.field("profile_gauge")
            self.geometry = model_geometry(geo, r0, l0, p["profile_gauge"] / GAUGE)
            self._roll_slope = None  # varies with y: central difference
        else:
            self.geometry = PiecewiseProfile(r0, lam, l0, p["d_f"], p["d2"], p["lam_r"], p["delta_f"])
            self._roll_slope = None  # varies with y: central difference
        self._has_flange_spring = geo == "G1"
        # flange contact: beyond the clearance, or beyond the table's jump onto the flank
        self._d_f = self.geometry.flange_onset if geo in MODEL_GEOMETRIES else p["d_f"]
        self._roll_rate = o["lateral_creepage"] == "roll_rate"
        self._sat = o["saturation"]

        # running condition
        self.on_rollers = o["on_rollers"] == "on"
        if self.on_rollers:
            RR = p["R_roller"] if self._R_roller_override is None else float(self._R_roller_override)
        else:
            RR = math.inf
        self.R_R = RR
        inv = 0.0 if math.isinf(RR) else 1.0 / RR
        self._spin_factor = 1.0 + r0 * inv                     # 2.6 item 4
        self._xc_factor = 1.0 / (1.0 + r0 * inv)               # R_R/(r0 + R_R), 2.6 item 2
        self._MN_coef = 2.0 * N0 * l0 * l0 * inv / (1.0 + r0 * inv)   # 2N0 l0^2/(r0 + R_R), 2.6 item 3

        f = (p["f33"], p["f11"], p["f12"], p["f22"])
        self.ellipse_ratio = (1.0, 1.0, 1.0, 1.0)
        if self.on_rollers and o["roller_ellipse"] == "on" and inv > 0.0:
            self.ellipse_ratio = roller_ellipse_ratio(N0, r0, p["R_crown"], RR, p["G_mod"])
        self.f33, self.f11, self.f12, self.f22 = (fi * ri for fi, ri in zip(f, self.ellipse_ratio))

        # primary suspension: per side, lateral and longitudinal spring-dampers
        b, dd = p["b"], p["d"]
        elems = []
        for i, xi in ((0, b), (1, -b)):
            for side in (1.0, -1.0):
                elems.append(Element(f"lateral primary {i + 1}{'L' if side > 0 else 'R'}", p["K_py"], p["C_py"],
                                     {_IY[i]: 1.0, _IYB: -1.0, _IPSIB: -xi}))
                # longitudinal deflection of the spring at lateral offset side*d: -side*d*(psi_i - psib)
                elems.append(Element(f"longitudinal primary {i + 1}{'L' if side > 0 else 'R'}", p["K_px"],
                                     p["C_px"], {_IPSI[i]: -side * dd, _IPSIB: side * dd}))
        self.suspension = tuple(elems)
        self.K, self.C = assemble(elems, 6)
        self.mass = np.array([p["m"], p["m"], p["I_w"], p["I_w"], p["m_b"], p["I_b"]])
        self._inv_mass = 1.0 / self.mass
        self._KC = np.hstack([self.K, self.C]) * self._inv_mass[:, None]
        # default input scaled with the model's size
        self.INPUTS = (Var(self.INPUTS[0].name, self.INPUTS[0].unit, self.INPUTS[0].description,
                           V_START_FULL_SCALE * r0 / R0_FULL_SCALE),) + type(self).INPUTS[1:]
        self._row = RECORD.row(dict(
            self.geometry.kernel_fields(), d_f=self._d_f, l0=l0, n0=N0, mu=self.mu, spin=self._spin_factor,
            xc=self._xc_factor, mn=self._MN_coef, f33=self.f33, f11=self.f11, f12=self.f12, f22=self.f22,
            slope=0.0 if self._roll_slope is None else self._roll_slope, hslope=ROLL_SLOPE_STEP,
            sat=saturation_code(self.SATURATION_LAW_OF_OPTION[self._sat]), roll_rate=int(self._roll_rate)))
        self._set_kernel_args(RECORD, self._row, self._KC, self._inv_mass)

    # ------------------------------------------------------------------ contact
    def roll_slope(self, y: float) -> float:
        """``d(phi)/dy`` of the kinematic roll at lateral shift ``y`` [rad/m]."""
        return jit.python(roll_slope_of)(self._row, float(y))

    def wheelset_contact(self, y: float, psi: float, yd: float, psid: float, V: float,
                         detail: bool = False):
        """Contact forces on one wheelset (the kernel :func:`wheelset_loads`, run as Python).

        Parameters
        ----------
        y, psi : float
            Lateral displacement [m] and yaw [rad] of the wheelset.
        yd, psid : float
            Their rates [m/s], [rad/s].
        V : float
            Forward (or roller surface) speed [m/s], > 0.
        detail : bool
            Also return the per-wheel forces.

        Returns
        -------
        (F_y, M_z) : total lateral force [N] and yaw moment about the wheelset centre [N*m];
        with ``detail``, a dict of the per-wheel quantities as well.
        """
        V = self._speed([V])
        out = np.empty(NOUT if detail else 0)
        Fy, Mz = jit.python(wheelset_loads)(self._row, float(y), float(psi), float(yd), float(psid), V, [V], 0,
                                            out, 0)
        if not detail:
            return Fy, Mz
        keys = ("Fx_L", "Fy_L", "Mz_L", "alpha_L", "Ny_L", "Fx_R", "Fy_R", "Mz_R", "alpha_R", "Ny_R",
                "F_fl", "flange")
        return Fy, Mz, {k: float(v) for k, v in zip(keys, out)}

    # ------------------------------------------------------------------ model contract
    def _check_fast_inputs(self, u) -> None:
        self._speed(u)
        if len(u) > 1:
            if len(u) != len(self.INPUTS):
                raise ModelError(f"{self.name}: {len(u)} inputs given; give V alone or all {len(self.INPUTS)} "
                                 f"({', '.join(self.input_names())})")
            irr = [float(v) for v in u[1:]]
            if not math.isfinite(sum(irr)):
                n = next(self.INPUTS[1 + i].name for i, v in enumerate(irr) if not math.isfinite(v))
                raise ModelError(f"{self.name}: input {n} is not finite; give finite irregularity inputs (SI)")
            if self.on_rollers and any(irr):
                n = next(self.INPUTS[1 + i].name for i, v in enumerate(irr) if v)
                raise ModelError(f"{self.name}: input {n} = {irr[self.input_names().index(n) - 1]!r} on rollers; "
                                 "a roller rig has no track irregularity: leave the irregularity inputs at 0 "
                                 "or set on_rollers = off")

    def native_input_bounds(self, nu: int):
        if nu != 1 and nu != len(self.INPUTS):
            return None
        lo, hi = _fast.speed_bounds(nu, MAX_SPEED)
        if self.on_rollers:       # no track irregularity on rollers: those inputs must stay 0
            lo[1:] = hi[1:] = 0.0
        return lo, hi

    def _input_rows_plain(self, U: np.ndarray) -> bool:
        return not self.on_rollers or U.shape[1] == 1 or not U[:, 1:].any()

    def _speed(self, u) -> float:
        V = float(u[0])
        if not 0.0 < V <= MAX_SPEED:
            raise ModelError(f"{self.name}: speed V = {V!r} m/s must be finite and > 0, and at most {MAX_SPEED:g} "
                             f"m/s (the creepages divide by V; {MAX_SPEED * 3.6:g} km/h is above the rail speed "
                             f"record); give a forward (or roller surface) speed in (0, {MAX_SPEED:g}] m/s")
        return V

    # ------------------------------------------------------------------ helpers
    def gravitational_stiffness(self) -> float:
        """First-order lateral gravitational stiffness of one wheelset [N/m], ``2*N0*lam_e/(l0*cos^2 lam_e)``.

        Valid for the cone geometries G0/G1 inside the flange clearance.
        """
        lam = self.params["lam_e"]
        return 2.0 * self.N0 * lam / (self.l0 * math.cos(lam) ** 2)

    def describe(self) -> str:
        """One line naming the set, the running condition and the options."""
        where = f"on rollers R_R = {self.R_R:g} m" if self.on_rollers else "on track"
        opts = ", ".join(f"{k}={v}" for k, v in self.options.items() if k != "on_rollers")
        return f"{self.params.name}, {where}, {opts}"

"""Where Bogie12's compiled right-hand side spends its time.

Usage (from the repository root)::

    python benchmarks/profile_rhs.py [--calls N] [--repeats R] [--json FILE]

Times the compiled ``rhs_into`` of Bogie12 (default parameters, ``cheng2012``) on three cases: the default
G1 geometry, the S1002/60E1 1:40 contact table, and the flexible track, each at the state the bogie reaches
after 2 s on the 6250 m curve from ``y1 = 1 mm``, at 300 km/h (on the S1002 table at 200 km/h: at 300 km/h
that bogie hunts into wheel lift, and a lifted wheel skips the saturation): creepages non-zero, the heuristic
saturation on its cubic branch, ``alpha < 1`` on every wheel (printed). It then
times compiled kernels of each part of the right-hand side on the inputs it sees at that state, each part
called as often as one right-hand side calls it (both wheelsets):

* rails: the wheelset relative to its rails (:func:`~railfmu.models.bogie12.rails_at`);
* geometry: rolling radii and contact angles, the flange spring, and on the table the axle-end rise;
* trigonometry: ``cos``, ``sin``, ``tan`` of the two contact-plane angles and, except on the cones G0 and G1
  (whose term is in the record), ``sin`` of the two contact angles (the spin creepages), per wheelset;
* Kalker: the linear creep forces of the four wheels;
* saturation: ``saturate_wheelset`` (the heuristic law per wheel by default);
* wheelset loads, the rest: what :func:`~railfmu.models.bogie12.wheelset_loads` costs beyond the four
  parts above (creepage and normal-force arithmetic, transformation to track axes, the generalised forces);
* details: what filling the per-wheel details (``det``, for the outputs) adds to ``wheelset_loads``; the
  right-hand side inside the RK4 loop skips them (``det`` empty);
* suspension: ``suspension_loads`` (the 12 x 12 stiffness and damping products, the curve's loads) and
  ``port_loads``;
* track masses (flexible track only): ``track_mass_rates``;
* the rest of ``rhs_into``: the difference between the whole and the parts (copying the state, the
  body loads, the inverse-mass multiply, call overheads; negative when the parts overlap in the CPU's
  out-of-order execution more than the whole does).

Each timing is a compiled loop of ``N`` calls in which every call's input depends on the previous call's
result by a term far below the input's last bit (so the compiler can hoist nothing and the calls run one
after the other, as in the right-hand side), minus the same loop around nothing; best of ``R`` repeats. The
parts do not add up exactly to the whole (the CPU overlaps independent work inside one right-hand side): the
shares say where the time goes, not how it would fall. The real-time factor a right-hand side allows is
``1/(8000 t_rhs)``: RK4 at 0.5 ms evaluates it 8000 times per simulated second.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from railfmu.contact.geometry import flange_force_lr, wheelset_geometry_lr, wheelset_rise_lr  # noqa: E402
from railfmu.contact.kalker import kalker_forces  # noqa: E402
from railfmu.contact.saturation import saturate_wheelset  # noqa: E402
from railfmu.models import bogie12 as b12  # noqa: E402

try:
    import numba
except ImportError:     # the profile is of the compiled kernels
    numba = None

#: multiplier of the previous result in the next input: far below any input's last bit, never denormal
TINY = 1e-200


def _njit(f):
    return numba.njit(cache=True, nogil=True, error_model="numpy")(f)


# --------------------------------------------------------------------------- timing kernels
def _loop_empty(v, n):
    acc = 0.0
    for _ in range(n):
        acc += v + TINY * acc
    return acc


def _loop_rhs(x, u, prm, mats, det, out, work, n):
    x0 = x[0]
    acc = 0.0
    for _ in range(n):
        x[0] = x0 + TINY * acc
        b12.rhs_into(x, u, prm, mats, det, out, work)
        acc += out[12]
    x[0] = x0
    return acc


def _loop_rails(prm, u, x, y, n):
    p = prm[0]
    acc = 0.0
    for _ in range(n):
        for j in range(2):
            r = b12.rails_at(p, u, x, j, y[j] + TINY * acc, y[2 + j])
            acc += r[0] + r[1] + r[8]
    return acc


def _loop_geometry(prm, yl, n):
    p = prm[0]
    table = p.geo == b12.GeometryKind.TABLE
    acc = 0.0
    for _ in range(n):
        for j in range(2):
            yL = yl[2 * j] + TINY * acc
            yR = yl[2 * j + 1]
            rL, rR, dL, dR = wheelset_geometry_lr(p, yL, yR)
            acc += rL + dR + flange_force_lr(p, yL, yR)
            if table:
                hL, hR = wheelset_rise_lr(p, yL, yR)
                acc += hL + hR
    return acc


def _loop_trig(prm, ang, n):
    cone = prm[0].geo <= b12.GeometryKind.FLANGE_SPRING     # whose sin(delta)/r0 is in the record
    acc = 0.0
    for _ in range(n):
        for j in range(2):
            eL = ang[4 * j] + TINY * acc
            eR, dL, dR = ang[4 * j + 1], ang[4 * j + 2], ang[4 * j + 3]
            acc += math.cos(eL) + math.sin(eL) + math.tan(eL) + math.cos(eR) + math.sin(eR) + math.tan(eR)
            if not cone:
                acc += math.sin(dL) + math.sin(dR)
    return acc


def _loop_kalker(prm, xi, n):
    p = prm[0]
    acc = 0.0
    for _ in range(n):
        for w in range(4):
            fx, fy, mz = kalker_forces(xi[3 * w] + TINY * acc, xi[3 * w + 1], xi[3 * w + 2],
                                       p.f33, p.f11, p.f12, p.f22)
            acc += fx + fy + mz
    return acc


def _loop_saturation(prm, f, n):
    p = prm[0]
    acc = 0.0
    for _ in range(n):
        for j in range(2):
            o = 8 * j
            r = saturate_wheelset(p.sat, f[o] + TINY * acc, f[o + 1], f[o + 2], f[o + 3], f[o + 4], f[o + 5],
                                  f[o + 6], f[o + 7], p.mu)
            acc += r[0] + r[4] + r[6]
    return acc


def _loop_wheelsets(prm, s, det, n):
    p = prm[0]
    run = b12.running_terms(p, s[10], s[12], s[13])
    acc = 0.0
    for _ in range(n):
        for j in range(2):
            o = 24 * j
            Fy, Fz, Mx, Mz = b12.wheelset_loads(
                p, s[o] + TINY * acc, s[o + 1], s[o + 2], s[o + 3], s[o + 4], s[o + 5], s[o + 6], s[o + 7],
                s[o + 8], s[o + 9], s[o + 10], s[o + 11], s[o + 12], run, s[o + 14], s[o + 15], s[o + 16],
                s[o + 17], s[o + 18], s[o + 19], s[o + 20], s[o + 21], s[o + 22], s[o + 23], det, b12.NDET * j)
            acc += Fy + Mz
    return acc


def _loop_suspension(prm, mats, q, qd, kap, u, Q, n):
    p = prm[0]
    K, C, q0k, KB, CB = mats[0], mats[1], mats[2], mats[4], mats[5]
    q0 = q[0]
    acc = 0.0
    for _ in range(n):
        q[0] = q0 + TINY * acc
        b12.suspension_loads(p, K, C, q0k, q, qd, kap, Q)
        b12.port_loads(u, KB, CB, Q)
        acc += Q[0] + Q[11]
    q[0] = q0
    return acc


def _loop_track(prm, x, det, u, out, n):
    p = prm[0]
    x0 = x[b12.NX]
    acc = 0.0
    for _ in range(n):
        x[b12.NX] = x0 + TINY * acc
        b12.track_mass_rates(p, x, det, u[2], u[3], u[4], out)
        acc += out[b12.NX + 8] + out[-1]
    x[b12.NX] = x0
    return acc


# --------------------------------------------------------------------------- the inputs of each part
def _case(name: str, kmh: float, **options: str) -> dict:
    """The model of one case and its state after 2 s at ``kmh`` on the default 6250 m curve."""
    from railfmu.integrate import RK4, simulate
    m = b12.Bogie12(**options)
    x0 = m.initial_state({"y1": 1e-3})
    u = m.default_inputs()
    u[0] = kmh / 3.6
    res = simulate(m, 2.0, x0=x0, inputs=lambda t: u, integrator=RK4(m.DEFAULT_STEP))
    x = np.ascontiguousarray(res.x[-1], dtype=float)
    y = m.outputs(2.0, x, u)
    names = m.output_names()
    alpha = {w: float(y[names.index(f"alpha_{w}")]) for w in ("L1", "R1", "L2", "R2")}
    return dict(name=name, model=m, x=x, u=np.asarray(u, dtype=float), alpha=alpha)


def _part_inputs(c: dict) -> dict:
    """The inputs each part sees at the case's state: read from the Python twins of the kernels."""
    from railfmu import jit
    m, x, u = c["model"], c["x"], c["u"]
    row = m._row
    rails = jit.python(b12.rails_at)
    geo = jit.python(wheelset_geometry_lr)
    det = np.asarray(jit.python(b12.details)(x.tolist(), u.tolist(), *m._py_args))
    V, kap, cant, agy, agz = (float(v) for v in u[:5])
    a_lat = V * V * kap - b12.G_ACC * cant - agy
    a_ver = b12.G_ACC + V * V * kap * cant + agz
    K, C, q0k = m.K, m.C, m._q0_per_kappa
    Q = -(K @ x[:12]) - (C @ x[12:24]) + kap * q0k
    yl, ang, xi, sat, ws = [], [], [], [], []
    for j in range(2):
        o = 4 * j
        r = rails(row, u.tolist(), x.tolist(), j, float(x[o]), float(x[12 + o]))
        yL, yR = r[0], r[1]
        rL, rR, dL, dR = geo(row, yL, yR)
        phi = float(x[o + 2])
        eL, eR = dL + phi, dR - phi
        yl += [yL, yR]
        ang += [eL, eR, dL, dR]
        d = det[b12.NDET * j: b12.NDET * (j + 1)]
        aL, aR = d[8], d[9]
        # the linear forces that give the saturated ones of the state, and the normal forces on the
        # contact planes: the saturation's own inputs
        FxL, FyL, FxR, FyR = (d[6] / aL, d[4] / aL, d[7] / aR, d[5] / aR)
        sat += [FxL, FyL, 0.1 * FyL, d[13] / math.cos(eL), FxR, FyR, 0.1 * FyR, d[14] / math.cos(eR)]
        xi += [-FxL / row.f33, -FyL / row.f11, 0.0, -FxR / row.f33, -FyR / row.f11, 0.0]
        ws += [float(x[o]), float(x[o + 1]), phi, float(x[o + 3]), float(x[12 + o]), float(x[13 + o]),
               float(x[14 + o]), float(x[15 + o]), float(Q[o + 1]), float(Q[o + 2]), V, kap, a_lat, a_ver,
               *r]
    f = np.asarray
    return dict(y=f([x[0], x[4], x[12], x[16]]), yl=f(yl), ang=f(ang), xi=f(xi), sat=f(sat), ws=f(ws),
                det=det[:2 * b12.NDET].copy(), Q=Q)


# --------------------------------------------------------------------------- measurement
def _time(fn, args, n: int, repeats: int) -> float:
    """Best of ``repeats`` wall times [s] of ``fn(*args, n)`` (after one call that compiles or loads it)."""
    fn(*args, 10)
    best = math.inf
    for _ in range(repeats):
        t = time.perf_counter()
        fn(*args, n)
        best = min(best, time.perf_counter() - t)
    return best


def profile(c: dict, kernels: dict, n: int, repeats: int) -> dict:
    """Microseconds per right-hand side of the whole and of each part, for one case."""
    m, x, u = c["model"], c["x"].copy(), c["u"]
    prm, mats = m._fast
    inp = _part_inputs(c)
    nx = len(x)
    empty = _time(kernels["empty"], (1.0,), n, repeats)

    def us(name, *args):
        return max(0.0, (_time(kernels[name], args, n, repeats) - empty) / n * 1e6)

    out, work = np.empty(nx), np.empty(b12.NWORK)
    whole = us("rhs", x, u, prm, mats, np.empty(0), out, work)
    with_det = us("rhs", x, u, prm, mats, np.empty(2 * b12.NDET), out, work)
    ws = us("wheelsets", prm, inp["ws"], np.empty(0))
    ws_det = us("wheelsets", prm, inp["ws"], np.empty(2 * b12.NDET))
    q, qd = x[:12].copy(), x[12:24].copy()
    parts = {
        "rails": us("rails", prm, u, x, inp["y"]),
        "geometry": us("geometry", prm, inp["yl"]),
        "trigonometry": us("trig", prm, inp["ang"]),
        "kalker": us("kalker", prm, inp["xi"]),
        "saturation": us("saturation", prm, inp["sat"]),
    }
    parts["wheelset loads, the rest"] = ws - sum(parts[k] for k in ("geometry", "trigonometry", "kalker",
                                                                      "saturation"))
    parts["suspension"] = us("suspension", prm, mats, q, qd, float(u[1]), u, np.empty(12))
    if m._row.track != 0:
        parts["track masses"] = us("track", prm, x, inp["det"], u, np.empty(nx))
    parts["rhs_into, the rest"] = whole - sum(parts.values())
    return {"case": c["name"], "states": nx, "alpha": c["alpha"], "rhs_us": whole,
            "rhs_with_details_us": with_det, "details_us": ws_det - ws, "wheelset_loads_us": ws,
            "parts_us": parts, "shares": {k: v / whole for k, v in parts.items()},
            "realtime_factor_allowed": 1.0 / (8000.0 * whole * 1e-6)}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--calls", type=int, default=200_000, help="calls per timing loop (default 200000)")
    ap.add_argument("--repeats", type=int, default=5, help="repeats per timing, best taken (default 5)")
    ap.add_argument("--json", help="write the numbers to this file as JSON")
    a = ap.parse_args(argv)
    if numba is None or not b12.Bogie12().compiled:
        print("profile_rhs: the compiled kernels are not available (numba missing or RAILFMU_JIT=0); "
              "this profile times them, so install numba (pip install -e .) or unset RAILFMU_JIT", file=sys.stderr)
        return 2
    kernels = {k[len("_loop_"):]: _njit(f) for k, f in globals().items() if k.startswith("_loop_")}
    cases = [_case("G1 (default), 300 km/h", 300.0),
             _case("S1002/60E1 1:40 table, 200 km/h", 200.0, geometry="S1002-60E1-1:40"),
             _case("G1, flexible track, 300 km/h", 300.0, track="flexible")]
    load = os.getloadavg()[0]
    rows = [profile(c, kernels, a.calls, a.repeats) for c in cases]
    print(f"Bogie12 right-hand side, compiled; {a.calls} calls per timing, best of {a.repeats}; "
          f"load average {load:.2f} at start, {os.getloadavg()[0]:.2f} at end")
    for r in rows:
        al = ", ".join(f"{w} {v:.3f}" for w, v in r["alpha"].items())
        print(f"\n{r['case']} ({r['states']} states; saturation factor alpha: {al})")
        print(f"  rhs_into: {r['rhs_us']:.3f} us per call ({r['realtime_factor_allowed']:.0f}x real time at "
              f"8000 calls per simulated s); with the per-wheel details {r['rhs_with_details_us']:.3f} us")
        for k, v in r["parts_us"].items():
            print(f"  {k:<26s} {v:7.3f} us  {100 * r['shares'][k]:5.1f} %")
        print(f"  {'(details, not in the loop)':<26s} {max(0.0, r['details_us']):7.3f} us")
    if a.json:
        Path(a.json).write_text(json.dumps({"calls": a.calls, "repeats": a.repeats, "load_average": load,
                                            "cases": rows}, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())

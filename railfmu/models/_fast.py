"""Compiled (numba) right-hand sides, outputs and RK4 step loops of Bogie12 and RollerRig.

These kernels are line-by-line transcriptions of the plain-Python methods of
:class:`~railfmu.models.bogie12.Bogie12` and
:class:`~railfmu.models.roller_rig.RollerRig`, written on flat float arrays so
that numba can compile them. The Python methods stay the reference and the
fallback: a model uses a kernel only when numba imports and compiles it, and
any non-finite result is recomputed by the Python path (which raises the typed
error with its message). ``tests/unit/test_fast_paths.py`` pins the two paths
to each other (1e-12 relative on the right-hand side, 1e-9 on trajectories).

Why compiled: at the default accuracy (RK4, 0.5 ms) one simulated second is
8000 right-hand-side evaluations; the plain-Python Bogie12 right-hand side
takes about 18 us, i.e. 7x real time. The kernels take well under 1 us, and
the fused RK4 loop removes the per-step cost of the Python integrator
(``benchmarks/README.md`` has the measured numbers).

Switches and caching
--------------------
* ``RAILFMU_JIT=0`` in the environment disables the kernels (pure Python).
* Compiled code is cached on disk (numba ``cache=True``). An FMU runs the
  railfmu sources from a fresh extraction directory every time it is loaded,
  where numba's default cache (keyed by file path and modification time) never
  hits; the cache locator below keys it by the module name and the SHA-256 of
  the source instead, under ``$RAILFMU_CACHE_DIR`` (default
  ``~/.cache/railfmu/numba``), so a host process pays the compilation once per
  source version, not per load.

Option codes (``I`` arrays) are documented next to the packing functions in the
model modules (``Bogie12._pack_fast``, ``RollerRig._pack_fast``).
"""
from __future__ import annotations

import hashlib
import math
import os
from pathlib import Path

import numpy as np

from ..units import G_ACC

_ENV_SWITCH = "RAILFMU_JIT"
_ENV_CACHE = "RAILFMU_CACHE_DIR"


def _numba():
    """The numba module, or None if it is missing, disabled or broken."""
    if os.environ.get(_ENV_SWITCH, "1").strip().lower() in ("0", "off", "false", "no"):
        return None
    try:
        import numba
    except Exception:  # noqa: BLE001 - any import failure means: no JIT
        return None
    return numba


_NB = _numba()


def _install_hash_locator(nb) -> bool:
    """Make numba cache this module's kernels by source hash (see the module docstring)."""
    try:
        from numba.core import caching
        _CacheLocator = caching._CacheLocator
        _CacheImpl = getattr(caching, "CacheImpl", None) or getattr(caching, "_CacheImpl")
        _CacheImpl._locator_classes  # noqa: B018 - the hook this relies on
    except Exception:  # noqa: BLE001 - internal API moved: keep numba's own locators
        return False
    here = os.path.abspath(__file__)

    class _SourceHashLocator(_CacheLocator):
        def __init__(self, py_func, py_file):
            self._py_file = py_file
            with open(py_file, "rb") as fh:
                self._hash = hashlib.sha256(fh.read()).hexdigest()[:20]
            base = os.environ.get(_ENV_CACHE) or os.path.join(Path.home(), ".cache", "railfmu", "numba")
            # one directory per source version and module name: a cached kernel refers to its module by
            # name, so an FMU's bundled copy (railfmu_b<hash>) never loads code written by another copy
            self._cache_path = os.path.join(base, f"{py_func.__module__}-{self._hash}")

        def ensure_cache_path(self):
            os.makedirs(self._cache_path, exist_ok=True)
            import tempfile
            tempfile.TemporaryFile(dir=self._cache_path).close()

        def get_cache_path(self):
            return self._cache_path

        def get_source_stamp(self):
            return self._hash

        def get_disambiguator(self):
            return self._hash[:10]

        @classmethod
        def from_function(cls, py_func, py_file):
            if os.path.abspath(py_file) != here:
                return None
            try:
                inst = cls(py_func, py_file)
                inst.ensure_cache_path()
            except OSError:
                return None
            return inst

    try:
        if not any(getattr(c, "__name__", "") == "_SourceHashLocator" and getattr(c, "_railfmu_file", "") == here
                   for c in _CacheImpl._locator_classes):
            _SourceHashLocator._railfmu_file = here
            _CacheImpl._locator_classes.insert(0, _SourceHashLocator)
        return True
    except Exception:  # noqa: BLE001
        return False


if _NB is not None:
    _install_hash_locator(_NB)

    def _jit(f):
        return _NB.njit(cache=True, nogil=True, error_model="numpy")(f)
else:
    def _jit(f):
        return f


#: True when the kernels below are numba-compiled (else they are plain Python and unused by the models).
AVAILABLE = _NB is not None

# ============================================================================ Bogie12
# float parameter pack P (Bogie12._pack_fast)
B_A, B_R0, B_LAM, B_N0, B_W0, B_HWEXT, B_MLOAD, B_MT = 0, 1, 2, 3, 4, 5, 6, 7
B_F11, B_F12, B_F22, B_F33, B_MU, B_IWY, B_KC, B_CC = 8, 9, 10, 11, 12, 13, 14, 15
B_DF, B_KF, B_EPSF, B_D1, B_D2, B_LAMR, B_DELF, B_TANF, B_RD2, B_DROOT = 16, 17, 18, 19, 20, 21, 22, 23, 24, 25
B_NP = 26
# integer option pack I: geometry (0 G0, 1 G1, 2 G2), normal (0 penalty, 1 constrained, 2 paper),
# saturation (0 per_wheel, 1 wheelset_average, 2 polach, 3 linear)
B_GEO, B_NORMAL, B_SAT = 0, 1, 2
#: Detail entries per wheelset (as the tuple of Bogie12._wheelset with detail=True).
B_NDET = 15
#: Scratch floats of one Bogie12 right-hand-side evaluation.
B_NWORK = 40
#: Finite-difference step of Bogie12._kinematic [m].
KIN_STEP = 1e-7


@_jit
def _b12_contact(P, geo, y):
    r0 = P[B_R0]
    if geo == 2:
        lam_e = P[B_LAM]
        d1 = P[B_D1]
        d2 = P[B_D2]
        u = y
        if u <= d1:
            dL, deL = lam_e * u, lam_e
        elif u <= d2:
            dL, deL = lam_e * u + P[B_LAMR] * (u - d1), P[B_DROOT]
        else:
            dL, deL = P[B_RD2] + P[B_TANF] * (u - d2), P[B_DELF]
        u = -y
        if u <= d1:
            dR, deR = lam_e * u, lam_e
        elif u <= d2:
            dR, deR = lam_e * u + P[B_LAMR] * (u - d1), P[B_DROOT]
        else:
            dR, deR = P[B_RD2] + P[B_TANF] * (u - d2), P[B_DELF]
        return r0 + dL, r0 + dR, deL, deR
    lam = P[B_LAM]
    d = lam * y
    return r0 + d, r0 - d, lam, lam


@_jit
def _b12_flange(P, geo, y):
    if geo != 1:
        return 0.0
    d = P[B_DF]
    e = P[B_EPSF]
    kf = P[B_KF]
    if e == 0.0:
        if y > d:
            return -kf * (y - d)
        if y < -d:
            return -kf * (y + d)
        return 0.0
    u1 = y - d
    u2 = -y - d
    e2 = e * e
    return -0.5 * kf * (u1 + math.sqrt(u1 * u1 + e2) - u2 - math.sqrt(u2 * u2 + e2))


@_jit
def _b12_kinematic(P, geo, y):
    a, r0 = P[B_A], P[B_R0]
    rL, rR, _, _ = _b12_contact(P, geo, y)
    h = KIN_STEP
    rLp, rRp, _, _ = _b12_contact(P, geo, y + h)
    rLm, rRm, _, _ = _b12_contact(P, geo, y - h)
    z = 0.5 * (rL + rR) - r0
    phi = (rL - rR) / (2.0 * a)
    dz = ((rLp + rRp) - (rLm + rRm)) / (4.0 * h)
    dphi = ((rLp - rRp) - (rLm - rRm)) / (4.0 * h * a)
    return z, phi, dz, dphi


@_jit
def _sat_heur(Fx, Fy, Mz, N, mu):
    if N <= 0.0:
        return 0.0, 0.0, 0.0, 0.0
    beta = math.sqrt(Fx * Fx + Fy * Fy) / (mu * N)
    if beta <= 3.0:
        alpha = 1.0 - beta / 3.0 + beta * beta / 27.0
    else:
        alpha = 1.0 / beta
    return alpha * Fx, alpha * Fy, alpha * Mz, alpha


@_jit
def _sat_polach(Fx, Fy, Mz, N, mu):
    if N <= 0.0:
        return 0.0, 0.0, 0.0, 0.0
    beta = math.sqrt(Fx * Fx + Fy * Fy) / (mu * N)
    eps = 0.25 * math.pi * beta
    if eps < 1e-4:
        alpha = 1.0 - (2.0 / 3.0) * eps * eps
    else:
        alpha = (eps / (1.0 + eps * eps) + math.atan(eps)) / (2.0 * eps)
    return alpha * Fx, alpha * Fy, alpha * Mz, alpha


@_jit
def _sat_pair(FxL, FyL, MzL, NL, FxR, FyR, MzR, NR, mu):
    liftL = NL <= 0.0
    liftR = NR <= 0.0
    if liftL and liftR:
        return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    if liftL:
        FxR, FyR, MzR, aR = _sat_heur(FxR, FyR, MzR, NR, mu)
        return 0.0, 0.0, 0.0, FxR, FyR, MzR, 0.0, aR
    if liftR:
        FxL, FyL, MzL, aL = _sat_heur(FxL, FyL, MzL, NL, mu)
        return FxL, FyL, MzL, 0.0, 0.0, 0.0, aL, 0.0
    beta = 0.5 * (math.sqrt(FxL * FxL + FyL * FyL) / (mu * NL) + math.sqrt(FxR * FxR + FyR * FyR) / (mu * NR))
    if beta <= 3.0:
        a = 1.0 - beta / 3.0 + beta * beta / 27.0
    else:
        a = 1.0 / beta
    return a * FxL, a * FyL, a * MzL, a * FxR, a * FyR, a * MzR, a, a


@_jit
def _b12_wheelset(P, I, y, z, phi, psi, yd, zd, phid, psid, Fsz, Msx, V, kap, a_lat, a_ver, det, o):
    """Transcription of Bogie12._wheelset; fills det[o:o+15] when det has room. Returns (Fy, Fz, Mx, Mz)."""
    geo = I[B_GEO]
    a, r0 = P[B_A], P[B_R0]
    f11, f12, f22, f33, mu = P[B_F11], P[B_F12], P[B_F22], P[B_F33], P[B_MU]
    rL, rR, dL, dR = _b12_contact(P, geo, y)
    Ffl = _b12_flange(P, geo, y)
    FflL = Ffl if Ffl < 0.0 else 0.0
    FflR = Ffl if Ffl > 0.0 else 0.0

    eL = dL + phi
    eR = dR - phi
    cL, sL, tL = math.cos(eL), math.sin(eL), math.tan(eL)
    cR, sR, tR = math.cos(eR), math.sin(eR), math.tan(eR)

    spin = 2.0 / (rL + rR)
    inv_v = 1.0 / V
    xi_xL = 1.0 + a * kap - rL * spin - a * psid * inv_v
    xi_xR = 1.0 - a * kap - rR * spin + a * psid * inv_v
    vy = yd - V * psi
    xi_yL = (vy + rL * phid) * inv_v
    xi_yR = (vy + rR * phid) * inv_v
    om = (psid - V * kap) * inv_v
    xi_sL = om - math.sin(dL) / r0
    xi_sR = om + math.sin(dR) / r0
    FxL = -f33 * xi_xL
    FyL = -f11 * xi_yL - f12 * xi_sL
    MzL = f12 * xi_yL - f22 * xi_sL
    FxR = -f33 * xi_xR
    FyR = -f11 * xi_yR - f12 * xi_sR
    MzR = f12 * xi_yR - f22 * xi_sR

    gyro = P[B_IWY] * V / r0
    Mgx = gyro * (psid - V * kap)
    Mgz = -gyro * phid
    Mex = -P[B_HWEXT] * (a_lat / G_ACC - (a_ver / G_ACC) * phi)
    W_dyn = P[B_W0] * a_ver / G_ACC

    mode = I[B_NORMAL]
    sm = I[B_SAT]
    n_iter = 1
    if mode == 0:
        kc, cc = P[B_KC], P[B_CC]
        pL = rL - r0 - z - a * phi
        pR = rR - r0 - z + a * phi
        NLz = P[B_N0] + kc * pL
        NRz = P[B_N0] + kc * pR
        if cc != 0.0:
            _, _, dzk, dpk = _b12_kinematic(P, geo, y)
            NLz += cc * ((dzk + a * dpk) * yd - zd - a * phid)
            NRz += cc * ((dzk - a * dpk) * yd - zd + a * phid)
        if NLz < 0.0:
            NLz = 0.0
        if NRz < 0.0:
            NRz = 0.0
    elif mode == 2:
        NLz = NRz = 0.5 * W_dyn
    else:
        NLz = NRz = 0.5 * W_dyn
        n_iter = 1 if sm == 3 else 3

    sxL = syL = smL = aL = 0.0
    sxR = syR = smR = aR = 0.0
    FnLx = FnLy = FnLz = FnRx = FnRy = FnRz = 0.0
    MnLx = MnRx = MnLz = MnRz = 0.0
    for _ in range(n_iter):
        NL = NLz / cL
        NR = NRz / cR
        if sm == 0:
            sxL, syL, smL, aL = _sat_heur(FxL, FyL, MzL, NL, mu)
            sxR, syR, smR, aR = _sat_heur(FxR, FyR, MzR, NR, mu)
        elif sm == 1:
            sxL, syL, smL, sxR, syR, smR, aL, aR = _sat_pair(FxL, FyL, MzL, NL, FxR, FyR, MzR, NR, mu)
        elif sm == 2:
            sxL, syL, smL, aL = _sat_polach(FxL, FyL, MzL, NL, mu)
            sxR, syR, smR, aR = _sat_polach(FxR, FyR, MzR, NR, mu)
        else:
            sxL, syL, smL, aL = FxL, FyL, MzL, 1.0
            sxR, syR, smR, aR = FxR, FyR, MzR, 1.0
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
        if mode != 1:
            break
        rest = (Mgx + (a - y) * FnLz + (-a - y) * FnRz + rL * (FnLy + FflL) + rR * (FnRy + FflR)
                + MnLx + MnRx + Mex + Msx)
        Sz = W_dyn - Fsz - FnLz - FnRz
        a11, a12 = 1.0, 1.0
        a21 = (a - y) - rL * tL
        a22 = (-a - y) + rR * tR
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
    Fy = QyL + QyR + P[B_MLOAD] * a_lat
    Fz = PL + PR - W_dyn
    Mx = Mgx + (a - y) * PL + (-a - y) * PR + rL * QyL + rR * QyR + MnLx + MnRx + Mex
    Mz = Mgz - a * psi * QyL + a * psi * QyR - (a - y) * FnLx + (a + y) * FnRx + MnLz + MnRz
    if det.shape[0] >= o + B_NDET:
        d = P[B_DF]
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
        det[o + 10] = 1.0 if y > d else 0.0
        det[o + 11] = 1.0 if -y > d else 0.0
        det[o + 12] = Ffl
        det[o + 13] = NLz
        det[o + 14] = NRz
    return Fy, Fz, Mx, Mz


@_jit
def _b12_rhs_into(x, u, P, I, K, C, q0k, inv_mass, det, out, work):
    """Transcription of Bogie12.rhs (and _generalised); writes dx/dt into out[24]. Returns a_lat.

    ``work`` is scratch space of B_NWORK floats (no allocation per call).
    """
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
    constrained = I[B_NORMAL] == 1
    if constrained:
        geo = I[B_GEO]
        for j in range(2):
            o = 4 * j
            zk, pk, dzk, dpk = _b12_kinematic(P, geo, q[o])
            q[o + 1] = zk
            q[o + 2] = pk
            qd[o + 1] = dzk * qd[o]
            qd[o + 2] = dpk * qd[o]
            kin[2 * j] = dzk
            kin[2 * j + 1] = dpk
    for i in range(12):
        s1 = 0.0
        s2 = 0.0
        for j in range(12):
            s1 += K[i, j] * q[j]
            s2 += C[i, j] * qd[j]
        Q[i] = -s1 - s2
    if kap != 0.0:
        for i in range(12):
            Q[i] += kap * q0k[i]
    Q[8] += P[B_MT] * a_lat
    Q[9] -= P[B_MT] * (a_ver - G_ACC)
    for j in range(2):
        o = 4 * j
        Fy, Fz, Mx, Mz = _b12_wheelset(P, I, q[o], q[o + 1], q[o + 2], q[o + 3], qd[o], qd[o + 1], qd[o + 2],
                                       qd[o + 3], Q[o + 1], Q[o + 2], V, kap, a_lat, a_ver, det, B_NDET * j)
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
    return a_lat


@_jit
def _finite(v):
    for i in range(v.shape[0]):
        if not math.isfinite(v[i]):
            return False
    return True


@_jit
def b12_rhs(x, u, P, I, K, C, q0k, inv_mass):
    """dx/dt of Bogie12 (24 states), or NaN in entry 0 when the result is not finite."""
    out = np.empty(24)
    det = np.empty(0)
    _b12_rhs_into(x, u, P, I, K, C, q0k, inv_mass, det, out, np.empty(B_NWORK))
    return out


@_jit
def b12_outputs(x, u, P, I, K, C, q0k, inv_mass):
    """Bogie12.outputs (32 values, OUTPUTS order)."""
    out = np.empty(24)
    det = np.empty(2 * B_NDET)
    a_lat = _b12_rhs_into(x, u, P, I, K, C, q0k, inv_mass, det, out, np.empty(B_NWORK))
    y = np.empty(32)
    Q1L, Q1R, P1L, P1R = det[0], det[1], det[2], det[3]
    Q2L, Q2R, P2L, P2R = det[15], det[16], det[17], det[18]
    y[0] = -Q1L / P1L if P1L > 0.0 else 0.0
    y[1] = Q1R / P1R if P1R > 0.0 else 0.0
    y[2] = -Q2L / P2L if P2L > 0.0 else 0.0
    y[3] = Q2R / P2R if P2R > 0.0 else 0.0
    y[4] = Q1L / P1L if P1L > 0.0 else 0.0
    y[5], y[6], y[7], y[8] = P1L, P1R, P2L, P2R
    y[9], y[10], y[11], y[12] = -Q1L, Q1R, -Q2L, Q2R
    y[13], y[14], y[15], y[16] = det[4], det[5], det[19], det[20]
    y[17], y[18], y[19], y[20] = det[6], det[7], det[21], det[22]
    y[21], y[22], y[23], y[24] = det[8], det[9], det[23], det[24]
    y[25], y[26], y[27], y[28] = det[10], det[11], det[25], det[26]
    y[29], y[30] = det[12], det[27]
    y[31] = a_lat
    return y


@_jit
def b12_rk4(x0, U, t0, dt, n, P, I, K, C, q0k, inv_mass):
    """``n`` RK4 steps of Bogie12 (the arithmetic of railfmu.integrate.RK4.advance).

    ``U`` holds the inputs: one row (held for all steps) or ``3*n`` rows (step k: rows 3k, 3k+1, 3k+2
    at t_k, t_k + dt/2, t_k + dt). Returns ``(x, ok)``; ``ok`` is False when a stage went non-finite.
    """
    nx = 24
    det = np.empty(0)
    x = x0.copy()
    k1 = np.empty(nx)
    k2 = np.empty(nx)
    k3 = np.empty(nx)
    k4 = np.empty(nx)
    xs = np.empty(nx)
    wk = np.empty(B_NWORK)
    held = U.shape[0] == 1
    half = 0.5 * dt
    w = dt / 6.0
    for k in range(n):
        r0 = 0 if held else 3 * k
        r1 = 0 if held else 3 * k + 1
        r2 = 0 if held else 3 * k + 2
        _b12_rhs_into(x, U[r0], P, I, K, C, q0k, inv_mass, det, k1, wk)
        for i in range(nx):
            xs[i] = x[i] + half * k1[i]
        _b12_rhs_into(xs, U[r1], P, I, K, C, q0k, inv_mass, det, k2, wk)
        for i in range(nx):
            xs[i] = x[i] + half * k2[i]
        _b12_rhs_into(xs, U[r1], P, I, K, C, q0k, inv_mass, det, k3, wk)
        for i in range(nx):
            xs[i] = x[i] + dt * k3[i]
        _b12_rhs_into(xs, U[r2], P, I, K, C, q0k, inv_mass, det, k4, wk)
        for i in range(nx):
            x[i] = x[i] + w * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
        if not _finite(x):
            return x, False
    return x, True


# ============================================================================ RollerRig
# float parameter pack (RollerRig._pack_fast)
R_R0, R_L0, R_N0, R_MU, R_LAM, R_DF, R_KF, R_EPSF, R_D1, R_D2, R_LAMR, R_DELF, R_TANF, R_RD2, R_DROOT = range(15)
R_SPIN, R_XC, R_MN, R_F33, R_F11, R_F12, R_F22, R_SLOPE, R_HSLOPE = 15, 16, 17, 18, 19, 20, 21, 22, 23
R_NP = 24
# integer pack: geometry (0 G0, 1 G1, 2 G2), saturation (0 per_wheel, 1 wheelset_average, 2 off),
# lateral creepage (1 roll_rate, 0 paper)
R_GEO, R_SAT, R_ROLLRATE = 0, 1, 2
#: Outputs per wheelset (RollerRig.OUTPUTS).
R_NOUT = 14


@_jit
def _rr_wheel(P, u):
    """(r - r0, delta) of one G2 wheel displaced by u towards its flange (PiecewiseProfile.wheel)."""
    if u <= P[R_D1]:
        return P[R_LAM] * u, P[R_LAM]
    if u <= P[R_D2]:
        return P[R_LAM] * u + P[R_LAMR] * (u - P[R_D1]), P[R_DROOT]
    return P[R_RD2] + P[R_TANF] * (u - P[R_D2]), P[R_DELF]


@_jit
def _rr_contact(P, geo, y):
    r0 = P[R_R0]
    if geo == 2:
        dL, deL = _rr_wheel(P, y)
        dR, deR = _rr_wheel(P, -y)
        return r0 + dL, r0 + dR, deL, deR
    lam = P[R_LAM]
    d = lam * y
    return r0 + d, r0 - d, lam, lam


@_jit
def _rr_roll_slope(P, geo, y):
    if geo != 2:
        return P[R_SLOPE]
    h = P[R_HSLOPE]
    rp = (_rr_wheel(P, y + h)[0] - _rr_wheel(P, -(y + h))[0]) / (2.0 * P[R_L0])
    rm = (_rr_wheel(P, y - h)[0] - _rr_wheel(P, -(y - h))[0]) / (2.0 * P[R_L0])
    return (rp - rm) / (2.0 * h)


@_jit
def _rr_flange(P, geo, y):
    if geo != 1:
        return 0.0
    d = P[R_DF]
    e = P[R_EPSF]
    kf = P[R_KF]
    if e == 0.0:
        if y > d:
            return -kf * (y - d)
        if y < -d:
            return -kf * (y + d)
        return 0.0
    u1 = y - d
    u2 = -y - d
    e2 = e * e
    return -0.5 * kf * (u1 + math.sqrt(u1 * u1 + e2) - u2 - math.sqrt(u2 * u2 + e2))


@_jit
def _rr_wheelset(P, I, y, psi, yd, psid, V, out, o):
    """Transcription of RollerRig.wheelset_contact; fills out[o:o+14] when out has room. Returns (Fy, Mz)."""
    geo = I[R_GEO]
    r0, l0, N0 = P[R_R0], P[R_L0], P[R_N0]
    rL, rR, dL, dR = _rr_contact(P, geo, y)
    phi = (rL - rR) / (2.0 * l0)
    phid = _rr_roll_slope(P, geo, y) * yd
    NyL = -N0 * math.tan(dL + phi)
    NyR = N0 * math.tan(dR - phi)
    Ffl = _rr_flange(P, geo, y)
    if y > 0.0:
        NyLt, NyRt = NyL + Ffl, NyR
    else:
        NyLt, NyRt = NyL, NyR + Ffl
    NL = math.hypot(N0, NyLt)
    NR = math.hypot(N0, NyRt)
    s = rL + rR
    yaw_x = l0 * psid / V
    xxL = -(rL - rR) / s - yaw_x
    xxR = (rL - rR) / s + yaw_x
    vy = yd + r0 * phid if I[R_ROLLRATE] == 1 else yd
    xy = vy / V - psi
    sp = P[R_SPIN] / r0
    spL = psid / V - math.sin(dL) * sp
    spR = psid / V + math.sin(dR) * sp
    f33, f11, f12, f22 = P[R_F33], P[R_F11], P[R_F12], P[R_F22]
    FxL, FyL, MzL = -f33 * xxL, -f11 * xy - f12 * spL, f12 * xy - f22 * spL
    FxR, FyR, MzR = -f33 * xxR, -f11 * xy - f12 * spR, f12 * xy - f22 * spR
    mu = P[R_MU]
    sat = I[R_SAT]
    if sat == 0:
        FxL, FyL, MzL, aL = _sat_heur(FxL, FyL, MzL, NL, mu)
        FxR, FyR, MzR, aR = _sat_heur(FxR, FyR, MzR, NR, mu)
    elif sat == 1:
        FxL, FyL, MzL, FxR, FyR, MzR, aL, aR = _sat_pair(FxL, FyL, MzL, NL, FxR, FyR, MzR, NR, mu)
    else:
        aL = aR = 1.0
    xc = l0 * psi * P[R_XC]
    Fy = FyL + FyR + NyLt + NyRt
    Mz = -l0 * (FxL - FxR) + xc * (FyR + NyRt) - xc * (FyL + NyLt) + MzL + MzR + P[R_MN] * psi
    if out.shape[0] >= o + R_NOUT:
        out[o + 0], out[o + 1], out[o + 2], out[o + 3], out[o + 4] = FxL, FyL, MzL, aL, NyL
        out[o + 5], out[o + 6], out[o + 7], out[o + 8], out[o + 9] = FxR, FyR, MzR, aR, NyR
        out[o + 10] = Ffl
        out[o + 11] = 1.0 if abs(y) > P[R_DF] else 0.0
        out[o + 12] = Fy
        out[o + 13] = Mz
    return Fy, Mz


@_jit
def _rr_rhs_into(x, V, P, I, KC, inv_mass, det, out):
    Fy1, Mz1 = _rr_wheelset(P, I, x[0], x[2], x[6], x[8], V, det, 0)
    Fy2, Mz2 = _rr_wheelset(P, I, x[1], x[3], x[7], x[9], V, det, R_NOUT)
    for i in range(6):
        s = 0.0
        for j in range(12):
            s += KC[i, j] * x[j]
        out[6 + i] = -s
        out[i] = x[6 + i]
    out[6] += Fy1 * inv_mass[0]
    out[7] += Fy2 * inv_mass[1]
    out[8] += Mz1 * inv_mass[2]
    out[9] += Mz2 * inv_mass[3]


@_jit
def rr_rhs(x, u, P, I, KC, inv_mass):
    """dx/dt of RollerRig (12 states)."""
    out = np.empty(12)
    _rr_rhs_into(x, u[0], P, I, KC, inv_mass, np.empty(0), out)
    return out


@_jit
def rr_outputs(x, u, P, I, KC, inv_mass):
    """RollerRig.outputs (28 values, OUTPUTS order)."""
    y = np.empty(2 * R_NOUT)
    _rr_wheelset(P, I, x[0], x[2], x[6], x[8], u[0], y, 0)
    _rr_wheelset(P, I, x[1], x[3], x[7], x[9], u[0], y, R_NOUT)
    return y


@_jit
def rr_rk4(x0, U, t0, dt, n, P, I, KC, inv_mass):
    """``n`` RK4 steps of RollerRig; ``U`` as in :func:`b12_rk4`. Returns ``(x, ok)``."""
    nx = 12
    det = np.empty(0)
    x = x0.copy()
    k1 = np.empty(nx)
    k2 = np.empty(nx)
    k3 = np.empty(nx)
    k4 = np.empty(nx)
    xs = np.empty(nx)
    held = U.shape[0] == 1
    half = 0.5 * dt
    w = dt / 6.0
    for k in range(n):
        r0 = 0 if held else 3 * k
        r1 = 0 if held else 3 * k + 1
        r2 = 0 if held else 3 * k + 2
        _rr_rhs_into(x, U[r0, 0], P, I, KC, inv_mass, det, k1)
        for i in range(nx):
            xs[i] = x[i] + half * k1[i]
        _rr_rhs_into(xs, U[r1, 0], P, I, KC, inv_mass, det, k2)
        for i in range(nx):
            xs[i] = x[i] + half * k2[i]
        _rr_rhs_into(xs, U[r1, 0], P, I, KC, inv_mass, det, k3)
        for i in range(nx):
            xs[i] = x[i] + dt * k3[i]
        _rr_rhs_into(xs, U[r2, 0], P, I, KC, inv_mass, det, k4)
        for i in range(nx):
            x[i] = x[i] + w * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
        if not _finite(x):
            return x, False
    return x, True


class CompiledKernels:
    """``rhs``, ``outputs`` and ``rk4_steps`` of a model through its compiled kernels.

    A model that mixes this in names its kernels in ``KERNELS`` (right-hand side, outputs, RK4
    loop: function names of this module), packs their trailing arguments into ``self._fast``
    (None: no kernels, e.g. numba missing or ``RAILFMU_JIT=0``), checks an input vector in
    ``_check_fast_inputs(u)`` (raising the model's typed error) and keeps the plain-Python
    reference in ``_rhs_python`` and ``_outputs_python``. A kernel result that is not finite is
    recomputed by the Python path, which then raises the typed error with its message.
    """

    KERNELS: tuple[str, str, str] = ("", "", "")
    _fast: tuple | None = None

    def _kernel(self, i: int):
        return globals()[self.KERNELS[i]]

    def rhs(self, t: float, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        """Time derivative of the state (SI)."""
        if self._fast is not None:
            self._check_fast_inputs(u)
            out = self._kernel(0)(np.asarray(x, dtype=float), np.asarray(u, dtype=float), *self._fast)
            if math.isfinite(out.sum()):
                return out
        return self._rhs_python(t, x, u)

    def outputs(self, t: float, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        """Derived outputs in ``OUTPUTS`` order."""
        if self._fast is not None:
            self._check_fast_inputs(u)
            y = self._kernel(1)(np.asarray(x, dtype=float), np.asarray(u, dtype=float), *self._fast)
            if math.isfinite(y.sum()):
                return y
        return self._outputs_python(t, x, u)

    def rk4_steps(self, x0: np.ndarray, U: np.ndarray, t0: float, dt: float, n: int) -> np.ndarray | None:
        """``n`` classical RK4 steps of ``dt`` [s] from ``x0`` by the compiled kernel, or None.

        ``U`` [SI] is one input row held over all steps, or ``3*n`` rows: for step ``k`` the inputs
        at ``t0 + k*dt``, ``+ dt/2`` and ``+ dt``. None means: no compiled kernel, or a stage went
        non-finite; the caller then integrates with :meth:`rhs` (which raises the typed error).
        Used by :class:`railfmu.integrate.RK4`; the arithmetic is that of ``RK4.advance``.
        """
        if self._fast is None:
            return None
        if U.shape[0] == 1:
            self._check_fast_inputs(U[0])
        elif not (np.isfinite(U).all() and (U[:, 0] > 0.0).all()):
            for row in U:
                self._check_fast_inputs(row)
        x, ok = self._kernel(2)(np.asarray(x0, dtype=float), U, float(t0), float(dt), int(n), *self._fast)
        return x if ok else None


def warm_up() -> float:
    """Compile (or load from the cache) every kernel once; returns the seconds it took."""
    import time
    t = time.perf_counter()
    if AVAILABLE:
        from .bogie12 import Bogie12
        from .roller_rig import RollerRig
        for m in (Bogie12(), RollerRig()):
            x = m.initial_state()
            u = m.default_inputs()
            m.rhs(0.0, x, u)
            m.outputs(0.0, x, u)
            m.rk4_steps(x, u[None, :], 0.0, 1e-4, 1)
    return time.perf_counter() - t

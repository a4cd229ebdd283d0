"""Kernel dispatch of the models: one source, run compiled or as plain Python.

A model's right-hand side is written once, as a kernel ``rhs_into(x, u, prm, mats, det, out,
work)`` of plain float code (see :mod:`railfmu.jit`): ``prm`` is a one-row container of the
model's parameter record, ``mats`` a tuple of its arrays (suspension matrices, inverse masses),
``det`` an array the kernel fills with per-wheel details when it is long enough, ``out`` the
time derivative it writes and ``work`` scratch space. :func:`model_kernels` makes the right-hand
side and the fused RK4 loop around it; :class:`CompiledKernels` runs them compiled when numba
is there and as their plain-Python twins otherwise, from the same source.

Why compiled: at the default accuracy (RK4, 0.5 ms) one simulated second is 8000 right-hand-side
evaluations; the Python Bogie12 right-hand side takes about 20 us, the compiled one well under
1 us, and the fused RK4 loop removes the per-step cost of the Python integrator
(``benchmarks/README.md`` has the measured numbers).
"""
from __future__ import annotations

import math
from typing import Callable

import numpy as np

from .. import jit
from ..errors import ModelError

#: True when the kernels are numba-compiled (else they run as plain Python).
AVAILABLE = jit.AVAILABLE


@jit.kernel
def finite(v):
    """True when every entry of the 1-D array ``v`` is finite."""
    for i in range(v.shape[0]):
        if not math.isfinite(v[i]):
            return False
    return True


@jit.kernel
def bisect_right(a, x):
    """Where ``x`` goes in the ascending 1-D array ``a`` after any equal entries (``bisect.bisect_right``)."""
    lo = 0
    hi = a.shape[0]
    while lo < hi:
        mid = (lo + hi) // 2
        if x < a[mid]:
            hi = mid
        else:
            lo = mid + 1
    return lo


def _scratch_list(n):
    return [0.0] * n


@jit.kernel(python_form=_scratch_list)
def scratch(n):
    """Scratch space of ``n`` floats: an array compiled, a list of floats in Python (whose slices are
    copies: a kernel uses its scratch slices only locally)."""
    return np.empty(n)


# The two templates below are specialised per model: RHS_INTO and NWORK are bound by model_kernels.
def _rhs_template(x, u, prm, mats):
    """dx/dt of the model (a new array)."""
    out = np.empty(len(x))
    RHS_INTO(x, u, prm, mats, np.empty(0), out, scratch(NWORK))  # noqa: F821 - bound by model_kernels
    return out


def _rk4_template(x0, U, dt, n, prm, mats):
    """``n`` classical RK4 steps of ``dt`` from ``x0`` (the arithmetic of railfmu.integrate.RK4.advance).

    ``U`` holds the inputs: one row (held for all steps) or ``3*n`` rows (step k: rows 3k, 3k+1,
    3k+2 at t_k, t_k + dt/2, t_k + dt). Returns ``(x, ok)``; ``ok`` is False when a step went
    non-finite.
    """
    nx = x0.shape[0]
    det = np.empty(0)
    work = np.empty(NWORK)  # noqa: F821 - bound by model_kernels
    x = x0.copy()
    # a held row whose HELD_RATE columns are not all 0: its HELD_POS columns run along them (first-order
    # hold through the held values at the end of the interval, t_end = n*dt); pairs beyond a shorter row
    # (a model given only its first inputs) are not there
    nu = U.shape[1]
    hold = False
    if U.shape[0] == 1:
        for j in range(HELD_RATE.shape[0]):  # noqa: F821 - bound by model_kernels
            if HELD_RATE[j] < nu and HELD_POS[j] < nu and U[0, HELD_RATE[j]] != 0.0:  # noqa: F821
                hold = True
    u0 = np.empty(nu)
    u1 = np.empty(nu)
    u2 = np.empty(nu)
    if hold:
        for i in range(nu):
            u0[i] = U[0, i]
            u1[i] = U[0, i]
            u2[i] = U[0, i]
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
        if hold:
            tk = (k - n) * dt
            for j in range(HELD_POS.shape[0]):  # noqa: F821
                ip = HELD_POS[j]  # noqa: F821
                if ip >= nu or HELD_RATE[j] >= nu:  # noqa: F821
                    continue
                r = U[0, HELD_RATE[j]]  # noqa: F821
                u0[ip] = U[0, ip] + r * tk
                u1[ip] = U[0, ip] + r * (tk + half)
                u2[ip] = U[0, ip] + r * (tk + dt)
            ua, ub, uc = u0, u1, u2
        else:
            ua, ub, uc = U[r0], U[r1], U[r2]
        RHS_INTO(x, ua, prm, mats, det, k1, work)  # noqa: F821
        for i in range(nx):
            xs[i] = x[i] + half * k1[i]
        RHS_INTO(xs, ub, prm, mats, det, k2, work)  # noqa: F821
        for i in range(nx):
            xs[i] = x[i] + half * k2[i]
        RHS_INTO(xs, ub, prm, mats, det, k3, work)  # noqa: F821
        for i in range(nx):
            xs[i] = x[i] + dt * k3[i]
        RHS_INTO(xs, uc, prm, mats, det, k4, work)  # noqa: F821
        for i in range(nx):
            x[i] = x[i] + w * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
        if not finite(x):
            return x, False
    return x, True


def _advance_template(x0, U, ts, h, prm, mats, lim, X, Y):
    """Advance over the sample times ``ts`` and compute the outputs at each: one call per run or per step.

    From ``x0`` at ``ts[0]``, for each interval ``[ts[k], ts[k+1]]`` the RK4 kernel takes the steps
    ``railfmu.integrate.RK4(h).advance`` takes (``n = max(1, ceil(span/h - 1e-9))`` of ``span/n``) with
    the held input row ``U[0]`` (continued along its held rates, as the RK4 kernel does); the state is
    checked as ``Model.check_state`` checks it (finite, ``|x| <= lim``) and stored in ``X[k]``, the
    outputs at the end of the interval in ``Y[k]``. Returns the number of intervals done: fewer than
    ``len(ts) - 1`` when one failed (went non-finite or beyond ``lim``); that interval is not stored.
    """
    x = x0.copy()
    nx = x.shape[0]
    for k in range(ts.shape[0] - 1):
        span = ts[k + 1] - ts[k]
        n = max(1, math.ceil(span / h - 1e-9))
        xn, ok = RK4(x, U, span / n, n, prm, mats)  # noqa: F821 - bound by advance_kernel
        if not ok:
            return k
        for i in range(nx):
            if not math.isfinite(xn[i]) or abs(xn[i]) > lim[i]:
                return k
        y = OUT(xn, U[0], prm, mats)  # noqa: F821 - bound by advance_kernel
        for i in range(nx):
            X[k, i] = xn[i]
        for i in range(y.shape[0]):
            Y[k, i] = y[i]
        x = xn
    return ts.shape[0] - 1


def advance_kernel(name: str, rk4: Callable, outputs: Callable) -> Callable:
    """The advance-and-output kernel (:func:`_advance_template`) of a model's RK4 and outputs kernels."""
    return jit.specialise(_advance_template, f"{name}_advance", RK4=rk4, OUT=outputs)


def model_kernels(name: str, rhs_into: Callable, nwork: int,
                  held: tuple[tuple[int, int], ...] = ()) -> tuple[Callable, Callable]:
    """``(rhs, rk4)`` kernels of a model around its ``rhs_into`` kernel (``nwork`` scratch floats).

    ``held`` lists ``(position, rate)`` input indices (e.g. a track irregularity and its rate
    ``V d/ds``): over one call of the RK4 kernel with a held input row, each position follows the
    straight line through the row's value at the END of the interval with the row's rate (a
    first-order hold), so that a signal held over a communication step reaches the right-hand side
    nearly continuous (jumps of ``x'' h^2/2`` between steps instead of ``x' h``) and equals the held
    value where the outputs are computed. With all those rates 0 the row is used as it is.
    """
    pos = np.array([p for p, _ in held], dtype=np.int64)
    rate = np.array([r for _, r in held], dtype=np.int64)
    return (jit.specialise(_rhs_template, f"{name}_rhs", RHS_INTO=rhs_into, NWORK=nwork),
            jit.specialise(_rk4_template, f"{name}_rk4", RHS_INTO=rhs_into, NWORK=nwork, HELD_POS=pos,
                           HELD_RATE=rate))


class CompiledKernels:
    """``rhs``, ``outputs`` and ``rk4_steps`` of a model through its kernels.

    A model that mixes this in names its kernels in ``KERNELS`` (right-hand side, outputs, RK4
    loop), calls :meth:`_set_kernel_args` in ``setup`` with its parameter record and arrays, and
    checks an input vector in ``_check_fast_inputs(u)`` (raising the model's typed error).
    ``self._fast`` holds the compiled kernels' arguments (None: the plain-Python twins run, as
    they do without numba or with ``RAILFMU_JIT=0``). A result that is not finite because the
    state is not is refused with a :class:`~railfmu.errors.ModelError` naming the state.
    """

    KERNELS: tuple[Callable, Callable, Callable] = ()
    #: ``(position, rate)`` input indices of the model's RK4 kernel (``model_kernels(held=...)``): see
    #: :func:`model_kernels`.
    HELD_RATES: tuple[tuple[int, int], ...] = ()
    _fast: tuple | None = None
    _py_args: tuple = ()

    def _set_kernel_args(self, record: jit.RecordType, row: tuple, *mats: np.ndarray) -> None:
        m = tuple(np.ascontiguousarray(a, dtype=float) for a in mats)
        # the Python path reads vectors element by element: lists of floats; matrices stay arrays (NumPy forms)
        self._py_args = ((row,), tuple(a.tolist() if a.ndim == 1 else a for a in m))
        self._fast = (record.pack(row), m) if AVAILABLE else None

    @property
    def compiled(self) -> bool:
        """True when this model runs its compiled kernels (False: their plain-Python twins)."""
        return self._fast is not None

    def use_python(self) -> None:
        """Run the plain-Python twins of the kernels from now on (the numba-free path, same source)."""
        self._fast = None

    def _call(self, i: int, x: np.ndarray, u: np.ndarray):
        if self._fast is not None:
            return self.KERNELS[i](x, u, *self._fast)
        # Python floats, not NumPy scalars, make the plain-Python arithmetic about 3 times faster
        return self._python_kernels()[i](x.tolist(), u.tolist(), *self._py_args)

    @classmethod
    def _python_kernels(cls) -> tuple[Callable, ...]:
        twins = cls.__dict__.get("_twins")
        if twins is None:
            twins = tuple(jit.python(k) for k in cls.KERNELS)
            cls._twins = twins
        return twins

    def _require_finite_inputs(self, u) -> None:
        """Refuse an input vector holding a NaN or an infinity, naming the first such input."""
        if not finite(np.asarray(u, dtype=float)):
            bad = next(v.name for v, x in zip(self.INPUTS, u) if not math.isfinite(float(x)))
            raise ModelError(f"{self.name}: input {bad} is not finite; give finite inputs (SI)")

    def _refuse_non_finite(self, t: float, x: np.ndarray) -> None:
        for v, val in zip(self.STATES, x):
            if not math.isfinite(val):
                raise ModelError(f"{self.name}: state {v.name} = {float(val)!r} {v.unit} at t = {t:g} s is not a "
                                 f"finite number; the integration diverged: reduce the time step or check "
                                 f"the parameters{self.initial_note()}")

    def _evaluate(self, i: int, t: float, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        self._check_fast_inputs(u)
        x = np.asarray(x, dtype=float)
        out = self._call(i, x, np.asarray(u, dtype=float))
        if not math.isfinite(out.sum()):
            self._refuse_non_finite(t, x)
        return out

    def rhs(self, t: float, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        """Time derivative of the state (SI)."""
        return self._evaluate(0, t, x, u)

    def outputs(self, t: float, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        """Derived outputs in ``OUTPUTS`` order."""
        return self._evaluate(1, t, x, u)

    def _input_rows_plain(self, U: np.ndarray) -> bool:
        """True when rows of inputs need no check beyond finite values and ``V > 0`` (a model whose
        inputs have other limits says False for rows that break them; each row is then checked)."""
        return True

    @classmethod
    def _advance(cls) -> Callable | None:
        """This class's advance-and-output kernel, made on first use; None where the class replaces the
        pieces it is made of (its own ``outputs``, ``rk4_steps`` or ``check_state``: the Vehicle's state order)."""
        adv = cls.__dict__.get("_advance_kernel", False)
        if adv is False:
            from .base import Model
            plain = (cls.outputs is CompiledKernels.outputs and cls.rk4_steps is CompiledKernels.rk4_steps
                     and cls.check_state is Model.check_state and len(cls.KERNELS) == 3)
            adv = advance_kernel(f"{cls.__module__.rpartition('.')[2]}_{cls.__name__}", cls.KERNELS[2],
                                 cls.KERNELS[1]) if plain else None
            cls._advance_kernel = adv
        return adv

    def advance_samples(self, x0: np.ndarray, u: np.ndarray, ts: np.ndarray, h: float, X: np.ndarray,
                        Y: np.ndarray) -> int | None:
        """Advance from ``x0`` at ``ts[0]`` through the times ``ts`` [s] by RK4 of step ``h`` [s] with the
        inputs ``u`` [SI] held, into ``X[k]`` (state at ``ts[k+1]``) and ``Y[k]`` (outputs there), in one
        call of the compiled kernel (:func:`_advance_template`); the same numbers as ``RK4(h).advance``,
        :meth:`check_state` and :meth:`outputs` interval by interval.

        Returns the number of intervals done (fewer when one went non-finite or beyond the state limits:
        the caller repeats that one on the step-by-step path, which says why), or None where there is no
        compiled kernel (plain Python, or a model that replaces the kernels' pieces). An input refused by
        the model raises its :class:`~railfmu.errors.ModelError`, as :meth:`rk4_steps` does.
        """
        if self._fast is None:
            return None
        adv = self._advance()
        if adv is None:
            return None
        U = np.asarray(u, dtype=float).reshape(1, -1)
        self._check_fast_inputs(U[0])
        return adv(np.asarray(x0, dtype=float), U, ts, float(h), *self._fast, self._limits, X, Y)

    def native_input_bounds(self, nu: int) -> tuple[np.ndarray, np.ndarray] | None:
        """Bounds ``lo <= u <= hi`` [SI] inside which :meth:`_check_fast_inputs` accepts every finite input vector
        of ``nu`` entries (and outside which it refuses it), for the native step; None: no native step for
        ``nu`` inputs. A model states them; without, it has no native step."""
        return None

    def native_step(self, h: float, nbuf: int, nu: int, nx: int, ny: int) -> NativeStep | None:
        """The doStep of this model as a C function (see "the compiled doStep" in :mod:`._fast`), for a
        buffer of ``nbuf`` floats laid out ``[inputs (nu) | declared states (nx) | outputs (ny) | ...]``, RK4 of
        step ``h`` [s]: the numbers of :meth:`advance_samples` over one interval. None where there is none (no
        compiled kernels, a model that replaces their pieces, no input bounds, more than 8 matrices)."""
        if self._fast is None or carray is None:
            return None
        adv = self._advance()
        bounds = self.native_input_bounds(nu)
        prm, mats = self._fast
        if adv is None or bounds is None or not 1 <= len(mats) <= 8 or ny != len(self.OUTPUTS):
            return None
        cls = type(self)
        shape = "".join("v" if a.ndim == 1 else "m" for a in mats)
        steps = cls.__dict__.get("_native_steps")
        if steps is None:
            steps = cls._native_steps = {}
        cf = steps.get(shape)
        if cf is None:
            base = f"{cls.__module__.rpartition('.')[2]}_{cls.__name__}_{shape}"
            unpack = jit.specialise(_MATS[len(mats)], f"{base}_mats",
                                    **{f"A{k}": _vec if c == "v" else _mat for k, c in enumerate(shape)})
            step = jit.specialise(_advance_step_template, f"{base}_step", ADV=adv, MATS=unpack)
            cf = steps[shape] = native_cfunc(base, step, prm.dtype)
        meta, data = pack_native(nbuf, len(self._limits), nu, nx, ny, h, self._limits, bounds[0], bounds[1], mats)
        return NativeStep(cf, meta, data, prm)

    def rk4_steps(self, x0: np.ndarray, U: np.ndarray, t0: float, dt: float, n: int) -> np.ndarray | None:
        """``n`` classical RK4 steps of ``dt`` [s] from ``x0`` by the compiled kernel, or None.

        ``U`` [SI] is one input row held over all steps, or ``3*n`` rows: for step ``k`` the inputs
        at ``t0 + k*dt``, ``+ dt/2`` and ``+ dt``. None means: no compiled kernel, or a step went
        non-finite; the caller then integrates with :meth:`rhs`. Used by
        :class:`railfmu.integrate.RK4`; the arithmetic is that of ``RK4.advance``. A held row with
        non-zero rates of :data:`HELD_RATES` is continued along them inside the kernel; without compiled
        kernels that run goes through the Python twin of the RK4 kernel.
        """
        if self._fast is None:
            if U.shape[0] == 1 and self.HELD_RATES and U.shape[1] > 1 and U[0, 1:].any():
                self._check_fast_inputs(U[0])
                x, ok = self._python_kernels()[2](np.asarray(x0, dtype=float), U, float(dt), int(n),
                                                  *self._py_args)
                return x if ok else None
            return None
        if U.shape[0] == 1:
            self._check_fast_inputs(U[0])
        elif not (np.isfinite(U).all() and (U[:, 0] > 0.0).all() and self._input_rows_plain(U)):
            for row in U:
                self._check_fast_inputs(row)
        x, ok = self.KERNELS[2](np.asarray(x0, dtype=float), U, float(dt), int(n), *self._fast)
        return x if ok else None


# ------------------------------------------------------------------ the compiled doStep: a C function
# A model's native step advances the model over one communication step [t, t + h] with its inputs held,
# reading and writing a caller's buffer laid out as [inputs (nu) | declared states (nx) | outputs (ny) | ...]
# and the whole state (declared states first) in its own array; it is compiled as a C function (numba
# cfunc) that a host calls with no Python and no GIL:
#
#     int step(double *buf, double *xs, int64_t *meta, double *data, void *prm, double t, double h)
#
# It returns 0 when the step is done (state, outputs written) and a positive code when it declined, having
# written nothing: an input outside the model's accepted range, a state that went non-finite or beyond its
# limits, a non-finite output. The caller then takes the model's own path, which says why.
#
# ``meta`` (int64): the sizes below, then per matrix of the kernel arguments (offset into data, rows,
# columns; columns 0 for a vector). ``data`` (float64): the step's own numbers (the integration step, the
# state limits, the inputs' bounds, the matrices packed one after another). ``prm``: the parameter record.
M_LEN, M_NBUF, M_NXS, M_NDATA, M_NU, M_NX, M_NY, M_NMATS = range(8)
M_MATS = 8
#: data: the RK4 step h [s] at 0, then the state limits (nxs), the inputs' lower bounds (nu), upper bounds (nu)
#: (then a model's own numbers: the matrices for the advance-kernel models)
D_H, D_LIM = 0, 1

carray = None          # without numba (or with RAILFMU_JIT=0, which must not import it): no native step
if AVAILABLE:
    from numba import carray


def _cfunc_template(bp, xp, mp, dp, pp, t, h):
    """The C entry of a native step: the pointers as arrays (sizes from ``meta``), then the step kernel."""
    head = carray(mp, M_MATS)
    return STEP(carray(bp, head[M_NBUF]), carray(xp, max(1, head[M_NXS])), carray(mp, head[M_LEN]),  # noqa: F821
                carray(dp, max(1, head[M_NDATA])), carray(pp, 1), t, h)


@jit.kernel
def _vec(data, meta, k):
    b = M_MATS + 3 * k
    return data[meta[b]:meta[b] + meta[b + 1]]


@jit.kernel
def _mat(data, meta, k):
    b = M_MATS + 3 * k
    return data[meta[b]:meta[b] + meta[b + 1] * meta[b + 2]].reshape((meta[b + 1], meta[b + 2]))


# the kernel arguments' tuple of matrices from data, for 1 to 8 of them (A0... bound to _vec or _mat)
def _mats1(d, m): return (A0(d, m, 0),)  # noqa: E704, F821
def _mats2(d, m): return (A0(d, m, 0), A1(d, m, 1))  # noqa: E704, F821
def _mats3(d, m): return (A0(d, m, 0), A1(d, m, 1), A2(d, m, 2))  # noqa: E704, F821
def _mats4(d, m): return (A0(d, m, 0), A1(d, m, 1), A2(d, m, 2), A3(d, m, 3))  # noqa: E704, F821
def _mats5(d, m): return (A0(d, m, 0), A1(d, m, 1), A2(d, m, 2), A3(d, m, 3), A4(d, m, 4))  # noqa: E704, F821
def _mats6(d, m): return (A0(d, m, 0), A1(d, m, 1), A2(d, m, 2), A3(d, m, 3), A4(d, m, 4), A5(d, m, 5))  # noqa: E704, E501, F821
def _mats7(d, m): return (A0(d, m, 0), A1(d, m, 1), A2(d, m, 2), A3(d, m, 3), A4(d, m, 4), A5(d, m, 5), A6(d, m, 6))  # noqa: E704, E501, F821
def _mats8(d, m): return (A0(d, m, 0), A1(d, m, 1), A2(d, m, 2), A3(d, m, 3), A4(d, m, 4), A5(d, m, 5), A6(d, m, 6), A7(d, m, 7))  # noqa: E704, E501, F821


_MATS = (None, _mats1, _mats2, _mats3, _mats4, _mats5, _mats6, _mats7, _mats8)


def _advance_step_template(buf, xs, meta, data, prm, t, h):
    """The native step of a model with an advance-and-output kernel: what ``ModelSlave._advance_step`` does
    (``ADV`` over ``[t, t + h]`` with the inputs held, state check, outputs) on the caller's buffer."""
    nu = meta[M_NU]
    nx = meta[M_NX]
    ny = meta[M_NY]
    nxs = meta[M_NXS]
    lo = D_LIM + nxs
    hi = lo + nu
    s0 = meta[M_NDATA] - (2 + nu + nxs + ny)    # the step's scratch, at the end of data (no allocation)
    ts = data[s0:s0 + 2]
    U = data[s0 + 2:s0 + 2 + nu].reshape((1, nu))
    X = data[s0 + 2 + nu:s0 + 2 + nu + nxs].reshape((1, nxs))
    Y = data[s0 + 2 + nu + nxs:s0 + 2 + nu + nxs + ny].reshape((1, ny))
    for i in range(nu):
        if not (data[lo + i] <= buf[i] <= data[hi + i]):
            return 1
        U[0, i] = buf[i]
    ts[0] = t
    ts[1] = t + h
    if ADV(xs[:nxs], U, ts, data[D_H], prm, MATS(data, meta), data[D_LIM:D_LIM + nxs], X, Y) != 1:  # noqa: F821
        return 2
    for i in range(ny):
        if not math.isfinite(Y[0, i]):
            return 3
    for i in range(nxs):
        xs[i] = X[0, i]
    for i in range(nx):
        buf[nu + i] = X[0, i]
    for i in range(ny):
        buf[nu + nx + i] = Y[0, i]
    return 0


@jit.kernel
def rk4_distance(s, V, t, h, h_rk4):
    """``s`` [m] after ``ds/dt = V`` over ``[t, t + h]`` with ``V`` [m/s] held, by the arithmetic of
    ``railfmu.integrate.RK4(h_rk4).advance`` (its sub-steps; exact for a held V up to rounding)."""
    span = (t + h) - t
    if span > 0:
        n = max(1, math.ceil(span / h_rk4 - 1e-9))
        dt = span / n
        for _ in range(n):
            s = s + (dt / 6.0) * (V + 2.0 * V + 2.0 * V + V)
    return s


_NATIVE: dict = {}


def native_cfunc(name: str, step: Callable, prm_dtype: np.dtype | None) -> Callable | None:
    """The C function (numba cfunc, cached on disk) around a native step kernel ``step(buf, xs, meta, data,
    prm, t, h)``; ``prm_dtype`` is the parameter record's dtype (None: ``prm`` is float64). None without numba."""
    if carray is None:
        return None
    key = (name, prm_dtype)
    got = _NATIVE.get(key)
    if got is None:
        import numba
        from numba import types as nt
        rec = nt.float64 if prm_dtype is None else numba.from_dtype(prm_dtype)
        sig = nt.int32(nt.CPointer(nt.float64), nt.CPointer(nt.float64), nt.CPointer(nt.int64),
                       nt.CPointer(nt.float64), nt.CPointer(rec), nt.float64, nt.float64)
        fn = jit.specialise(_cfunc_template, f"{name}_native", compile=False, STEP=step)
        got = _NATIVE[key] = numba.cfunc(sig, cache=True, nopython=True, error_model="numpy")(fn)
    return got


class NativeStep:
    """A model's native step, ready to call: the C function's address and the arrays it reads (kept alive
    here; their addresses stay valid while this object lives)."""

    __slots__ = ("cfunc", "meta", "data", "prm")

    def __init__(self, cfunc, meta: np.ndarray, data: np.ndarray, prm: np.ndarray):
        self.cfunc, self.meta, self.data, self.prm = cfunc, meta, data, prm

    @property
    def address(self) -> int:
        return self.cfunc.address

    def pointers(self) -> tuple[int, int, int]:
        """The addresses of ``meta``, ``data`` and ``prm``."""
        return self.meta.ctypes.data, self.data.ctypes.data, self.prm.ctypes.data


def speed_bounds(nu: int, v_max: float) -> tuple[np.ndarray, np.ndarray]:
    """Native-step input bounds of ``nu`` inputs whose first is a speed in ``(0, v_max]`` [m/s] and whose others
    may take any value."""
    lo = np.full(nu, -np.inf)
    hi = np.full(nu, np.inf)
    lo[0], hi[0] = np.nextafter(0.0, 1.0), v_max     # 0 < V: the smallest positive float is the first accepted
    return lo, hi


def native_arrays(nbuf: int, nxs: int, nu: int, nx: int, ny: int, parts, extra=(), nmats: int = 0
                  ) -> tuple[np.ndarray, np.ndarray]:
    """``(meta, data)`` of a native step (layout above): ``data`` is ``parts`` (numbers and arrays) one after
    another, ``meta`` the sizes, the number of matrices and then ``extra`` (a step kernel's own integers)."""
    data = np.concatenate([np.ravel(np.asarray(p, dtype=float)) for p in parts])
    meta = [M_MATS + len(extra), nbuf, nxs, len(data), nu, nx, ny, nmats, *extra]
    return np.array(meta, dtype=np.int64), data


def pack_native(nbuf: int, nxs: int, nu: int, nx: int, ny: int, h: float, lim: np.ndarray, lo: np.ndarray,
                hi: np.ndarray, mats: tuple[np.ndarray, ...]) -> tuple[np.ndarray, np.ndarray]:
    """``(meta, data)`` of a native step with an advance kernel (layout above; data ends with the step's
    scratch: the interval's two times, the inputs, the state and the outputs)."""
    parts = [[h], lim, lo, hi]
    off = 1 + len(lim) + len(lo) + len(hi)
    where = []
    for a in mats:
        where += [off, a.shape[0], a.shape[1] if a.ndim == 2 else 0]
        off += a.size
    return native_arrays(nbuf, nxs, nu, nx, ny, parts + [np.ascontiguousarray(a) for a in mats]
                         + [np.zeros(2 + nu + nxs + ny)], where, len(mats))

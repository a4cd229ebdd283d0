"""Time integrators behind one small interface, and the direct (FMI-free) simulation loop.

An integrator advances ``dx/dt = f(t, x)`` from ``t0`` to ``t1`` with
``advance(f, t0, x0, t1)``. Models never choose their integrator; the caller
does (the FMU adapter sub-steps with one inside ``doStep``).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable, Sequence

import numpy as np

from .errors import IntegrationError, ModelError

Rhs = Callable[[float, np.ndarray], np.ndarray]


class ModelRhs:
    """``f(t, x) = model.rhs(t, x, u(t))`` as an object an integrator can see through.

    Calling it is exactly calling the model. :class:`RK4` additionally asks the
    model for its compiled step loop (``model.rk4_steps``, see
    :mod:`railfmu.models._fast`) and, when the model has one, runs the whole
    interval in it: same arithmetic, no per-step Python.

    Parameters
    ----------
    model : railfmu.models.base.Model
    u : array_like, optional
        Input vector (SI) held constant.
    inputs : callable, optional
        ``u(t)`` instead of a held ``u``; evaluated at the stage times.
    """

    __slots__ = ("model", "u", "inputs")

    def __init__(self, model, u: Sequence[float] | None = None,
                 inputs: Callable[[float], Sequence[float]] | None = None):
        if (u is None) == (inputs is None):
            raise ModelError("ModelRhs needs exactly one of a held input vector u or an input function inputs(t)")
        self.model = model
        self.u = None if u is None else np.asarray(u, dtype=float)
        self.inputs = inputs

    def __call__(self, t: float, x: np.ndarray) -> np.ndarray:
        u = self.u if self.inputs is None else np.asarray(self.inputs(t), dtype=float)
        return self.model.rhs(t, x, u)

    def rk4_steps(self, t0: float, x0: np.ndarray, dt: float, n: int) -> np.ndarray | None:
        """``n`` RK4 steps by the model's compiled loop, or None if it has none (or declined)."""
        steps = getattr(self.model, "rk4_steps", None)
        if steps is None:
            return None
        if self.inputs is None:
            U = self.u.reshape(1, -1)
        else:
            U = np.empty((3 * n, len(self.model.INPUTS)))
            for k in range(n):
                t = t0 + k * dt
                U[3 * k] = self.inputs(t)
                U[3 * k + 1] = self.inputs(t + 0.5 * dt)
                U[3 * k + 2] = self.inputs(t + dt)
        return steps(x0, U, t0, dt, n)


class RK4:
    """Classical fixed-step fourth-order Runge-Kutta.

    The interval ``[t0, t1]`` is split into ``ceil((t1 - t0)/h)`` equal steps, so
    that the end point is hit exactly; sub-step times are ``t0 + k*dt``.

    Parameters
    ----------
    h : float
        Largest step [s].
    """

    name = "rk4"

    def __init__(self, h: float = 5e-4):
        if not (h > 0 and math.isfinite(h)):
            raise ModelError(f"RK4 step h = {h!r} s must be a finite number > 0")
        self.h = float(h)

    def advance(self, f: Rhs, t0: float, x0: np.ndarray, t1: float) -> np.ndarray:
        span = t1 - t0
        if span <= 0:
            return np.array(x0, dtype=float)
        n = max(1, math.ceil(span / self.h - 1e-9))
        dt = span / n
        if isinstance(f, ModelRhs):
            xf = f.rk4_steps(t0, np.array(x0, dtype=float), dt, n)
            if xf is not None:
                return xf
        x = np.array(x0, dtype=float)
        for k in range(n):
            t = t0 + k * dt
            k1 = f(t, x)
            k2 = f(t + 0.5 * dt, x + 0.5 * dt * k1)
            k3 = f(t + 0.5 * dt, x + 0.5 * dt * k2)
            k4 = f(t + dt, x + dt * k3)
            x = x + (dt / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        return x

    def describe(self) -> str:
        return f"RK4, h = {self.h:g} s"


class Scipy:
    """An adaptive or stiff solver of :func:`scipy.integrate.solve_ivp` (``RK45``, ``Radau``, ``BDF``, ``LSODA``...).

    Parameters
    ----------
    method : str
        solve_ivp method name.
    rtol, atol : float
        Relative and absolute tolerances.
    max_step : float
        Largest step [s].
    """

    METHODS = ("RK45", "RK23", "DOP853", "Radau", "BDF", "LSODA")

    def __init__(self, method: str = "LSODA", rtol: float = 1e-6, atol: float = 1e-9, max_step: float = np.inf):
        if method not in self.METHODS:
            raise ModelError(f"unknown solver {method!r}; choose one of {', '.join(self.METHODS)}")
        self.name = method.lower()
        self.method, self.rtol, self.atol, self.max_step = method, rtol, atol, max_step

    def advance(self, f: Rhs, t0: float, x0: np.ndarray, t1: float) -> np.ndarray:
        if t1 <= t0:
            return np.array(x0, dtype=float)
        from scipy.integrate import solve_ivp   # here, not at the top: half a second of imports RK4 never needs
        sol = solve_ivp(f, (t0, t1), np.asarray(x0, dtype=float), method=self.method, rtol=self.rtol,
                        atol=self.atol, max_step=self.max_step)
        if not sol.success:
            raise IntegrationError(f"{self.method} failed at t = {sol.t[-1]:.6g} s: {sol.message}", float(sol.t[-1]))
        return sol.y[:, -1]

    def describe(self) -> str:
        return f"{self.method}, rtol = {self.rtol:g}, atol = {self.atol:g}"


@dataclass
class SimulationResult:
    """Time histories of a direct simulation (all SI).

    ``x[k, i]`` is state ``state_names[i]`` at ``t[k]``; ``y`` the outputs; ``u`` the inputs.
    ``error`` holds the :class:`IntegrationError` that stopped the run early, if any;
    everything up to that time is kept.
    """

    t: np.ndarray
    x: np.ndarray
    y: np.ndarray
    u: np.ndarray
    state_names: list[str]
    output_names: list[str]
    input_names: list[str]
    error: IntegrationError | None = None
    info: dict = field(default_factory=dict)

    def __getitem__(self, name: str) -> np.ndarray:
        for names, arr in ((self.state_names, self.x), (self.output_names, self.y), (self.input_names, self.u)):
            if name in names:
                return arr[:, names.index(name)]
        if name == "time":
            return self.t
        raise KeyError(f"no signal {name!r}; signals: {', '.join(self.state_names + self.output_names + self.input_names)}")


def _advance_held(model, integrator, inputs, x0, u, ts, X, U, Y) -> int:
    """The samples of a held-input RK4 run that the model's compiled advance-and-output kernel computes in
    one call (``model.advance_samples``): the number of leading samples stored in ``X``, ``U``, ``Y``
    (0 where there is no such kernel). The loop of :func:`simulate` goes on from there, so a failing
    interval is repeated on the step-by-step path, which raises or records the reason."""
    adv = getattr(model, "advance_samples", None)
    if adv is None or inputs is not None or type(integrator) is not RK4 or len(ts) < 2:
        return 0
    X[0] = x0
    U[:] = u
    Y[0] = model.outputs(ts[0], x0, U[0])
    done = adv(x0, u, ts, integrator.h, X[1:], Y[1:])
    return 0 if done is None else done + 1


def simulate(model, t_end: float, *, t0: float = 0.0, x0: np.ndarray | None = None,
             inputs: Callable[[float], Sequence[float]] | None = None, integrator=None,
             dt_out: float = 5e-3, raise_on_divergence: bool = True) -> SimulationResult:
    """Integrate ``model`` from ``t0`` to ``t_end``, sampling every ``dt_out`` seconds.

    Parameters
    ----------
    model : railfmu.models.base.Model
    t_end, t0, dt_out : float
        Times [s]; output times are ``t0 + k*dt_out``.
    x0 : array, optional
        Initial state (SI); default ``model.initial_state()``.
    inputs : callable, optional
        ``u(t)`` returning the input vector (SI) in ``model.INPUTS`` order; default
        the inputs' start values.
    integrator : optional
        An object with ``advance(f, t0, x0, t1)``; default :class:`RK4` with ``h = 5e-4 s``, or the model's
        ``DEFAULT_STEP`` where that is smaller (Bogie12 on flexible track: 0.1 ms, its validated step).
    raise_on_divergence : bool
        If False, a divergence ends the run and is returned in ``result.error``
        with the history up to it.
    """
    if not (t_end > t0):
        raise ModelError(f"t_end = {t_end!r} s must be greater than t0 = {t0!r} s")
    if not (dt_out > 0):
        raise ModelError(f"output step dt_out = {dt_out!r} s must be > 0")
    integrator = integrator or RK4(min(5e-4, getattr(model, "DEFAULT_STEP", 5e-4)))
    x = model.initial_state() if x0 is None else np.array(x0, dtype=float)
    u_def = model.default_inputs()
    ufun = (lambda t: u_def) if inputs is None else (lambda t: np.asarray(inputs(t), dtype=float))
    f = ModelRhs(model, u=u_def) if inputs is None else ModelRhs(model, inputs=inputs)
    n = int(math.floor((t_end - t0) / dt_out + 1e-9))
    ts = t0 + dt_out * np.arange(n + 1)
    X = np.empty((n + 1, len(x)))
    U = np.empty((n + 1, len(u_def)))
    Y = np.empty((n + 1, len(model.OUTPUTS)))
    err = None
    k_done = 0
    k_fast = _advance_held(model, integrator, inputs, x, u_def, ts, X, U, Y)
    if k_fast:
        x, k_done = X[k_fast - 1].copy(), k_fast
    for k in range(k_fast, n + 1):
        t = ts[k]
        if k > 0:
            try:
                x = integrator.advance(f, ts[k - 1], x, t)
                model.check_state(t, x)
            except IntegrationError as e:
                if raise_on_divergence:
                    raise
                err = e
                break
        X[k] = x
        U[k] = ufun(t)
        Y[k] = model.outputs(t, x, U[k])
        k_done = k + 1
    return SimulationResult(ts[:k_done], X[:k_done], Y[:k_done], U[:k_done], model.state_names(),
                            model.output_names(), model.input_names(), err,
                            {"integrator": getattr(integrator, "describe", lambda: str(integrator))()})

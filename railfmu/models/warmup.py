"""Compile (or load from the cache) the kernels of the compiled models once, ahead of use.

Nothing in the models imports this module: it imports them. Call :func:`warm_up` where the first
simulation should not pay the compilation (the benchmarks do).
"""
from __future__ import annotations

import time

from .. import jit


def warm_up() -> float:
    """Compile (or load from the cache) every kernel of Bogie12 and RollerRig, and the native steps (the
    FMUs' doStep as C functions) of them and of CarBody, TrackCurvature and Earthquake; returns the seconds
    taken.

    Without numba (or with ``RAILFMU_JIT=0``) there is nothing to compile and it returns at once.
    """
    t = time.perf_counter()
    if jit.AVAILABLE:
        from .bogie12 import Bogie12
        from .carbody import CarBody
        from .earthquake import Earthquake
        from .irregularity import TrackIrregularity
        from .roller_rig import RollerRig
        from .track import TrackCurvature
        for m in (Bogie12(), RollerRig()):
            x = m.initial_state()
            u = m.default_inputs()
            m.rhs(0.0, x, u)
            m.outputs(0.0, x, u)
            m.rk4_steps(x, u[None, :], 0.0, 1e-4, 1)
        Bogie12().forces(0.0, Bogie12().initial_state(), Bogie12().default_inputs())
        for m in (Bogie12(), RollerRig(), CarBody(), TrackCurvature(), TrackIrregularity(), Earthquake()):
            native_step(m)
    return time.perf_counter() - t


def native_step(m):
    """The native step of model ``m`` for an FMU's buffer of its inputs, states and outputs (made, which
    compiles it or loads it from the cache), or None where it has none."""
    nu, nx, ny = len(m.default_inputs()), len(type(m).STATES), len(m.OUTPUTS)
    make = getattr(m, "native_step", None)
    return make(5e-4, 2 * nu + nx + ny + 1, nu, nx, ny) if make is not None else None


__all__ = ["native_step", "warm_up"]

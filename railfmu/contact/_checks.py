"""Input checks shared by the contact functions.

Every check raises :class:`railfmu.errors.ModelError` with a message that names
the function, the argument, its value and unit, the limit it broke and what to
pass instead. The checks are plain float comparisons so that they cost little
on the hot path.
"""
from __future__ import annotations

import math

from ..errors import ModelError

_INF = math.inf


def bad(func: str, name: str, value: object, unit: str, problem: str, fix: str) -> ModelError:
    """Build the standard error: ``"<func>: <name> = <value> <unit> <problem>; <fix>"``."""
    u = f" {unit}" if unit and unit != "1" else ""
    return ModelError(f"{func}: {name} = {value!r}{u} {problem}; {fix}")


def finite(func: str, name: str, x: float, unit: str) -> float:
    """``x`` as float if it is a finite number, else raise."""
    try:
        x = float(x)
    except (TypeError, ValueError):
        raise bad(func, name, x, unit, "is not a number", f"pass a finite number in {unit}") from None
    if x != x or x == _INF or x == -_INF:
        raise bad(func, name, x, unit, "is not a finite number", f"pass a finite number in {unit}")
    return x


def positive(func: str, name: str, x: float, unit: str, allow_inf: bool = False) -> float:
    """``x`` as float if it is > 0 (and finite unless ``allow_inf``), else raise."""
    try:
        x = float(x)
    except (TypeError, ValueError):
        raise bad(func, name, x, unit, "is not a number", f"pass a number > 0 {unit}") from None
    if x != x:
        raise bad(func, name, x, unit, "is NaN", f"pass a number > 0 {unit}")
    if x == _INF and allow_inf:
        return x
    if x == _INF or x == -_INF:
        raise bad(func, name, x, unit, "is not finite", f"pass a finite number > 0 {unit}")
    if x <= 0.0:
        what = "is negative" if x < 0.0 else "is zero"
        raise bad(func, name, x, unit, f"{what}; it must be > 0",
                  f"pass a positive value in {unit}" + (" (inf for a flat surface)" if allow_inf else ""))
    return x


def nonnegative(func: str, name: str, x: float, unit: str) -> float:
    """``x`` as float if it is finite and >= 0, else raise."""
    x = finite(func, name, x, unit)
    if x < 0.0:
        raise bad(func, name, x, unit, "is negative; it must be >= 0", f"pass a value >= 0 {unit}")
    return x

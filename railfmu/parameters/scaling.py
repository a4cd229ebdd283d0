"""Scaling laws for scale models of rail vehicles (length scale sigma, time scale 1).

With the time scale 1 (the strategy of Anyakwo et al. 2012 and of the MMU 1/5
rig), a quantity whose SI dimension is kg^a m^b s^c scales as sigma^-(3a + b):
masses as 1/sigma^3 (density kept), lengths as 1/sigma, inertias 1/sigma^5,
stiffness and damping 1/sigma^3, forces 1/sigma^4, speeds 1/sigma, frequencies 1.
The exponent is therefore derived from each field's unit, not typed in.

References
----------
Jaschinski, Chollet, Iwnicki, Wickens, von Wuerzen, "The application of roller
rigs to railway vehicle dynamics", Vehicle System Dynamics 31 (1999) 345-392.
"""
from __future__ import annotations

from dataclasses import replace
from typing import Iterable

from ..errors import ParameterError
from ..units import UNITS
from .base import ParameterSet, check_value


def length_exponent(unit: str) -> int:
    """Power of the length scale in a quantity of ``unit`` when the time scale is 1."""
    dims = UNITS[unit][1]
    return 3 * dims.get("kg", 0) + dims.get("m", 0)


def scale_ideal(full: ParameterSet, sigma: float, *, name: str, title: str,
                keep: Iterable[str] = (), set_values: dict[str, float] | None = None,
                reason: str = "") -> ParameterSet:
    """A parameter set scaled by ``1/sigma`` in length with ideal similarity (time scale 1).

    Parameters
    ----------
    full : ParameterSet
        Full-scale set.
    sigma : float
        Length scale factor (> 1 for a smaller model), dimensionless.
    name, title : str
        Name and title of the new set.
    keep : iterable of str
        Fields that keep their full-scale value (e.g. a threshold).
    set_values : dict, optional
        Fields whose scaled value is given instead (e.g. a physical roller radius); SI.
    reason : str
        Written into the source of every derived field.
    """
    if not (sigma > 0 and sigma == sigma and sigma != float("inf")):
        raise ParameterError(f"length scale sigma = {sigma!r} must be a finite number > 0")
    keep = set(keep)
    set_values = dict(set_values or {})
    for k in list(keep) + list(set_values):
        if k not in full:
            raise ParameterError(full._unknown(k))
    fields = {}
    for k, f in full.fields.items():
        if k in set_values:
            fields[k] = replace(f, value=check_value(f, set_values[k], name), source=set_values_source(f, reason))
            continue
        if k in keep:
            fields[k] = replace(f, source=f"{f.source}; kept at full-scale value under scaling")
            continue
        e = length_exponent(f.unit)
        v = f.value / sigma ** e
        fields[k] = replace(f, value=v, source=f"derived: full-scale value / sigma^{e} (sigma = {sigma:g}, "
                                                 f"time scale 1){'; ' + reason if reason else ''}; full-scale "
                                                 f"source: {f.source}")
    return ParameterSet(name, title, full.reference, fields, notes=full.notes, derived_from=full.name)


def set_values_source(f, reason: str) -> str:
    return f"set at the scaled model, not derived: {reason}" if reason else "set at the scaled model, not derived"

"""Published parameter sets, each with units, ranges and sources, and their registry.

>>> from railfmu.parameters import get_parameter_set
>>> ps = get_parameter_set("cheng2012")
>>> ps["K_px"]      # N/m
900000.0
"""
from __future__ import annotations

from typing import Callable

from ..errors import ParameterError
from ..errors import nearest
from .anyakwo2012 import SIGMA_RIG, anyakwo2012_full, anyakwo2012_rig
from .base import Field, ParameterSet, Range
from .carbody import carbody_mpe2019
from .cooperrider import carbody_cooperrider, cooperrider
from .cheng2012 import cheng2012
from .earthquake import earthquake_default
from .track_irregularity import track_irregularity_default
from .track_layout import track_layout_default

def anyakwo2012_rig_physical() -> ParameterSet:
    """The 1/5 rig with the "physical rig" scaling: real steel and gravity, Hertz and Kalker recomputed
    at the rig's load and radii (:func:`railfmu.parameters.scaling_rig.scale_rig`)."""
    from .scaling_rig import scale_rig   # Hertz and Kalker (scipy) are loaded only when asked for
    return scale_rig(anyakwo2012_full(), SIGMA_RIG, "physical", name="anyakwo2012_rig_physical")


_REGISTRY: dict[str, Callable[[], ParameterSet]] = {
    "cheng2012": cheng2012,
    "anyakwo2012_full": anyakwo2012_full,
    "anyakwo2012_rig": anyakwo2012_rig,
    "anyakwo2012_rig_physical": anyakwo2012_rig_physical,
    "track_layout": track_layout_default,
    "earthquake": earthquake_default,
    "track_irregularity": track_irregularity_default,
    "carbody_mpe2019": carbody_mpe2019,
    "cooperrider": cooperrider,
    "carbody_cooperrider": carbody_cooperrider,
}


def available() -> list[str]:
    """Names of the parameter sets railfmu ships."""
    return list(_REGISTRY)


def get_parameter_set(name: str) -> ParameterSet:
    """The parameter set called ``name``.

    Raises
    ------
    ParameterError
        If there is no such set; the message lists the valid names.
    """
    try:
        return _REGISTRY[name]()
    except KeyError:
        near = nearest(name, _REGISTRY)
        hint = f" (did you mean {near[0]!r}?)" if near else ""
        raise ParameterError(f"unknown parameter set {name!r}{hint}; valid names: {', '.join(_REGISTRY)}") from None


__all__ = ["Field", "ParameterSet", "Range", "available", "get_parameter_set",
           "cheng2012", "anyakwo2012_full", "anyakwo2012_rig",
           "anyakwo2012_rig_physical"]

"""Track layout: tangent, clothoid transition, circular curve, clothoid transition, tangent.

The default reproduces the curve of Cheng, Chen & Yang (2012), Table I
(``R = 6250 m``, no cant given, so ``phi_c = 0`` per ``shared/model_spec.md``
C-7), preceded and followed by clothoid transitions so that the curvature and
the cant rise linearly along distance instead of jumping. The paper runs its
bogie on the full curve only and gives no transition or tangent lengths; those
lengths are assumptions, chosen so that a vehicle at 300 km/h spends several
seconds on each part. All values SI.
"""
from __future__ import annotations

from .base import P, ParameterSet

_T1 = "Cheng 2012, Table I"


def track_layout_default() -> ParameterSet:
    """The parameter set ``track_layout``: the Cheng 2012 curve with transitions."""
    fields = [
        P("L_tan", 100.0, "m", "length of the tangent before the entry transition", "[0, 1e6]",
          "assumption: long enough for a vehicle to settle before the curve"),
        P("L_tr1", 200.0, "m", "length of the entry transition (clothoid: curvature and cant linear in s)",
          "[0, 1e5]", "assumption: a typical high-speed transition length for R = 6250 m"),
        P("L_circ", 1000.0, "m", "length of the circular curve", "[0, 1e6]",
          "assumption: about 12 s at 300 km/h, long enough to reach steady curving"),
        P("L_tr2", 200.0, "m", "length of the exit transition (clothoid)", "[0, 1e5]",
          "assumption: symmetric with the entry transition"),
        P("R", 6250.0, "m", "radius of the circular curve (magnitude; the side is the option 'direction')",
          "[1, 1e7]", _T1),
        P("phi_c", 0.0, "rad", "cant (superelevation) angle in the circular curve, raising the outer rail",
          "[0, 0.25]", "assumption: Cheng 2012 gives no cant; 0 per shared/model_spec.md C-7"),
    ]
    return ParameterSet.from_fields(
        "track_layout", "Tangent, clothoid, circular curve, clothoid, tangent",
        "Cheng, Chen & Yang, Applied Mechanics and Materials 110-116 (2012) 186-195, Table I (radius)", fields)

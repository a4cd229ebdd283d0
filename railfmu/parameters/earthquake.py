"""Ground-motion parameters for the Earthquake model.

Cheng, Chen & Yang (2012) announce earthquake forces but give neither a record
nor a symbol (``shared/model_spec.md`` C-8); the model therefore takes ground
acceleration from a record file or, with no file, from a synthetic
Kanai-Tajimi process under a Jennings-Housner-Tsai envelope. All values SI.

References
----------
K. Kanai, "Semi-empirical formula for the seismic characteristics of the
ground", Bull. Earthquake Res. Inst. Univ. Tokyo 35 (1957) 309-325.
H. Tajimi, "A statistical method of determining the maximum response of a
building structure during an earthquake", Proc. 2nd World Conf. Earthquake
Eng., Tokyo (1960) 781-798.
P. C. Jennings, G. W. Housner, N. C. Tsai, "Simulated earthquake motions",
EERL report, California Institute of Technology (1968).
N. M. Newmark, J. A. Blume, K. K. Kapur, "Seismic design spectra for nuclear
power plants", J. Power Division ASCE 99 (1973) 287-303 (vertical/horizontal 2/3).
"""
from __future__ import annotations

from .base import P, ParameterSet

#: Most samples of a synthetic record (``duration / dt_gen``): a million take a few seconds to generate. Here,
#: with the parameters, and not in the model, so that the runner checks it without importing the model.
MAX_SYNTHETIC_SAMPLES = 1_000_000

_KT = "Kanai 1957 / Tajimi 1960: the firm-ground values usually quoted with the model"
_JHT = "assumption: Jennings, Housner & Tsai 1968 envelope shape; durations of a moderate event"


def earthquake_default() -> ParameterSet:
    """The parameter set ``earthquake``: scaling, delay and the synthetic default motion."""
    fields = [
        P("pga", 0.1 * 9.81, "m/s2", "target peak lateral ground acceleration (the record is scaled to it)",
          "[0, 100]", "assumption: 0.1 g, a moderate event"),
        P("t_delay", 1.0, "s", "time before the ground starts to move", "[0, 1e5]",
          "assumption: lets the vehicle settle first"),
        P("dt_gen", 0.005, "s", "sample interval of the synthetic record", "[1e-4, 0.1]",
          "Cheng 2012, Sec. 4 (earthquake record sampled at 0.005 s)"),
        P("omega_g", 15.6, "rad/s", "Kanai-Tajimi ground natural frequency", "(0, 1e3]", _KT),
        P("zeta_g", 0.6, "1", "Kanai-Tajimi ground damping ratio", "(0, 5]", _KT),
        P("t_rise", 2.0, "s", "envelope: end of the quadratic build-up", "(0, 1e3]", _JHT),
        P("t_strong", 8.0, "s", "envelope: end of the strong-motion plateau (>= t_rise)", "(0, 1e3]", _JHT),
        P("c_decay", 0.4, "1/s", "envelope: exponential decay rate after the plateau", "(0, 100]", _JHT),
        P("duration", 20.0, "s", "length of the synthetic record", "(0, 1e4]", _JHT),
        P("vh_ratio", 2.0 / 3.0, "1", "vertical/horizontal peak ratio of the synthetic record", "[0, 5]",
          "Newmark, Blume & Kapur 1973 (vertical about 2/3 of horizontal)"),
        P("seed", 2012.0, "1", "seed of the synthetic white noise (an integer)", "[0, 2147483647]",
          "assumption: any fixed integer; the synthetic record is reproducible from it"),
    ]
    return ParameterSet.from_fields(
        "earthquake", "Ground acceleration: record scaling and synthetic Kanai-Tajimi default",
        "Kanai 1957; Tajimi 1960; Jennings, Housner & Tsai 1968", fields)

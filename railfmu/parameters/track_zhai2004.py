"""A moving track mass per rail, reduced from a published ballasted-track model.

The vehicle models' flexible track (``track = "flexible"``) carries under each wheel a mass on a spring
and a damper to the ground, laterally and vertically, that moves along with the wheel (the moving track
masses of vehicle-dynamics codes). Its mass, stiffness and damping are reduced here from the layered,
discretely supported track of

    W.-M. Zhai, K.-Y. Wang, J.-H. Lin, "Modelling and experiment of railway ballast vibrations",
    Journal of Sound and Vibration 270 (2004) 673-683, Table 1 (rail, rail pad, half sleeper, ballast
    block and subgrade of one rail seat; values read through the transcription in the public TTB-2D
    model, file ``TrackProp_Zhai_et_al_NoBallastOnBridge.m``),

by the static deflection shape of a rail on an elastic (Winkler) foundation under a point load
(M. Hetenyi, *Beams on Elastic Foundation*, University of Michigan Press, 1946, ch. II):

* the supports of one rail seat are springs in series, ``k_s = 1 / sum(1/k_i)``, smeared over the
  sleeper spacing ``s`` into a foundation modulus ``kappa = k_s / s`` [N/m^2];
* ``beta = (kappa / (4 E I))^(1/4)`` [1/m]; the rail deflects by ``w(x) = w0 e^(-beta|x|) (cos beta x +
  sin beta x)`` with ``w0 = F beta / (2 kappa)``: the point stiffness is ``K = 2 kappa / beta``;
* each mass moves with the shape, scaled by its share of the deflection of the rail seat
  (``r_i``: the compliance below it over the whole chain's); the kinetic energy of the shape gives the
  equivalent mass ``M = (mu + sum(m_i r_i^2) / s) L_e`` and the dissipation the equivalent damping
  ``C = sum(c_i (r_(i-1) - r_i)^2) / s * L_e``, with the shape's effective length
  ``L_e = integral (w/w0)^2 dx = 3 / (2 beta)`` (a Rayleigh reduction to one degree of freedom).

Zhai's model is vertical. Laterally the same reduction runs on the rail's lateral bending stiffness and
a lateral support chain (fastener, then the sleeper on the ballast) whose values are assumptions: no
table of lateral track parameters was available; each says so in its source.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

ZHAI2004 = ("Zhai, Wang & Lin 2004, J. Sound Vib. 270, 673-683, Table 1 (via the TTB-2D transcription, "
            "TrackProp_Zhai_et_al_NoBallastOnBridge.m)")


@dataclass(frozen=True)
class Layer:
    """One spring-damper of a rail seat's support chain, with the mass resting on it from above.

    ``k`` [N/m], ``c`` [N.s/m] per rail seat; ``mass_above`` [kg] is the mass between this layer and the
    one above it (0 for the rail pad: the rail is the beam itself).
    """

    name: str
    k: float
    c: float
    mass_above: float


@dataclass(frozen=True)
class RailSeatTrack:
    """A rail on discrete supports: mass per length ``mu`` [kg/m], bending stiffness ``EI`` [N.m^2],
    support spacing ``s`` [m] and the support chain from the rail down (:class:`Layer`)."""

    mu: float
    EI: float
    s: float
    layers: tuple[Layer, ...]


@dataclass(frozen=True)
class MovingMass:
    """Equivalent point mass ``m`` [kg], stiffness ``k`` [N/m] and damping ``c`` [N.s/m] of one rail under
    one wheel, with the intermediate quantities of the reduction."""

    m: float
    k: float
    c: float
    beta: float       #: [1/m]
    kappa: float      #: foundation modulus [N/m^2]
    L_e: float        #: effective length of the deflection shape [m]

    @property
    def frequency(self) -> float:
        """Undamped natural frequency ``sqrt(k/m) / (2 pi)`` [Hz]."""
        return math.sqrt(self.k / self.m) / (2.0 * math.pi)

    @property
    def damping_ratio(self) -> float:
        """``c / (2 sqrt(k m))`` [-]."""
        return self.c / (2.0 * math.sqrt(self.k * self.m))


def moving_mass(track: RailSeatTrack) -> MovingMass:
    """The moving track mass of one rail under one wheel (module docstring: the reduction)."""
    compliance = [1.0 / layer.k for layer in track.layers]
    total = sum(compliance)
    k_s = 1.0 / total
    kappa = k_s / track.s
    beta = (kappa / (4.0 * track.EI)) ** 0.25
    L_e = 1.5 / beta
    # share of the rail seat's deflection below each layer: 1 at the rail, 0 at the ground
    r = [1.0]
    for cpl in compliance:
        r.append(r[-1] - cpl / total)
    r[-1] = 0.0
    m_supports = sum(layer.mass_above * r[i] ** 2 for i, layer in enumerate(track.layers))
    c_supports = sum(layer.c * (r[i] - r[i + 1]) ** 2 for i, layer in enumerate(track.layers))
    return MovingMass(m=(track.mu + m_supports / track.s) * L_e, k=2.0 * kappa / beta,
                      c=c_supports / track.s * L_e, beta=beta, kappa=kappa, L_e=L_e)


#: Zhai et al. (2004), Table 1, per rail: the 60 kg/m rail (E = 2.059e11 Pa, I = 3.217e-5 m^4), sleepers at
#: 0.6 m, the rail pad, the half sleeper (125.5 kg) on its ballast block (531.4 kg), the subgrade.
ZHAI2004_VERTICAL = RailSeatTrack(
    mu=60.64, EI=2.059e11 * 3.217e-5, s=0.6,
    layers=(Layer("rail pad", 6.5e7, 7.5e4, 0.0),
            Layer("ballast", 137.75e6, 5.88e4, 125.5),
            Layer("subgrade", 77.5e6, 3.115e4, 531.4)))

#: Lateral: the same rail and sleepers bending about the vertical axis (I_z = 5.13e-6 m^4, the lateral second
#: moment of area of the UIC 60 rail) on a fastener in series with the sleeper's lateral resistance in the
#: ballast. The two lateral stiffnesses and dampings are assumptions (module docstring), of the order of
#: tens of MN/m per rail seat; the ballast block does not move laterally with the sleeper.
ZHAI2004_LATERAL = RailSeatTrack(
    mu=60.64, EI=2.059e11 * 5.13e-6, s=0.6,
    layers=(Layer("fastener (lateral)", 3.0e7, 6.0e4, 0.0),
            Layer("sleeper in the ballast (lateral)", 5.0e7, 4.0e4, 125.5)))

#: The reduced moving masses (per rail, under each wheel).
VERTICAL = moving_mass(ZHAI2004_VERTICAL)
LATERAL = moving_mass(ZHAI2004_LATERAL)

_REDUCTION = "reduced to a moving mass per rail by the Winkler-beam shape (railfmu.parameters.track_zhai2004)"
#: The sources of the six fields of a vehicle set.
SOURCE_VERTICAL = f"derived: {ZHAI2004}, {_REDUCTION}"
SOURCE_LATERAL = (f"assumption: the rail and sleepers of {ZHAI2004} with lateral fastener (30 MN/m, 60 kN.s/m) "
                  f"and ballast (50 MN/m, 40 kN.s/m) values that are not verified against a source, "
                  f"{_REDUCTION}")


def fields():
    """The six moving-track-mass fields of a vehicle parameter set (``m_ry``, ``k_ry``, ``c_ry``, ``m_rz``,
    ``k_rz``, ``c_rz``), with their sources."""
    from .base import P
    used = "; used only with track = flexible"

    def r4(v: float) -> float:
        return float(f"{v:.4g}")    # four significant digits: the published inputs have three or four
    return [
        P("m_ry", r4(LATERAL.m), "kg", "moving track mass per rail under each wheel, lateral (rail and sleepers)"
          + used, "(0, 1e5]", SOURCE_LATERAL),
        P("k_ry", r4(LATERAL.k), "N/m", "lateral track stiffness per rail under each wheel" + used, "(0, 1e11]",
          SOURCE_LATERAL),
        P("c_ry", r4(LATERAL.c), "N.s/m", "lateral track damping per rail under each wheel" + used, "[0, 1e9]",
          SOURCE_LATERAL),
        P("m_rz", r4(VERTICAL.m), "kg", "moving track mass per rail under each wheel, vertical (rail, sleepers and "
          "ballast)" + used, "(0, 1e5]", SOURCE_VERTICAL),
        P("k_rz", r4(VERTICAL.k), "N/m", "vertical track stiffness per rail under each wheel" + used, "(0, 1e11]",
          SOURCE_VERTICAL),
        P("c_rz", r4(VERTICAL.c), "N.s/m", "vertical track damping per rail under each wheel" + used, "[0, 1e9]",
          SOURCE_VERTICAL),
    ]


__all__ = ["Layer", "MovingMass", "RailSeatTrack", "moving_mass", "VERTICAL", "LATERAL", "fields"]

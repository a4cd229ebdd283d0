"""Wheel-rail contact, free of FMI: Kalker's linear theory, Hertz, saturation laws,
contact geometry and equivalent conicity.

Submodules
----------
kalker      Kalker coefficients, creep coefficients, linear creep forces, inversion
hertz       Hertz contact ellipse from the normal load, the curvatures and the material
saturation  heuristic (Cheng), Polach and Shen-Hedrick-Elkins (as DYTSI) saturation laws
geometry    G0 cone/knife edge, G1 flange spring, G2 piecewise profile, tabulated profiles
conicity    equivalent conicity (least squares, harmonic linearisation)

Every function takes and returns SI floats and raises
:class:`railfmu.errors.ModelError` for NaN, negative loads or radii.
"""
from .conicity import equivalent_conicity_harmonic, equivalent_conicity_ls
from .geometry import (ConeFlangeSpring, ConeKnifeEdge, ContactGeometry, PiecewiseProfile, TabulatedProfile,
                       delta_r_function)
from .hertz import hertz_ellipse, hertz_mn, shear_modulus
from .kalker import (creep_coefficients, invert_creep_coefficients, kalker_c11_c22_c23,
                     kalker_coefficients, linear_creep)
from .saturation import (SATURATION_LAWS, get_saturation_law, heuristic_alpha, polach, shen_hedrick_elkins,
                         saturate_heuristic, saturate_heuristic_pair)

__all__ = ["equivalent_conicity_harmonic", "equivalent_conicity_ls",
           "ConeFlangeSpring", "ConeKnifeEdge", "ContactGeometry", "PiecewiseProfile", "TabulatedProfile",
           "delta_r_function",
           "creep_coefficients", "invert_creep_coefficients", "kalker_c11_c22_c23",
           "kalker_coefficients", "linear_creep", "SATURATION_LAWS", "get_saturation_law",
           "heuristic_alpha", "polach", "shen_hedrick_elkins", "saturate_heuristic", "saturate_heuristic_pair",
           "hertz_ellipse", "hertz_mn", "shear_modulus"]

"""Generic linear stability (railfmu.analysis.stability) on a closed-form model, then on the Cheng bogie."""
from __future__ import annotations

import math
from typing import ClassVar

import numpy as np
import pytest

from railfmu.analysis import stability as st
from railfmu.errors import ModelError, RailFmuError
from railfmu.models.base import Model, Var
from railfmu.models.bogie12 import Bogie12
from railfmu.parameters import get_parameter_set
from railfmu.parameters.base import P, ParameterSet


def _toy_set() -> ParameterSet:
    return ParameterSet.from_fields("toy", "closed-form oscillator", "test", [
        P("m", 2.0, "kg", "mass", "(0, 1e6]", "test"),
        P("k", 800.0, "N/m", "stiffness", "(0, 1e9]", "test"),
        P("c0", 30.0, "N.s/m", "damping at rest", "(0, 1e6]", "test"),
        P("V0", 50.0, "m/s", "speed scale of the negative damping", "(0, 1e4]", "test"),
        P("x_ref", 0.1, "m", "length scale of the cubic stiffening", "(0, 10]", "test"),
        P("rate", 1000.0, "1/s", "decay rate of a stiff, decoupled real mode", "(0, 1e6]", "test"),
    ])


class Oscillator(Model):
    """``m x'' = F0 - k (x + x^3/x_ref^2) - c(V) x'``, ``c(V) = c0 - 2 sqrt(k m) V/V0``; ``w' = -rate w``.

    Closed forms: linear critical speed ``V0 c0/(2 sqrt(k m))``, frequency there ``sqrt(k/m)/(2 pi)``;
    elasticities of the critical speed: +1 to ``c0`` and ``V0``, -1/2 to ``k`` and ``m``.
    """

    name: ClassVar[str] = "oscillator"
    STATES = (Var("x", "m", "displacement"), Var("v", "m/s", "velocity"), Var("w", "m", "stiff mode"))
    INPUTS = (Var("V", "m/s", "speed", start=10.0), Var("F0", "N", "static force", start=0.0))
    OUTPUTS = ()
    STATE_LIMITS = {"x": 1.0, "v": 10.0, "w": 1.0}

    def __init__(self, params: ParameterSet | None = None, **options: str):
        super().__init__(params or _toy_set(), **options)

    def rhs(self, t, x, u):
        p = self.params
        c = p["c0"] - 2.0 * math.sqrt(p["k"] * p["m"]) * u[0] / p["V0"]
        f = u[1] - p["k"] * (x[0] + x[0] ** 3 / p["x_ref"] ** 2) - c * x[1]
        return np.array([x[1], f / p["m"], -p["rate"] * x[2]])

    def outputs(self, t, x, u):
        return np.zeros(0)


def test_jacobian_matches_the_closed_form():
    m = Oscillator()
    u = st.input_vector(m, {"F0": 0.0}, V=20.0)
    A = st.jacobian(m, np.zeros(3), u)
    p = m.params
    c = p["c0"] - 2 * math.sqrt(p["k"] * p["m"]) * 20.0 / p["V0"]
    expect = np.array([[0, 1, 0], [-p["k"] / p["m"], -c / p["m"], 0], [0, 0, -p["rate"]]])
    assert np.allclose(A, expect, rtol=1e-8, atol=1e-8)


def test_equilibrium_solves_the_cubic():
    m = Oscillator()
    F0 = 150.0
    x = st.equilibrium(m, st.input_vector(m, {"F0": F0}))
    p = m.params
    roots = np.roots([p["k"] / p["x_ref"] ** 2, 0.0, p["k"], -F0])
    real = roots[np.abs(roots.imag) < 1e-12].real
    assert x[0] == pytest.approx(real[0], rel=1e-10)
    assert abs(x[1]) < 1e-12 and abs(x[2]) < 1e-12


def test_eigen_and_hunting_mode():
    m = Oscillator()
    e = st.eigen(m, 20.0)
    p = m.params
    c = p["c0"] - 2 * math.sqrt(p["k"] * p["m"]) * 20.0 / p["V0"]
    lam = np.roots([p["m"], c, p["k"]])
    k = st.hunting_mode(e)
    assert e.values[k] == pytest.approx(lam[np.argmax(lam.imag)], rel=1e-7)
    assert e.values.real[-1] == pytest.approx(-p["rate"], rel=1e-8)      # sorted by real part
    with pytest.raises(RailFmuError, match="no oscillatory mode between 50 and 60 Hz"):
        st.hunting_mode(e, (50.0, 60.0))


def test_linear_critical_speed_and_frequency_closed_form():
    m = Oscillator()
    p = m.params
    cs = st.linear_critical_speed(m, 1.0, 60.0, tol=1e-6)
    assert cs.V == pytest.approx(p["V0"] * p["c0"] / (2 * math.sqrt(p["k"] * p["m"])), abs=1e-5)
    assert cs.frequency == pytest.approx(math.sqrt(p["k"] / p["m"]) / (2 * math.pi), rel=1e-6)
    with pytest.raises(RailFmuError, match="stays stable up to V_hi"):
        st.linear_critical_speed(m, 1.0, 5.0)
    with pytest.raises(RailFmuError, match="already unstable at V_lo"):
        st.linear_critical_speed(m, 30.0, 60.0)


def test_sensitivity_elasticities_closed_form():
    sens = {s.name: s for s in st.sensitivity(Oscillator(), ["c0", "V0", "k", "m"], 1.0, 60.0,
                                              rel_step=0.05, tol=1e-7)}
    assert sens["c0"].elasticity == pytest.approx(1.0, abs=1e-4)
    assert sens["V0"].elasticity == pytest.approx(1.0, abs=1e-4)
    assert sens["k"].elasticity == pytest.approx(-0.5, rel=2e-3)
    assert sens["m"].elasticity == pytest.approx(-0.5, rel=2e-3)


def test_unknown_input_name_is_rejected_with_a_suggestion():
    with pytest.raises(ModelError, match=r"model 'oscillator' has no input 'F'; did you mean 'F0'\?"):
        st.input_vector(Oscillator(), {"F": 1.0})


# ------------------------------------------------------------------ the Cheng bogie
TANGENT = {"curvature": 0.0, "cant": 0.0}
PS = get_parameter_set("cheng2012")


@pytest.fixture(scope="module")
def bogie_vcr():
    return st.linear_critical_speed(Bogie12(geometry="G0"), 60.0, 200.0, tol=1e-3, inputs=TANGENT)


def test_bogie_T6_stable_below_and_unstable_above_the_critical_speed(bogie_vcr):
    m = Bogie12(geometry="G0")
    assert st.eigen(m, 0.8 * bogie_vcr.V, inputs=TANGENT).max_real() < 0
    assert st.hunting_growth(m, 1.1 * bogie_vcr.V, inputs=TANGENT)[0] > 0
    assert abs(bogie_vcr.eigenvalue.real) < 1e-3


def test_bogie_hunting_wavelength_rigid_bogie_limit_and_bracket(bogie_vcr):
    """Rigid primary suspension at low speed: the kinematic wavelength of a rigid two-axle bogie,
    2*pi*sqrt(r0*a/lam*(1 + (L1/a)^2)) = 31.9 m (Wickens 2003). Table I (elastic): between the single
    wheelset's Klingel wavelength (15.6 m) and the rigid-bogie value."""
    r0, a, lam, L1 = PS["r0"], PS["a"], PS["lam"], PS["L1"]
    L_klingel = 2 * math.pi * math.sqrt(r0 * a / lam)
    L_rigid = L_klingel * math.sqrt(1 + (L1 / a) ** 2)
    rigid = Bogie12(PS.with_overrides(K_px=1e9, K_py=1e9, f12=0.0, f22=0.0), geometry="G0")
    V = 5.0
    e = st.eigen(rigid, V, inputs=TANGENT)
    f = e.values[st.hunting_mode(e, (0.05, 30.0))].imag / (2 * math.pi)
    assert V / f == pytest.approx(L_rigid, rel=0.015)
    assert L_klingel < bogie_vcr.wavelength < 1.05 * L_rigid


def test_bogie_critical_speed_insensitive_to_contact_stiffness_and_saturation_variant(bogie_vcr):
    """Spec 0.6: a few per cent for k_c in 1e8..1e10; spec 0.4: the saturation variants agree closely."""
    for kc in (1e8, 1e10):
        v = st.linear_critical_speed(Bogie12(PS.with_overrides(k_c=kc), geometry="G0"), 60.0, 200.0,
                                     tol=1e-2, inputs=TANGENT).V
        assert v == pytest.approx(bogie_vcr.V, rel=0.03)
    v = st.linear_critical_speed(Bogie12(geometry="G0", saturation="wheelset_average"), 60.0, 200.0,
                                 tol=1e-2, inputs=TANGENT).V
    assert v == pytest.approx(bogie_vcr.V, rel=0.01)


def test_bogie_sensitivity_signs():
    """Stiffer yaw and more yaw damping raise the critical speed, higher conicity lowers it."""
    s = {x.name: x for x in st.sensitivity(Bogie12(geometry="G0"), ["K_px", "C_sx", "lam"], 60.0, 250.0,
                                           inputs=TANGENT, tol=1e-2)}
    assert s["K_px"].elasticity > 0 and s["C_sx"].elasticity > 0 and s["lam"].elasticity < 0


def test_bogie_steady_curving_linearisation_is_stable_at_300_kmh():
    m = Bogie12()
    e = st.eigen(m, 300 / 3.6, at="equilibrium")
    assert e.x[0] > 0 and e.x[4] > 0          # wheelsets outward on the curve
    assert np.max(np.abs(m.rhs(0.0, e.x, e.u))) < 1e-6
    assert e.max_real() < 0

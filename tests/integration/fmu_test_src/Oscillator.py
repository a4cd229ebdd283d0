"""Test-only FMU: a damped mass-spring oscillator driven by a force, whose response has a closed form.

It exercises every kind of FMU variable the adapter generates (Real fields with
ranges, a tunable field, an initial condition in the set and one outside it, a
Boolean and an Integer option, an input, states, a feed-through output) and
reports through ``weight = m*G_ACC`` which copy of ``railfmu.units`` it runs.
"""
import numpy as np

from railfmu.fmu.adapter import ModelSlave
from railfmu.models.base import Model, Option, Var
from railfmu.parameters.base import P, ParameterSet
from railfmu.units import G_ACC

_T = "assumption: test value"


def oscillator_set() -> ParameterSet:
    return ParameterSet.from_fields("oscillator", "test oscillator", "tests/integration", [
        P("m", 2.0, "kg", "mass", "(0, 1e6]", _T),
        P("k", 800.0, "N/m", "spring stiffness", "[0, 1e9]", _T),
        P("c", 4.0, "N.s/m", "viscous damping", "[0, 1e6]", _T),
        P("x_0", 0.01, "m", "initial displacement", "[-1, 1]", _T),
    ])


class OscillatorModel(Model):
    name = "oscillator"
    STATES = (Var("x", "m", "displacement"), Var("v", "m/s", "velocity"))
    INPUTS = (Var("F", "N", "applied force"),)
    OUTPUTS = (Var("a", "m/s2", "acceleration"),
               Var("weight", "N", "m*G_ACC of the railfmu copy that runs", feedthrough=False))
    OPTIONS = (Option("damping", "viscous damping", ("off", "on"), "on"),
               Option("force_sign", "direction of the applied force", ("plus", "minus"), "plus"))
    STATE_LIMITS = {"x": 1.0}

    def setup(self):
        p = self.params
        self.m, self.k = p["m"], p["k"]
        self.c = p["c"] if self.options["damping"] == "on" else 0.0
        self.sign = 1.0 if self.options["force_sign"] == "plus" else -1.0

    def rhs(self, t, x, u):
        return np.array([x[1], (self.sign * u[0] - self.k * x[0] - self.c * x[1]) / self.m])

    def outputs(self, t, x, u):
        return np.array([(self.sign * u[0] - self.k * x[0] - self.c * x[1]) / self.m, self.m * G_ACC])


class Oscillator(ModelSlave):
    model_class = OscillatorModel
    parameter_set = oscillator_set
    tunable = ("k",)
    internal_step = 1e-3

"""A vehicle FMU's quasi-static start: the steady-curving state at the inputs it has when the run starts.

A run on a curve that starts with the bogie centred begins with the wheelsets flying into the flange
(wheel lift and chatter for a few tenths of a second) before they settle where the curve puts them.
With ``initial_state = "quasi_static"`` for an FMU instance, the runner computes, before the FMU leaves
initialisation, the state in which the model's right-hand side vanishes at the parameters and inputs
(curvature, cant, speed, the irregularity at the start) the instance has been given, by the Newton
solver of the linear-stability analysis (:func:`railfmu.analysis.stability.equilibrium`, the one the
curving checks use), and sets it as the FMU's initial-state parameters (``y1_0``, ``psi1_0``, ...,
``<state>_0``): through FMI, like any start value.

The model is railfmu's own (the runner's ``fmu_src/<modelName>.py`` and its model class, configured by
the same adapter code as inside the FMU), so this is for railfmu's vehicle FMUs.

Instances that feed each other (a CarBody on two Bogie12s: the car body's pivot motion into the bogies'
ports, their secondary-suspension loads back) are solved together (:func:`coupled_quasi_static`): one
Newton iteration on all their states at once, each model's inputs from the others' outputs, so that the
car body starts on its secondary suspension (and on its bump stops, where the curve puts it there) as the
one-piece vehicle's equilibrium does.
"""
from __future__ import annotations

import importlib.util
from typing import Any, Mapping, Sequence

import numpy as np

from ..errors import RailFmuError, ScenarioError


def _slave_class(model_name: str, where: str):
    from ..fmu.build import default_source_dir
    src = default_source_dir() / f"{model_name}.py"
    if not src.is_file():
        raise ScenarioError(f"{where}: initial_state = 'quasi_static' needs railfmu's model of the FMU, but "
                            f"{model_name!r} is not one of railfmu's FMUs (no {src}); use initial_state = 'given'")
    spec = importlib.util.spec_from_file_location(f"_railfmu_qs_{model_name}", src)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    cls = getattr(mod, model_name, None)
    if cls is None or getattr(cls, "model_class", None) is None:
        raise ScenarioError(f"{where}: {src} defines no FMU class {model_name!r}")
    return cls


def quasi_static_state(model_name: str, parameters: Mapping[str, Any], inputs: Mapping[str, float],
                       where: str) -> dict[str, float]:
    """``{"<state>_0": value}``: the state of FMU ``model_name`` in which its model is at rest.

    Parameters
    ----------
    model_name : str
        The FMU's ``modelName`` (``Bogie12``, ``RollerRig``).
    parameters : mapping
        The parameter values the instance is given (FMU variable name: value, SI, choices as numbers).
    inputs : mapping
        The instance's input values at the start (FMU variable name: SI value); the others are the
        model's defaults.
    where : str
        Where the request comes from, for messages (``"x.toml: fmus.bogie"``).
    """
    from ..analysis.stability import equilibrium, input_vector

    model = _configured_model(model_name, parameters, where)
    names = {v.name for v in model.INPUTS}
    try:
        u = input_vector(model, {k: v for k, v in inputs.items() if k in names})
        x = equilibrium(model, u, np.zeros(len(model.STATES)))
    except RailFmuError as e:
        raise ScenarioError(f"{where}: no quasi-static state found at the start ({e}); use initial_state = "
                            f"'given' and a run-in instead") from None
    # the states the FMU declares (an option may add internal ones after them, e.g. Bogie12's flexible
    # track, whose masses then start undeflected)
    return {f"{n}_0": float(v) for n, v in zip(type(model).state_names(), x)}


def _configured_model(model_name: str, parameters: Mapping[str, Any], where: str):
    """The model of FMU ``model_name`` configured by the FMU's own adapter code from ``parameters``."""
    given = sorted(k for k in parameters if k.endswith("_0"))
    if given:
        raise ScenarioError(f"{where}: initial_state = 'quasi_static' computes the initial state, but "
                            f"{', '.join(given)} {'is' if len(given) == 1 else 'are'} also given; remove "
                            f"{'it' if len(given) == 1 else 'them'} or use initial_state = 'given'")
    slave = _slave_class(model_name, where)(instance_name="quasi_static_start", resources=None)
    for k, v in parameters.items():
        slave._set_parameter(k, v)
    err = slave._configure()
    if err:
        raise ScenarioError(f"{where}: the quasi-static start cannot be computed: {err}")
    model = slave.model
    if not model.STATES:
        raise ScenarioError(f"{where}: initial_state = 'quasi_static': FMU {model_name!r} has no states")
    return model


class _Coupled:
    """Models that feed each other as one model for :func:`~railfmu.analysis.stability.equilibrium`: the
    state is theirs end to end; each model's inputs are its fixed inputs with the linked ones taken from
    the others' outputs (evaluated as many times as there are models, so that outputs that depend on
    inputs, such as a bogie port's loads on the car body's position, reach every model exact)."""

    def __init__(self, models: Mapping[str, Any], inputs: Mapping[str, np.ndarray],
                 links: Sequence[tuple[str, int, str, int]]):
        self.names = list(models)
        self.models = [models[n] for n in self.names]
        self.inputs = [np.array(inputs[n], dtype=float) for n in self.names]
        at = {n: i for i, n in enumerate(self.names)}
        self.links = [(at[s], j, at[d], k) for s, j, d, k in links]
        sizes = [len(m.STATES) for m in self.models]
        self.cuts = np.cumsum([0] + sizes)
        self._names = [f"{n}.{s}" for n, m in zip(self.names, self.models) for s in m.state_names()]
        self.STATES = self._names
        self.STATE_LIMITS = {f"{n}.{s}": lim for n, m in zip(self.names, self.models)
                             for s, lim in m.STATE_LIMITS.items()}
        self.name = " + ".join(self.names)

    def state_names(self) -> list[str]:
        return list(self._names)

    def split(self, x: np.ndarray) -> list[np.ndarray]:
        return [x[a:b] for a, b in zip(self.cuts[:-1], self.cuts[1:])]

    def coupled_inputs(self, t: float, x: np.ndarray) -> list[np.ndarray]:
        xs, us = self.split(x), [u.copy() for u in self.inputs]
        for _ in range(len(self.models)):
            ys = [m.outputs(t, xi, ui) for m, xi, ui in zip(self.models, xs, us)]
            for s, j, d, k in self.links:
                us[d][k] = ys[s][j]
        return us

    def rhs(self, t: float, x: np.ndarray, u=None) -> np.ndarray:
        us = self.coupled_inputs(t, x)
        return np.concatenate([m.rhs(t, xi, ui) for m, xi, ui in zip(self.models, self.split(x), us)])


def coupled_quasi_static(members: Mapping[str, tuple[str, Mapping[str, Any], Mapping[str, float]]],
                         links: Sequence[tuple[str, str, str, str]], where: str) -> dict[str, dict[str, float]]:
    """The quasi-static start of FMU instances that feed each other, solved together.

    Parameters
    ----------
    members : mapping
        ``{instance: (modelName, parameters, inputs)}`` as for :func:`quasi_static_state`; ``inputs`` are
        those not fed by another member (constants, and outputs of FMUs initialised before).
    links : sequence
        ``(source instance, output name, destination instance, input name)`` between members.
    where : str
        For messages.

    Returns ``{instance: {"<state>_0": value}}``.
    """
    from ..analysis.stability import equilibrium, input_vector

    models = {n: _configured_model(mn, prm, f"{where}.{n}") for n, (mn, prm, _) in members.items()}
    us = {}
    for n, (_, _, inp) in members.items():
        names = {v.name for v in models[n].INPUTS}
        us[n] = input_vector(models[n], {k: v for k, v in inp.items() if k in names})
    idx = []
    for s, out, d, inp in links:
        outs, ins = models[s].output_names(), models[d].input_names()
        if out not in outs or inp not in ins:
            raise ScenarioError(f"{where}: the quasi-static start links {s}.{out} -> {d}.{inp}, which the "
                                f"models do not have; use initial_state = 'given' for these instances")
        idx.append((s, outs.index(out), d, ins.index(inp)))
    group = _Coupled(models, us, idx)
    try:
        x = equilibrium(group, None, np.zeros(len(group.STATES)))
    except RailFmuError as e:
        raise ScenarioError(f"{where}: no quasi-static state of {', '.join(members)} found together at the "
                            f"start ({e}); use initial_state = 'given' and a run-in instead") from None
    # the states each FMU declares (an option may add internal ones after them, e.g. Bogie12's flexible
    # track, whose masses then start undeflected)
    return {n: {f"{s}_0": float(v) for s, v in zip(type(m).state_names(), xi)}
            for (n, m), xi in zip(models.items(), group.split(x))}


__all__ = ["coupled_quasi_static", "quasi_static_state"]

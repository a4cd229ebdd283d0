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
"""
from __future__ import annotations

import importlib.util
from typing import Any, Mapping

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
    names = {v.name for v in model.INPUTS}
    try:
        u = input_vector(model, {k: v for k, v in inputs.items() if k in names})
        x = equilibrium(model, u, np.zeros(len(model.STATES)))
    except RailFmuError as e:
        raise ScenarioError(f"{where}: no quasi-static state found at the start ({e}); use initial_state = "
                            f"'given' and a run-in instead") from None
    # the states the FMU declares (an option may add internal ones, e.g. Bogie12's flexible track, whose
    # masses then start undeflected)
    return {f"{n}_0": float(v) for n, v in zip(type(model).state_names(), x)}


__all__ = ["quasi_static_state"]

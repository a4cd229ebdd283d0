"""The contract every railfmu model fulfils, so that one FMU adapter and one
simulation loop serve them all.

A model is FMI-free. It declares

* ``STATES``: its state variables (name, unit, description), in state-vector order;
* ``INPUTS``: time-varying inputs, in input-vector order, with start values;
* ``OUTPUTS``: derived outputs (the states are outputs too; the adapter adds them);
* ``OPTIONS``: modelling switches, each a set of named choices;
* ``FILES``: text parameters (file names), e.g. a track layout or an earthquake record;
* ``default_parameter_set``: the registry name of the set it uses by default.

and implements ``rhs(t, x, u)`` and ``outputs(t, x, u)``. Parameters come from a
:class:`~railfmu.parameters.ParameterSet`; initial conditions from the set's
``<state>_0`` fields where present, else 0, unless given explicitly.
"""
from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import ClassVar, Mapping

import numpy as np

from ..errors import IntegrationError, ModelError
from ..parameters import ParameterSet, get_parameter_set
from ..errors import nearest

#: Highest forward (or roller surface) speed the vehicle models accept [m/s]: 1080 km/h, almost twice the rail
#: speed record (574.8 km/h, TGV V150, 2007), and above the 250 m/s the linear stability searches bracket.
#: Far beyond it the wheel-rail contact laws do not hold and the integration breaks down.
MAX_SPEED = 300.0


@dataclass(frozen=True)
class Var:
    """A state, input or output of a model.

    ``start`` is the default of an input (SI). ``feedthrough`` is False for an
    output that depends on the states only (an FMU then declares no dependency
    on the inputs).
    """

    name: str
    unit: str
    description: str
    start: float = 0.0
    feedthrough: bool = True


@dataclass(frozen=True)
class Option:
    """A modelling switch with named choices; an FMU exports it as an Integer
    (index into ``choices``) or, for ``("off", "on")``, a Boolean."""

    name: str
    description: str
    choices: tuple[str, ...]
    default: str

    @property
    def is_boolean(self) -> bool:
        return self.choices == ("off", "on")


#: The wheel-rail geometry switch shared by the models with wheelsets (model_spec.md 0.5).
GEOMETRY_OPTION = Option("geometry", "wheel-rail contact geometry: G1 cone on knife-edge rails plus a flange spring "
                                     "with clearance d_f, G0 cone on knife-edge rails, G2 piecewise "
                                     "tread/flange-root/flange profile (model_spec.md 0.5), or the S1002 wheel "
                                     "on the 60E1 rail inclined 1:40 or 1:20 (contact table, docs/track.md)",
                         ("G1", "G0", "G2", "S1002-60E1-1:40", "S1002-60E1-1:20"), "G1")
#: Bogie12's geometry switch: the shared choices and ``table_file``, an externally computed contact table
#: (railfmu.contact.external_table) named by the String parameter ``contact_table_file``.
TABLE_FILE_GEOMETRY = "table_file"


@dataclass(frozen=True)
class FileParameter:
    """A text parameter of a model (a file name); an FMU exports it as a String parameter.

    ``default`` empty means "no file": the model then uses its numeric parameters.
    """

    name: str
    description: str
    default: str = ""


class _class_or_instance:
    """A method that receives the instance when called on one and the class when called on the class: a
    model's states are declared by its class, and an instance whose options add states (Bogie12's flexible
    track) lists them as well."""

    def __init__(self, f):
        self.f = f
        self.__doc__ = f.__doc__

    def __get__(self, obj, cls=None):
        owner = obj if obj is not None else cls
        return lambda: self.f(owner)


class Model(ABC):
    """Base class of the FMI-free models."""

    name: ClassVar[str] = "model"
    STATES: ClassVar[tuple[Var, ...]] = ()
    INPUTS: ClassVar[tuple[Var, ...]] = ()
    OUTPUTS: ClassVar[tuple[Var, ...]] = ()
    OPTIONS: ClassVar[tuple[Option, ...]] = ()
    #: Text parameters (file names); an FMU exports each as a String parameter.
    FILES: ClassVar[tuple[FileParameter, ...]] = ()
    default_parameter_set: ClassVar[str] = ""
    #: Largest |state| that is still physical, per state name (SI); beyond it a run is diverging.
    STATE_LIMITS: ClassVar[Mapping[str, float]] = {}

    def __init__(self, params: ParameterSet | str | None = None, **options: str):
        if params is None:
            params = self.default_parameter_set
        if isinstance(params, str):
            params = get_parameter_set(params)
        self.params: ParameterSet = params
        self.options: dict[str, str] = self._check_options(options)
        self._limits = np.array([self.STATE_LIMITS.get(v.name, np.inf) for v in self.STATES])
        self.setup()

    # ------------------------------------------------------------------ options
    @classmethod
    def option(cls, name: str) -> Option:
        for o in cls.OPTIONS:
            if o.name == name:
                return o
        near = nearest(name, [o.name for o in cls.OPTIONS])
        raise ModelError(f"model {cls.name!r} has no option {name!r}"
                         + (f"; did you mean {', '.join(map(repr, near))}?" if near else
                            f"; options: {', '.join(o.name for o in cls.OPTIONS) or 'none'}"))

    def _check_options(self, given: Mapping[str, str]) -> dict[str, str]:
        out = {o.name: o.default for o in self.OPTIONS}
        for k, v in given.items():
            o = self.option(k)
            if v not in o.choices:
                raise ModelError(f"model {self.name!r}: option {k!r} = {v!r} is not one of "
                                 f"{', '.join(map(repr, o.choices))}")
            out[k] = v
        return out

    # ------------------------------------------------------------------ hooks
    def setup(self) -> None:
        """Derive whatever the right-hand side needs from ``self.params`` and ``self.options``."""

    @abstractmethod
    def rhs(self, t: float, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        """Time derivative of the state [SI units per second]."""

    @abstractmethod
    def outputs(self, t: float, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        """Derived outputs, in ``OUTPUTS`` order."""

    # ------------------------------------------------------------------ helpers
    @_class_or_instance
    def state_names(self_or_cls) -> list[str]:
        """Names of the states: the class's declared ones, or an instance's (an option may add states)."""
        return [v.name for v in self_or_cls.STATES]

    @classmethod
    def input_names(cls) -> list[str]:
        return [v.name for v in cls.INPUTS]

    @classmethod
    def output_names(cls) -> list[str]:
        return [v.name for v in cls.OUTPUTS]

    def default_inputs(self) -> np.ndarray:
        """Input vector of the start values (SI)."""
        return np.array([v.start for v in self.INPUTS], dtype=float)

    def initial_state(self, overrides: Mapping[str, float] | None = None) -> np.ndarray:
        """Initial state: ``<state>_0`` of the parameter set where present, else 0; then ``overrides``."""
        names = self.state_names()
        x0 = np.zeros(len(names))
        for i, n in enumerate(names):
            if f"{n}_0" in self.params:
                x0[i] = self.params[f"{n}_0"]
        for k, v in (overrides or {}).items():
            key = k[:-2] if k.endswith("_0") else k
            if key not in names:
                near = nearest(key, names)
                raise ModelError(f"model {self.name!r} has no state {key!r}"
                                 + (f"; did you mean {', '.join(map(repr, near))}?" if near else ""))
            if not np.isfinite(v):
                raise ModelError(f"model {self.name!r}: initial value of {key!r} = {v!r} is not finite")
            x0[names.index(key)] = float(v)
        over = np.abs(x0) > self._limits
        if np.any(over):        # inside its declared range, but beyond what the model can start from
            i = int(np.argmax(over))
            n, unit = names[i], self.STATES[i].unit
            raise ModelError(f"{self.name}: the initial value {n}_0 = {x0[i]:g} {unit} exceeds the physical limit "
                             f"{self._limits[i]:g} {unit} of {n}; give |{n}_0| < {self._limits[i]:g} {unit}")
        return x0

    def initial_note(self) -> str:
        """For a divergence message: the initial conditions (``<state>_0``) given values other than their
        parameter set's, the first suspects when a run diverges at once; empty if none was."""
        items = []
        for v in self.STATES:
            k = f"{v.name}_0"
            if k in self.params and " (set value " in self.params.field(k).source:
                items.append(f"{k} = {self.params[k]:g} {v.unit}")
        return f"; the initial state was set to {', '.join(items)}: check it first" if items else ""

    def check_state(self, t: float, x: np.ndarray) -> None:
        """Raise :class:`IntegrationError` if ``x`` is not finite or beyond ``STATE_LIMITS``."""
        if not np.all(np.isfinite(x)):
            bad = [n for n, v in zip(self.state_names(), x) if not np.isfinite(v)]
            raise IntegrationError(
                f"{self.name}: the simulation diverged at t = {t:.6g} s (non-finite {', '.join(bad[:4])}); "
                f"reduce the time step or check the parameters{self.initial_note()}", t)
        over = np.abs(x) > self._limits
        if np.any(over):
            i = int(np.argmax(over))
            n = self.state_names()[i]
            raise IntegrationError(
                f"{self.name}: the simulation diverged at t = {t:.6g} s: |{n}| = {abs(x[i]):.4g} exceeds "
                f"the physical limit {self._limits[i]:.4g} {self.STATES[i].unit}; reduce the time step, "
                f"lower the speed or check the parameters{self.initial_note()}", t)

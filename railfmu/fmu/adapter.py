"""One generic pythonfmu slave that turns any :class:`railfmu.models.base.Model` into an FMI 2.0
co-simulation FMU.

A thin class per FMU (``fmu_src/*.py``) names the model and its parameter set::

    class TrackCurvature(ModelSlave):
        model_class = track.TrackCurvature
        parameter_set = track_layout_default

Everything else is derived from the model's declarations (:mod:`railfmu.fmu.spec`):
parameters from the set's fields (start, unit, min, max, description with the
source), options as Integer/Boolean parameters, file names as String
parameters, ``<state>_0`` initial conditions, the sub-step integrator, inputs,
outputs and states (outputs that depend on no input).

Behaviour the FMI standard asks for and pythonfmu leaves to the slave:

* statuses through railfmu's native layer (railfmu/fmu/native/railfmu_fmi2.c):
  a method returns None or True for fmi2OK, ``do_step`` returns False for
  fmi2Discard, and any method may return a :class:`Fmi2Status` (``error``) after
  logging why; an exception that still escapes becomes fmi2Error with its text;
* parameter values are checked (range, NaN, option index, files) when
  initialisation ends; a bad value makes ``fmi2ExitInitializationMode`` return
  fmi2Error with its name, value and range, and every later ``do_step`` too;
* call-sequence checks, each fmi2Error with a message: ``do_step`` before
  initialisation, at a communication point other than the FMU's time, with a
  non-positive or non-finite step or with a non-finite input; a fixed parameter
  set after initialisation; an output set;
* a step that diverges (non-finite state, state beyond ``STATE_LIMITS``,
  non-finite output, an integrator failure) is refused with fmi2Discard and the
  FMU stays at the start of the step, so a master can retry (with the saved
  state) or stop;
* the model is sub-stepped with its own internal step inside ``do_step``;
* ``fmi2Get/SetFMUstate`` and their serialisation save and restore the whole
  state: time, state vector, inputs, outputs, parameter values, mode, errors.
"""
from __future__ import annotations

import json
import math
import re
from enum import IntEnum
from pathlib import Path
from typing import Any, ClassVar

import numpy as np
from pythonfmu import Boolean, Fmi2Causality, Fmi2Slave, Fmi2Variability, Integer, Real, String
from pythonfmu.default_experiment import DefaultExperiment
from pythonfmu.enums import Fmi2Initial, Fmi2Status

from .. import __version__
from ..errors import RailFmuError
from ..integrate import RK4, ModelRhs, Scipy
from ..switches import env_switch
from .sources import package_hash
from .spec import SOLVERS, Kind, VarSpec, build_specs, resolve_parameter_set

#: Relative tolerance on the communication point [-]: |t - t_FMU| <= TIME_TOL*max(1 s, |t|) is accepted,
#: which absorbs the round-off between masters that compute t = t0 + n*h and t += h or integer nanoseconds.
TIME_TOL = 1e-9

#: Internal step [s] of a model that declares no DEFAULT_STEP (the integrate.simulate default).
FALLBACK_STEP = 5e-4

_STATE_FORMAT = 2
#: Start values baked into a copy of the FMU (railfmu.cosim.ssp), in ``resources/``.
START_FILE = "railfmu_start.json"

#: What a callback returns to railfmu's native layer for fmi2Error (None or True is fmi2OK).
ERROR = Fmi2Status.error


class Mode(IntEnum):
    """Where an instance is in the FMI 2.0 co-simulation life cycle."""

    INSTANTIATED = 0
    INIT = 1        # between fmi2EnterInitializationMode and fmi2ExitInitializationMode
    STEP = 2
    TERMINATED = 3
_HASH_RE = re.compile(r'BUNDLE_HASH\s*=\s*"([0-9a-f]+)"')
_FILES_RE = re.compile(r"BUNDLE_FILES\s*=\s*(\(.*?\))", re.S)


def _own_package():
    import importlib
    top = __name__.split(".")[0]
    return top, importlib.import_module(top)


def repoint_bundle(resources: str | None) -> None:
    """Make this FMU's ``resources/<package>`` the first place submodules of the running package are
    looked for.

    A host may load an FMU, delete its extraction directory and load another FMU
    built from the same sources: the package (same name, same hash) is then still in
    ``sys.modules`` but points to the deleted directory, and a submodule imported
    later would not be found. Namespace subpackages follow their parent automatically.
    """
    if not resources:
        return
    import sys
    top, _ = _own_package()
    if not re.fullmatch(r"railfmu_b[0-9a-f]{12}", top):
        return  # not an isolated bundle: never redirect a host's package
    here = Path(resources) / top
    if not here.is_dir():
        return
    for n, m in list(sys.modules.items()):
        if n == top or n.startswith(top + "."):
            path = getattr(m, "__path__", None)
            if isinstance(path, list):
                d = str(here.joinpath(*n.split(".")[1:]))
                if d not in path:
                    path.insert(0, d)


def bundle_problem(resources: str | None) -> str | None:
    """Why the code running this slave is not the code bundled in ``resources``, or None if it is.

    The FMU's ``resources/<package>/_bundle.py`` records the hash of the sources it
    was built from. The running package is the one ``sys.modules`` gave us: a
    host that imported another copy of the same package name makes it differ.
    """
    if not resources:
        return None
    top, pkg = _own_package()
    rec = Path(resources) / top / "_bundle.py"
    if not rec.is_file():
        return None  # not run from a built FMU (e.g. pythonfmu's build-time instantiation)
    m = _HASH_RE.search(rec.read_text())
    if not m:
        return f"{rec} records no BUNDLE_HASH; rebuild the FMU"
    expected = m.group(1)
    pkg_dir = Path(pkg.__file__).parent
    if re.fullmatch(r"railfmu_b[0-9a-f]{12}", top):   # an isolated bundle: the name is the hash
        own, expected = top[len("railfmu_b"):], expected[:12]
    elif (pkg_dir / "_bundle.py").is_file():          # a plain bundle, possibly another FMU's
        m_own = _HASH_RE.search((pkg_dir / "_bundle.py").read_text())
        own = m_own.group(1) if m_own else ""
    else:                                              # a source tree: hash the files the bundle holds
        import ast
        m_files = _FILES_RE.search(rec.read_text())
        files = ast.literal_eval(m_files.group(1)) if m_files else None
        try:
            own = package_hash(pkg_dir, files)
        except OSError:                                # the host's tree lacks one of them: another version
            own = ""
    if own != expected:
        return (f"this FMU was built with railfmu sources of hash {expected[:12]} (bundled in {rec.parent}), "
                f"but the host process had already imported another {top} from {pkg_dir} (hash {own[:12]}), "
                f"and Python runs that copy; refusing to run code the FMU was not built with. Load the FMU in "
                f"a process that has not imported {top}, use the railfmu sources the FMU was built from, or "
                f"rebuild it with isolation (the default), which bundles railfmu under a unique name")
    return None


class ModelSlave(Fmi2Slave):
    """Generic co-simulation slave of a railfmu model; subclass it with the class attributes below."""

    #: The :class:`~railfmu.models.base.Model` subclass.
    model_class: ClassVar[type] = None  # type: ignore[assignment]
    #: Registry name, factory or set; None: the model's ``default_parameter_set``.
    parameter_set: ClassVar[Any] = None
    #: Registry names of sets with the same fields that the Integer parameter ``parameter_set`` selects
    #: from (the first is the default); a parameter set explicitly overrides the selected set's value.
    parameter_sets: ClassVar[tuple[str, ...]] = ()
    #: Fields that may change between steps (``variability="tunable"``); all others are fixed.
    tunable: ClassVar[tuple[str, ...]] = ()
    #: Constant keyword arguments of the model constructor.
    model_kwargs: ClassVar[dict] = {}
    #: Default internal (sub-)step of the integrator [s]; None: the model's ``DEFAULT_STEP`` if it has one.
    internal_step: ClassVar[float | None] = None
    #: DefaultExperiment of the modelDescription [s].
    default_step_size: ClassVar[float] = 1e-3
    default_stop_time: ClassVar[float] = 10.0

    author = "railfmu"
    license = "MIT"
    version = __version__

    def __init_subclass__(cls, **kw):
        super().__init_subclass__(**kw)
        if cls.model_class is not None:
            if "description" not in cls.__dict__:
                doc = (cls.model_class.__doc__ or cls.model_class.__name__).strip().splitlines()[0]
                cls.description = doc.replace("``", "")
            cls.default_experiment = DefaultExperiment(start_time=0.0, stop_time=cls.default_stop_time,
                                                       step_size=cls.default_step_size)

    # ------------------------------------------------------------------ construction
    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        cls = type(self)
        first = cls.parameter_sets[0] if cls.parameter_sets else None
        self._ps0 = resolve_parameter_set(cls.parameter_set if cls.parameter_set is not None
                                          else first or cls.model_class.default_parameter_set)
        self._sets = [self._ps0] + [resolve_parameter_set(n) for n in cls.parameter_sets[1:]]
        for alt in self._sets[1:]:
            if list(alt.fields) != list(self._ps0.fields):
                raise ValueError(f"parameter set {alt.name!r} does not have the fields of {self._ps0.name!r}")
        self.model = cls.model_class(self._ps0, **cls.model_kwargs)
        step = cls.internal_step or getattr(cls.model_class, "DEFAULT_STEP", FALLBACK_STEP)
        self.specs: list[VarSpec] = build_specs(self.model, self._ps0, tunable=tuple(cls.tunable),
                                                internal_step=step, set_names=tuple(cls.parameter_sets))
        self._by_name = {s.name: s for s in self.specs}
        self._values: dict[str, Any] = {s.name: s.start for s in self.specs if s.causality == "parameter"}
        self._explicit: set[str] = set()                    # fields (and solver_step) set by the importer
        self._active: dict[str, Any] = dict(self._values)   # values the current model was built with
        self._active_explicit: set[str] = set()
        self._nx = len(self.model.STATES)
        self._input_specs = [s for s in self.specs if s.kind is Kind.INPUT]
        self._output_specs = [s for s in self.specs if s.kind is Kind.OUTPUT]
        nu, nx, ny = len(self._input_specs), self._nx, len(self.model.OUTPUTS)
        # inputs, states, outputs and the inputs' "set by the importer" flags in one buffer that the
        # native layer reads and writes directly (native_layout): only ever assigned in place
        # and the FMU's time after them (the native step advances it: see native_step)
        self._buf = np.zeros(2 * nu + nx + ny + 1)
        self._u = self._buf[:nu]
        self._x = self._buf[nu:nu + nx]
        self._y = self._buf[nu + nx:nu + nx + ny]
        self._u_set = self._buf[nu + nx + ny:2 * nu + nx + ny]
        self._t_slot = 2 * nu + nx + ny
        self._native = None     # (model, step h, NativeStep) of the last native_step
        # the whole state: the declared states (self._x, the FMU's state variables) and any an option adds
        # after them (Bogie12's flexible track), which have no FMU variable and live here only
        self._xs = np.zeros(nx)
        self._u[:] = [float(s.start) for s in self._input_specs]
        self._y[:] = math.nan
        self._t0 = 0.0
        self._mode = Mode.INSTANTIATED
        self._error: str | None = None    # permanent: every do_step is refused
        self._tunable_dirty = False
        self._preview_dirty = True
        self._integrator = None
        self._step_out = None   # the compiled step's output arrays (_advance_step)
        for s in self.specs:
            self._register(s)
        problem = None
        try:
            problem = bundle_problem(self.resources)
            if problem is None:
                repoint_bundle(self.resources)
        except Exception as e:  # noqa: BLE001 - never let an exception reach pythonfmu
            problem = f"could not check the bundled sources: {type(e).__name__}: {e}"
        if problem is None:
            problem = self._apply_start_file()
        if problem:
            self._error = problem
            self.log(problem, Fmi2Status.error)

    @property
    def _t(self) -> float:
        """The FMU's time [s] (in the shared buffer: the native step advances it)."""
        return float(self._buf[self._t_slot])

    @_t.setter
    def _t(self, t: float) -> None:
        self._buf[self._t_slot] = t

    def _apply_start_file(self) -> str | None:
        """Start values written into this copy of the FMU by the SSP export (``resources/START_FILE``):
        they apply as if the importer had set them before initialisation. Returns a problem or None."""
        if not self.resources:
            return None
        f = Path(self.resources) / START_FILE
        if not f.is_file():
            return None
        try:
            values = json.loads(f.read_text(encoding="utf-8"))
            for name, v in values.items():
                s = self._by_name.get(name)
                if s is None or not s.settable:
                    return f"{f}: {name!r} is not a parameter or input of {type(self).__name__}"
                if s.kind is Kind.INPUT:
                    self._set_input(s.index, name, v)
                elif self._set_parameter(name, v) is ERROR:
                    return f"{f}: the start value {name} = {v!r} was refused"
        except Exception as e:  # noqa: BLE001 - reported when initialisation ends
            return f"{f} cannot be applied: {type(e).__name__}: {e}"
        return None

    def _register(self, s: VarSpec) -> None:
        vtype = {"Real": Real, "Integer": Integer, "Boolean": Boolean, "String": String}[s.type]
        causality = getattr(Fmi2Causality, s.causality)
        variability = getattr(Fmi2Variability, s.variability)
        initial = {"parameter": Fmi2Initial.exact, "output": Fmi2Initial.calculated}.get(s.causality)
        kw = dict(causality=causality, variability=variability, description=s.description)
        if initial is not None:
            kw["initial"] = initial
        var = vtype(s.name, start=s.start, **kw)
        name = s.name
        if s.kind is Kind.FIELD:
            var.getter = lambda name=name: self._field_value(name)
            var.setter = lambda v, name=name: self._set_parameter(name, v)
        elif s.causality == "parameter":
            var.getter = lambda name=name: self._values[name]
            var.setter = lambda v, name=name: self._set_parameter(name, v)
        elif s.kind is Kind.INPUT:
            i = s.index
            var.getter = lambda i=i: self._u[i]
            var.setter = lambda v, i=i, name=name: self._set_input(i, name, v)
        elif s.kind is Kind.STATE:
            i = s.index
            var.getter = lambda i=i: self._get_state(i)
        else:
            i = s.index
            var.getter = lambda i=i: self._get_output(i)
        self.register_variable(var, nested=False)
        if not s.settable:
            var.setter = None

    # ------------------------------------------------------------------ model description
    def to_xml(self, model_options: dict | None = None):
        from .xml import postprocess
        root = super().to_xml(model_options or {})
        return postprocess(root, self.specs)

    # ------------------------------------------------------------------ messages
    def _fail(self, msg: str) -> Fmi2Status:
        """Log ``msg`` as an error; the value to return for fmi2Error."""
        self.log(f"{self.instance_name}: {msg}", Fmi2Status.error)
        return ERROR

    def _discard(self, msg: str) -> bool:
        """Log ``msg`` as an error; the value ``do_step`` returns for fmi2Discard."""
        self.log(f"{self.instance_name}: {msg}", Fmi2Status.error)
        return False

    # ------------------------------------------------------------------ setters
    def _set_parameter(self, name: str, value: Any) -> Fmi2Status | None:
        s = self._by_name[name]
        if self._mode is Mode.TERMINATED:
            return self._fail(f"parameter {name} was set after fmi2Terminate; the value {value!r} is ignored")
        if self._mode is Mode.STEP and s.variability != "tunable":
            return self._fail(f"parameter {name} is fixed and cannot be set after initialisation "
                              f"(attempted value {value!r}); the value is ignored. Set it before "
                              f"fmi2ExitInitializationMode")
        if s.type == "Real":
            value = float(value)
        elif s.type == "Integer":
            value = int(value)
        elif s.type == "Boolean":
            value = bool(value)
        else:
            value = str(value)
        self._values[name] = value
        if s.kind is Kind.FIELD or name == "solver_step":    # solver_step: the model's default step otherwise
            self._explicit.add(name)
        self._preview_dirty = True
        if self._mode is Mode.STEP:
            self._tunable_dirty = True
        return None

    def _set_input(self, i: int, name: str, value: float) -> None:
        self._u[i] = float(value)
        self._u_set[i] = 1.0
        self._preview_dirty = True

    # ------------------------------------------------------------------ configuration
    def _configure(self) -> str | None:
        """Build the model from the current parameter values; return an error message or None."""
        cls = type(self)
        overrides, options, files = {}, {}, {}
        init: dict[str, float] = {}
        for s in self.specs:
            if s.causality != "parameter":
                continue
            v = self._values[s.name]
            if s.kind is Kind.FIELD:
                if s.name in self._explicit:
                    overrides[s.name] = v
            elif s.kind is Kind.PSET:
                if not (0 <= v < len(self._sets)):
                    listing = ", ".join(f"{k} = {c}" for k, c in enumerate(s.choices))
                    return f"parameter_set = {v!r} is not a valid choice; use one of {listing}"
            elif s.kind is Kind.INIT:
                if not math.isfinite(v):
                    return (f"initial condition {s.name} = {v!r} {s.unit} is not finite; "
                            f"give a finite value in {s.unit}")
                init[s.name] = v
            elif s.kind is Kind.OPTION:
                if not (0 <= v < len(s.choices)):
                    listing = ", ".join(f"{k} = {c}" for k, c in enumerate(s.choices))
                    return f"option {s.name} = {v!r} is not a valid choice; use one of {listing}"
                options[s.name] = s.choices[v]
            elif s.kind is Kind.BOOLEAN:
                options[s.name] = "on" if v else "off"
            elif s.kind is Kind.STRING:
                files[s.name] = v
        solver = self._solver_from_values()
        if isinstance(solver, str):
            return solver
        try:
            base = self._base_set()
            ps = base.with_overrides(overrides, source="FMU parameter") if overrides else base
            model = cls.model_class(ps, **cls.model_kwargs, **options, **files)
            if self._mode is not Mode.STEP:
                x0 = model.initial_state(init)
                model.check_state(self._t, x0)
        except RailFmuError as e:
            return str(e)
        except Exception as e:  # noqa: BLE001 - a model bug must not abort the host
            return f"the model could not be built: {type(e).__name__}: {e}"
        # an option may ask for a shorter step than the class's (Bogie12 on flexible track): the default
        # follows it unless the importer set solver_step
        h_model = getattr(model, "DEFAULT_STEP", None)
        if (isinstance(solver, RK4) and "solver_step" not in self._explicit and h_model is not None
                and h_model < self._values["solver_step"]):
            solver = RK4(h_model)
        self.model = model
        self._integrator = solver
        self._active = dict(self._values)
        self._active_explicit = set(self._explicit)
        if self._mode is not Mode.STEP:
            self._set_state(x0)
            u0 = model.default_inputs()   # inputs never set start at the selected set's defaults
            for i in range(len(self._u)):
                if not self._u_set[i]:
                    self._u[i] = float(u0[i])
        return None

    def _base_set(self):
        k = self._values.get("parameter_set", 0)
        return self._sets[k] if 0 <= k < len(self._sets) else self._ps0

    def _field_value(self, name: str) -> float | int:
        if name in self._explicit:
            return self._values[name]
        v = self._base_set()[name]
        return int(v) if self._by_name[name].type == "Integer" else v

    def _solver_from_values(self):
        if not self._nx:
            return None
        k = self._values["solver"]
        h = self._values["solver_step"]
        rtol, atol = self._values["solver_rtol"], self._values["solver_atol"]
        if not (0 <= k < len(SOLVERS)):
            listing = ", ".join(f"{i} = {c}" for i, c in enumerate(SOLVERS))
            return f"parameter solver = {k!r} is not a valid choice; use one of {listing}"
        for n, v in (("solver_step", h), ("solver_rtol", rtol), ("solver_atol", atol)):
            if not (math.isfinite(v) and v > 0):
                return f"parameter {n} = {v!r} must be a finite number > 0"
        if SOLVERS[k] == "rk4":
            return RK4(h)
        return Scipy(SOLVERS[k], rtol=rtol, atol=atol, max_step=h)

    def _compute_outputs(self, t: float, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        return np.asarray(self.model.outputs(t, x, np.array(u, dtype=float)), dtype=float)

    # ------------------------------------------------------------------ getters
    def _preview(self) -> None:
        """Before the end of initialisation: states and outputs from the current parameters and inputs."""
        if not self._preview_dirty:
            return
        self._preview_dirty = False
        saved = (self.model, self._integrator, dict(self._active))
        saved_explicit = set(self._active_explicit)
        err = self._configure()
        if err is None:
            try:
                self._y[:] = self._compute_outputs(self._t, self._xs, self._u)
            except Exception:  # noqa: BLE001 - reported when initialisation ends
                self._y[:] = math.nan
        else:
            self.model, self._integrator, self._active = saved
            self._active_explicit = saved_explicit
            self._xs[:] = math.nan
            self._x[:] = math.nan
            self._y[:] = math.nan

    def _get_state(self, i: int) -> float:
        if self._mode <= Mode.INIT:
            self._preview()
        return float(self._x[i])

    def _get_output(self, i: int) -> float:
        if self._mode <= Mode.INIT:
            self._preview()
        return float(self._y[i])

    _TYPES = {"fmi2GetReal": Real, "fmi2GetInteger": Integer, "fmi2GetBoolean": Boolean, "fmi2GetString": String,
              "fmi2SetReal": Real, "fmi2SetInteger": Integer, "fmi2SetBoolean": Boolean, "fmi2SetString": String}

    def _variable(self, what: str, vr: int):
        var = self.vars.get(vr)
        vtype = self._TYPES[what]
        if var is None or not isinstance(var, vtype):
            raise RailFmuError(f"{what}: there is no {vtype.__name__} variable with value reference {vr}")
        return var

    def _get(self, what: str, vrs) -> list:
        return [self._variable(what, vr).getter() for vr in vrs]

    def get_real(self, vrs):
        return [float(v) for v in self._get("fmi2GetReal", vrs)]

    def get_integer(self, vrs):
        return [int(v) for v in self._get("fmi2GetInteger", vrs)]

    def get_boolean(self, vrs):
        return [bool(v) for v in self._get("fmi2GetBoolean", vrs)]

    def get_string(self, vrs):
        return [str(v) for v in self._get("fmi2GetString", vrs)]

    def _set(self, what: str, vrs, values) -> Fmi2Status | None:
        """Set every value; nothing is set if a value reference is wrong or names an output."""
        vars_ = [self._variable(what, vr) for vr in vrs]
        for var in vars_:
            if var.setter is None:
                return self._fail(f"{what}: {var.name} is an output and cannot be set")
        worst = None
        for var, v in zip(vars_, values):
            if var.setter(v) is ERROR:
                worst = ERROR
        return worst

    def set_real(self, vrs, values):
        return self._set("fmi2SetReal", vrs, values)

    def set_integer(self, vrs, values):
        return self._set("fmi2SetInteger", vrs, values)

    def set_boolean(self, vrs, values):
        return self._set("fmi2SetBoolean", vrs, values)

    def set_string(self, vrs, values):
        return self._set("fmi2SetString", vrs, values)

    # ------------------------------------------------------------------ life cycle
    def setup_experiment(self, start_time: float, stop_time=None, tolerance=None):
        t0 = float(start_time)
        if not math.isfinite(t0):
            self._error = f"fmi2SetupExperiment: start time {start_time!r} s is not finite"
            return self._fail(self._error)
        self._t0 = self._t = t0
        self._preview_dirty = True
        return None

    def enter_initialization_mode(self):
        if self._mode is not Mode.INSTANTIATED:
            return self._fail(f"fmi2EnterInitializationMode called in mode {self._mode.name}")
        self._mode = Mode.INIT
        return None

    def exit_initialization_mode(self):
        if self._mode is not Mode.INIT:
            return self._fail(f"fmi2ExitInitializationMode called in mode {self._mode.name}; "
                              "call fmi2EnterInitializationMode first")
        try:
            err = self._configure()   # in INIT mode: also sets the initial state
            if err is None:
                self._y[:] = self._compute_outputs(self._t, self._xs, self._u)
                bad = [s.name for s in self.specs if s.kind is Kind.OUTPUT and not math.isfinite(self._y[s.index])]
                if bad:
                    err = f"initial outputs {', '.join(bad)} are not finite at t = {self._t:g} s"
        except Exception as e:  # noqa: BLE001 - reported as fmi2Error, and every later step refused
            err = f"{type(e).__name__}: {e}"
        self._mode = Mode.STEP
        self._tunable_dirty = False
        if err is not None and self._error is None:
            self._error = f"initialisation failed: {err}"
        return self._fail(self._error) if self._error else None

    def terminate(self):
        self._mode = Mode.TERMINATED
        return None

    def do_step(self, current_time: float, step_size: float):
        try:
            return self._do_step(float(current_time), float(step_size))
        except Exception as e:  # noqa: BLE001 - fmi2Error with the reason, the instance stays usable
            return self._fail(f"doStep at t = {current_time!r} s failed: {type(e).__name__}: {e}")

    def _do_step(self, t: float, h: float) -> bool:
        if self._mode is not Mode.STEP:
            return self._fail(f"doStep called in mode {self._mode.name}; initialise the FMU first "
                              "(fmi2EnterInitializationMode, fmi2ExitInitializationMode)")
        if self._error:
            return self._fail(self._error)
        if not (math.isfinite(h) and h > 0):
            return self._fail(f"doStep with step size {h!r} s refused: the communication step must be "
                              "a finite number > 0")
        if not math.isfinite(t) or abs(t - self._t) > TIME_TOL * max(1.0, abs(self._t)):
            return self._fail(f"doStep at currentCommunicationPoint = {t!r} s refused: the FMU is at "
                              f"t = {self._t!r} s; step from the FMU's current time (or restore a saved "
                              "FMU state first)")
        u = self._u.copy()
        if not math.isfinite(u.sum()):   # a NaN or an infinity (or finite inputs whose sum overflows)
            for s in self._input_specs:
                if not math.isfinite(u[s.index]):
                    return self._fail(f"input {s.name} = {float(u[s.index])!r} {s.unit} at t = {t:g} s is not "
                                      "finite; step refused")
        if self._tunable_dirty:
            err = self._configure()
            if err is not None:
                changed = [k for k in self._values if self._values[k] != self._active.get(k)]
                for k in changed:
                    self._values[k] = self._active[k]
                self._explicit = set(self._active_explicit)
                self._tunable_dirty = False
                return self._fail(f"new value of {', '.join(changed)} refused (previous value kept): {err}")
            self._tunable_dirty = False
        t1 = t + h
        model = self.model
        x1 = self._xs
        if self._nx and self._advance_step(t, t1, u):
            return True
        if self._nx:
            try:
                x1 = self._integrator.advance(ModelRhs(model, u=u), t, self._xs.copy(), t1)
                model.check_state(t1, x1)
            except RailFmuError as e:
                return self._discard(f"step from t = {t:g} s to {t1:g} s refused, the FMU stays at "
                                     f"t = {t:g} s: {e}")
        y = np.asarray(model.outputs(t1, x1, u), dtype=float)
        if not math.isfinite(y.sum()):
            bad = [s.name for s in self._output_specs if not math.isfinite(y[s.index])]
            if bad:
                return self._discard(f"step from t = {t:g} s to {t1:g} s refused: outputs {', '.join(bad)} are "
                                     f"not finite; the FMU stays at t = {t:g} s")
        self._set_state(x1)
        self._y[:] = y
        self._t = t1
        return True

    def _advance_step(self, t: float, t1: float, u: np.ndarray) -> bool:
        """The step by the model's compiled advance-and-output kernel (one call: RK4 sub-steps, the state
        check, the outputs), where the model has one and the solver is RK4. True when the step is done;
        False leaves everything as it was for the step-by-step path (no kernel, or a refused input, a
        diverging state or a non-finite output, whose message that path gives)."""
        adv = getattr(self.model, "advance_samples", None)
        if adv is None or type(self._integrator) is not RK4:
            return False
        if self._step_out is None or self._step_out[0].shape[1] != len(self._xs):
            self._step_out = (np.empty((1, len(self._xs))), np.empty((1, len(self._y))),
                              np.empty(2))
        X, Y, ts = self._step_out
        ts[0], ts[1] = t, t1
        try:
            done = adv(self._xs, u, ts, self._integrator.h, X, Y)
        except RailFmuError:
            return False
        if done != 1 or not math.isfinite(Y.sum()):
            return False
        self._set_state(X[0])
        self._y[:] = Y[0]
        self._t = t1
        return True

    def _set_state(self, x) -> None:
        """The whole state ``x`` (declared states first); the declared ones also into the shared buffer."""
        x = np.asarray(x, dtype=float)
        if x.shape != self._xs.shape:
            self._xs = x.copy()
        else:
            self._xs[:] = x
        self._x[:] = x[:self._nx]

    # ------------------------------------------------------------------ for the native layer
    @property
    def fmi_mode(self) -> str:
        """The mode a restored FMU state put the slave in (INSTANTIATED, INIT, STEP, TERMINATED): the
        native layer's state machine follows it after fmi2SetFMUstate."""
        return self._mode.name

    def native_layout(self) -> tuple[np.ndarray, bytes, bytes, int]:
        """The values the native layer serves from memory, without calling into Python (nor taking the GIL).

        Returns ``(buffer, get_slots, set_slots, flag_offset)``: the float64 buffer that holds the
        inputs, states and outputs (this slave only ever assigns it in place, so its address holds for
        the slave's life); per value reference (int32, native byte order), the slot of the buffer
        fmi2GetReal reads, and the slot fmi2SetReal writes, -1 for a variable that goes through
        :meth:`get_real` / :meth:`set_real`. A set also writes 1.0 at ``slot + flag_offset`` (the
        input was set by the importer). The native layer uses the buffer only where these methods
        would do nothing but read or write it: getters in stepComplete and terminated (before, outputs
        are previews computed on demand; in the error state the getters warn), setters of inputs in
        stepComplete. Parameters, strings, Integers and Booleans always take the methods.
        """
        nvr = max(self.vars) + 1 if self.vars else 0
        get = np.full(nvr, -1, dtype=np.int32)
        put = np.full(nvr, -1, dtype=np.int32)
        base = {Kind.INPUT: 0, Kind.STATE: len(self._u), Kind.OUTPUT: len(self._u) + self._nx}
        for vr, var in self.vars.items():
            s = self._by_name[var.name]
            if s.type == "Real" and s.kind in base:
                get[vr] = base[s.kind] + s.index
                if s.kind is Kind.INPUT:
                    put[vr] = s.index
        return self._buf, get.tobytes(), put.tobytes(), len(self._u) + self._nx + len(self._y)

    def native_step(self) -> tuple | None:
        """The doStep the native layer may run with no Python: the model's step as a C function, or None.

        Returns ``(address, xs, meta, data, prm, t_slot, time_tol, keep)``: the C function
        ``int step(double *buf, double *xs, int64_t *meta, double *data, void *prm, double t, double h)``
        (:mod:`railfmu.models._fast`, "the compiled doStep"), the addresses of the whole state and of the
        step's own arrays, the buffer slot of the FMU's time, :data:`TIME_TOL`, and the object that keeps the
        arrays alive. The native layer asks after each doStep it passed to :meth:`do_step`, and runs the C
        function for the following doSteps until any other call reaches this slave: it checks the step
        as :meth:`_do_step` does (the communication point within ``time_tol`` of the FMU's time, a finite
        step size > 0, finite inputs), calls the function (0: done), then sets the time to ``t + h``;
        anything else it leaves to :meth:`do_step`, which says why. None where a doStep has Python-side
        duties (not stepping, the error state, a tunable parameter set since, a solver other than RK4),
        where the model has no native step, or with ``RAILFMU_NATIVE_STEP=0`` in the environment.
        """
        if self._mode is not Mode.STEP or self._error or self._tunable_dirty or \
                not env_switch("RAILFMU_NATIVE_STEP", True):
            return None
        make = getattr(self.model, "native_step", None)
        if make is None or (self._nx and type(self._integrator) is not RK4):
            return None
        h = self._integrator.h if self._nx else 0.0
        got = self._native
        if got is None or got[0] is not self.model or got[1] != h:
            got = self._native = (self.model, h, make(h, len(self._buf), len(self._u), self._nx, len(self._y)))
        step = got[2]
        if step is None:
            return None
        meta, data, prm = step.pointers()
        xs = self._xs if self._xs.size else np.zeros(1)     # a model without states: a valid address all the same
        return (step.address, xs.ctypes.data, meta, data, prm, self._t_slot, TIME_TOL, (step, xs))

    def runtime_report(self) -> tuple[str, bool]:
        """How this FMU's kernels run, for the native layer's instantiation message: (text, a fault?).

        Only an FMU whose model imported the kernels (:mod:`railfmu.jit`) has any; which copy of the
        package is the one bundled in this FMU, so it is looked up by this module's own package name.
        """
        import sys
        jit = sys.modules.get(f"{__name__.split('.')[0]}.jit")
        if jit is None:
            return "none used by this FMU", False
        return jit.status()

    # ------------------------------------------------------------------ FMU state
    def _get_fmu_state(self) -> dict:
        return {
            "format": _STATE_FORMAT,
            "fmu": type(self).__name__,
            "mode": self._mode.name,
            "t": self._t,
            "t0": self._t0,
            "x": self._xs.tolist(),
            "u": self._u.tolist(),
            "y": self._y.tolist(),
            "values": dict(self._values),
            "active": dict(self._active),
            "explicit": sorted(self._explicit),
            "active_explicit": sorted(self._active_explicit),
            "u_explicit": [i for i in range(len(self._u)) if self._u_set[i]],
            "error": self._error,
            "tunable_dirty": self._tunable_dirty,
        }

    def _set_fmu_state(self, state: dict):
        if not isinstance(state, dict) or state.get("format") != _STATE_FORMAT \
                or state.get("fmu") != type(self).__name__:
            return self._fail(f"fmi2SetFMUstate: the state was not saved by a {type(self).__name__} FMU "
                              "of this version; nothing restored")
        try:   # read everything first: a malformed state must leave the instance as it was
            mode = Mode[state["mode"]]
            active, active_explicit = dict(state["active"]), set(state["active_explicit"])
            values, explicit, u_explicit = dict(state["values"]), set(state["explicit"]), set(state["u_explicit"])
            t, t0 = float(state["t"]), float(state["t0"])
            x = np.array(state["x"], dtype=float)
            u = [float(v) for v in state["u"]]
            y = [float(v) for v in state["y"]]
            error, tunable_dirty = state["error"], bool(state["tunable_dirty"])
            sizes = (len(x), len(u), len(y))
            if sizes[1:] != (len(self._u), len(self._y)) or sizes[0] < self._nx \
                    or not u_explicit <= set(range(len(u))):
                raise ValueError(f"{sizes[0]} states, {sizes[1]} inputs and {sizes[2]} outputs where this FMU has "
                                 f"{len(self._x)}, {len(self._u)} and {len(self._y)}")
        except (KeyError, TypeError, ValueError) as e:
            return self._fail(f"fmi2SetFMUstate: the state is malformed ({type(e).__name__}: {e}); nothing restored")
        rebuild = active != self._active or active_explicit != self._active_explicit
        if rebuild:
            saved = (self._mode, self._values, self._explicit)
            self._values, self._explicit = active, active_explicit
            self._mode = Mode.STEP   # rebuild the model without touching the state vector or inputs
            err = self._configure()
            if err is None and len(x) != len(self.model.STATES):
                err = f"the state has {len(x)} states where they give {len(self.model.STATES)}"
            if err is not None:
                self._values, self._explicit = saved[1], saved[2]
                self._configure()          # the model the instance had (its parameters built it before)
                self._mode = saved[0]
                return self._fail(f"fmi2SetFMUstate: the saved parameters no longer build a model: {err}; "
                                  "nothing restored")
            self._mode = saved[0]
        elif len(x) != len(self.model.STATES):
            return self._fail(f"fmi2SetFMUstate: the state has {len(x)} states where its parameters give "
                              f"{len(self.model.STATES)}; nothing restored")
        self._values, self._explicit = values, explicit
        self._u_set[:] = 0.0
        self._u_set[sorted(u_explicit)] = 1.0
        self._mode = mode
        self._t, self._t0 = t, t0
        self._set_state(x)
        self._u[:], self._y[:] = u, y
        self._error = error
        self._tunable_dirty = tunable_dirty
        self._preview_dirty = self._mode <= Mode.INIT
        return None

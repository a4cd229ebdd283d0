"""Scenario files (TOML): which FMUs, their parameters, connections, the master settings,
what to record and, for sweeps, a grid.

A value may be a number (SI) or a string ``"<number> <unit>"`` such as ``"300 km/h"``
or ``"1800 kN/m"``; it is converted to SI once, here. Every key is checked: an
unknown key, a wrong type, a non-positive step or a missing file is a
:class:`~railfmu.errors.ScenarioError` that names the file and the key.

Example::

    [scenario]
    name = "earthquake_curve"
    stop = 10.0            # s
    step = 0.005           # communication step, s
    algorithm = "gauss-seidel"

    [fmus.track]
    fmu = "TrackCurvature"
    parameters = { R = 6250.0 }

    [fmus.bogie]
    fmu = "Bogie12"

    [inputs]
    "bogie.V" = "300 km/h"
    "track.V" = "300 km/h"

    [[connections]]
    from = "track.curvature"
    to = "bogie.curvature"
"""
from __future__ import annotations

import math
import re
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping, Sequence

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

from ..errors import ScenarioError
from ..errors import nearest
from ..fmu import FMU_NAMES as BUILTIN_FMUS
from ..units import UNITS, canonical, to_si

SCENARIO_DIR = Path(__file__).resolve().parents[2] / "scenarios"
ALGORITHMS = ("gauss-seidel", "jacobi")
#: How a vehicle FMU's states start: its parameters' start values, or the quasi-static (steady-curving)
#: state at the inputs it has when the run starts (railfmu.cosim.initial).
INITIAL_STATES = ("given", "quasi_static")
#: The car-body acceleration kinds of EN 14363 (railfmu.analysis.comfort.carbody_accelerations): kind -> its key
#: there (lateral or vertical; percentile maximum, RMS, or quasi-static lateral value per section).
CARBODY_KINDS = {"carbody_y_max": "y_max", "carbody_z_max": "z_max", "carbody_y_rms": "y_rms",
                 "carbody_z_rms": "z_rms", "carbody_y_qst": "y_qst"}
METRIC_KINDS = ("rms", "max", "min", "maxabs", "mean", "final", "time_above", "yq_2m", "sum_y_2m", "frame_rms",
                "nadal", "n_mv", "wz_lateral", "wz_vertical") + tuple(CARBODY_KINDS)
#: The EN 14363 assessment kinds (railfmu.analysis.assessment): their own keys, each (unit dimension or
#: "signal", required); their limit and its source go into the result JSON.
ASSESSMENT_KEYS: dict[str, dict[str, tuple[Any, bool]]] = {
    "yq_2m": {"distance": ("signal", True)},
    "sum_y_2m": {"distance": ("signal", True), "axle_load": ({"kg": 1, "m": 1, "s": -2}, True),
                 "alpha": ({}, False)},
    "frame_rms": {"distance": ("signal", True), "bogie_mass": ({"kg": 1}, True), "f0": ({"s": -1}, False)},
    "nadal": {"angle": ("signal", True), "mu": ({}, True)},
    # ride comfort (railfmu.analysis.comfort): the signal is the lateral floor acceleration for n_mv
    "n_mv": {"vertical": ("signal", True), "longitudinal": ("signal", False)},
    "wz_lateral": {},
    "wz_vertical": {},
    **{k: {"speed": ({"m": 1, "s": -1}, True)} for k in CARBODY_KINDS},
}


@dataclass(frozen=True)
class Key:
    """One key of a scenario table: how its value is read (``kind``, see :func:`_read_key`), its default,
    whether it must be there, and for a choice the valid values. Adding a key to a table is one line."""
    kind: str
    default: Any = None
    required: bool = False
    choices: tuple[str, ...] = ()


#: The scenario file's tables and their keys: the one place that says which keys exist and what each holds.
#: ``*`` is a table of named entries (``[fmus.<instance>]``), ``[]`` an array of tables.
SCHEMA: dict[str, dict[str, Key]] = {
    "": {"scenario": Key("table", required=True), "fmus": Key("table", required=True), "inputs": Key("table", {}),
         "connections": Key("tables", []), "record": Key("table", {}), "sweep": Key("table"),
         "metrics": Key("table", {})},
    "scenario": {"name": Key("name"), "description": Key("string", ""), "start": Key("time", 0.0),
                 "stop": Key("time", required=True), "step": Key("time", required=True),
                 "algorithm": Key("choice", "gauss-seidel", choices=ALGORITHMS), "extrapolate": Key("bool", False),
                 "headline": Key("signal"), "order": Key("instances")},
    "fmus.*": {"fmu": Key("string", required=True), "parameters": Key("table", {}),
               "initial_state": Key("choice", "given", choices=INITIAL_STATES)},
    "connections[]": {"from": Key("signal", required=True), "to": Key("signal", required=True)},
    "record": {"signals": Key("signals")},
    "sweep": {"axis": Key("tables", required=True)},
    "sweep.axis[]": {"name": Key("string", required=True), "targets": Key("signals", required=True),
                     "values": Key("list", required=True), "reduced": Key("list"), "unit": Key("string")},
    "metrics.*": {"signal": Key("signal", required=True), "kind": Key("choice", "rms", choices=METRIC_KINDS),
                  "from": Key("time"), "to": Key("time"), "threshold": Key("number"), "labels": Key("labels")},
}
_KIND_TEXT = {"table": "a table", "tables": "an array of tables ([[...]])", "string": "a string",
              "bool": "true or false", "signal": "a string 'instance.variable'",
              "signals": "a list of 'instance.variable' strings", "list": "a list of numbers",
              "instances": "a list of FMU instance names",
              "number": "a number or '<number> <unit>'", "time": "a time in seconds or '<number> <unit of time>'"}
_QTY = re.compile(r"^\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*(\S.*)?$")
#: A scenario's name names its results directory: letters, digits, '_', '-' and '.', not starting with '.'.
_NAME = re.compile(r"^[A-Za-z0-9_][A-Za-z0-9_.-]*$")
#: A parameter that names a data file: ``*_file`` or ``*_file_<suffix>`` (``record_file_z``).
_FILE_KEY = re.compile(r"^\w*_file(_\w+)?$")


class Quantity(float):
    """An SI value that was written with a unit (``"300 km/h"``): the runner checks the unit's dimension
    against the FMU variable's unit. A plain number is a plain ``float`` (SI, not checked)."""

    def __new__(cls, si: float, unit: str, text: str):
        q = super().__new__(cls, si)
        q.unit, q.text = unit, text
        return q

    def __reduce__(self):
        return (Quantity, (float(self), self.unit, self.text))


@dataclass(frozen=True)
class FmuSpec:
    """One FMU instance of a scenario."""
    instance: str
    fmu: str                       # built-in name or path
    parameters: Mapping[str, Any]  # SI floats, ints, bools or strings
    initial_state: str = "given"   # one of INITIAL_STATES


@dataclass(frozen=True)
class Connection:
    src: str   # "instance.variable"
    dst: str

    @property
    def src_instance(self) -> str:
        return self.src.split(".", 1)[0]

    @property
    def dst_instance(self) -> str:
        return self.dst.split(".", 1)[0]


@dataclass(frozen=True)
class Metric:
    name: str
    signal: str
    kind: str
    t_from: float | None = None
    t_to: float | None = None
    threshold: float | None = None
    labels: tuple[str, str] | None = None   # names of the regions above and below the threshold, for figures
    #: the assessment kinds' signals ("distance", "angle": "instance.variable") and numbers (SI)
    signals: tuple[tuple[str, str], ...] = ()
    values: tuple[tuple[str, float], ...] = ()

    def option(self, key: str, default: Any = None) -> Any:
        """An assessment key of this metric (a signal name or an SI number), or ``default``."""
        return dict(self.signals + self.values).get(key, default)


@dataclass(frozen=True)
class SweepAxis:
    name: str
    targets: tuple[str, ...]   # "instance.variable"
    values: tuple[float, ...]  # SI
    reduced: tuple[float, ...] | None = None
    unit: str | None = None    # unit the values were given in, used to display them


class Grid(Sequence):
    """The points of a cartesian grid, first axis slowest, made on demand (``grid[i]``, ``len(grid)``)."""

    def __init__(self, names: tuple[str, ...], values: tuple[tuple[float, ...], ...]):
        self.names, self.values = names, values
        self._len = math.prod(len(v) for v in values)

    def __len__(self) -> int:
        return self._len

    def __getitem__(self, i):
        if isinstance(i, slice):
            return [self[k] for k in range(*i.indices(self._len))]
        if i < 0:
            i += self._len
        if not 0 <= i < self._len:
            raise IndexError(i)
        point = {}
        for name, vals in zip(reversed(self.names), reversed(self.values)):
            i, k = divmod(i, len(vals))
            point[name] = vals[k]
        return {n: point[n] for n in self.names}


@dataclass(frozen=True)
class Scenario:
    """A validated scenario (all values SI)."""
    name: str
    path: Path | None
    description: str
    start: float
    stop: float
    step: float
    algorithm: str
    extrapolate: bool
    fmus: tuple[FmuSpec, ...]
    inputs: Mapping[str, float]
    connections: tuple[Connection, ...]
    signals: tuple[str, ...] | None
    metrics: tuple[Metric, ...]
    sweep: tuple[SweepAxis, ...] = ()
    headline: str | None = None
    #: Gauss-Seidel stepping order given by the scenario (needed when the connections form a loop, as a car
    #: body and its bogies do); None: the dependency order of the connections.
    order: tuple[str, ...] | None = None
    raw: Mapping[str, Any] = field(default_factory=dict, repr=False, compare=False)

    def fmu(self, instance: str) -> FmuSpec:
        for f in self.fmus:
            if f.instance == instance:
                return f
        raise ScenarioError(f"{self.where()}: no FMU instance {instance!r}; instances: "
                            f"{', '.join(f.instance for f in self.fmus)}")

    def where(self) -> str:
        return str(self.path) if self.path else f"scenario {self.name!r}"

    def grid(self, reduced: bool = False) -> "Grid":
        """The sweep's points as ``{axis name: SI value}`` dicts (cartesian product, first axis slowest); a
        lazy sequence: a point is made when it is asked for, so a grid of a million points costs nothing."""
        if not self.sweep:
            return Grid((), ())
        axes = [(a.name, a.reduced if (reduced and a.reduced) else a.values) for a in self.sweep]
        return Grid(tuple(n for n, _ in axes), tuple(tuple(v) for _, v in axes))

    @property
    def n_steps(self) -> int:
        return int(round((self.stop - self.start) / self.step))


def shipped_scenarios() -> list[str]:
    """Names of the scenario files in ``scenarios/``."""
    return sorted(p.stem for p in SCENARIO_DIR.glob("*.toml"))


def resolve(name_or_path: str | Path) -> Path:
    p = Path(name_or_path)
    if p.suffix == ".toml" or p.exists():
        if not p.exists():
            raise ScenarioError(f"scenario file {str(p)!r} does not exist; shipped scenarios: "
                                f"{', '.join(shipped_scenarios())}")
        return p
    cand = SCENARIO_DIR / f"{p.name}.toml"
    if cand.exists():
        return cand
    near = nearest(str(name_or_path), shipped_scenarios())
    raise ScenarioError(f"no scenario {str(name_or_path)!r}"
                        + (f" (did you mean {', '.join(map(repr, near))}?)" if near else "")
                        + f"; shipped scenarios: {', '.join(shipped_scenarios())}, or give a path to a .toml file")


def quantity(value: Any, where: str) -> float:
    """A number (SI) or ``"<number> <unit>"`` converted to SI."""
    if isinstance(value, bool):
        raise ScenarioError(f"{where}: expected a number, got {value!r}")
    if isinstance(value, (int, float)):
        x = float(value)
    elif isinstance(value, str):
        m = _QTY.match(value)
        if not m:
            raise ScenarioError(f"{where}: {value!r} is not a number or '<number> <unit>' (e.g. '300 km/h')")
        try:
            unit = canonical(m.group(2) or "1")
        except ValueError:
            raise ScenarioError(f"{where}: unknown unit {m.group(2)!r} in {value!r}; known units: "
                                f"{', '.join(sorted(UNITS))}") from None
        x = to_si(float(m.group(1)), unit)
        if m.group(2) and math.isfinite(x):
            return Quantity(x, unit, value.strip())
    else:
        raise ScenarioError(f"{where}: expected a number, got {type(value).__name__} {value!r}")
    if not math.isfinite(x):
        raise ScenarioError(f"{where}: {value!r} is not finite")
    return x


def seconds(value: Any, where: str) -> float:
    """A time: a number (s) or a string with a unit of time."""
    x = quantity(value, where)
    if isinstance(x, Quantity) and UNITS[x.unit][1] != {"s": 1}:
        raise ScenarioError(f"{where} = {value!r} is not a time; give seconds (a number) or e.g. '5 s'")
    return float(x)


def _check_keys(d: Any, allowed: set[str], where: str) -> None:
    if not isinstance(d, dict):
        raise ScenarioError(f"{where}: expected a table, got {type(d).__name__}")
    for k in d:
        if k not in allowed:
            near = nearest(k, sorted(allowed))
            raise ScenarioError(f"{where}: unknown key {k!r}"
                                + (f" (did you mean {', '.join(map(repr, near))}?)" if near else "")
                                + f"; valid keys: {', '.join(sorted(allowed))}")


def _qualified(name: Any, where: str, instances: list[str]) -> str:
    if not isinstance(name, str) or "." not in name:
        raise ScenarioError(f"{where}: {name!r} must be 'instance.variable'")
    inst = name.split(".", 1)[0]
    if inst not in instances:
        near = nearest(inst, instances)
        raise ScenarioError(f"{where}: unknown FMU instance {inst!r} in {name!r}"
                            + (f" (did you mean {', '.join(map(repr, near))}?)" if near else "")
                            + f"; instances: {', '.join(instances)}")
    return name


def _param_value(v: Any, where: str) -> Any:
    if isinstance(v, bool):
        return v
    if isinstance(v, int):
        return v
    if isinstance(v, str) and not _QTY.match(v):
        return v  # a String parameter (file name, option choice)
    return quantity(v, where)


def _data_file(value: str, path: Path | None, where: str) -> str:
    """A file a String parameter names (``*_file``): relative to the scenario file, absolute after this."""
    p = Path(value).expanduser()
    if not p.is_absolute() and path is not None:
        p = path.resolve().parent / p
    if not p.is_file():
        raise ScenarioError(f"{where} = {value!r}: no such file ({str(p)!r}); a relative name is taken from "
                            f"the folder of the scenario file")
    return str(p.resolve())


def _assessment_keys(m: dict, kind: str, where: str, instances: list[str]
                     ) -> tuple[tuple[tuple[str, str], ...], tuple[tuple[str, float], ...]]:
    """The signals and SI numbers an assessment kind (:data:`ASSESSMENT_KEYS`) needs, checked."""
    sigs, vals = [], []
    for key, (dim, required) in ASSESSMENT_KEYS.get(kind, {}).items():
        if key not in m:
            if required:
                raise ScenarioError(f"{where}: kind = {kind!r} needs key {key!r}"
                                    + (" ('instance.variable' of the distance travelled, e.g. 'track.s')"
                                       if key == "distance" else ""))
            continue
        if dim == "signal":
            sigs.append((key, _qualified(m[key], f"{where}.{key}", instances)))
            continue
        x = quantity(m[key], f"{where}.{key}")
        if isinstance(x, Quantity) and UNITS[x.unit][1] != dim:
            raise ScenarioError(f"{where}.{key} = {m[key]!r} has the wrong dimension; give "
                                + {"axle_load": "a force, e.g. '67 kN'", "bogie_mass": "a mass, e.g. '2600 kg'",
                                   "f0": "a frequency, e.g. '5 Hz'", "speed": "a speed, e.g. '250 km/h'"
                                   }.get(key, "a plain number"))
        if not (math.isfinite(x) and x > 0):
            raise ScenarioError(f"{where}.{key} = {m[key]!r} must be a finite number > 0")
        vals.append((key, float(x)))
    return tuple(sigs), tuple(vals)


def _static_limit(kind: str, vals: dict[str, float]) -> float | None:
    """The limit of an assessment kind that the scenario alone fixes (the default threshold)."""
    from ..analysis import assessment as en
    if kind == "yq_2m":
        return en.YQ_LIMIT_EN14363
    if kind == "sum_y_2m":
        return en.prudhomme_limit(vals["axle_load"], vals.get("alpha", en.ALPHA_PASSENGER))
    if kind == "frame_rms":
        return en.frame_acceleration_limit(vals["bogie_mass"])
    return None


def _labels(v: Any, where: str) -> tuple[str, str] | None:
    if v is None:
        return None
    if not (isinstance(v, list) and len(v) == 2 and all(isinstance(x, str) for x in v)):
        raise ScenarioError(f"{where}: give two strings, the regions above and below the threshold, "
                            f"e.g. [\"dangerous region\", \"safe region\"]")
    return (v[0], v[1])


def _read_key(v: Any, key: Key, where: str, instances: list[str] | None) -> Any:
    """A value of a scenario key checked against its :class:`Key` (``where``: ``"<file>: scenario.step"``)."""
    k = key.kind
    if k == "time":
        return seconds(v, where)
    if k == "number":
        return quantity(v, where)
    if k == "choice":
        if not isinstance(v, str) or v not in key.choices:
            raise ScenarioError(f"{where} = {v!r}; choose one of {', '.join(key.choices)}")
        return v
    if k == "name":
        return checked_name(v, where, "it names the results directory inside --out", "earthquake_curve")
    if k == "labels":
        return _labels(v, where)
    if k == "signal":
        if instances is not None:
            return _qualified(v, where, instances)
        if not isinstance(v, str):
            raise ScenarioError(f"{where} = {v!r} must be {_KIND_TEXT[k]}")
        return v
    if k == "signals":
        if not isinstance(v, list):
            raise ScenarioError(f"{where} = {v!r} must be {_KIND_TEXT[k]}")
        return [_qualified(x, where, instances) for x in v] if instances is not None else v
    ok = {"table": lambda x: isinstance(x, dict), "string": lambda x: isinstance(x, str),
          "bool": lambda x: isinstance(x, bool), "list": lambda x: isinstance(x, list),
          "instances": lambda x: isinstance(x, list) and all(isinstance(i, str) for i in x),
          "tables": lambda x: isinstance(x, list) and all(isinstance(t, dict) for t in x)}[k]
    if not ok(v):
        raise ScenarioError(f"{where} = {v!r} must be {_KIND_TEXT[k]}"
                            + (f", got {type(v).__name__}" if k in ("table", "tables") else ""))
    return v


def _read_table(d: Any, schema: str, w: str, table: str, label: str,
                instances: list[str] | None = None) -> dict[str, Any]:
    """The keys of the table ``d`` read by ``SCHEMA[schema]``: unknown keys refused with the nearest names,
    required ones demanded, every value checked; defaults filled in. ``w`` names the file, ``table`` the
    table (``[scenario]``), ``label`` the prefix of its keys in messages (``scenario.``)."""
    keys = SCHEMA[schema]
    _check_keys(d, set(keys), f"{w}: {table}" if table else w)
    out = {}
    for name, key in keys.items():
        at = f"{w}: {label}{name}" if label else f"{w}: [{name}]"
        if name not in d:
            if key.required:
                raise ScenarioError(f"{at} is missing; give {_KIND_TEXT.get(key.kind, 'it')}")
            out[name] = key.default
            continue
        out[name] = _read_key(d[name], key, at, instances)
    return out


def checked_name(v: Any, where: str, why: str, example: str) -> str:
    """A user-given name that becomes part of a file or folder name (a scenario, an FMU instance, a metric):
    letters, digits, ``_``, ``-`` and ``.``, not starting with ``.``; anything else is refused, so that no
    name can put a file outside its folder (``"../x"``, ``"/abs"``, ``"a/b"``)."""
    if not isinstance(v, str) or not _NAME.match(v):
        raise ScenarioError(f"{where} = {v!r} must be a string of letters, digits, '_', '-' and '.' that does not "
                            f"start with '.' ({why}), e.g. \"{example}\"")
    return v


def is_file_key(name: str) -> bool:
    """Whether the parameter ``name`` names a data file (``record_file``, ``record_file_z``, ``layout_file``):
    its value is a file name, never a quantity, resolved against the scenario's folder."""
    return bool(_FILE_KEY.match(name))


def load_scenario(name_or_path: str | Path) -> Scenario:
    """Read and validate a scenario file (path, or the name of a shipped scenario)."""
    from ..datafile import read_lines
    path = resolve(name_or_path)
    text = "\n".join(read_lines(path, "scenario file", error=ScenarioError))
    try:
        raw = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise ScenarioError(f"{path}: not valid TOML: {e}") from None
    return parse_scenario(raw, path)


def parse_scenario(raw: Mapping[str, Any], path: Path | None = None) -> Scenario:
    """Validate a scenario given as a dict (the parsed TOML), table by table through :data:`SCHEMA`."""
    w = str(path) if path else "scenario"
    top = _read_table(raw, "", w, "", "")
    if top["scenario"] is None:
        raise ScenarioError(f"{w}: missing table [scenario] (with at least 'stop' and 'step')")
    if "name" not in top["scenario"]:
        top["scenario"] = dict(top["scenario"], name=path.stem if path else "scenario")
    s = _read_table(top["scenario"], "scenario", w, "[scenario]", "scenario.")
    name, start, stop, step = s["name"], s["start"], s["stop"], s["step"]
    if not step > 0:
        raise ScenarioError(f"{w}: scenario.step = {step!r} s must be > 0 (the communication step)")
    if not stop > start:
        raise ScenarioError(f"{w}: scenario.stop = {stop!r} s must be greater than scenario.start = {start!r} s")
    if step > stop - start:
        raise ScenarioError(f"{w}: scenario.step = {step!r} s is longer than the run (stop - start = "
                            f"{stop - start!r} s); give a step of at most {stop - start!r} s that divides it")
    n = (stop - start) / step
    if not math.isfinite(n):
        raise ScenarioError(f"{w}: (stop - start)/step = {n!r} communication steps (start = {start!r} s, stop = "
                            f"{stop!r} s, step = {step!r} s) is more than any run can take; give a shorter run "
                            f"or a longer step")
    if abs(n - round(n)) > 1e-6 * max(1.0, n):
        raise ScenarioError(f"{w}: (stop - start)/step = {n:.6g} is not a whole number of communication steps; "
                            f"choose stop or step so that it is")

    fm = top["fmus"]
    if not fm:
        raise ScenarioError(f"{w}: no [fmus.<instance>] table; a scenario needs at least one FMU")
    fmus = []
    for inst, spec in fm.items():
        checked_name(inst, f"{w}: fmus.{inst!r}", "it names the instance's folder and file", "bogie")
        if "." in inst:
            raise ScenarioError(f"{w}: fmus.{inst!r}: an instance name holds no '.' (signals are "
                                f"'instance.variable'); e.g. \"bogie\"")
        if isinstance(spec, dict) and "fmu" not in spec:
            raise ScenarioError(f"{w}: fmus.{inst}.fmu is missing; give one of {', '.join(BUILTIN_FMUS)} "
                                f"or a path to a .fmu file")
        spec = _read_table(spec, "fmus.*", w, f"[fmus.{inst}]", f"fmus.{inst}.")
        ref = spec["fmu"]
        if ref not in BUILTIN_FMUS:
            p = Path(ref)
            if not p.is_absolute() and path is not None:
                p = (path.parent / p)
            if p.suffix != ".fmu":
                near = nearest(str(ref), BUILTIN_FMUS)
                raise ScenarioError(f"{w}: fmus.{inst}.fmu = {ref!r} is neither a built-in FMU"
                                    + (f" (did you mean {near[0]!r}?)" if near else "")
                                    + f" ({', '.join(BUILTIN_FMUS)}) nor a path to a .fmu file")
            if not p.exists():
                raise ScenarioError(f"{w}: fmus.{inst}.fmu: file {str(p)!r} does not exist")
            ref = str(p)
        values = {}
        for k, v in spec["parameters"].items():
            at = f"{w}: fmus.{inst}.parameters.{k}"
            if is_file_key(k):     # a file name, never a quantity ("1995_kobe.AT2")
                if not isinstance(v, str):
                    raise ScenarioError(f"{at} = {v!r} must be a file name (a string)")
                values[k] = _data_file(v, path, at) if v else v
            else:
                values[k] = _param_value(v, at)
        fmus.append(FmuSpec(inst, ref, values, spec["initial_state"]))
    instances = [f.instance for f in fmus]
    if s["headline"] is not None:
        _qualified(s["headline"], f"{w}: scenario.headline", instances)

    inputs = {}
    for k, v in top["inputs"].items():
        _qualified(k, f"{w}: [inputs]", instances)
        inst, var = k.split(".", 1)
        if var in next(f for f in fmus if f.instance == inst).parameters:
            raise ScenarioError(f"{w}: {k} is given twice, in fmus.{inst}.parameters and in [inputs]; keep one")
        inputs[k] = quantity(v, f"{w}: inputs.{k!r}")

    conns = []
    for i, c in enumerate(top["connections"]):
        c = _read_table(c, "connections[]", w, f"connections[{i}]", f"connections[{i}].", instances)
        conns.append(Connection(c["from"], c["to"]))
    dsts = [c.dst for c in conns]
    for d in set(dsts):
        if dsts.count(d) > 1:
            raise ScenarioError(f"{w}: input {d!r} is connected more than once")
    for d in dsts:
        if d in inputs:
            raise ScenarioError(f"{w}: input {d!r} is both connected and set in [inputs]; keep one")

    rec = _read_table(top["record"], "record", w, "[record]", "record.", instances)
    signals = tuple(rec["signals"]) if rec["signals"] is not None else None

    metrics = []
    for mname, m in top["metrics"].items():
        mw = f"{w}: metrics.{mname}"
        checked_name(mname, f"{w}: metrics.{mname!r}", "it names the metric's figure file", "QP_L1_max")
        kind = m.get("kind", "rms") if isinstance(m, dict) else "rms"
        kind = kind if isinstance(kind, str) else repr(kind)     # a kind that is not a string: refused below
        own = set(ASSESSMENT_KEYS.get(kind, {}))
        if isinstance(m, dict) and kind in METRIC_KINDS:
            _check_keys(m, set(SCHEMA["metrics.*"]) | own, mw)
        base = {k: v for k, v in m.items() if k not in own} if isinstance(m, dict) else m
        mm = _read_table(base, "metrics.*", w, f"metrics.{mname}", f"metrics.{mname}.", instances)
        if mm["from"] is not None and mm["to"] is not None and mm["from"] > mm["to"]:
            raise ScenarioError(f"{mw}: from = {mm['from']!r} s is after to = {mm['to']!r} s; give from <= to")
        sigs, vals = _assessment_keys(m, kind, mw, instances)
        thr = mm["threshold"] if mm["threshold"] is not None else _static_limit(kind, dict(vals))
        if signals is not None:      # the assessment's own signals are recorded too
            signals = signals + tuple(q for _, q in sigs if q not in signals)
        metrics.append(Metric(mname, mm["signal"], kind, mm["from"], mm["to"], thr, mm["labels"], sigs, vals))

    axes = []
    if top["sweep"] is not None:
        sw = _read_table(top["sweep"], "sweep", w, "[sweep]", "sweep.")
        if not sw["axis"]:
            raise ScenarioError(f"{w}: [sweep] needs at least one [[sweep.axis]]")
        for i, a in enumerate(sw["axis"]):
            if not isinstance(a.get("name", ""), str) or ("name" in a and not a["name"]):
                raise ScenarioError(f"{w}: sweep.axis[{i}].name = {a['name']!r} must be a non-empty string (it "
                                    f"names the axis in sweep.csv)")
            at = f"sweep.axis[{i}]" + (f" ({a['name']!r})" if "name" in a else "")
            aw = f"{w}: {at}"
            if isinstance(a.get("targets"), str):
                a = dict(a, targets=[a["targets"]])
            if "targets" in a and a["targets"] == []:
                raise ScenarioError(f"{aw}: targets = [] sets nothing, so every run would be the same; give the "
                                    f"'instance.variable' names the axis value goes to, e.g. [\"bogie.V\"]")
            a = _read_table(a, "sweep.axis[]", w, at, f"sweep.axis[{i}].", instances)
            aname, unit, targets = a["name"], a["unit"], a["targets"]
            if aname in [x.name for x in axes]:
                raise ScenarioError(f"{aw}: the name {aname!r} is already used by sweep.axis"
                                    f"[{[x.name for x in axes].index(aname)}]; give every axis its own name")
            if unit is not None:
                try:
                    unit = canonical(unit)
                except ValueError:
                    raise ScenarioError(f"{aw}.unit: unknown unit {unit!r}; known units: "
                                        f"{', '.join(sorted(UNITS))}") from None
            conv = (lambda v, ww: quantity(f"{v} {unit}" if isinstance(v, (int, float)) and not isinstance(v, bool)
                                           else v, ww)) if unit else quantity
            for t in targets:
                for x in axes:
                    if t in x.targets:
                        raise ScenarioError(f"{aw}: target {t!r} is also a target of axis {x.name!r}; a variable "
                                            f"can follow one axis only")
            if len(set(targets)) != len(targets):
                raise ScenarioError(f"{aw}: targets = {targets!r} names a variable twice")
            vals = tuple(conv(v, f"{aw}.values") for v in a["values"])
            if not vals:
                raise ScenarioError(f"{aw}: values is empty")
            red = tuple(conv(v, f"{aw}.reduced") for v in a["reduced"]) if a["reduced"] is not None else None
            axes.append(SweepAxis(aname, tuple(targets), vals, red, unit))
    order = s["order"]
    if order is not None:
        names = [f.instance for f in fmus]
        if sorted(order) != sorted(names):
            raise ScenarioError(f"{w}: scenario.order = {order!r} must list every FMU instance once "
                                f"({', '.join(names)}), in the Gauss-Seidel stepping order")
        if s["algorithm"] != "gauss-seidel":
            raise ScenarioError(f"{w}: scenario.order is the Gauss-Seidel stepping order; remove it or set "
                                f"scenario.algorithm = \"gauss-seidel\"")
        order = tuple(order)
    return Scenario(name=name, path=path, description=s["description"], start=start, stop=stop,
                    step=step, algorithm=s["algorithm"], extrapolate=s["extrapolate"], fmus=tuple(fmus),
                    inputs=inputs, connections=tuple(conns), signals=signals, metrics=tuple(metrics),
                    sweep=tuple(axes), headline=s["headline"], order=order, raw=dict(raw))

"""The co-simulation master over fmpy's ``FMU2Slave``.

Fixed communication step ``h``; time from the step count, ``t_n = t0 + n*h``.

* **Gauss-Seidel** (default): the FMUs step one after another in dependency
  order (a topological sort of the connections), and each takes its inputs
  from its upstream FMUs' outputs at the END of the step, i.e. fresh values.
* **Jacobi**: every FMU takes its inputs at the START of the step, then all
  step; the same algorithm libcosim runs.
* ``extrapolate = true`` replaces the held input by a mid-step estimate: the
  mean of the upstream values at both ends of the step (Gauss-Seidel), or
  ``u_n + (u_n - u_(n-1))/2`` (Jacobi). Both cut the coupling error of a smooth
  one-way signal by about an order of magnitude.

A doStep that fails (Discard, Error, Fatal) stops the run cleanly: the result
keeps everything up to the last good communication point, the time of the
failure and the FMU's own log messages.

A run has four parts: :func:`bind` checks the scenario against the FMUs'
modelDescriptions (names, causalities, types, the dimension of every value
written with a unit, the limits that combine parameters) without loading a
binary; :func:`plan` lays out which values move and which are recorded at each
step; :func:`initialise` instantiates and initialises the FMUs in dependency
order; :func:`step` advances them to the stop time.
"""
from __future__ import annotations

import ctypes
import graphlib
import os
import re
import shutil
import tempfile
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Mapping

import numpy as np

from ..errors import RailFmuError, ScenarioError, nearest
from ..units import UNITS, canonical, same_dimension
from .scenario import BUILTIN_FMUS, Quantity, Scenario

FMU_STATUS = ["OK", "Warning", "Discard", "Error", "Fatal", "Pending"]
#: Most internal solver steps per communication step (``scenario.step / solver_step``). A few microseconds
#: each: 1e5 of them make one communication step last about a second.
MAX_SUBSTEPS = 100_000


class Interrupted(RailFmuError):
    """A run was stopped on request (a signal) before its end; nothing of it is kept."""


class StopFlag:
    """Set by SIGINT or SIGTERM inside :func:`stop_on_signals`; a run or a sweep polls it and stops."""

    def __init__(self) -> None:
        self.signum: int | None = None

    def __call__(self) -> bool:
        return self.signum is not None


@contextmanager
def stop_on_signals(flag: StopFlag):
    """While inside, SIGINT and SIGTERM set ``flag`` instead of ending the process (main thread only)."""
    import signal
    import threading
    if threading.current_thread() is not threading.main_thread():
        yield       # signal handlers can only be installed from the main thread
        return

    def handler(signum, frame):
        if flag.signum is None:         # the first signal is the one reported
            flag.signum = signum

    old = {sig: signal.signal(sig, handler) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield
    finally:
        for sig, h in old.items():
            signal.signal(sig, h)


def signal_name(signum: int) -> str:
    """``SIGTERM`` for 15, and so on."""
    import signal
    try:
        return signal.Signals(signum).name
    except ValueError:
        return f"signal {signum}"


_OWN_TMP = re.compile(r"^railfmu-(work|preload)-(\d+)-")


def own_temp_dir(kind: str) -> Path:
    """A fresh temporary folder of this process, ``railfmu-<kind>-<pid>-*`` (``kind``: ``work`` for the FMUs a
    run unpacks, ``preload`` for a sweep's preload); the caller removes it on every exit path it controls.
    Folders of this form left by processes that no longer exist (ended by SIGKILL) are removed first."""
    import os
    root = Path(tempfile.gettempdir())
    try:
        entries = list(root.iterdir())
    except OSError:
        entries = []
    for d in entries:
        m = _OWN_TMP.match(d.name)
        if m and not _alive(int(m.group(2))):
            shutil.rmtree(d, ignore_errors=True)
    return Path(tempfile.mkdtemp(prefix=f"railfmu-{kind}-{os.getpid()}-"))


def _alive(pid: int) -> bool:
    import os
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:        # another user's process: alive, not ours to judge
        return True
    return True


def default_fmu_dir() -> Path:
    """Where built-in FMUs are looked for (and built if missing): ``$RAILFMU_FMU_DIR`` or ``build/fmus``."""
    import os
    return Path(os.environ.get("RAILFMU_FMU_DIR", "build/fmus"))


def locate_fmu(ref: str, fmu_dir: Path | None = None, build_missing: bool = True,
               log: Callable[[str], None] | None = None) -> Path:
    """Path of an FMU given by built-in name or path; builds a missing built-in one, and (with
    ``build_missing``) rebuilds one whose bundled sources no longer match railfmu's
    (:func:`railfmu.fmu.build.stale_reason`), so that a run never uses an FMU older than the code."""
    if ref not in BUILTIN_FMUS:
        return Path(ref)
    d = Path(fmu_dir or default_fmu_dir())
    p = d / f"{ref}.fmu"
    if not p.exists():
        if not build_missing:
            raise ScenarioError(f"FMU {ref} not found at {p}; build it with 'railfmu build --out {d}'")
        from ..fmu.build import build_all
        if log:
            log(f"building {ref}.fmu into {d}")
        build_all(d, names=[ref])
    elif build_missing and _file_key(p) not in _CURRENT:
        from ..fmu.build import build_all, stale_reason
        why = stale_reason(p)
        if why:
            if log:
                log(f"rebuilding {ref}.fmu in {d}: {why}")
            build_all(d, names=[ref])
    if build_missing:
        _CURRENT.add(_file_key(p))     # checked (or built) from this process's sources: not again
    return p


#: Built-in FMU files (path, size, mtime) found current in this process, so that the check of a run and the
#: run itself compare each FMU's bundle with the sources once; a file that changes is checked again.
_CURRENT: set[tuple[str, int, int]] = set()


def _file_key(p: Path) -> tuple[str, int, int]:
    st = p.stat()
    return str(p.resolve()), st.st_size, st.st_mtime_ns


@dataclass(frozen=True)
class _Var:
    name: str
    vr: int
    type: str
    causality: str
    variability: str
    unit: str | None
    start: str | None
    choices: tuple[str, ...] = ()      #: names of an Integer choice (railfmu's "(0 = a, 1 = b)" listing)


_LISTING = re.compile(r"\((0 = [^()]*)\)")


def _choices(v) -> tuple[str, ...]:
    """The choice names of an Integer variable whose description lists them as railfmu's FMUs do,
    ``... (0 = G1, 1 = G0, 2 = G2)``; () for any other variable."""
    if v.type != "Integer" or not v.description:
        return ()
    m = _LISTING.search(v.description)
    if not m:
        return ()
    names = []
    for k, item in enumerate(m.group(1).split(", ")):
        idx, _, name = item.partition(" = ")
        if idx != str(k) or not name:
            return ()
        names.append(name)
    return tuple(names)


def _dimension(exps: Mapping[str, int]) -> str:
    return ".".join(f"{b}{e if e != 1 else ''}" for b, e in sorted(exps.items()) if e) or "dimensionless"


class _Fmu:
    """One FMU instance as its modelDescription describes it: variables, units. No binary is loaded."""

    def __init__(self, name: str, path: Path, md=None):
        from fmpy import read_model_description

        self.name, self.path = name, path
        try:
            self.md = md if md is not None else read_model_description(str(path), validate=False)
        except Exception as e:  # fmpy raises plain exceptions for unreadable archives
            raise ScenarioError(f"FMU instance {name!r}: cannot read {path}: {e}") from None
        if self.md.coSimulation is None:
            raise ScenarioError(f"FMU instance {name!r}: {path} is not a co-simulation FMU")
        self.vars: dict[str, _Var] = {}
        for v in self.md.modelVariables:
            unit = v.unit or (v.declaredType.unit if v.declaredType is not None else None)
            self.vars[v.name] = _Var(v.name, v.valueReference, v.type, v.causality, v.variability, unit, v.start,
                                     _choices(v))
        self._units = {u.name: u.baseUnit for u in (self.md.unitDefinitions or [])}

    def var(self, name: str, where: str, causality: tuple[str, ...] | None = None) -> _Var:
        v = self.vars.get(name)
        pool = [k for k, x in self.vars.items() if causality is None or x.causality in causality]
        if v is not None and causality is not None and v.causality not in causality:
            raise ScenarioError(f"{where}: {name!r} of FMU instance {self.name!r} ({self.path.name}) is "
                                f"{'an' if v.causality[0] in 'aeiou' else 'a'} {v.causality}, not "
                                f"{' or '.join(causality)}")
        if v is None:
            near = nearest(name, pool)
            kind = "/".join(causality) if causality else "variable"
            raise ScenarioError(f"{where}: FMU instance {self.name!r} ({self.path.name}) has no {kind} {name!r}"
                                + (f"; did you mean {', '.join(map(repr, near))}?" if near else
                                   f"; valid: {', '.join(pool[:20])}"))
        return v

    def unit_of(self, v: _Var) -> tuple[dict[str, int], float, float] | None:
        """The SI exponents, factor and offset of ``v``'s unit (``value_SI = factor*value + offset``), from
        the modelDescription's UnitDefinitions, else from :data:`railfmu.units.UNITS`; None if unknown."""
        if v.unit is None:
            return None
        bu = self._units.get(v.unit)
        if bu is not None:
            exps = {b: getattr(bu, b) for b in ("kg", "m", "s", "A", "K", "mol", "cd", "rad") if getattr(bu, b)}
            return exps, float(bu.factor), float(bu.offset)
        try:
            factor, exps = UNITS[canonical(v.unit)]
        except ValueError:
            return None
        return dict(exps), factor, 0.0

    def check_value(self, v: _Var, value: Any, where: str, key: str | None = None) -> Any:
        """``value`` converted to the FMI type (and unit) of ``v``; a :class:`ScenarioError` if it does not fit.

        A value written with a unit (a :class:`Quantity`) must have the dimension of the variable's unit
        and is converted to it; a plain number is taken as it is (SI for railfmu's FMUs).
        """
        key = key or v.name
        bad = None
        if isinstance(value, Quantity) and v.type != "Real":
            bad = "a plain number (a unit fits Real variables only)"
        elif v.type == "Real":
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                bad = "a number"
            elif isinstance(value, Quantity):
                return self._convert(v, value, where, key)
            else:
                return float(value)
        elif v.type in ("Integer", "Enumeration"):
            if isinstance(value, str) and v.choices:
                if value in v.choices:
                    return v.choices.index(value)
                near = nearest(value, list(v.choices))
                raise ScenarioError(f"{where}: {key} = {value!r} is not a choice of {v.name} of FMU instance "
                                    f"{self.name!r} ({self.path.name})"
                                    + (f" (did you mean {', '.join(map(repr, near))}?)" if near else "")
                                    + f"; give one of {', '.join(map(repr, v.choices))} or its number 0-"
                                    + f"{len(v.choices) - 1}")
            if isinstance(value, bool) or not isinstance(value, (int, float)) or float(value) != int(value):
                bad = "a whole number" + (f" or a choice name ({', '.join(v.choices)})" if v.choices else "")
            else:
                return int(value)
        elif v.type == "Boolean":
            if not isinstance(value, bool):
                bad = "true or false"
            else:
                return value
        else:
            if not isinstance(value, str):
                bad = "a string"
            else:
                return value
        shown = value.text if isinstance(value, Quantity) else value
        raise ScenarioError(f"{where}: {key} = {shown!r} does not fit the {v.type} variable of FMU instance "
                            f"{self.name!r} ({self.path.name}); give {bad}")

    def _convert(self, v: _Var, q: Quantity, where: str, key: str) -> float:
        info = self.unit_of(v)
        own = f"{v.name} of FMU instance {self.name!r} ({self.path.name})"
        if info is None:
            raise ScenarioError(f"{where}: {key} = {q.text!r} carries a unit, but {own} declares "
                                + (f"the unit {v.unit!r}, which railfmu does not know" if v.unit else "no unit")
                                + "; give a plain number in the variable's own unit")
        exps, factor, offset = info
        given = UNITS[q.unit][1]
        if given != exps:
            raise ScenarioError(f"{where}: {key} = {q.text!r} is in {q.unit} ({_dimension(given)}), but {own} is "
                                f"in {v.unit} ({_dimension(exps)}); give a value in {v.unit} or in another unit "
                                f"of that dimension, or a plain number in SI units")
        return (float(q) - offset) / factor


class _Instance(_Fmu):
    """One FMU instance: its slave, its variables and its log."""

    def __init__(self, name: str, path: Path, workdir: Path | None, md=None, unzip: str | None = None):
        """``unzip``: an extraction of ``path`` to load (from :class:`Unpacked`); else it is unpacked into
        ``workdir``."""
        from fmpy.fmi2 import FMU2Slave

        super().__init__(name, path, md)
        self.unzip = unzip if unzip is not None else _unpack(name, path, Path(workdir) / name)
        try:
            self.slave = FMU2Slave(guid=self.md.guid, unzipDirectory=self.unzip,
                                   modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName=name)
        except Exception as e:  # fmpy raises plain exceptions when the binary is missing or does not load
            raise ScenarioError(f"FMU instance {name!r}: cannot load the binary of {path}: {e}; is it built "
                                f"for this platform?") from None
        self.messages: list[tuple[str, str]] = []
        self._callbacks = None
        self._log_key: int | None = None
        self.instantiated = False

    def instantiate(self) -> None:
        self._log_key, self._callbacks = _LOG_ROUTER.register(self)
        try:
            self.slave.instantiate(callbacks=self._callbacks, loggingOn=True)
        except Exception as e:  # fmpy raises a plain exception when fmi2Instantiate returns NULL
            raise ScenarioError(f"FMU instance {self.name!r} ({self.path.name}) could not be instantiated: {e}"
                                + (f"; the FMU said: {self.log_text()}" if self.messages else "")) from None
        self.instantiated = True

    def set(self, v: _Var, value: Any) -> None:
        if v.type == "Real":
            self.slave.setReal([v.vr], [float(value)])
        elif v.type in ("Integer", "Enumeration"):
            self.slave.setInteger([v.vr], [int(value)])
        elif v.type == "Boolean":
            self.slave.setBoolean([v.vr], [bool(value)])
        else:
            self.slave.setString([v.vr], [str(value)])   # fmpy encodes to UTF-8 itself

    def log_text(self, last: int = 5) -> str:
        msgs: list[str] = []
        for s, m in self.messages:
            line = f"[{s}] {m}"
            if s != "OK" and line not in msgs:
                msgs.append(line)
        return "; ".join(msgs[-last:])

    def close(self) -> None:
        if self.instantiated:
            try:
                self.slave.terminate()
            except Exception:
                pass
            try:
                self.slave.freeInstance()
            except Exception:
                pass
            self.instantiated = False
        if self._log_key is not None:
            _LOG_ROUTER.unregister(self._log_key)
            self._log_key = None


def _unpack(name: str, path: Path, dest: Path) -> str:
    """Unpack FMU ``path`` of instance ``name`` into ``dest``; the folder.

    A railfmu FMU whose slave module this process has imported already (an earlier run, an earlier instance)
    is unpacked without its bytecode (``__pycache__``), which only its first import uses: about 60 files
    fewer to write and remove per FMU."""
    from fmpy import extract
    include = None
    if _slave_module_loaded(path):
        include = lambda n: "/__pycache__/" not in n    # noqa: E731
    try:
        try:
            return extract(str(path), unzipdir=str(dest), include=include)
        except TypeError:        # an fmpy without the include filter: the whole archive
            if include is None:
                raise
            return extract(str(path), unzipdir=str(dest))
    except Exception as e:  # fmpy raises plain exceptions for broken archives
        raise ScenarioError(f"FMU instance {name!r}: cannot unpack {path}: {e}") from None


def _slave_module_loaded(path: Path) -> bool:
    """Whether ``path`` is a railfmu FMU whose slave module (named in ``resources/railfmu_native.json``,
    one name per build) is imported in this process."""
    import json
    import sys
    import zipfile
    try:
        with zipfile.ZipFile(path) as z:
            module = json.loads(z.read("resources/railfmu_native.json")).get("module")
    except Exception:  # noqa: BLE001 - not a railfmu FMU, or unreadable: unpacked whole (and judged there)
        return False
    return isinstance(module, str) and module in sys.modules


class Unpacked:
    """FMUs read and unpacked once for the many runs of one process (a sweep's worker, a sweep run in-process).

    The first run that uses an FMU file for an instance name parses its modelDescription and unpacks it, under
    one temporary folder; a later run with the same file (same path, size and modification time: a rebuilt
    file is read afresh) and instance name takes both from here. Every run still loads the binary and makes
    FMU instances of its own, so its result is the one it has alone. :meth:`close` removes the folder.
    """

    def __init__(self) -> None:
        self._dir: Path | None = None
        self._described: dict[tuple, _Fmu] = {}
        self._unzipped: dict[tuple, str] = {}

    def described(self, name: str, path: Path) -> _Fmu:
        """FMU ``path`` of instance ``name`` as its modelDescription describes it."""
        try:
            key = (_file_key(path), name)
        except OSError:      # not there: read as without this cache, which says why
            return _Fmu(name, path)
        if key not in self._described:
            self._described[key] = _Fmu(name, path)
        return self._described[key]

    def unzipped(self, name: str, path: Path) -> str:
        """The folder FMU ``path`` of instance ``name`` is unpacked in."""
        key = (_file_key(path), name)
        if key not in self._unzipped:
            if self._dir is None:
                self._dir = own_temp_dir("work")
            self._unzipped[key] = _unpack(name, path, self._dir / f"{len(self._unzipped)}_{name}")
        return self._unzipped[key]

    def close(self) -> None:
        self._described.clear()
        self._unzipped.clear()
        if self._dir is not None:
            shutil.rmtree(self._dir, ignore_errors=True)
            self._dir = None


class _LogRouter:
    """Delivers each FMU message to the instance that sent it.

    fmpy's native logger proxy (which formats printf-style messages) keeps one Python logger per process,
    the one registered last. So every instance registers the same logger, and gives the FMU a key of its
    own as ``componentEnvironment``, which the FMU hands back with each message.
    """

    def __init__(self) -> None:
        self._sinks: dict[int, _Instance] = {}
        self._next = 1
        self._cfunc = None
        self._proxied = False    # True once fmpy's proxy formats the messages (printf-style, "%%" -> "%")

    def _log(self, env, instance, status, category, message) -> None:
        inst = self._sinks.get(env or 0)
        if inst is None:   # an FMU that does not hand the environment back: fall back on the instance name
            name = instance.decode("utf-8", "replace") if instance else ""
            inst = next((i for i in reversed(list(self._sinks.values())) if i.name == name), None)
        if inst is not None:
            text = message.decode("utf-8", "replace") if message else ""
            if not self._proxied:   # the raw format string: undo the FMUs' doubling of "%"
                text = text.replace("%%", "%")
            inst.messages.append((FMU_STATUS[status] if 0 <= status < len(FMU_STATUS) else str(status), text))

    def register(self, inst: _Instance):
        from fmpy import calloc, free
        from fmpy.fmi2 import (fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE, fmi2CallbackFunctions,
                               fmi2CallbackLoggerTYPE)
        if self._cfunc is None:
            self._cfunc = fmi2CallbackLoggerTYPE(self._log)
            self._alloc = fmi2CallbackAllocateMemoryTYPE(calloc)
            self._free = fmi2CallbackFreeMemoryTYPE(free)
        key, self._next = self._next, self._next + 1
        self._sinks[key] = inst
        cb = fmi2CallbackFunctions()
        cb.logger = self._cfunc
        cb.allocateMemory = self._alloc
        cb.freeMemory = self._free
        cb.componentEnvironment = ctypes.c_void_p(key)
        try:
            from fmpy.logging import addLoggerProxy
            addLoggerProxy(ctypes.byref(cb))
            self._proxied = True
        except Exception:  # the proxy only formats printf-style messages; plain ones still arrive
            self._proxied = False
        return key, cb

    def unregister(self, key: int) -> None:
        self._sinks.pop(key, None)


#: The one router of this process (fmpy's proxy is one per process too).
_LOG_ROUTER = _LogRouter()


@dataclass
class RunResult:
    """Time histories of a co-simulation (SI), plus how it ended.

    ``status`` is ``"ok"`` or ``"failed"``; after a failure ``t`` and ``signals``
    hold everything up to the last good communication point, ``failed_at`` the
    time of the failed step and ``message`` the reason with the FMU's log.
    """

    scenario: str
    t: np.ndarray
    signals: dict[str, np.ndarray]
    units: dict[str, str]
    status: str = "ok"
    message: str = ""
    failed_at: float | None = None
    settings: dict = field(default_factory=dict)

    def __getitem__(self, name: str) -> np.ndarray:
        if name == "time":
            return self.t
        try:
            return self.signals[name]
        except KeyError:
            near = nearest(name, self.signals)
            raise KeyError(f"no recorded signal {name!r}" + (f"; did you mean {', '.join(near)}?" if near else ""))


def dependency_order(instances: list[str], edges: list[tuple[str, str]]) -> list[str]:
    """The instances in an order where every FMU comes after those that feed it (a topological sort)."""
    ts = graphlib.TopologicalSorter({i: set() for i in instances})
    for a, b in edges:
        if a != b:
            ts.add(b, a)
    try:
        return list(ts.static_order())
    except graphlib.CycleError as e:
        loop = list(dict.fromkeys(e.args[1]))
        raise ScenarioError(f"the connections form a loop through {', '.join(sorted(loop))}: Gauss-Seidel needs "
                            f"a stepping order; give it as scenario.order = [...] (an FMU whose outputs come "
                            f"from its states alone, such as a car body, first) or set "
                            f"scenario.algorithm = \"jacobi\"") from None


@dataclass
class Binding:
    """A scenario checked against its FMUs: what is set, what is connected, in which order, what is recorded."""
    params: dict[str, dict[_Var, Any]]
    const_inputs: dict[str, dict[_Var, Any]]
    links: list[tuple[str, _Var, str, _Var]]     # (source instance, output, destination instance, input)
    dependency_order: list[str] | None            # None: the connections form a loop (Jacobi only)
    order: list[str]                              # stepping order
    rec: list[tuple[str, _Var, str]]              # (instance, variable, "instance.variable")


def bind(sc: Scenario, fmus: Mapping[str, _Fmu], overrides: Mapping[str, Any] | None = None) -> Binding:
    """Check ``sc`` (and ``overrides``) against the FMUs' variables; no binary is needed."""
    w = sc.where()
    overrides = dict(overrides or {})
    params: dict[str, dict[_Var, Any]] = {n: {} for n in fmus}
    const_inputs: dict[str, dict[_Var, Any]] = {n: {} for n in fmus}
    for f in sc.fmus:
        for k, v in f.parameters.items():
            where = f"{w}: fmus.{f.instance}.parameters"
            var = fmus[f.instance].var(k, where, ("parameter",))
            params[f.instance][var] = fmus[f.instance].check_value(var, v, where)
    connected = {c.dst for c in sc.connections}
    for a in sc.sweep:
        for q in a.targets:
            inst, name = q.split(".", 1)
            where = f"{w}: sweep.axis {a.name!r}"
            if q in connected:
                raise ScenarioError(f"{where}: target {q} is connected to an output, so the axis value would be "
                                    f"overwritten at every step; sweep the source of the connection instead")
            var = fmus[inst].var(name, f"{where} -> {q}", ("input", "parameter"))
            for x in a.values + (a.reduced or ()):
                fmus[inst].check_value(var, x, where, q)
    for q, v in list(sc.inputs.items()) + list(overrides.items()):
        inst, name = q.split(".", 1)
        where = f"{w}: [inputs]" if q in sc.inputs and q not in overrides else f"{w}: override"
        if inst not in fmus:
            raise ScenarioError(f"{w}: unknown FMU instance {inst!r} in {q!r}; instances: {', '.join(fmus)}")
        if q in connected:
            raise ScenarioError(f"{w}: {q} is connected to an output, so a value given for it would be "
                                f"overwritten at every step; set or sweep the source of the connection instead")
        var = fmus[inst].var(name, f"{w}: {q}", ("input", "parameter"))
        value = fmus[inst].check_value(var, v, where, q)
        if var.causality == "input":
            const_inputs[inst][var] = value
        else:
            params[inst][var] = value
    _check_combined_limits(sc, fmus, params)
    links: list[tuple[str, _Var, str, _Var]] = []
    for c in sc.connections:
        si, sn = c.src.split(".", 1)
        di, dn = c.dst.split(".", 1)
        sv = fmus[si].var(sn, f"{w}: connection from", ("output",))
        dv = fmus[di].var(dn, f"{w}: connection to", ("input",))
        su, du = _unit(sv.unit), _unit(dv.unit)
        if su != du:
            how = "the same dimension but a different scale" if _same_dimension(su, du) else "different dimensions"
            raise ScenarioError(f"{w}: connection {c.src} [{su}] -> {c.dst} [{du}]: the units differ ({how}); "
                                f"connect variables of the same unit")
        if sv.type != "Real" or dv.type != "Real":
            raise ScenarioError(f"{w}: connection {c.src} -> {c.dst}: only Real variables can be connected")
        links.append((si, sv, di, dv))

    names = list(fmus)
    try:
        dep: list[str] | None = dependency_order(names, [(c.src_instance, c.dst_instance) for c in sc.connections])
    except ScenarioError as e:
        if sc.algorithm == "gauss-seidel" and sc.order is None:
            raise ScenarioError(f"{sc.where()}: {e}") from None
        dep = None   # a loop: Jacobi needs no order, Gauss-Seidel takes the scenario's
    if sc.order is not None:
        dep = list(sc.order)

    rec = _recorded(sc, fmus)
    for m in sc.metrics:      # a threshold with a unit is in the unit of the metric's signal
        if isinstance(m.threshold, Quantity):
            inst, name = m.signal.split(".", 1)
            fmus[inst].check_value(fmus[inst].var(name, w), m.threshold, f"{w}: metrics.{m.name}",
                                   f"threshold (for {m.signal})")
    return Binding(params, const_inputs, links, dep, dep if sc.algorithm == "gauss-seidel" else names, rec)


def _recorded(sc: Scenario, fmus: Mapping[str, _Fmu]) -> list[tuple[str, _Var, str]]:
    """The recorded signals: ``[record]`` (default every output), plus each metric's and the headline's."""
    w = sc.where()
    names = list(fmus)
    rec: list[tuple[str, _Var, str]] = []
    if sc.signals is None:
        rec = [(n, v, f"{n}.{v.name}") for n in names for v in fmus[n].vars.values() if v.causality == "output"]
    else:
        for q in sc.signals:
            inst, name = q.split(".", 1)
            rec.append((inst, fmus[inst].var(name, f"{w}: record.signals"), q))
    extra = [(m.signal, f"{w}: metrics.{m.name}.signal") for m in sc.metrics]
    if sc.headline:
        inst = sc.headline.split(".", 1)[0] if "." in sc.headline else ""
        if inst not in fmus:
            raise ScenarioError(f"{w}: scenario.headline = {sc.headline!r} must be 'instance.variable' of one of "
                                f"the instances {', '.join(fmus)}")
        extra.append((sc.headline, f"{w}: scenario.headline"))
    for q, where in extra:
        inst, name = q.split(".", 1)
        v = fmus[inst].var(name, where)
        if q not in {r[2] for r in rec}:
            rec.append((inst, v, q))
    for inst, v, q in rec:
        if v.type not in ("Real", "Integer", "Enumeration", "Boolean"):
            raise ScenarioError(f"{w}: {q} is a {v.type} variable; only numbers can be recorded")
    return rec


def _quotient_limits() -> tuple[tuple[str, str, float, str, str], ...]:
    """Limits on a quotient of two parameters of one FMU, ``(a, b, most a/b, what a/b counts, unless)``: the
    FMUs check them at initialisation; the runner checks them before any FMU is loaded (``unless``: a
    parameter that, when set, makes the limit moot)."""
    from ..parameters.earthquake import MAX_SYNTHETIC_SAMPLES
    from ..track.synthesis import MAX_GRID_POINTS
    return (("duration", "dt_gen", MAX_SYNTHETIC_SAMPLES, "samples of the synthetic record", "record_file"),
            ("L_track", "ds", MAX_GRID_POINTS, "points of the synthesised track grid", "irregularity_file"))


def _check_combined_limits(sc: Scenario, fmus: Mapping[str, _Fmu], params: dict[str, dict[_Var, Any]]) -> None:
    """Limits that involve a scenario setting and an FMU parameter together, or two FMU parameters."""
    def value(n: str, name: str) -> tuple[Any, str, str]:
        v = fmus[n].vars.get(name)
        if v is None or v.causality != "parameter":
            return None, "", ""
        unit = "" if _unit(v.unit) == "1" else f" {_unit(v.unit)}"
        if v in params[n]:
            return params[n][v], f"fmus.{n}.parameters.{name}", unit
        return v.start, f"{n}.{name} (the FMU's default)", unit

    for n in fmus:
        for a, b, most, what, unless in _quotient_limits():
            (xa, wa, ua), (xb, wb, ub), (xu, _, _) = value(n, a), value(n, b), value(n, unless)
            if xa is None or xb is None or xu:
                continue
            xa, xb = float(xa), float(xb)
            if xb > 0 and xa / xb > most:
                raise ScenarioError(f"{sc.where()}: {wa} = {xa!r}{ua} with {wb} = {xb!r}{ub} makes {xa / xb:.3g} "
                                    f"{what} (at most {most:g}); give {b} >= {xa / most:.3g}{ub} or a smaller {a}")
    for n, f in fmus.items():
        v = f.vars.get("solver_step")
        if v is None or v.causality != "parameter" or v.type != "Real":
            continue
        h_int = params[n].get(v, float(v.start) if v.start is not None else None)
        if h_int is None or not h_int > 0:
            continue
        per_step = sc.step / h_int
        if per_step > MAX_SUBSTEPS:
            given = f"fmus.{n}.parameters.solver_step" if v in params[n] else f"{n}.solver_step (the FMU's default)"
            raise ScenarioError(f"{sc.where()}: {given} = {h_int!r} s with scenario.step = {sc.step!r} s means "
                                f"{per_step:.3g} internal steps per communication step (at most {MAX_SUBSTEPS:g}); "
                                f"give solver_step >= {sc.step / MAX_SUBSTEPS:.3g} s or a shorter scenario.step")


#: Most communication steps of a run: at a few tens of microseconds each at the very least, 1e8 steps are
#: more than an hour of stepping.
MAX_STEPS = 100_000_000
#: Most memory the recorded rows of one run may take [bytes], and the share of the memory available now
#: that they may take at most.
MAX_RECORD_BYTES = 8 * 2 ** 30
RECORD_MEMORY_SHARE = 0.5


def available_memory() -> int | None:
    """The memory available to new allocations now [bytes] (Linux ``MemAvailable``; else None)."""
    try:
        with open("/proc/meminfo") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    return None


def check_budget(sc: Scenario, b: Binding, runs_at_once: int = 1) -> None:
    """Refuse a run whose communication steps or recorded rows exceed their limits (:data:`MAX_STEPS`; the
    rows' memory against :data:`MAX_RECORD_BYTES` and :data:`RECORD_MEMORY_SHARE` of the memory available,
    shared by ``runs_at_once`` runs), before any FMU is loaded."""
    w, n = sc.where(), sc.n_steps
    if n > MAX_STEPS:
        raise ScenarioError(f"{w}: (stop - start)/step = {sc.stop - sc.start:g} s / {sc.step:g} s = {n:.3g} "
                            f"communication steps (at most {MAX_STEPS:g}); give a longer scenario.step or a "
                            f"shorter run")
    cols = len(b.rec)
    need = 8.0 * (n + 1) * max(cols, 1)
    avail = available_memory()
    limit = MAX_RECORD_BYTES if avail is None else min(MAX_RECORD_BYTES, RECORD_MEMORY_SHARE * avail)
    limit /= max(runs_at_once, 1)
    if need > limit:
        how = (f"{RECORD_MEMORY_SHARE:g} of the {avail / 2 ** 30:.3g} GiB available"
               + (f", shared by {runs_at_once} runs at once" if runs_at_once > 1 else "")
               + f", at most {MAX_RECORD_BYTES / 2 ** 30:g} GiB") if avail is not None else "the stated maximum"
        raise ScenarioError(f"{w}: {n + 1:.4g} recorded rows x {cols} signals x 8 bytes = {need / 2 ** 30:.3g} GiB "
                            f"of results, more than the {limit / 2 ** 30:.3g} GiB a run may take ({how}); give a "
                            f"longer scenario.step, a shorter run or fewer [record] signals")


def check_scenario(sc: Scenario, fmu_dir: Path | None = None, overrides: Mapping[str, Any] | None = None,
                   log: Callable[[str], None] | None = None, runs_at_once: int | None = 1) -> Binding:
    """:func:`bind` from the modelDescriptions alone (nothing is loaded into this process), then
    :func:`check_budget` (``runs_at_once``: how many runs share the memory; None: no budget, for an export)."""
    b = bind(sc, {f.instance: _Fmu(f.instance, locate_fmu(f.fmu, fmu_dir, log=log)) for f in sc.fmus}, overrides)
    if runs_at_once is not None:
        check_budget(sc, b, runs_at_once)
    return b


@dataclass
class _Plan:
    """Which values move at each step: one getReal per FMU serves both the couplings and the recording."""
    reals: dict[str, list[int]]                                  # Real value references read from each FMU
    pos: dict[str, dict[int, int]]                               # their positions in the read
    feeds: dict[str, tuple[list[int], list[tuple[str, int]]]]    # connected inputs: (vrs, [(source, position)])
    by_inst: dict[str, dict[str, list[tuple[int, str]]]]         # recorded, per instance and type
    keys: list[str]                                              # recorded signal names, in column order


def plan(b: Binding) -> _Plan:
    names = list(b.params)
    by_inst: dict[str, dict[str, list[tuple[int, str]]]] = {}
    for inst, v, q in b.rec:
        g = by_inst.setdefault(inst, {"Real": [], "Integer": [], "Boolean": []})
        g["Integer" if v.type == "Enumeration" else v.type if v.type in g else "Real"].append((v.vr, q))
    reals: dict[str, list[int]] = {n: [] for n in names}
    for si, sv, di, dv in b.links:
        if sv.vr not in reals[si]:
            reals[si].append(sv.vr)
    for n, g in by_inst.items():
        for vr, _ in g["Real"]:
            if vr not in reals[n]:
                reals[n].append(vr)
    pos = {n: {vr: i for i, vr in enumerate(vrs)} for n, vrs in reals.items()}
    feeds: dict[str, tuple[list[int], list[tuple[str, int]]]] = {n: ([], []) for n in names}
    for si, sv, di, dv in b.links:
        feeds[di][0].append(dv.vr)
        feeds[di][1].append((si, pos[si][sv.vr]))
    keys = [q for g in by_inst.values() for kind in ("Real", "Integer", "Boolean") for _, q in g[kind]]
    return _Plan(reals, pos, feeds, by_inst, keys)


def initialise(sc: Scenario, insts: Mapping[str, _Instance], b: Binding) -> None:
    """Instantiate and initialise in dependency order: each FMU gets its upstream outputs as initial inputs."""
    from fmpy.fmi1 import FMICallException

    init_order = b.dependency_order or list(insts)
    starts = {f.instance: f.initial_state for f in sc.fmus}
    # quasi-static instances that feed each other (a car body on its bogies) are solved together
    qs = {n for n in init_order if starts.get(n) == "quasi_static"}
    group = sorted({x for si, _, di, _ in b.links if si in qs and di in qs and si != di for x in (si, di)},
                   key=init_order.index)
    solved: dict[str, dict[str, float]] = {}
    for k, n in enumerate(init_order):
        inst = insts[n]
        try:
            inst.instantiate()
            inst.slave.setupExperiment(startTime=sc.start, stopTime=sc.stop)
            inst.slave.enterInitializationMode()
            for v, val in b.params[n].items():
                inst.set(v, val)
            for v, val in b.const_inputs[n].items():
                inst.set(v, val)
            for si, sv, di, dv in b.links:
                if di == n and si in init_order[:k]:
                    inst.set(dv, insts[si].slave.getReal([sv.vr])[0])
            if n in group:
                if not solved:
                    solved = _coupled_quasi_static_start(sc, group, b, insts, init_order[:k])
                _set_start(sc, n, inst, solved[n])
            elif starts.get(n) == "quasi_static":
                _quasi_static_start(sc, n, inst, b, insts, init_order[:k])
            inst.slave.exitInitializationMode()
        except FMICallException as e:
            raise ScenarioError(f"{sc.where()}: FMU instance {n!r} refused initialisation "
                                f"({_status(e.status)}): {inst.log_text() or 'no message'}") from None


def _quasi_static_start(sc: Scenario, n: str, inst: _Instance, b: Binding, insts: Mapping[str, _Instance],
                        upstream: list[str]) -> None:
    """Set instance ``n``'s initial-state parameters to its quasi-static state at the inputs it has now."""
    from .initial import quasi_static_state
    x0 = quasi_static_state(inst.md.modelName, {v.name: val for v, val in b.params[n].items()},
                            _start_inputs(n, b, insts, upstream), f"{sc.where()}: fmus.{n}")
    _set_start(sc, n, inst, x0)


def _start_inputs(n: str, b: Binding, insts: Mapping[str, _Instance], upstream: list[str]) -> dict[str, float]:
    """Instance ``n``'s input values at the start: its constant inputs and the outputs of the ``upstream``
    instances (initialised before it) that feed it."""
    inputs = {v.name: float(val) for v, val in b.const_inputs[n].items()}
    for si, sv, di, dv in b.links:
        if di == n and si in upstream:
            inputs[dv.name] = insts[si].slave.getReal([sv.vr])[0]
    return inputs


def _set_start(sc: Scenario, n: str, inst: _Instance, x0: Mapping[str, float]) -> None:
    for name, val in x0.items():
        inst.set(inst.var(name, f"{sc.where()}: fmus.{n} (quasi-static start)", ("parameter",)), val)


def _coupled_quasi_static_start(sc: Scenario, group: list[str], b: Binding, insts: Mapping[str, _Instance],
                                upstream: list[str]) -> dict[str, dict[str, float]]:
    """The quasi-static start of the instances of ``group`` (which feed each other), solved together before
    the first of them leaves initialisation; every other FMU that feeds them must be initialised before."""
    from .initial import coupled_quasi_static
    late = sorted({si for si, _, di, _ in b.links if di in group and si not in group and si not in upstream})
    if late:
        raise ScenarioError(f"{sc.where()}: the quasi-static start of {', '.join(group)} needs the outputs of "
                            f"{', '.join(late)} first; put {'it' if len(late) == 1 else 'them'} before "
                            f"{group[0]} in scenario.order")
    # upstream holds no member: the members are solved before the first of them leaves initialisation
    members = {n: (insts[n].md.modelName, {v.name: val for v, val in b.params[n].items()},
                   _start_inputs(n, b, insts, upstream)) for n in group}
    links = [(si, sv.name, di, dv.name) for si, sv, di, dv in b.links if si in group and di in group]
    return coupled_quasi_static(members, links, f"{sc.where()}: fmus")


def _status(st: Any) -> str:
    return FMU_STATUS[st] if isinstance(st, int) and 0 <= st < len(FMU_STATUS) else str(st)


class _Calls:
    """The per-step FMI calls of one instance (fmi2GetReal of its read values, fmi2SetReal of its connected
    inputs, fmi2DoStep) straight through ctypes with their arrays made once: fmpy's ``FMU2Slave.getReal`` and
    ``setReal`` build two ctypes arrays and a list at every call, which costs as much as the FMU's own answer.
    The same C functions are called; a status above fmi2Warning raises fmpy's ``FMICallException``, as fmpy does.
    """

    __slots__ = ("_c", "_get", "_set", "_step", "_gvr", "_gval", "_gval_p", "_ng", "_svr", "_sval", "_sval_p", "_ns")

    def __init__(self, slave, reads: list[int], writes: list[int]):
        u32, dbl, size = ctypes.c_uint, ctypes.c_double, ctypes.c_size_t
        dll = slave.dll
        self._c = slave.component
        self._get, self._set, self._step = dll["fmi2GetReal"], dll["fmi2SetReal"], dll["fmi2DoStep"]
        self._get.argtypes = self._set.argtypes = [ctypes.c_void_p, ctypes.POINTER(u32), size, ctypes.POINTER(dbl)]
        self._step.argtypes = [ctypes.c_void_p, dbl, dbl, ctypes.c_int]
        for f in (self._get, self._set, self._step):
            f.restype = ctypes.c_int
        self._ng, self._ns = len(reads), len(writes)
        self._gvr, self._gval = (u32 * self._ng)(*reads), np.zeros(self._ng)
        self._svr, self._sval = (u32 * self._ns)(*writes), np.zeros(self._ns)
        self._gval_p = self._gval.ctypes.data_as(ctypes.POINTER(dbl))
        self._sval_p = self._sval.ctypes.data_as(ctypes.POINTER(dbl))

    @staticmethod
    def _check(fn: str, status: int) -> None:
        if status > 1:
            from fmpy.fmi1 import FMICallException
            raise FMICallException(function=fn, status=status)

    def get(self) -> np.ndarray:
        """The values of ``reads`` (an array that the next ``get`` overwrites)."""
        self._check("fmi2GetReal", self._get(self._c, self._gvr, self._ng, self._gval_p))
        return self._gval

    def set(self, values) -> None:
        """Set ``writes`` to ``values``."""
        self._sval[:] = values
        self._check("fmi2SetReal", self._set(self._c, self._svr, self._ns, self._sval_p))

    def step(self, t: float, h: float) -> None:
        self._check("fmi2DoStep", self._step(self._c, t, h, 1))


def _stopped(sc: Scenario, t: float, end: dict, keep_on_stop: bool) -> None:
    """A stop request at ``t`` [s]: :class:`Interrupted`, or with ``keep_on_stop`` the run's end as stopped there."""
    if not keep_on_stop:
        raise Interrupted(f"{sc.where()}: stopped at t = {t:.6g} s on request")
    end.update(status="stopped", failed_at=t,
               message=f"{sc.where()}: stopped at t = {t:.6g} s on request; results are kept up to t = {t:.6g} s")


def _failed(end: dict, inst: str, status: int, t: float, h: float, insts) -> None:
    """The run's end as failed: instance ``inst`` answered ``status`` in the step from ``t`` [s]."""
    end.update(status="failed", failed_at=t,
               message=f"FMU instance {inst!r} returned {_status(status)} in the step from t = {t:.6g} s "
                       f"to {t + h:.6g} s: {insts[inst].log_text() or 'no message'}; results are kept up to "
                       f"t = {t:.6g} s")


class _LoopInst(ctypes.Structure):
    """One instance for the C stepping loop (``rf_inst`` of railfmu/fmu/native/runner_loop.c)."""
    _p, _n = ctypes.c_void_p, ctypes.c_size_t
    _fields_ = [("c", _p), ("step", _p), ("get", _p), ("set", _p), ("gvr", _p), ("ng", _n), ("gval", _p),
                ("svr", _p), ("ns", _n), ("sval", _p), ("fsrc", _p), ("fpos", _p), ("prev", _p),
                ("nrec", _n), ("rpos", _p), ("rcol", _p)]


_LOOP: list = []     # [the loaded C stepping loop or None], filled on first use
_LOOP_SWITCH = "RAILFMU_RUNNER_LOOP"      # "python": every run steps in the Python loop


def _c_loop():
    """``rf_steps`` of the C stepping loop (compiled once per machine and source), or None where it cannot be
    had (no compiler, another platform) or ``RAILFMU_RUNNER_LOOP=python``: the Python loop then runs."""
    if os.environ.get(_LOOP_SWITCH, "").strip().lower() == "python":
        return None
    if not _LOOP:
        fn = None
        try:
            from ..fmu.binaries import SOURCE, host_library_name, host_program
            lib = ctypes.CDLL(str(host_program(SOURCE.parent / "runner_loop.c", "runner-loop",
                                               host_library_name("railfmu_runner_loop"), shared=True)))
            fn = lib.rf_steps
            L = ctypes.c_long
            fn.argtypes = [ctypes.POINTER(_LoopInst), L, ctypes.c_void_p, ctypes.c_int, ctypes.c_int,
                           ctypes.c_double, ctypes.c_double, L, L, ctypes.c_void_p, L, ctypes.c_void_p]
            fn.restype = L
        except Exception:  # noqa: BLE001 - no C loop here: the Python loop does the same
            fn = None
        _LOOP.append(fn)
    return _LOOP[0]


def step(sc: Scenario, insts: Mapping[str, _Instance], b: Binding, p: _Plan,
         progress: Callable[[int, int], None] | None = None,
         should_stop: Callable[[], bool] | None = None, keep_on_stop: bool = False) -> tuple[np.ndarray, dict]:
    """Advance the initialised FMUs to the stop time; the recorded rows and how the run ended.

    When ``should_stop()`` turns true: with ``keep_on_stop`` the run ends with status ``"stopped"`` and
    its rows so far, otherwise :class:`Interrupted` is raised.
    """
    from fmpy.fmi1 import FMICallException

    names = list(insts)
    cache: dict[str, np.ndarray] = {n: np.zeros(0) for n in names}     # each FMU's values read at the last fetch
    calls = {n: _Calls(insts[n].slave, p.reals[n], p.feeds[n][0]) for n in names}
    # connected inputs: per FMU, per source FMU the positions in the source's read and in the inputs
    sources: dict[str, list[tuple[str, np.ndarray, np.ndarray]]] = {}
    for n in names:
        srcs = [src for src, _ in p.feeds[n][1]]
        sources[n] = [(src, np.array([i for s_, i in p.feeds[n][1] if s_ == src], dtype=np.intp),
                       np.array([j for j, s_ in enumerate(srcs) if s_ == src], dtype=np.intp))
                      for src in dict.fromkeys(srcs)]
    # recorded columns: per FMU its Real values (positions in its read), then its Integers and Booleans
    columns: list[tuple[str, int, np.ndarray, list[int], list[int]]] = []
    col = 0
    for n, g in p.by_inst.items():
        columns.append((n, col, np.array([p.pos[n][vr] for vr, _ in g["Real"]], dtype=np.intp),
                        [vr for vr, _ in g["Integer"]], [vr for vr, _ in g["Boolean"]]))
        col += len(g["Real"]) + len(g["Integer"]) + len(g["Boolean"])

    def fetch(n: str) -> None:
        if p.reals[n]:
            cache[n] = calls[n].get()

    def inputs_now(n: str) -> np.ndarray:
        u = np.empty(len(p.feeds[n][1]))
        for src, at_src, at_u in sources[n]:
            u[at_u] = cache[src][at_src]
        return u

    def record(row: np.ndarray) -> None:
        for n, c0, at, ints, bools in columns:
            c1 = c0 + len(at)
            if len(at):
                np.take(cache[n], at, out=row[c0:c1], mode="clip")
            s_ = insts[n].slave
            if ints:
                row[c1:c1 + len(ints)] = [float(x) for x in s_.getInteger(ints)]
            if bools:
                row[c1 + len(ints):c1 + len(ints) + len(bools)] = [float(bool(x)) for x in s_.getBoolean(bools)]

    # initial coupling values
    for n in names:
        fetch(n)
    for n in names:
        if p.feeds[n][0]:
            calls[n].set(inputs_now(n))
    prev = {n: inputs_now(n) for n in names}

    t0, h, N = sc.start, sc.step, sc.n_steps
    data = np.full((N + 1, len(p.keys)), np.nan)
    record(data[0])
    end = {"status": "ok", "message": "", "failed_at": None, "done": 0}
    every = max(1, N // 100)
    cur = b.order[0]
    loop = _c_loop() if not any(ints or bools for _, _, _, ints, bools in columns) else None
    if loop is not None:
        _step_in_c(loop, sc, insts, b, p, calls, prev, columns, data, end, every, progress, should_stop,
                   keep_on_stop)
        return data[:end["done"] + 1], end
    for k in range(N):
        if should_stop is not None and should_stop():
            _stopped(sc, t0 + k * h, end, keep_on_stop)
            break
        t = t0 + k * h
        try:
            if sc.algorithm == "jacobi":
                for n in names:
                    if p.feeds[n][0]:
                        u = inputs_now(n)
                        if sc.extrapolate and k > 0:
                            u_new = u + 0.5 * (u - prev[n])
                            prev[n] = u
                            u = u_new
                        calls[n].set(u)
                for n in names:
                    cur = n
                    calls[n].step(t, h)
                for n in names:
                    fetch(n)
            else:
                for n in b.order:
                    cur = n
                    if p.feeds[n][0]:
                        u = inputs_now(n)
                        if sc.extrapolate:
                            u_mid = 0.5 * (u + prev[n])
                            prev[n] = u
                            u = u_mid
                        calls[n].set(u)
                    calls[n].step(t, h)
                    fetch(n)
        except FMICallException as e:
            _failed(end, cur, e.status, t, h, insts)
            break
        record(data[k + 1])
        end["done"] = k + 1
        if progress and (end["done"] % every == 0 or end["done"] == N):
            progress(end["done"], N)
    return data[:end["done"] + 1], end


def _step_in_c(loop, sc: Scenario, insts, b: Binding, p: _Plan, calls: dict, prev: dict, columns: list,
               data: np.ndarray, end: dict, every: int, progress, should_stop, keep_on_stop: bool) -> None:
    """:func:`step`'s loop by the C stepping loop (railfmu/fmu/native/runner_loop.c): the same calls, order and
    arithmetic, ``every`` steps per call; progress, stop requests and the failure message as in :func:`step`."""
    names = list(insts)
    L = np.dtype(ctypes.c_long)
    keep: list = []      # the arrays the table points into, alive for the whole loop

    def ptr(a: np.ndarray) -> int:
        keep.append(a)
        return a.ctypes.data

    table = (_LoopInst * len(names))()
    recorded = {col[0]: col for col in columns}
    for i, n in enumerate(names):
        c, dll = calls[n], insts[n].slave.dll
        srcs = p.feeds[n][1]
        rec = recorded.get(n)
        at = rec[2] if rec is not None else np.zeros(0, dtype=np.intp)
        addr = lambda f: ctypes.cast(dll[f], ctypes.c_void_p).value  # noqa: E731
        table[i] = _LoopInst(
            c=c._c, step=addr("fmi2DoStep"), get=addr("fmi2GetReal"), set=addr("fmi2SetReal"),
            gvr=ctypes.cast(c._gvr, ctypes.c_void_p).value, ng=c._ng, gval=ptr(c._gval),
            svr=ctypes.cast(c._svr, ctypes.c_void_p).value, ns=c._ns, sval=ptr(c._sval),
            fsrc=ptr(np.array([names.index(src) for src, _ in srcs] or [0], dtype=L)),
            fpos=ptr(np.array([j for _, j in srcs] or [0], dtype=L)),
            prev=ptr(np.array(prev[n] if len(srcs) else [0.0], dtype=float)),
            nrec=len(at), rpos=ptr(np.array(list(at) or [0], dtype=L)),
            rcol=ptr(np.array([rec[1] + j for j in range(len(at))] or [0], dtype=L)))
    order = np.array([names.index(n) for n in b.order], dtype=L)
    bad = np.zeros(3, dtype=L)
    t0, h, N = sc.start, sc.step, sc.n_steps
    k = 0
    while k < N:
        if should_stop is not None and should_stop():
            _stopped(sc, t0 + k * h, end, keep_on_stop)
            return
        k1 = min(N, (k // every + 1) * every)
        done = loop(table, len(names), order.ctypes.data, int(sc.algorithm == "jacobi"), int(bool(sc.extrapolate)),
                    t0, h, k, k1, data.ctypes.data, data.shape[1], bad.ctypes.data)
        k += done
        end["done"] = k
        if k < k1:
            _failed(end, names[int(bad[0])], int(bad[2]), t0 + k * h, h, insts)
            return
        if progress and (k % every == 0 or k == N):
            progress(k, N)


def run_scenario(sc: Scenario, *, overrides: Mapping[str, Any] | None = None, fmu_dir: Path | None = None,
                 progress: Callable[[int, int], None] | None = None,
                 log: Callable[[str], None] | None = None,
                 should_stop: Callable[[], bool] | None = None, keep_on_stop: bool = False,
                 unpacked: Unpacked | None = None) -> RunResult:
    """Run a scenario through its FMUs.

    Parameters
    ----------
    sc : Scenario
    overrides : mapping, optional
        ``{"instance.variable": value}`` (SI) applied on top of the scenario: a
        parameter is set before initialisation, an input is held at the value.
    fmu_dir : Path, optional
        Where built-in FMUs are (built there if missing).
    progress : callable, optional
        Called as ``progress(n_done, n_total)`` every few hundred steps.
    should_stop : callable, optional
        Polled before every step; when it returns True the run ends with :class:`Interrupted`, or, with
        ``keep_on_stop``, with status ``"stopped"`` and what was computed up to then.
    unpacked : Unpacked, optional
        Where the FMUs were read and unpacked by earlier runs of this process (a sweep's); by default each
        is unpacked for this run into a folder removed after it.
    """
    overrides = dict(overrides or {})
    paths = {f.instance: locate_fmu(f.fmu, fmu_dir, log=log) for f in sc.fmus}
    described = {n: unpacked.described(n, p) if unpacked else _Fmu(n, p) for n, p in paths.items()}
    b = bind(sc, described, overrides)
    check_budget(sc, b)
    pl = plan(b)
    work = own_temp_dir("work") if unpacked is None else None
    insts: dict[str, _Instance] = {}
    try:
        for n, path in paths.items():
            insts[n] = _Instance(n, path, work, described[n].md, unpacked.unzipped(n, path) if unpacked else None)
        initialise(sc, insts, b)
        data, end = step(sc, insts, b, pl, progress, should_stop, keep_on_stop)
    finally:
        for i in insts.values():
            i.close()
        if work is not None:
            shutil.rmtree(work, ignore_errors=True)
    done = end["done"]
    tt = sc.start + sc.step * np.arange(done + 1)
    units = {q: _unit(v.unit) for inst, v, q in b.rec}
    return RunResult(sc.name, tt, {q: data[:, i] for i, q in enumerate(pl.keys)}, units, end["status"],
                     end["message"], end["failed_at"],
                     {"algorithm": sc.algorithm, "step": sc.step, "start": sc.start, "stop": sc.stop,
                      "extrapolate": sc.extrapolate, "order": b.order,
                      "fmus": {n: str(p) for n, p in paths.items()},
                      "overrides": {k: float(v) if isinstance(v, Quantity) else v for k, v in overrides.items()}})


def _unit(u: str | None) -> str:
    """The canonical spelling of a railfmu unit; an FMU's own unit that railfmu does not know, as written."""
    try:
        return canonical(u or "1")
    except ValueError:
        return u or "1"


def _same_dimension(u1: str, u2: str) -> bool:
    try:
        return same_dimension(u1, u2)
    except ValueError:
        return False

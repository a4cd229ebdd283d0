"""Small FMI hosts for the integration tests: an fmpy slave wrapper with a log, a Jacobi loop, libcosim runs."""
from __future__ import annotations

import gc
import sys
from pathlib import Path

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE, defaultCallbacks

_EXTRACTED: dict[str, tuple[str, object]] = {}


def one_line_error(err: str) -> str:
    """The one ``railfmu: error:`` line of a command's stderr (there must be exactly one, and no traceback)."""
    lines = [ln for ln in err.splitlines() if ln.startswith("railfmu: error: ")]
    assert len(lines) == 1 and "Traceback" not in err, err
    return lines[0][len("railfmu: error: "):]


def refused(argv: list[str], capsys) -> str:
    """Run the CLI in this process, expect a one-line refusal (exit 2) and no traceback; return the line."""
    from railfmu.cli import main
    code = main(argv)
    err = capsys.readouterr().err
    assert code == 2, err
    return one_line_error(err)


def runner_fmus(needed, fmu_dir, fmu_names, monkeypatch):
    """For tests of the runner: skip unless the FMUs ``needed`` were built, and let scenarios find them
    (``RAILFMU_FMU_DIR``); returns the FMU directory."""
    import pytest
    for n in needed:
        if n not in fmu_names:
            pytest.skip(f"{n} FMU not available")
    monkeypatch.setenv("RAILFMU_FMU_DIR", str(fmu_dir))
    return fmu_dir


def _extracted(path: Path):
    key = str(Path(path).resolve())
    if key not in _EXTRACTED:
        _EXTRACTED[key] = (extract(key), read_model_description(key))
    return _EXTRACTED[key]


class Fmu:
    """One FMU instance driven by hand through fmpy's FMU2Slave; ``log`` collects its messages."""

    def __init__(self, path, instance: str = "inst"):
        self.dir, self.md = _extracted(Path(path))
        self.vars = {v.name: v for v in self.md.modelVariables}
        self.log: list[tuple[int, str]] = []

        def logger(env, name, status, category, message):
            self.log.append((int(status), message.decode(errors="replace")))

        self._logger = fmi2CallbackLoggerTYPE(logger)
        cb = fmi2CallbackFunctions()
        cb.logger = self._logger
        cb.allocateMemory = defaultCallbacks.allocateMemory
        cb.freeMemory = defaultCallbacks.freeMemory
        self._cb = cb
        self.slave = FMU2Slave(guid=self.md.guid, unzipDirectory=self.dir,
                               modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName=instance)
        self.slave.instantiate(callbacks=cb, loggingOn=True)
        self.t = 0.0

    # values by name, whatever the type
    def set(self, **values):
        for k, v in values.items():
            var = self.vars[k]
            f = {"Real": self.slave.setReal, "Integer": self.slave.setInteger,
                 "Boolean": self.slave.setBoolean, "String": self.slave.setString}[var.type]
            f([var.valueReference], [v])

    def get(self, *names):
        out = []
        for k in names:
            var = self.vars[k]
            f = {"Real": self.slave.getReal, "Integer": self.slave.getInteger,
                 "Boolean": self.slave.getBoolean, "String": self.slave.getString}[var.type]
            out.append(f([var.valueReference])[0])
        return out

    def init(self, t0: float = 0.0, strict: bool = True, **start):
        """Initialise with start values; ``init_status`` is the FMI status of fmi2ExitInitializationMode.

        With ``strict`` a non-OK status raises RuntimeError with the FMU's messages.
        """
        self.slave.setupExperiment(startTime=t0)
        self.slave.enterInitializationMode()
        self.set(**start)
        try:
            self.slave.exitInitializationMode()
            self.init_status = 0
        except FMICallException as e:
            self.init_status = e.status
            if strict:
                raise RuntimeError(f"fmi2ExitInitializationMode returned {e.status}: {self.messages()}") from None
        self.t = t0
        return self

    def try_set(self, **values) -> int:
        """set(); the FMI status instead of an exception."""
        try:
            self.set(**values)
            return 0
        except FMICallException as e:
            return e.status

    def step(self, t: float, h: float) -> int:
        """doStep; the FMI status (0 OK, 2 Discard, ...)."""
        try:
            self.slave.doStep(currentCommunicationPoint=t, communicationStepSize=h)
            return 0
        except FMICallException as e:
            return e.status

    def run(self, n: int, h: float, names, t0: float = 0.0, n0: int = 0) -> np.ndarray:
        """n steps of h from step n0 (t = t0 + k*h); outputs ``names`` after each step."""
        out = np.empty((n, len(names)))
        for k in range(n):
            st = self.step(t0 + (n0 + k) * h, h)
            if st != 0:
                raise RuntimeError(f"doStep {n0 + k} returned {st}: {self.messages()}")
            out[k] = self.get(*names)
        return out

    def messages(self, min_status: int = 1) -> str:
        return "\n".join(m for s, m in self.log if s >= min_status)

    def close(self):
        try:
            self.slave.terminate()
        except FMICallException:
            pass
        self.slave.freeInstance()


def jacobi(fmus: dict[str, Fmu], connections, h: float, n: int, record) -> dict[str, np.ndarray]:
    """A Jacobi master: every FMU steps from t_k = k*h, then outputs go to the connected inputs.

    Connected inputs are also set once in initialisation mode, as libcosim does.
    ``connections`` is ``[(src, var, dst, var)]``; ``record`` is ``{fmu: [names]}``;
    the FMUs must be in initialisation mode (``enterInitializationMode`` done).
    """
    def transfer():
        vals = [(d, dv, fmus[s].get(sv)[0]) for s, sv, d, dv in connections]
        for d, dv, v in vals:
            fmus[d].set(**{dv: v})

    transfer()
    for f in fmus.values():
        f.slave.exitInitializationMode()
    rec = {k: np.empty((n, len(v))) for k, v in record.items()}
    for k in range(n):
        t = k * h
        for name, f in fmus.items():
            st = f.step(t, h)
            if st != 0:
                raise RuntimeError(f"{name}: doStep at t = {t} returned {st}: {f.messages()}")
        transfer()
        for name, names in record.items():
            rec[name][k] = fmus[name].get(*names)
    return rec


def libcosim_run(fmus: dict[str, Path], connections, h: float, n: int, record, initial=None):
    """The same system under libcosim's fixed-step (Jacobi) algorithm; outputs after each step."""
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave

    log_output_level(CosimLogLevel.ERROR)
    h_ns = int(round(h * 1e9))
    ex = CosimExecution.from_step_size(step_size=h_ns)
    idx, vrs = {}, {}
    for name, path in fmus.items():
        idx[name] = ex.add_local_slave(CosimLocalSlave(fmu_path=str(Path(path).resolve()), instance_name=name))
        vrs[name] = {v.name.decode(): v.reference for v in ex.slave_variables(idx[name])}
    for (name, var), value in (initial or {}).items():
        ex.real_initial_value(idx[name], vrs[name][var], float(value))
    for s, sv, d, dv in connections:
        ex.connect_real_variables(idx[s], vrs[s][sv], idx[d], vrs[d][dv])
    obs = CosimObserver.create_last_value()
    ex.add_observer(obs)
    rec = {k: np.empty((n, len(v))) for k, v in record.items()}
    for k in range(n):
        if not ex.step(1):
            raise RuntimeError(f"libcosim step {k} failed: {ex.status()}")
        for name, names in record.items():
            rec[name][k] = obs.last_real_values(idx[name], [vrs[name][x] for x in names])
    return rec


def slave_of(f: "Fmu"):
    """The Python slave behind an fmpy instance (same process: the FMU runs in this interpreter)."""
    gc.collect()          # slaves of freed or reset instances hold reference cycles
    found = [o for o in gc.get_objects()
             if callable(getattr(type(o), "native_layout", None)) and o.instance_name == f.slave.instanceName]
    assert len(found) == 1, found
    return found[0]


class PythonCalls:
    """The names of the Python functions that run while the context is open (this thread's profile hook,
    which also sees calls that the FMU's native layer makes into Python on this thread)."""

    def __enter__(self):
        self.names: list[str] = []
        sys.setprofile(lambda frame, event, arg: self.names.append(frame.f_code.co_name) if event == "call" else None)
        return self

    def __exit__(self, *exc):
        sys.setprofile(None)

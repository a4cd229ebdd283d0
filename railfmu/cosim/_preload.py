"""Imported by a sweep's forkserver (a multiprocessing preload module): load the scenario's FMUs' Python
code and their compiled kernels once, so that every run's worker process, forked from the server,
starts with them instead of loading them again (about half a second a run).

The sweep names the FMUs and an extraction folder in ``$RAILFMU_SWEEP_PRELOAD`` (JSON
``{"dir": ..., "fmus": [...]}``) before the server starts, and removes the folder when the sweep ends.
For each railfmu FMU the slave module named in its ``resources/railfmu_native.json`` (and nothing else;
other FMUs are left alone) is imported as the FMU's own loader would import it
(by module name, ``resources/`` on ``sys.path``) and its model is built once with its default
parameters and stepped, which loads the kernels from their cache (or compiles them). A worker's FMU
then finds its slave module, the bundled ``railfmu_b<hash>`` package of the same sources and the
kernels in ``sys.modules`` (the adapter points the package at the worker's own extraction). Nothing
here may fail the server: any error leaves the workers to load everything themselves.
"""
from __future__ import annotations

import importlib
import json
import os
import re
import sys
import zipfile
from pathlib import Path

ENV = "RAILFMU_SWEEP_PRELOAD"


def _warm(model_class) -> None:
    """Load the kernels an FMU of ``model_class`` calls with its default RK4 solver: the native step, the
    outputs (its initialisation) and, for a model with an advance kernel, that kernel (its first doStep,
    before the native step takes over). A run with another solver, or one that falls back to stepping
    interval by interval, loads the right-hand side and RK4 kernels in its worker."""
    import numpy as np
    m = model_class()
    from ..models.warmup import native_step
    native_step(m)                                  # the FMU's doStep as a C function (made or loaded here)
    x = m.initial_state()
    u = m.default_inputs()
    m.outputs(0.0, x, u)
    advance = getattr(m, "advance_samples", None) if getattr(m, "compiled", False) else None
    if advance is not None:
        advance(x, u, np.array([0.0, 1e-4]), 1e-4, np.empty((1, len(x))), np.empty((1, len(m.OUTPUTS))))


def _slave_module(res: Path) -> str | None:
    """The slave module railfmu's native layer loads from ``res`` (``railfmu_native.json``), or None."""
    try:
        name = json.loads((res / "railfmu_native.json").read_text())["module"]
    except (OSError, ValueError, KeyError, TypeError):
        return None
    if isinstance(name, str) and re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", name) and (res / f"{name}.py").is_file():
        return name
    return None


def preload(spec: dict) -> list[str]:
    """Import the slave modules of the FMUs in ``spec`` and warm their models; the modules imported.
    An FMU that cannot be read or loaded is skipped (its workers load it themselves)."""
    done = []
    base = Path(spec["dir"])
    for i, fmu in enumerate(spec.get("fmus", [])):
        try:
            dest = base / f"{i}_{Path(fmu).stem}"
            with zipfile.ZipFile(fmu) as z:
                z.extractall(dest, [n for n in z.namelist() if n.startswith("resources/")])
            res = dest / "resources"
            name = _slave_module(res)
            if name is None or name in sys.modules:
                continue            # not a railfmu FMU (left alone), or loaded already
            sys.path.insert(0, str(res))
            try:
                mod = importlib.import_module(name)
                for obj in list(vars(mod).values()):
                    model_class = getattr(obj, "model_class", None) if isinstance(obj, type) else None
                    if model_class is not None:
                        _warm(model_class)
                done.append(name)
            finally:
                try:
                    sys.path.remove(str(res))
                except ValueError:
                    pass
        except Exception:  # noqa: BLE001 - this FMU is then loaded by each worker, as without a preload
            continue
    return done


def _from_environment() -> None:
    raw = os.environ.get(ENV)
    if not raw:
        return
    import signal
    import threading
    # Ctrl-C reaches the whole process group: the sweep decides, and the server must not die of it here. It
    # stays ignored: the forkserver gives the workers it forks the handlers it finds after this preload, so a
    # worker starts with Ctrl-C ignored instead of dying of one in the instant before its own handler is set.
    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        preload(json.loads(raw))
    except BaseException:  # noqa: BLE001 - the workers then load the FMUs themselves, as without a preload
        pass


_from_environment()

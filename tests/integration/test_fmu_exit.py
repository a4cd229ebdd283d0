"""A plain Python script that loads the FMUs with fmpy and ends normally (no os._exit) exits 0, every time,
and valgrind finds no invalid read, write or free in the FMUs' native layer."""
from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import textwrap
import time
import zipfile
from concurrent.futures import ThreadPoolExecutor

import pytest

SCRIPT = textwrap.dedent("""
    import sys
    from pathlib import Path
    from fmpy import read_model_description
    from fmpy.fmi2 import FMU2Slave

    d = Path(sys.argv[1])
    slaves = []
    for name in sys.argv[2:]:
        md = read_model_description(str(d / f"{name}.fmu"))
        for k in range(3):
            s = FMU2Slave(guid=md.guid, unzipDirectory=str(d / f"unz_{name}"),
                          modelIdentifier=md.coSimulation.modelIdentifier, instanceName=f"{name}_{k}")
            s.instantiate()
            s.setupExperiment(startTime=0.0)
            s.enterInitializationMode()
            s.exitInitializationMode()
            for j in range(4):      # the first doStep runs in Python, the others by the model's native step
                s.doStep(currentCommunicationPoint=j * 1e-3, communicationStepSize=1e-3)
            slaves.append(s)
    for s in slaves:
        s.terminate()
        s.freeInstance()
    print("done", len(slaves))
""")


@pytest.fixture(scope="module")
def script(fmu_dir, fmu_names, tmp_path_factory):
    d = tmp_path_factory.mktemp("exit")
    for n in fmu_names:
        zipfile.ZipFile(fmu_dir / f"{n}.fmu").extractall(d / f"unz_{n}")
        shutil.copy(fmu_dir / f"{n}.fmu", d)
    p = d / "load_and_exit.py"
    p.write_text(SCRIPT)
    return p, [str(p), str(d), *fmu_names], len(fmu_names) * 3


def _run(argv, env=None, timeout=300):
    return subprocess.run([sys.executable, *argv], capture_output=True, text=True, timeout=timeout,
                          env={**os.environ, **(env or {})})


def test_a_plain_fmpy_script_exits_cleanly(script):
    _, argv, n = script
    p = _run(argv)
    assert p.returncode == 0 and p.stdout.strip() == f"done {n}", p.stderr[-3000:]


@pytest.mark.slow
def test_two_hundred_runs_all_exit_0(script):
    """200 runs, 2 at a time. The first 20 run with the compiled kernels (numba), the other 180 with
    RAILFMU_JIT=0 to keep the time down: the native layer's exit path is the same in both."""
    _, argv, n = script
    t0 = time.perf_counter()
    with ThreadPoolExecutor(2) as ex:
        procs = list(ex.map(lambda k: _run(argv, None if k < 20 else {"RAILFMU_JIT": "0"}), range(200)))
    wall = time.perf_counter() - t0
    bad = [(p.returncode, p.stderr[-1500:]) for p in procs if p.returncode != 0 or p.stdout.strip() != f"done {n}"]
    assert not bad, f"{len(bad)} of 200 runs failed; first: {bad[0]}"
    print(f"200 runs in {wall:.0f} s")


_REPORT = re.compile(r"^==\d+== (Invalid (read|write|free)|Mismatched free|Source and destination overlap)", re.M)


@pytest.mark.slow
def test_valgrind_finds_no_invalid_access_in_the_native_layer(script, tmp_path):
    valgrind = shutil.which("valgrind")
    if not valgrind:
        pytest.skip("valgrind is not installed")
    _, argv, n = script
    log = tmp_path / "valgrind.txt"
    p = subprocess.run([valgrind, f"--log-file={log}", "--num-callers=40", sys.executable, *argv],
                       capture_output=True, text=True, timeout=900,
                       env={**os.environ, "PYTHONMALLOC": "malloc", "RAILFMU_JIT": "0"})
    assert p.returncode == 0 and p.stdout.strip() == f"done {n}", p.stderr[-3000:]
    text = log.read_text()
    blocks = re.split(r"\n==\d+== \n", text)
    reports = [b for b in blocks if _REPORT.search(b)]
    ours = [b for b in reports if "binaries/linux64/" in b or "railfmu_fmi2" in b]
    # ld.so's own strncmp over-reads while it maps libraries are noise and are not counted
    assert not ours, ours[0][:3000]
    assert "ERROR SUMMARY" in text

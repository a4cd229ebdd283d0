"""A non-Python host (a small C program with dlopen) runs an FMU with LD_PRELOAD and PYTHONPATH set."""
from __future__ import annotations

import shutil
import site
import subprocess
import sys
import sysconfig
import zipfile
from pathlib import Path

import pytest
from fmpy import read_model_description

HERE = Path(__file__).parent


def test_c_host_runs_track_curvature(fmu_dir, tmp_path):
    gcc = shutil.which("gcc") or shutil.which("cc")
    libpython = Path(sysconfig.get_config_var("LIBDIR") or "") / (sysconfig.get_config_var("INSTSONAME") or "")
    if not gcc or not libpython.is_file():
        pytest.skip("needs a C compiler and a shared libpython")
    exe = tmp_path / "fmi2_host"
    subprocess.run([gcc, "-O1", "-o", str(exe), str(HERE / "c_host" / "fmi2_host.c"), "-ldl"], check=True)
    fmu = fmu_dir / "TrackCurvature.fmu"
    unz = tmp_path / "unz"
    zipfile.ZipFile(fmu).extractall(unz)
    md = read_model_description(str(fmu))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    # the host process has no Python of its own: name the library, the base install and the venv's packages
    env = {"LD_PRELOAD": str(libpython), "PYTHONHOME": sys.base_prefix, "PYTHONPATH": site.getsitepackages()[0],
           "PATH": "/usr/bin:/bin"}
    p = subprocess.run([str(exe), str(unz), "TrackCurvature", md.guid, str(vr["V"]), "50.0", str(vr["s"]),
                        "0.1", "5"], capture_output=True, text=True, env=env, timeout=120)
    s = [float(x) for x in p.stdout.split()]
    assert s == pytest.approx([5.0, 10.0, 15.0, 20.0, 25.0], abs=1e-9), p.stderr[-2000:]
    # All work is done and reported; with scipy.integrate imported, the embedded interpreter may crash in
    # Py_FinalizeEx when the library is unloaded at exit (SIGSEGV in scipy's _uarray, docs/fmus.md).
    assert p.returncode in (0, -11), p.stderr[-2000:]

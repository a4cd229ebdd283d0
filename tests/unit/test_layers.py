"""The import layers: parameters and contact stand without the models, the FMU adapter or the master."""
from __future__ import annotations

import json
import subprocess
import sys

_SCRIPT = """
import json, sys
import railfmu.parameters, railfmu.contact
from railfmu.parameters import get_parameter_set
for name in railfmu.parameters.available():
    get_parameter_set(name)          # every set, the scaled rig included
print(json.dumps(sorted(m for m in sys.modules if m.startswith("railfmu"))))
"""


def test_parameters_and_contact_load_no_model_fmu_or_cosim_module():
    out = subprocess.run([sys.executable, "-c", _SCRIPT], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    loaded = json.loads(out.stdout.strip().splitlines()[-1])
    assert "railfmu.parameters" in loaded and "railfmu.contact" in loaded
    above = [m for m in loaded if m.split(".")[1:2] and m.split(".")[1] in ("models", "fmu", "cosim", "analysis")]
    assert above == []


_RUN_SIDE = """
import json, sys
import railfmu.cosim.master, railfmu.cosim.results, railfmu.cosim.sweep, railfmu.fmu.adapter
from railfmu.models.bogie12 import Bogie12
from railfmu.models.track import TrackCurvature
from railfmu.models.roller_rig import RollerRig
Bogie12(), TrackCurvature(), RollerRig()
print(json.dumps(sorted(m for m in sys.modules if m.startswith("scipy."))))
"""


def test_the_run_side_and_the_rk4_models_load_no_scipy_solver_module():
    """A sweep's worker server and every FMU load import these modules: scipy's solvers (solve_ivp, brentq, the
    elliptic integrals) come in where they are used, not at import (about 0.3 s of imports a process)."""
    out = subprocess.run([sys.executable, "-c", _RUN_SIDE], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    loaded = json.loads(out.stdout.strip().splitlines()[-1])
    assert [m for m in loaded if m.split(".")[1] in ("integrate", "optimize", "special")] == []

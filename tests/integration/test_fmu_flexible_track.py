"""The flexible track through FMI: Bogie12's option ``track`` (an Integer parameter) gives the direct model's run,
the rails' deflections come out as outputs, and the instance's saved state carries the track masses."""
from __future__ import annotations

import numpy as np
import pytest

from fmuhelp import Fmu
from railfmu.integrate import RK4, simulate

RAILS = [f"rail_{k}_{w}" for w in ("L1", "R1", "L2", "R2") for k in "yz"]


def test_bogie12_fmu_on_flexible_track_equals_the_direct_model(fmu_dir, fmu_names):
    if "Bogie12" not in fmu_names:
        pytest.skip("Bogie12 model not available")
    from railfmu.models.bogie12 import Bogie12

    names = ["y1", "psi1", "Q_L1", "P_L1"] + RAILS
    f = Fmu(fmu_dir / "Bogie12.fmu")
    assert f.vars["track"].type == "Integer"
    # 0 = rigid, 1 = flexible; the flexible track's RK4 step (0.1 ms) instead of Bogie12's 0.5 ms
    f.init(track=1, solver_step=1e-4)
    out = f.run(40, 0.005, names)                     # 0.2 s from y1 = 1 mm on the 6250 m curve
    m = Bogie12(track="flexible")
    assert m.DEFAULT_STEP == 1e-4
    r = simulate(m, 0.2, dt_out=0.005, integrator=RK4(m.DEFAULT_STEP))
    direct = np.column_stack([r[n][1:] for n in names])
    assert np.max(np.abs(out - direct) / (np.abs(direct).max(axis=0) + 1e-30)) < 1e-12
    rails = out[:, 4:]
    assert np.all(np.abs(rails[-1]) > 0.0) and np.max(np.abs(rails)) < 2e-3   # deflected, by under 2 mm

    # the saved FMU state holds the 16 track-mass states too: a restored run repeats itself to the bit
    s = f.slave.getFMUstate()
    again = f.run(10, 0.005, names, n0=40)
    f.slave.setFMUstate(s)
    assert np.array_equal(f.run(10, 0.005, names, n0=40), again)
    f.close()

    # the default is the rigid track: the same outputs exist and stay 0
    g = Fmu(fmu_dir / "Bogie12.fmu").init()
    assert g.get("track") == [0]
    rigid = g.run(10, 0.005, RAILS)
    assert np.all(rigid == 0.0)
    g.close()


def test_the_flexible_track_takes_its_own_step_unless_solver_step_is_set(fmu_dir, fmu_names):
    """With ``track = 1`` and ``solver_step`` left alone the FMU steps at the flexible track's 0.1 ms (the same
    run, to the bit, as ``solver_step = 1e-4``); a ``solver_step`` the importer sets is kept (0.2 ms differs)."""
    if "Bogie12" not in fmu_names:
        pytest.skip("Bogie12 model not available")
    names = ["y1", "Q_L1", "rail_y_L1"]
    runs = {}
    for key, start in (("default", {}), ("0.1 ms", {"solver_step": 1e-4}), ("0.2 ms", {"solver_step": 2e-4})):
        f = Fmu(fmu_dir / "Bogie12.fmu")
        f.init(track=1, **start)
        runs[key] = f.run(20, 0.005, names)
        f.close()
    assert np.array_equal(runs["default"], runs["0.1 ms"])
    assert not np.array_equal(runs["0.2 ms"], runs["0.1 ms"])

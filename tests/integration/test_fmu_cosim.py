"""Connected FMUs: a hand-written Jacobi master over fmpy and libcosim agree; instances are independent."""
from __future__ import annotations

import numpy as np
import pytest

from fmuhelp import Fmu, jacobi, libcosim_run

H = 0.005
REC = ["y1", "psi1", "yt", "QP_L1"]


def _need_bogie(fmu_names):
    if "Bogie12" not in fmu_names:
        pytest.skip("Bogie12 model not available")


def _bogie_record(fmu_dir):
    from fmpy import read_model_description
    names = {v.name for v in read_model_description(str(fmu_dir / "Bogie12.fmu")).modelVariables}
    return [n for n in REC if n in names]


def _start(fmus, starts):
    for name, f in fmus.items():
        f.slave.setupExperiment(startTime=0.0)
        f.slave.enterInitializationMode()
        f.set(**starts.get(name, {}))


@pytest.mark.parametrize("source,links,start,n", [
    ("TrackCurvature", [("curvature", "curvature"), ("cant", "cant")], {"V": 83.0, "L_tan": 2.0, "L_tr1": 20.0}, 100),
    ("Earthquake", [("a_gy", "a_gy"), ("a_gz", "a_gz")], {"t_delay": 0.0, "pga": 2.0}, 100),
])
def test_chain_into_bogie12_same_in_fmpy_jacobi_and_libcosim(fmu_dir, fmu_names, source, links, start, n):
    _need_bogie(fmu_names)
    rec_names = _bogie_record(fmu_dir)
    conns = [("src", a, "bogie", b) for a, b in links]
    fmus = {"src": Fmu(fmu_dir / f"{source}.fmu", "src"), "bogie": Fmu(fmu_dir / "Bogie12.fmu", "bogie")}
    bogie_start = {"V": 83.0} if source == "TrackCurvature" else {"curvature": 0.0}
    _start(fmus, {"src": start, "bogie": bogie_start})
    ours = jacobi(fmus, conns, H, n, {"bogie": rec_names, "src": [a for a, _ in links]})
    for f in fmus.values():
        f.close()
    initial = {("src", k): v for k, v in start.items()}
    initial.update({("bogie", k): v for k, v in bogie_start.items()})
    theirs = libcosim_run({"src": fmu_dir / f"{source}.fmu", "bogie": fmu_dir / "Bogie12.fmu"}, conns, H, n,
                          {"bogie": rec_names, "src": [a for a, _ in links]}, initial)
    # the input really drives the bogie: the coupled signal is not zero
    assert np.max(np.abs(ours["src"])) > 0
    for k in ours:
        assert np.max(np.abs(ours[k] - theirs[k])) <= 1e-9 * max(1.0, np.max(np.abs(theirs[k]))), k


def test_all_four_fmus_in_one_process_and_independent_instances(fmu_dir, fmu_names):
    _need_bogie(fmu_names)
    fmus = [Fmu(fmu_dir / f"{n}.fmu", f"i_{n}").init() for n in fmu_names]
    for f in fmus:
        for k in range(5):
            assert f.step(k * H, H) == 0, f.messages()
    for f in fmus:
        f.close()
    # two Bogie12 instances, different primary yaw stiffness, stepped alternately
    a = Fmu(fmu_dir / "Bogie12.fmu", "a").init()
    b = Fmu(fmu_dir / "Bogie12.fmu", "b").init(K_px=3.0e6)
    ya, yb = [], []
    for k in range(100):
        assert a.step(k * H, H) == 0 and b.step(k * H, H) == 0
        ya.append(a.get("psi1")[0])
        yb.append(b.get("psi1")[0])
    a.close(), b.close()
    alone = Fmu(fmu_dir / "Bogie12.fmu", "alone").init()
    y_alone = alone.run(100, H, ["psi1"])[:, 0]
    alone.close()
    assert np.array_equal(np.array(ya), y_alone)          # b did not disturb a
    assert np.max(np.abs(np.array(ya) - np.array(yb))) > 1e-6 * np.max(np.abs(ya))   # and b differs

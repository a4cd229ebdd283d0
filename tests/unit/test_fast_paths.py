"""The compiled kernels against their plain-Python twins: one source, two paths.

Each model's right-hand side is written once (railfmu.models.bogie12 / roller_rig kernels, built
from the railfmu.contact primitives); ``railfmu.jit.python`` runs that source as Python (the path
of a machine without numba or with RAILFMU_JIT=0, and of ``m.use_python()``). The two must agree to
round-off: 1e-12 of the largest entry for a right-hand side or an output vector, 1e-9 of the largest
state over a 1 s trajectory. The parameter-dependent branches are covered too: contact damping
``c_c > 0`` and the sharp flange ``eps_f = 0``. Without numba the comparisons are skipped (the Python
path is then the only one), but the subprocess test still runs it.
"""
from __future__ import annotations

import itertools
import os
import subprocess
import sys

import numpy as np
import pytest

from railfmu import jit as railfmu_jit
from railfmu.errors import ModelError
from railfmu.integrate import RK4, ModelRhs, simulate
from railfmu.models.bogie12 import Bogie12
from railfmu.models.roller_rig import RollerRig
from railfmu.models.track import TrackCurvature
from railfmu.parameters import get_parameter_set

jit = pytest.mark.skipif(not railfmu_jit.AVAILABLE, reason="numba is not installed (or RAILFMU_JIT=0)")

#: parameter variants whose branches the option product alone does not reach
BOGIE_VARIANTS = {"base": {}, "contact_damping": {"c_c": 2.0e5}, "sharp_flange": {"eps_f": 0.0}}
RIG_VARIANTS = {"base": {}, "sharp_flange": {"eps_f": 0.0}}

BOGIE_OPTIONS = dict(geometry=("G0", "G1", "G2", "S1002-60E1-1:40", "S1002-60E1-1:20"),
                     saturation=("per_wheel", "wheelset_average", "polach", "she", "linear"),
                     normal_contact=("penalty", "constrained", "paper"),
                     yaw_curvature=("corrected", "paper"))
RIG_OPTIONS = dict(geometry=("G0", "G1", "G2", "S1002-60E1-1:40", "S1002-60E1-1:20"), saturation=("per_wheel", "wheelset_average", "off"),
                   on_rollers=("off", "on"), lateral_creepage=("roll_rate", "paper"))


def _combos(opts):
    return [dict(zip(opts, c)) for c in itertools.product(*opts.values())]


def _random_states(m, rng, n=4):
    half = len(m.STATES) // 2
    # positions up to ~1 cm / 10 mrad (past the flange clearance: flange, G2 jumps), rates up to ~0.1
    scale = np.r_[[4e-3] * half, [4e-2] * half]
    return [m.initial_state() + rng.normal(size=2 * half) * scale for _ in range(n)]


def _rel(a, b):
    return float(np.max(np.abs(a - b)) / max(np.max(np.abs(b)), 1e-300))


def _python_twin(m):
    """The same model running the plain-Python twins of its kernels."""
    twin = type(m)(m.params, **m.options)
    twin.use_python()
    return twin


def _compare(m, u, rng):
    py = _python_twin(m)
    for x in _random_states(m, rng):
        assert _rel(m.rhs(0.0, x, u), py.rhs(0.0, x, u)) < 1e-12
        assert _rel(m.outputs(0.0, x, u), py.outputs(0.0, x, u)) < 1e-12


def _with_irregularity(m, u, rng):
    """``u`` with random track irregularity (a few mm, rates up to ~0.1 m/s) in every irregularity input."""
    u = np.array(u, dtype=float)
    out = np.r_[u, np.zeros(len(m.INPUTS) - len(u))]
    names = m.input_names()
    for i in range(len(u), len(names)):
        out[i] = rng.normal() * (0.05 if "_rate" in names[i] else 2e-3)
    return out


@jit
@pytest.mark.parametrize("variant", BOGIE_VARIANTS)
@pytest.mark.parametrize("kw", _combos(BOGIE_OPTIONS), ids=lambda kw: "-".join(kw.values()))
def test_bogie12_kernel_equals_python_rhs_and_outputs(kw, variant):
    ps = get_parameter_set("cheng2012")
    if BOGIE_VARIANTS[variant]:
        ps = ps.with_overrides(BOGIE_VARIANTS[variant], source="test")
    m = Bogie12(ps, **kw)
    assert m.compiled
    u = m.default_inputs()
    u[3], u[4] = 0.7, -0.4     # earthquake accelerations in the loads
    rng = np.random.default_rng(12)
    _compare(m, u, rng)
    _compare(m, _with_irregularity(m, u, rng), rng)     # every irregularity input in the contact


@jit
@pytest.mark.parametrize("variant", RIG_VARIANTS)
@pytest.mark.parametrize("kw", _combos(RIG_OPTIONS), ids=lambda kw: "-".join(kw.values()))
def test_roller_rig_kernel_equals_python_rhs_and_outputs(kw, variant):
    ps = get_parameter_set("anyakwo2012_full")
    if RIG_VARIANTS[variant]:
        ps = ps.with_overrides(RIG_VARIANTS[variant], source="test")
    m = RollerRig(ps, **kw)
    assert m.compiled
    rng = np.random.default_rng(7)
    _compare(m, m.default_inputs()[:1], rng)
    if not m.on_rollers:       # a roller rig has no track irregularity
        _compare(m, _with_irregularity(m, m.default_inputs()[:1], rng), rng)


def test_the_parameter_branches_are_reached():
    """c_c > 0 and eps_f = 0 change the result where they should (so the comparisons above see them)."""
    base = get_parameter_set("cheng2012")
    m0 = Bogie12(base)
    x = m0.initial_state({"y1": 9.15e-3, "y1_dot": 0.05})   # just past the 9.1 mm clearance, moving
    u = m0.default_inputs()
    damped = Bogie12(base.with_overrides({"c_c": 2.0e5}, source="test"))
    sharp = Bogie12(base.with_overrides({"eps_f": 0.0}, source="test"))
    for m in (damped, sharp):
        assert _rel(m.rhs(0.0, x, u), m0.rhs(0.0, x, u)) > 1e-6
    # the sharp flange is exactly the dead-band spring: k_f*(y - d_f) past the clearance
    i = Bogie12.output_names().index("F_flange_1")
    assert sharp.outputs(0.0, x, u)[i] == pytest.approx(-base["k_f"] * (9.15e-3 - base["d_f"]), rel=1e-12)


@pytest.mark.parametrize("python", [False, True], ids=["compiled", "python"])
def test_contact_damping_adds_c_c_times_the_contact_rate(python):
    """Penalty contact on the G1 cone: d(r_L)/dy = lam, so a lateral rate alone changes the left and
    right normal forces by +-c_c*lam*y_dot (spec 0.6 N-B), on either path."""
    base = get_parameter_set("cheng2012")
    c_c = 2.0e5
    plain = Bogie12(base)
    damped = Bogie12(base.with_overrides({"c_c": c_c}, source="test"))
    if python:
        plain.use_python()
        damped.use_python()
    # the wheelset on its kinematic roll, so that both wheels are loaded (no penetration change)
    x = plain.initial_state({"y1": 2e-3, "phi1": base["lam"] * 2e-3 / base["a"], "y1_dot": 0.05})
    u = plain.default_inputs()
    f0, f1 = plain.forces(0.0, x, u), damped.forces(0.0, x, u)
    expect = c_c * base["lam"] * 0.05
    assert f1["N_L1"] - f0["N_L1"] == pytest.approx(expect, rel=1e-6)
    assert f1["N_R1"] - f0["N_R1"] == pytest.approx(-expect, rel=1e-6)
    assert f1["N_L2"] == pytest.approx(f0["N_L2"], rel=1e-12)     # the rear wheelset does not move


@jit
def test_the_python_twins_call_no_compiled_code():
    seen = set()

    def walk(f):
        if id(f) in seen:
            return
        seen.add(id(f))
        for name in f.__code__.co_names:
            g = f.__globals__.get(name)
            assert not hasattr(g, "py_func"), f"{f.__name__} calls the compiled {name}"
            if isinstance(g, type(walk)) and g.__module__.startswith("railfmu"):
                walk(g)

    for k in Bogie12.KERNELS + RollerRig.KERNELS:
        walk(railfmu_jit.python(k))
    assert len(seen) >= 14     # the kernels and the contact primitives they are made of


def _python_trajectory(m, x0, t_end, inputs, h):
    u_fun = inputs if callable(inputs) else (lambda t: inputs)
    py = _python_twin(m)
    f = lambda t, x: py.rhs(t, x, np.asarray(u_fun(t), dtype=float))  # noqa: E731
    return RK4(h).advance(f, 0.0, x0, t_end)


@jit
def test_bogie12_fused_rk4_trajectory_matches_python_loop():
    # curve entry with a 1 mm lateral offset: flange contact, load transfer, saturation all active
    m = Bogie12()
    x0 = m.initial_state({"y1": 1e-3})
    u = m.default_inputs()
    xf = RK4(m.DEFAULT_STEP).advance(ModelRhs(m, u=u), 0.0, x0, 1.0)
    xp = _python_trajectory(m, x0, 1.0, u, m.DEFAULT_STEP)
    assert _rel(xf, xp) < 1e-9


@jit
def test_time_varying_inputs_go_through_the_kernel_at_the_stage_times():
    m = Bogie12()
    x0 = m.initial_state({"y1": 1e-3})
    base = m.default_inputs()

    def inputs(t):
        u = base.copy()
        u[3] = 0.8 * np.sin(2 * np.pi * 3.0 * t)   # 3 Hz lateral ground acceleration
        u[1] = base[1] * min(1.0, t / 0.2)          # curvature ramp
        return u

    xf = RK4(m.DEFAULT_STEP).advance(ModelRhs(m, inputs=inputs), 0.0, x0, 0.5)
    xp = _python_trajectory(m, x0, 0.5, inputs, m.DEFAULT_STEP)
    assert _rel(xf, xp) < 1e-9
    # and the held input differs from it (the test would not see a kernel that ignored U's rows)
    xh = RK4(m.DEFAULT_STEP).advance(ModelRhs(m, u=inputs(0.0)), 0.0, x0, 0.5)
    assert _rel(xh, xp) > 1e-3


@jit
@pytest.mark.parametrize("model", ["bogie12", "roller_rig"])
def test_irregular_track_trajectory_matches_python_loop(model):
    """Time-varying irregularity (a 40 m alignment wave, a 15 m level wave, a cross-level and a gauge
    wave on both wheelsets) through the fused RK4 kernel and through the Python twins."""
    m = Bogie12() if model == "bogie12" else RollerRig()
    x0 = m.initial_state({"y1": 1e-3})
    base = m.default_inputs()
    names = m.input_names()
    V = float(base[0])
    waves = {"alignment": (2e-3, 40.0), "level": (3e-3, 15.0), "cross_level": (1e-3, 25.0), "gauge": (1e-3, 10.0)}

    def inputs(t):
        u = base.copy()
        for j, lag in ((1, 0.0), (2, 2.5)):
            for ch, (A, wl) in waves.items():
                k = 2 * np.pi / wl
                s = V * t - lag
                if f"{ch}{j}" in names:
                    u[names.index(f"{ch}{j}")] = A * np.sin(k * s)
                    u[names.index(f"{ch}_rate{j}")] = A * k * V * np.cos(k * s)
        return u

    h = 5e-4
    xf = RK4(h).advance(ModelRhs(m, inputs=inputs), 0.0, x0, 0.5)
    xp = _python_trajectory(m, x0, 0.5, inputs, h)
    assert _rel(xf, xp) < 1e-9
    # the irregularity moved the run (the comparison is not of two perfect-track runs)
    x_flat = RK4(h).advance(ModelRhs(m, u=base), 0.0, x0, 0.5)
    assert _rel(x_flat, xp) > 1e-3


@jit
def test_roller_rig_fused_rk4_trajectory_matches_python_loop():
    m = RollerRig(on_rollers="on")
    x0 = m.initial_state({"y1": 2e-3})
    u = np.array([1.6 * m.default_inputs()[0]])   # above the critical speed: a growing hunting cycle
    xf = RK4(5e-4).advance(ModelRhs(m, u=u), 0.0, x0, 1.0)
    xp = _python_trajectory(m, x0, 1.0, u, 5e-4)
    assert _rel(xf, xp) < 1e-9


@jit
def test_simulate_through_the_kernel_equals_the_python_path():
    m = Bogie12()
    r_fast = simulate(m, 0.3, x0=m.initial_state({"y1": 1e-3}))
    m.use_python()
    r_py = simulate(m, 0.3, x0=m.initial_state({"y1": 1e-3}))
    assert _rel(r_fast.x, r_py.x) < 1e-9
    assert _rel(r_fast.y, r_py.y) < 1e-9


@jit
def test_a_non_finite_state_is_refused_with_the_same_error_on_both_paths():
    m = Bogie12()
    x = m.initial_state()
    x[0] = np.nan
    with pytest.raises(ModelError, match=r"bogie12: state y1 = nan m at t = 0 s is not a finite number; "
                                         r"the integration diverged") as fast_err:
        m.rhs(0.0, x, m.default_inputs())
    m.use_python()
    with pytest.raises(ModelError) as py_err:
        m.rhs(0.0, x, m.default_inputs())
    assert str(fast_err.value) == str(py_err.value)
    # the fused loop declines a diverging interval, and RK4 then takes the Python path
    m2 = Bogie12()
    x2 = m2.initial_state()
    x2[12] = 1e300
    assert m2.rk4_steps(x2, m2.default_inputs()[None, :], 0.0, 5e-4, 3) is None


@jit
def test_bad_inputs_are_refused_on_the_fast_paths_too():
    m = Bogie12()
    u = m.default_inputs()
    u[0] = -1.0
    with pytest.raises(ModelError, match=r"V = -1.0 m/s must be a finite speed > 0"):
        m.rhs(0.0, m.initial_state(), u)
    with pytest.raises(ModelError, match=r"V = -1.0 m/s must be a finite speed > 0"):
        RK4(5e-4).advance(ModelRhs(m, u=u), 0.0, m.initial_state(), 0.01)
    r = RollerRig()
    with pytest.raises(ModelError, match=r"speed V = nan m/s must be finite and > 0"):
        RK4(5e-4).advance(ModelRhs(r, u=[np.nan]), 0.0, r.initial_state(), 0.01)


def test_model_rhs_is_the_model_and_models_without_a_kernel_use_the_generic_loop():
    tr = TrackCurvature()
    u = tr.default_inputs()
    x0 = tr.initial_state()
    f = ModelRhs(tr, u=u)
    assert np.array_equal(f(0.0, x0), tr.rhs(0.0, x0, u))
    x_a = RK4(1e-3).advance(f, 0.0, x0, 0.1)
    x_b = RK4(1e-3).advance(lambda t, x: tr.rhs(t, x, u), 0.0, x0, 0.1)
    assert np.array_equal(x_a, x_b)
    with pytest.raises(ModelError, match="exactly one of"):
        ModelRhs(tr)


_NO_JIT_SCRIPT = """
import sys
import numpy as np
from railfmu import jit
from railfmu.models.bogie12 import Bogie12
from railfmu.parameters import get_parameter_set
ps = get_parameter_set("cheng2012").with_overrides({"c_c": 2.0e5, "eps_f": 0.0}, source="test")
m = Bogie12(ps, normal_contact="penalty")
x = m.initial_state({"y1": 9.15e-3, "y1_dot": 0.05})
print(jit.AVAILABLE, not m.compiled, "numba" in sys.modules)
print(" ".join(repr(float(v)) for v in np.r_[m.rhs(0.0, x, m.default_inputs()), m.outputs(0.0, x, m.default_inputs())]))
"""


def test_the_environment_switch_runs_the_same_source_without_numba():
    env = dict(os.environ, RAILFMU_JIT="0")
    out = subprocess.run([sys.executable, "-c", _NO_JIT_SCRIPT], env=env, capture_output=True, text=True,
                         timeout=60)
    assert out.returncode == 0, out.stderr
    flags, values = out.stdout.strip().splitlines()
    assert flags.split() == ["False", "True", "False"]
    ps = get_parameter_set("cheng2012").with_overrides({"c_c": 2.0e5, "eps_f": 0.0}, source="test")
    m = Bogie12(ps, normal_contact="penalty")
    x = m.initial_state({"y1": 9.15e-3, "y1_dot": 0.05})
    here = np.r_[m.rhs(0.0, x, m.default_inputs()), m.outputs(0.0, x, m.default_inputs())]
    assert _rel(np.array([float(v) for v in values.split()]), here) < 1e-12


@jit
def test_the_source_hash_cache_is_used_only_on_tested_numba_versions():
    import numba

    tested = ".".join(numba.__version__.split(".")[:2]) in railfmu_jit.TESTED_NUMBA
    assert railfmu_jit.HASH_LOCATOR == tested

    class Untested:
        __version__ = "0.99.0"

    # another version keeps numba's own cache locators: compiled all the same, only not found again
    # from a fresh FMU extraction directory
    assert railfmu_jit.install_hash_locator(Untested()) is False


_CACHED_LOAD_SCRIPT = """
import sys
import numpy as np
from railfmu import jit
from railfmu.models.bogie12 import Bogie12
m = Bogie12()
x = m.initial_state({"y1": 3e-3, "psi1": 1e-3, "y1_dot": 0.02})
u = m.default_inputs()
values = np.r_[m.rhs(0.0, x, u), m.outputs(0.0, x, u)]
# numba's compiler set-up imports numba.np.arraymath; a load from the cache alone does not need it
print(jit.LEAN_CACHE_LOAD, "numba.np.arraymath" in sys.modules)
print(" ".join(repr(float(v)) for v in values))
import numba
sort_sum = numba.njit(lambda a: np.sum(np.sort(a)))     # a compilation after the lean loads
print(repr(float(sort_sum(np.array([3.0, 1.0, 2.5])))))
"""


@jit
def test_cached_kernels_load_without_the_compiler_set_up_and_give_the_same_numbers():
    """railfmu.jit.install_lean_cache_load: the same cached code, loaded without numba's refresh; a compilation
    afterwards still works (the compiler sets itself up)."""
    import numba
    tested = ".".join(numba.__version__.split(".")[:2]) in railfmu_jit.TESTED_NUMBA

    def run(**env):
        base = {k: v for k, v in os.environ.items() if k != "RAILFMU_FULL_CACHE_LOAD"}
        out = subprocess.run([sys.executable, "-c", _CACHED_LOAD_SCRIPT], env=dict(base, **env),
                             capture_output=True, text=True, timeout=600)
        assert out.returncode == 0, out.stderr
        return out.stdout.strip().splitlines()

    run()                                    # fills the cache if this test is the first to use these kernels
    lean = run()
    full = run(RAILFMU_FULL_CACHE_LOAD="1")
    assert lean[0].split() == (["True", "False"] if tested else ["False", "True"])
    assert full[0].split() == ["False", "True"]
    assert lean[1] == full[1]                # bit for bit: the same machine code
    assert lean[2] == full[2] == repr(6.5)

    class Untested:
        __version__ = "0.99.0"

    assert railfmu_jit.install_lean_cache_load(Untested()) is False


def test_the_kernel_status_says_compiled_or_why_not_and_only_a_missing_numba_is_a_fault():
    """What the FMUs' instantiation message says about the kernels (railfmu.jit.status)."""
    import subprocess
    import sys
    code = "from railfmu import jit; print(repr(jit.status()))"
    off = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         env={**__import__("os").environ, "RAILFMU_JIT": "0"})
    assert off.returncode == 0, off.stderr
    assert eval(off.stdout) == ("pure Python, switched off (RAILFMU_JIT=0)", False)   # a choice, not a fault
    from railfmu import jit
    text, fault = jit.status()
    if jit.AVAILABLE:
        import numba
        assert (text, fault) == (f"compiled (numba {numba.__version__})", False)
    else:
        assert fault and "numba cannot be imported" in text

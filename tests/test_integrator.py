"""The modal exponential integrator against independent references.

* linear part: the ETD coefficients against their power series, the step-by-step modal update
  against ``scipy.linalg.expm`` of the augmented first-order system (exact for forces linear in time);
* the full nonlinear model: an independent right-hand side in physical coordinates
  ``M q'' + C q' + K q = F + G^T f_nl(G q, G q', t)`` (Hertzian balls with clearance, defect depth and
  slip re-draws; gear mesh with stiffness/profile tables, backlash and back flank; mesh damping)
  integrated by ``solve_ivp`` (DOP853, tight tolerances) and compared with the kernel's internal
  sensor accelerations and forces; second-order convergence of the kernel towards it;
* step halving of whole recordings (envelope lines, resonance peak), finiteness over presets, faults
  and speed/load profiles, divergence detection and determinism.
"""
from __future__ import annotations

import dataclasses
from math import factorial

import numpy as np
import pytest
from scipy import signal
from scipy.integrate import solve_ivp
from scipy.linalg import eig, expm

from datagen.diagnostics import band_amplitude, bearing_frequencies, envelope_spectrum
from datagen.diagnostics.realism import line_prominence
from datagen.machines.load import load_machine
from datagen.sim import integrate
from datagen.sim.scenario import LoadProfile, SpeedProfile
from datagen.sim.simulate import Settings, SimulationError, default_scenario, simulate
from reference_model import Reference, rel_rms, steady

TWO_PI = 2.0 * np.pi


def run(name, fault="healthy", duration=0.01, seed=1, overrides=(), fault_overrides=None, scenario=None, **settings):
    machine = load_machine(name, dict(overrides))
    sc = scenario if scenario is not None else default_scenario(machine, fault, fault_overrides)
    return machine, sc, simulate(machine, sc, duration, seed, Settings(**settings))


# ================================================================== linear part


def test_etd_coefficients_match_power_series():
    """``I_0 = h sum x^k/(k+1)!``, ``I_1 = h sum x^k/(k+2)!`` (x = lambda h) on both sides of the
    series/closed-form switch at |x| = 1e-3, over the stable half plane."""
    h = 1e-3
    mags = np.logspace(-9, 1.5, 300)
    angles = np.linspace(np.pi / 2, np.pi, 7)
    x = (mags[:, None] * np.exp(1j * angles[None, :])).ravel()
    E, I0, I1 = integrate.etd_coefficients(x / h, h)
    small = np.abs(x) < 2

    def series(k0):
        return sum(x**k / factorial(k + k0) for k in range(60))

    ref0 = np.where(small, h * series(1), h * (np.exp(x) - 1) / x)
    ref1 = np.where(small, h * series(2), h * (np.exp(x) - 1 - x) / x**2)
    np.testing.assert_allclose(E, np.exp(x), rtol=1e-14)
    assert np.max(np.abs(I0 / ref0 - 1)) < 1e-12
    # the closed form of I_1 cancels just above the switch: 2.2e-10 measured at |x| = 1e-3
    assert np.max(np.abs(I1 / ref1 - 1)) < 1e-9


def _linear_system():
    """3 DOF, non-proportional damping, one DOF overdamped (real eigenvalues)."""
    M = np.array([1.0, 2.0, 0.5])
    K = np.array([[6e4, -2e4, 0.0], [-2e4, 3e4, -1e4], [0.0, -1e4, 1.5e4]])
    C = np.array([[2.0, 0.0, 0.0], [0.0, 0.5, -0.5], [0.0, -0.5, 400.5]])
    B = np.array([[1.0, 0.0], [0.0, 1.0], [0.5, -2.0]])  # two input channels
    return M, K, C, B


def _augmented(M, K, C, B):
    """``Y = [q, q', u, u']`` with ``u'' = 0``: ``expm`` of it is exact for forces linear in time."""
    n, n_c = len(M), B.shape[1]
    A = np.zeros((2 * n + 2 * n_c, 2 * n + 2 * n_c))
    A[:n, n:2 * n] = np.eye(n)
    A[n:2 * n, :n] = -K / M[:, None]
    A[n:2 * n, n:2 * n] = -C / M[:, None]
    A[n:2 * n, 2 * n:2 * n + n_c] = B / M[:, None]
    A[2 * n:2 * n + n_c, 2 * n + n_c:] = np.eye(n_c)
    return A


def _modal_steps(sys, u):
    """The documented update ``z+ = E z + (I0 - I1) P u_n + I1 P u_{n+1}`` from rest; returns
    displacement, velocity and acceleration (``S z + D u``) after each step."""
    n = sys.R.shape[0] // 2
    z = np.zeros(len(sys.lam), complex)
    out = []
    for k in range(len(u) - 1):
        z = sys.E * z + (sys.I0 - sys.I1) * (sys.P @ u[k]) + sys.I1 * (sys.P @ u[k + 1])
        s = (sys.R @ z).real
        out.append(np.concatenate([s[:n], s[n:], (sys.S @ z).real + sys.D @ u[k + 1]]))
    return np.array(out)


@pytest.mark.parametrize("h", [2e-5, 2e-3])  # |lambda h| 6e-4 (series branch) to 1.5; 1e-13 measured
def test_linear_modal_update_is_exact_for_piecewise_linear_forces(h):
    M, K, C, B = _linear_system()
    n = len(M)
    A = _augmented(M, K, C, B)
    lam = eig(A[:2 * n, :2 * n])[0]
    assert np.sum(np.abs(lam.imag) < 1e-9) >= 2, "test system should have an overdamped (real) mode pair"
    I = np.eye(n)
    sys = integrate.modal_system(M, K, C, B, I, I, I, h)
    assert set(sys.weight) == {1.0, 2.0}
    rng = np.random.default_rng(7)
    n_steps = 300
    u = rng.normal(0.0, 100.0, (n_steps + 1, B.shape[1]))
    got = _modal_steps(sys, u)

    y = np.zeros(2 * n)
    ref = []
    for k in range(n_steps):
        Phi = expm(A * h)
        y = Phi[:2 * n] @ np.concatenate([y, u[k], (u[k + 1] - u[k]) / h])
        acc = (B @ u[k + 1] - K @ y[:n] - C @ y[n:]) / M
        ref.append(np.concatenate([y, acc]))
    ref = np.array(ref)
    scale = np.max(np.abs(ref), axis=0)
    err = np.max(np.abs(got - ref), axis=0) / scale
    assert np.all(err < 1e-10), err


def test_first_order_hold_is_exact_for_a_ramp_whatever_the_step():
    """A force ramp over 40 large steps (h of the order of the fastest period) against one expm of
    the whole interval; a zero-order hold would be off by O(h)."""
    M, K, C, B = _linear_system()
    n = len(M)
    A = _augmented(M, K, C, B)
    h, n_steps = 4e-3, 40
    a, b = np.array([50.0, -20.0]), np.array([3e3, 1e4])
    t = h * np.arange(n_steps + 1)
    u = a + b * t[:, None]
    sys = integrate.modal_system(M, K, C, B, np.eye(n), np.eye(n), np.eye(n), h)
    got = _modal_steps(sys, u)
    ref = np.array([(expm(A * tk) @ np.concatenate([np.zeros(2 * n), a, b]))[:2 * n] for tk in t[1:]])
    err = np.max(np.abs(got[:, :2 * n] - ref), axis=0) / np.max(np.abs(ref), axis=0)
    assert np.all(err < 1e-10), err
    # the same update with the forces held at their start value is visibly wrong (sanity of the test)
    held = _modal_steps(dataclasses.replace(sys, I1=np.zeros_like(sys.I1)), u)
    assert np.max(np.abs(held[:, :n] - ref[:, :n])) / np.max(np.abs(ref[:, :n])) > 1e-2


# ================================================================== independent nonlinear reference


def _same_force_model(a, b):
    """The same random draws and kinematics (the steep-defect marks depend on the step by design)."""
    return all(np.array_equal(getattr(a, f), getattr(b, f)) for f in a._fields if f != "d_steep")


def test_reference_bearing_rig_outer_race():
    """Outer-race spall, 0.01 s after a 5.3 ms lead-in (two impacts): the kernel at the default
    oversampling (h = 5.2 us) within 1e-2 relative rms of the reference (3.5e-4 measured; refined
    near the spall's edges), and unrefined at h/2 and h/4 second order (1.4e-3, then 3.2e-4)."""
    recs = {}
    for ovs in (4, 8, 16):  # the default step with its refinement; unrefined at h/2 and h/4 for the order
        machine, _, recs[ovs] = run("bearing_rig", "bearing_outer_race", 0.01, seed=1, record_forces=True,
                                    settle_s=0.0, oversampling=ovs, refine_depth=Settings().refine_depth if ovs == 4 else 1.0,
                                    overrides={**steady("bearing_rig"), "operating.radial_load_n": 1000})
    d4, d8, d16 = (recs[k].diagnostics for k in (4, 8, 16))
    assert _same_force_model(d4["force_model"], d8["force_model"])
    t4, t16 = d4["t_internal"], d16["t_internal"]
    np.testing.assert_allclose(t16[3::4], t4, rtol=0, atol=1e-12)
    ref = Reference(machine, recs[16])
    assert ref.static_residual < 1e-10
    acc, frc = ref.solve(t16, max_step=t4[1] - t4[0])
    err4 = rel_rms(d4["accel_internal"], acc[3::4])
    err8 = rel_rms(d8["accel_internal"], acc[1::2])
    err16 = rel_rms(d16["accel_internal"], acc)
    print(f"relative rms error: {err4[0]:.2e} at h, {err8[0]:.2e} at h/2, {err16[0]:.2e} at h/4")
    assert np.all(err4 < 1e-2), err4
    assert np.all(err16 < 0.35 * err8), (err8, err16)
    assert np.max(np.abs(acc)) > 100.0  # the window holds the impacts (peak ~300 m/s^2)
    # forces: the kernel records the Hertz force of the shaft on the bearing (minus the restoring one)
    f4 = d4["forces"]
    static = -d4["force_model"].f_s
    ferr = rel_rms(f4 - static, -frc[3::4] - static)  # fluctuating part: 4.6-5.2e-4 measured
    assert np.all(ferr < 2e-3), ferr
    # static reactions: 1000 N and the rotor's weight at midspan shared by the two bearings
    shaft = machine.shafts["rotor"]
    mass = shaft.material.density * np.pi * shaft.diameter**2 / 4 * shaft.length + shaft.rotor_mass + sum(
        b.inner_ring_mass for b in machine.bearings.values())
    half = (1000 + 9.80665 * mass) / 2
    np.testing.assert_allclose(d4["operating_point"].bearing_force, [[0, -half], [0, -half]], atol=1e-9)


def test_reference_gearbox_healthy():
    """34 DOF with the gear mesh (backlash law, time-varying stiffness, mesh damping), two sensors,
    0.01 s after the 5.3 ms lead-in: relative rms error 3.9e-3 (resonator) and 7.8e-4 (casing)."""
    machine, sc, rec = run("unsw_spur_gearbox", "healthy", 0.01, seed=1, record_forces=True, settle_s=0.0,
                           overrides=steady("unsw_spur_gearbox"))
    d = rec.diagnostics
    ref = Reference(machine, rec)
    assert ref.static_residual < 1e-10
    err, ferr, frc = ref.errors(rec)
    assert np.all(err < 1e-2), err  # 3.9e-3 and 7.8e-4 measured
    assert np.all(ferr < 1.5e-2), ferr  # fluctuating part: <= 5.2e-3 measured
    # static mesh force: the load torque over the driven base radius; each bearing half of it
    wheel = machine.gears[machine.meshes[0].driven]
    r_b = wheel.module * wheel.n_teeth / 2 * np.cos(wheel.pressure_angle)
    op = d["operating_point"]
    np.testing.assert_allclose(op.mesh_force, [sc.load.load_nm / r_b], rtol=1e-9)
    np.testing.assert_allclose(np.abs(op.bearing_force[:, 1]), op.mesh_force[0] / 2, rtol=1e-9)
    np.testing.assert_allclose(op.bearing_force[:, 0], 0.0, atol=1e-9)
    # the mean force over the run settles on the statics
    np.testing.assert_allclose(frc[:, -1].mean(), -op.mesh_force[0], rtol=3e-3)  # 4e-4 measured


@pytest.mark.parametrize("name", ["bearing_rig", "unsw_spur_gearbox"])
def test_mean_forces_match_statics(name):
    """Over 0.3 s the mean kernel forces equal the static reactions (time average of M q'' ~ 0)."""
    machine, _, rec = run(name, "healthy", 0.3, seed=2)
    d = rec.diagnostics
    op = d["operating_point"]
    n_b = len(machine.bearings)
    mean = d["mean_force"]
    fy = op.bearing_force[:, 1]
    np.testing.assert_allclose(mean[1:2 * n_b:2], fy, rtol=5e-3)
    np.testing.assert_allclose(mean[2 * n_b:], op.mesh_force, rtol=5e-3)


@pytest.mark.parametrize("angle", ["0 deg", "15 deg", "30 deg"])
def test_first_step_bearing_force_matches_documented_law(angle):
    """After one step from the static state the kernel's bearing force equals the documented Hertz law
    at the static displacement and the cage angle of that step (the deviation is O(h^2) small)."""
    machine, _, rec = run("bearing_rig", "healthy", 0.002, seed=3, record_forces=True, settle_s=0.0,
                          overrides={**steady("bearing_rig"), "bearings.de.contact_angle": angle,
                                     "bearings.nde.contact_angle": angle})
    d = rec.diagnostics
    ref = Reference(machine, rec)
    t1 = d["t_internal"][0]
    expected = -ref.forces(ref.q_s, np.zeros_like(ref.q_s), ref.omega * (t1 - ref.t0))
    np.testing.assert_allclose(d["forces"][0, 1::2], expected[1::2], rtol=2e-4)  # 3.5e-5 measured at 0 deg
    np.testing.assert_allclose(d["forces"][0, 0::2], expected[0::2], atol=1e-4 * np.abs(expected).max())


# ================================================================== step halving


def _internal(rec, duration):
    """Internal-rate sensor signal over [0, duration] (independent of the output decimation)."""
    d = rec.diagnostics
    t = d["t_internal"]
    keep = (t > 1e-12) & (t <= duration + 1e-12)
    return d["accel_internal"][keep, 0], float(round(1.0 / (t[1] - t[0])))


def _peak_frequency(x, fs, lo, hi):
    """Peak of the Welch PSD with 4 ms segments (shorter than the impact period, so the smooth
    resonance and not a single line of the fault's harmonic comb), interpolated on log power."""
    f, p = signal.welch(x, fs, nperseg=int(fs / 250))
    idx = np.flatnonzero((f > lo) & (f < hi))
    i = idx[np.argmax(p[idx])]
    a, b, c = np.log(p[i - 1:i + 2])
    return f[i] + 0.5 * (a - c) / (a - 2 * b + c) * (f[1] - f[0])


@pytest.mark.parametrize("name, fault", [("bearing_rig", "bearing_outer_race"), ("unsw_spur_gearbox", "bearing_inner_race")])
def test_step_halving(name, fault):
    """Same scenario and seed at oversampling 4, 8, 16 (same output rate), without the refinement of
    steps over a defect's steep parts: the squared-envelope line at the fault frequency and its
    second harmonic converge (the 8 -> 16 change below half the 4 -> 8 one), the housing resonance
    peak moves by < 0.1 %. At the default step with its refinement through a spall's abrupt exit
    the lines are within 1 % of those at 16 (0.1 % and 0.2 % measured; ~3 % without it)."""
    duration = 1.0
    recs = {}
    for key, ovs, depth in (("default", 4, Settings().refine_depth), (4, 4, 1.0), (8, 8, 1.0), (16, 16, 1.0)):
        machine, sc, recs[key] = run(name, fault, duration, seed=3, record_forces=True, oversampling=ovs,
                                     refine_depth=depth)
    # identical random streams: the slip, phases and defect tables do not depend on the step
    for key in (8, 16, "default"):
        assert _same_force_model(recs[4].diagnostics["force_model"], recs[key].diagnostics["force_model"])
    b = machine.bearings[sc.faults[0].bearing]
    shaft_hz = machine.operating.speed_hz * recs[4].diagnostics["operating_point"].model.line_ratio[b.shaft]
    bf = bearing_frequencies(b.n_balls, b.ball_diameter, b.pitch_diameter, np.degrees(b.contact_angle), shaft_hz)
    f0 = bf.bpfo if fault == "bearing_outer_race" else bf.bpfi
    f_res = b.pedestal.resonator_frequency
    amp, peak = {}, {}
    for key, rec in recs.items():
        x, fs = _internal(rec, duration)
        assert len(x) == round(duration * fs)
        freqs, ses = envelope_spectrum(x, fs, band=(0.7 * f_res, 1.3 * f_res))
        amp[key] = np.array([band_amplitude(freqs, ses, k * f0) for k in (1, 2)])
        peak[key] = _peak_frequency(x, fs, 0.8 * f_res, 1.2 * f_res)
        if key == 16:  # the lines compared are there: well above the envelope spectrum's floor
            assert all(line_prominence(freqs, ses, k * f0).prominence > 5 for k in (1, 2)), key
    d48 = amp[8] / amp[4] - 1
    d816 = amp[16] / amp[8] - 1
    default = amp["default"] / amp[16] - 1
    print(f"{name}: line changes 4->8 {d48}, 8->16 {d816}; default step against 16: {default}")
    assert np.all(np.abs(d816) < np.maximum(0.5 * np.abs(d48), 2e-3)), (d48, d816)
    assert np.all(np.abs(default) < 1e-2), default
    for key in (8, 16):
        assert abs(peak[key] / peak[4] - 1) < 1e-3, peak


@pytest.mark.parametrize("ovs", [4, 8])
def test_output_matches_internal_signal(ovs):
    """Regression (the anti-alias FIR once carried a gain of ``oversampling`` and the output ran one
    internal step ahead of ``t_out``): output sample k is the internal signal at ``t_out[k]``,
    low-passed, at unit gain; one internal step later it fits clearly worse."""
    rigid = {"sensors.de_accel.path.n_modes": 0, "sensors.de_accel.path.housing.n_modes": 0,
             "sensors.de_accel.mount_frequency": None,
             "sensors.de_accel.highpass": 0, "sensors.de_accel.noise_floor": 0}  # the decimation alone
    _, _, rec = run("bearing_rig", "bearing_outer_race", 0.2, seed=3, record_forces=True, oversampling=ovs,
                    passband=0.45, overrides=rigid)
    d = rec.diagnostics
    t, a = d["t_internal"], d["accel_internal"][:, 0]
    y = rec.primary
    t_out = np.arange(len(y)) / rec.fs
    idx = np.searchsorted(t, t_out - 1e-12)
    assert np.allclose(t[idx], t_out, atol=1e-12)
    ref = a[idx]
    gain = (y @ ref) / (ref @ ref)
    assert abs(gain - 1) < 0.01, gain
    here, later = rel_rms(y, ref), rel_rms(y, a[idx + 1])
    assert here < 0.03 and later > 2 * here, (here, later)


# ================================================================== robustness


CASES = [
    ("bearing_rig", "healthy", {}, None),
    ("bearing_rig", "bearing_outer_race", {}, None),
    ("bearing_rig", "bearing_inner_race", {"depth": "200 um", "size": "2 mm"}, None),
    ("bearing_rig", "bearing_ball", {"latitude": 0.0}, None),  # on the track: strikes
    ("bearing_rig", "bearing_outer_race", {"extent": "extended"}, "ramp"),
    ("bearing_rig", "bearing_inner_race", {}, "fluctuating_load"),
    ("unsw_spur_gearbox", "healthy", {}, "ramp"),
    ("unsw_spur_gearbox", "bearing_inner_race", {}, "fluctuating_speed"),
    ("unsw_spur_gearbox", "bearing_ball", {"latitude": 0.0}, "fluctuating_load"),
    ("unsw_spur_gearbox", "gear_crack", {}, None),
    ("unsw_spur_gearbox", "gear_spall", {}, None),
    ("unsw_spur_gearbox", "gear_chipped_tooth", {}, "ramp"),
    ("unsw_spur_gearbox", "gear_missing_tooth", {}, "fluctuating_load"),
    ("unsw_spur_gearbox", "healthy", {}, "no_load"),  # the mesh can separate inside the backlash
]


@pytest.mark.parametrize("name, fault, fields, profile", CASES)
def test_all_outputs_finite(name, fault, fields, profile):
    machine = load_machine(name)
    sc = default_scenario(machine, fault, fields)
    v, load = sc.speed.speed_hz, sc.load.load_nm
    if profile == "ramp":
        sc = dataclasses.replace(sc, speed=SpeedProfile(v, kind="ramp", end_speed_hz=2.5 * v))
    elif profile == "fluctuating_speed":
        sc = dataclasses.replace(sc, speed=SpeedProfile(v, kind="fluctuating", amplitude=0.3, frequency_hz=5.0))
    elif profile == "fluctuating_load":
        sc = dataclasses.replace(sc, load=LoadProfile(load, kind="fluctuating", amplitude=0.8, frequency_hz=20.0))
    elif profile == "no_load":
        sc = dataclasses.replace(sc, load=LoadProfile(0.0))
    rec = simulate(machine, sc, 0.25, 5, Settings(record_forces=True))
    d = rec.diagnostics
    for y in rec.accel.values():
        assert len(y) == round(0.25 * rec.fs) and np.all(np.isfinite(y)) and np.std(y) > 0
    assert np.all(np.isfinite(rec.tacho))
    assert np.all(np.isfinite(d["accel_internal"])) and np.all(np.isfinite(d["forces"]))
    assert np.max(np.abs(d["accel_internal"])) < 1e6


@pytest.mark.parametrize("overrides, fault", [
    ({"bearings.de.hertz_constant": 1e15, "bearings.de.radial_clearance": "5 um", "operating.radial_load_n": 1000,
      "shafts.rotor.rotor_mass": 0,
      "operating.fs_out": 34000},
     "bearing_outer_race"),
    ({"bearings.de.hertz_constant": 1e15, "bearings.de.radial_clearance": "5 um", "operating.radial_load_n": 1000,
      "shafts.rotor.rotor_mass": 0},
     "healthy"),
])
def test_too_stiff_contacts_raise_simulation_error(overrides, fault):
    """Explicit nonlinear forces: a contact stiffness far above the step's stability limit diverges
    (at the first contact, 4e292 m/s^2 measured) and is reported, not returned as garbage."""
    machine = load_machine("bearing_rig", overrides)
    fixed = Settings(oversampling=4)  # a step chosen for the physical contact, not for this one
    with pytest.raises(SimulationError, match=r"integration diverged at t = .* too stiff for the step h"):
        simulate(machine, default_scenario(machine, fault), 0.2, 0, fixed)
    # control: the same rate with the physical contact constant runs
    control = load_machine("bearing_rig", {k: v for k, v in overrides.items() if "hertz" not in k})
    rec = simulate(control, default_scenario(control, fault), 0.2, 0, fixed)
    assert np.all(np.isfinite(rec.primary))



def test_deterministic_in_seed():
    machine = load_machine("unsw_spur_gearbox")
    sc = default_scenario(machine, "bearing_outer_race")
    st = Settings(record_forces=True)
    a = simulate(machine, sc, 0.1, 11, st)
    b = simulate(machine, sc, 0.1, np.random.SeedSequence(11), st)
    c = simulate(machine, sc, 0.1, 12, st)
    for name in a.accel:
        assert np.array_equal(a.accel[name], b.accel[name])
        assert not np.allclose(a.accel[name], c.accel[name])
    assert np.array_equal(a.diagnostics["accel_internal"], b.diagnostics["accel_internal"])
    assert np.array_equal(a.tacho, b.tacho)
    assert _same_force_model(a.diagnostics["force_model"], b.diagnostics["force_model"])
    assert not np.array_equal(a.diagnostics["force_model"].cage0, c.diagnostics["force_model"].cage0)
    # noise: the difference from a run without sensor noise, same seed (the dynamics are identical)
    quiet = load_machine("unsw_spur_gearbox", {f"sensors.{s}.noise_floor": 0.0 for s in machine.sensors})
    noise = {}
    for seed in (11, 12):
        loud = simulate(machine, sc, 0.1, seed, st)
        calm = simulate(quiet, sc, 0.1, seed, st)
        assert np.array_equal(loud.diagnostics["accel_internal"], calm.diagnostics["accel_internal"])
        noise[seed] = {s: loud.accel[s] - calm.accel[s] for s in machine.sensors}
    for s, sensor in machine.sensors.items():
        assert abs(np.std(noise[11][s]) / sensor.noise_floor - 1) < 0.05
        assert abs(np.corrcoef(noise[11][s], noise[12][s])[0, 1]) < 0.05


def test_reference_radau_bearing_rig():
    """The same comparison with an implicit solver: scipy's Radau (rtol 1e-8) on 5 ms of the bearing
    rig with an outer-race spall agrees with the compiled loop within 1 % relative rms."""
    machine, _, rec = run("bearing_rig", "bearing_outer_race", 0.005, seed=1, record_forces=True, settle_s=0.0,
                          overrides=steady("bearing_rig"))
    d = rec.diagnostics
    ref = Reference(machine, rec)
    t = d["t_internal"]
    n = len(ref.M)
    y0 = np.concatenate([ref.q_s, np.zeros(n)])
    atol = np.concatenate([np.full(n, 1e-13), np.full(n, 1e-9)])
    sol = solve_ivp(lambda tt, y: np.concatenate([y[n:], ref.accel(tt, y[:n], y[n:])]), (ref.t0, t[-1]), y0,
                    method="Radau", t_eval=t, rtol=1e-8, atol=atol, max_step=4 * (t[1] - t[0]))
    assert sol.success, sol.message
    acc = np.array([ref.accel(tt, y[:n], y[n:]) for tt, y in zip(sol.t, sol.y.T)]) @ ref.sensor_rows.T
    err = rel_rms(d["accel_internal"], acc)
    assert np.all(err < 1e-2), err


def test_force_model_holds_the_separately_tested_constants():
    """What the reference solver takes from the simulator is what the separately tested functions give:
    each bearing's Hertz constant (:func:`~datagen.sim.bearing.hertz_constant`, against ISO 16281 and
    the Brewe-Hamrock forms in test_bearing) with its radial factor, the contact-ellipse constants, and
    the mesh stiffness table (:func:`~datagen.sim.gear_mesh.mesh_stiffness`, against Tian's integrals in
    test_gear_mesh)."""
    import math

    from datagen.sim import bearing as brg
    from datagen.sim.gear_mesh import mesh_stiffness

    machine, _, rec = run("unsw_spur_gearbox", "healthy", 0.002, record_forces=True)
    fm = rec.diagnostics["force_model"]
    bearings = list(machine.bearings.values())
    np.testing.assert_array_equal(fm.hertz, [brg.hertz_constant(b) for b in bearings])
    np.testing.assert_allclose(fm.cos_alpha, [math.cos(b.contact_angle) for b in bearings])
    np.testing.assert_array_equal(fm.ellipse, [brg.contact_ellipse(b)[:, 0] for b in bearings])
    mesh = machine.meshes[0]
    table = mesh_stiffness(machine.gears[mesh.driver], machine.gears[mesh.driven], (), (), mesh.samples_per_mesh,
                           mesh.profile_error_rms, np.random.default_rng(0))
    np.testing.assert_allclose(fm.k_table[0, :fm.mesh_period[0]], table.k, rtol=1e-12)

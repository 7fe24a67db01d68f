"""Healthy-machine excitations, slip and ball-defect contact against closed forms and the linearised model."""
import dataclasses

import numpy as np
import pytest

from datagen.machines.load import load_machine
from datagen.sim.excitation import (Impacts, OrnsteinUhlenbeck, RandomWalk, cage_wander_step, lever,
                                    loaded_speed)
from datagen.sim.scenario import LoadProfile, SpeedProfile
from datagen.sim.simulate import default_scenario, sensor_rows, simulate
from idealised import BACKGROUND_OFF

BEARINGS = ("de", "nde")
SILENT = {  # the bearing rig with every excitation off and a rigid, noiseless measurement chain
    **BACKGROUND_OFF, "motor.magnetic_pull": 0, "motor.bar_pass_force": 0, "motor.torque_ripple": 0,
    "motor.rated_speed_drop": 0, "shafts.rotor.unbalance": 0, "shafts.rotor.misalignment_force": 0,
    "sensors.de_accel.path.n_modes": 0, "sensors.de_accel.path.housing.n_modes": 0,
    "sensors.de_accel.mount_frequency": None, "sensors.de_accel.highpass": 0,
    "sensors.de_accel.noise_floor": 0, "sensors.de_accel.adc_bits": 0, "operating.speed_hz": 30,
    **{f"bearings.{b}.surface.{k}": 0 for b in BEARINGS for k in ("waviness", "roughness", "ball_size_spread")},
    **{f"bearings.{b}.{k}": 0 for b in BEARINGS for k in ("slip", "cage_slip")},
}


def rig(**overrides):
    return load_machine("bearing_rig", {**SILENT, **overrides})


def line(x, fs, f):
    """Amplitude of the tone at ``f`` in ``x`` (least squares on sin and cos)."""
    t = np.arange(len(x)) / fs
    basis = np.column_stack([np.sin(2 * np.pi * f * t), np.cos(2 * np.pi * f * t)])
    return float(np.hypot(*np.linalg.lstsq(basis, x, rcond=None)[0]))


def linear_response(rec, machine, force, omega):
    """Sensor acceleration amplitude of the linearised model under a harmonic force vector (complex)."""
    op = rec.diagnostics["operating_point"]
    M = np.diag(op.model.M) if op.model.M.ndim == 1 else op.model.M
    q = np.linalg.solve(op.K0 - omega**2 * M + 1j * omega * op.C0, force)
    return float(abs(omega**2 * (sensor_rows(machine, op.model)[0] @ q)))


def test_unbalance_1x_matches_the_linearised_model():
    u = 500e-6  # kg m
    m = rig(**{"shafts.rotor.unbalance": u})
    rec = simulate(m, default_scenario(m), 1.0, seed=2)
    op = rec.diagnostics["operating_point"]
    w = 2 * np.pi * 30.0
    # a force of u w^2 turning with the shaft: [cos, sin] = Re((1, -i) e^{i w t})
    fx, fy = (lever(op.model, m, "rotor", None, d) for d in "xy")
    expected = linear_response(rec, m, u * w**2 * (fx - 1j * fy), w)
    assert line(rec.primary, rec.fs, 30.0) == pytest.approx(expected, rel=0.02)
    quiet = simulate(rig(), default_scenario(rig()), 1.0, seed=2)
    assert line(quiet.primary, quiet.fs, 30.0) < 1e-3 * expected  # the line is the unbalance's


def test_magnetic_pull_at_twice_line_frequency_matches_the_linearised_model():
    pull = 20.0
    m = rig(**{"motor.magnetic_pull": pull})
    rec = simulate(m, default_scenario(m), 1.0, seed=3)
    op = rec.diagnostics["operating_point"]
    w = 2 * np.pi * 120.0
    expected = linear_response(rec, m, pull * lever(op.model, m, "rotor", None, "y").astype(complex), w)
    assert line(rec.primary, rec.fs, 120.0) == pytest.approx(expected, rel=0.02)


def test_roughness_excites_a_broadband_response_in_proportion_to_its_rms():
    """Linear in the surface amplitude: twice the roughness, four times the power in every band."""
    from scipy.signal import welch

    def band_power(rough):
        m = rig(**{f"bearings.{b}.surface.roughness": rough for b in BEARINGS})
        rec = simulate(m, default_scenario(m), 0.5, seed=4)
        f, p = welch(rec.primary, rec.fs, nperseg=2048)
        return np.array([p[(f > lo) & (f < hi)].sum() for lo, hi in ((200, 1e3), (1e3, 3e3))])

    none, small, double = band_power(0.0), band_power(1e-9), band_power(2e-9)
    assert np.all(small > 100 * none)  # broadband, where the silent machine has nothing
    assert double / small == pytest.approx([4.0, 4.0], rel=0.1)


def test_motor_speed_falls_with_load_and_load_changes_the_signal():
    m = load_machine("bearing_rig")
    speed = loaded_speed(m, SpeedProfile(1797 / 60), LoadProfile(12.4))
    assert speed.speed_hz * 60 == pytest.approx(1730, abs=1)  # the CWRU motor at 3 hp
    a, b = (simulate(mm, default_scenario(mm), 0.2, seed=1)
            for mm in (load_machine("bearing_rig", {"operating.load_nm": t}) for t in (0.5, 12.4)))
    assert b.labels["speed_hz"] < a.labels["speed_hz"]
    assert np.max(np.abs(a.primary - b.primary)) > 0.1 * np.std(a.primary)
    with pytest.raises(ValueError, match="load.load_nm"):
        loaded_speed(m, SpeedProfile(30.0), LoadProfile(1e4))


def test_cage_random_walk_gives_the_stated_ball_pass_jitter():
    """Cumulative slip: the intervals between ball passes jitter by ``slip`` of their length."""
    slip, n_balls, cage_speed, h = 0.015, 9, 75.0, 1e-5
    walk = RandomWalk([cage_wander_step(slip, n_balls, cage_speed, h)], np.random.default_rng(0))
    phase = np.concatenate([walk.block(100001)[:, 0], walk.block(100001)[1:, 0]])
    pitch_steps = int(round(2 * np.pi / n_balls / cage_speed / h))  # steps per ball pass
    d = phase[pitch_steps::pitch_steps] - phase[:-pitch_steps:pitch_steps]
    assert np.std(d) / (2 * np.pi / n_balls) == pytest.approx(slip, rel=0.1)
    # blocks join without a jump: consecutive blocks share their end points
    w2 = RandomWalk([1.0], np.random.default_rng(0))
    a, b = w2.block(10), w2.block(10)
    assert a[-1, 0] == b[0, 0]


def test_ball_defect_wander_statistics():
    ou = OrnsteinUhlenbeck([1.0], [50e-5], 1e-5, np.random.default_rng(1))
    x = np.concatenate([ou.block(200001)[:, 0] for _ in range(3)])
    assert np.std(x) == pytest.approx(1.0, rel=0.1)
    lag = 50  # one correlation time: autocorrelation e^-1
    r = np.corrcoef(x[:-lag], x[lag:])[0, 1]
    assert r == pytest.approx(np.exp(-1), abs=0.05)


def test_ball_strikes_are_not_locked_to_the_nominal_spin():
    """The spin slips (``spin_slip``, cumulative): with slip the harmonics of 2 BSF smear, without they
    stay; at the default 0.1 even the fundamental line is gone, as in measured ball faults."""
    from datagen.diagnostics import envelope_spectrum
    from datagen.diagnostics.realism import envelope_band, fault_lines, line_prominence, machine_geometry

    def harmonic(slip, k):
        m = rig()
        fault = {"axis_wander": 0.0, "latitude": 0.0, "race_damage": 0.0, "size": 0.5e-3, "spin_slip": slip}
        rec = simulate(m, default_scenario(m, "bearing_ball", fault), 2.0, seed=4)
        f0 = fault_lines(machine_geometry(m), rec.labels["speed_hz"])["two_bsf"]
        f, s = envelope_spectrum(rec.primary, rec.fs, envelope_band(rec.fs))
        return line_prominence(f, s, k * f0).prominence

    assert harmonic(0.0, 6) > 3 * harmonic(0.03, 6)
    assert harmonic(0.0, 1) > 3 * harmonic(0.1, 1)


def test_misalignment_2x_matches_the_linearised_model():
    """A reaction of amplitude F at twice the shaft speed along a direction drawn per recording (the
    load vectors of its x and y channels): the 2X line of the linearised model's response, in phase."""
    from datagen.sim.simulate import Settings

    force = 30.0
    m = rig(**{"shafts.rotor.misalignment_force": force})
    rec = simulate(m, default_scenario(m), 1.0, seed=2, settings=Settings(record_forces=True))
    exc = rec.diagnostics["excitation"]
    along = sum(exc.B[:, exc.names.index(f"misalignment.rotor.{d}")] for d in "xy")
    expected = linear_response(rec, m, force * along.astype(complex), 2 * np.pi * 60.0)
    assert line(rec.primary, rec.fs, 60.0) == pytest.approx(expected, rel=0.02)


def test_gear_runout_is_a_shaft_rate_sinusoid_in_the_profile_deviation():
    """Each gear's eccentricity adds e sin(2 pi u / z + phase) to the mesh deviation (u in mesh cycles):
    once per turn of that gear, of amplitude e."""
    from datagen.sim.gear_mesh import mesh_stiffness

    g = load_machine("unsw_spur_gearbox").gears
    pinion, wheel = (dataclasses.replace(x, eccentricity=0.0) for x in (g["pinion"], g["wheel"]))
    base = mesh_stiffness(pinion, wheel)
    ecc = mesh_stiffness(dataclasses.replace(pinion, eccentricity=5e-6), wheel, rng=np.random.default_rng(0))
    d = ecc.e - base.e
    u = np.arange(d.size) / base.samples_per_mesh
    basis = np.column_stack([np.sin(2 * np.pi * u / 32), np.cos(2 * np.pi * u / 32)])
    coef = np.linalg.lstsq(basis, d, rcond=None)[0]
    assert np.hypot(*coef) == pytest.approx(5e-6, rel=1e-9)
    assert np.allclose(basis @ coef, d, atol=1e-15)
    assert np.array_equal(ecc.k, base.k)  # the stiffness is untouched


def test_rotor_bar_passing_force_matches_the_linearised_model():
    """The rotor-bar passing force at rotor_bars x the shaft speed (28 x 30 Hz), vertical at the rotor."""
    bar = 5.0
    m = rig(**{"motor.bar_pass_force": bar})
    rec = simulate(m, default_scenario(m), 1.0, seed=3)
    op = rec.diagnostics["operating_point"]
    f = m.motor.rotor_bars * 30.0
    expected = linear_response(rec, m, bar * lever(op.model, m, "rotor", None, "y").astype(complex), 2 * np.pi * f)
    assert line(rec.primary, rec.fs, f) == pytest.approx(expected, rel=0.02)


def test_two_defects_at_once_each_show_their_line():
    """An outer- and an inner-race spall in one bearing: the envelope shows both BPFO and BPFI; with
    one defect alone the other's line stays at the floor (measured: 32 and 11 together, 62 and 36
    alone, the absent lines 1.6 and 3.7)."""
    from datagen.diagnostics import envelope_spectrum
    from datagen.diagnostics.realism import envelope_band, fault_lines, line_prominence, machine_geometry
    from datagen.sim.scenario import Scenario

    m = load_machine("bearing_rig", {"operating.fs_out": 24000})
    outer = default_scenario(m, "bearing_outer_race", {"size": 0.356e-3}).faults[0]
    inner = default_scenario(m, "bearing_inner_race", {"size": 0.356e-3}).faults[0]
    base = default_scenario(m)

    def lines(*faults):
        rec = simulate(m, Scenario(base.speed, base.load, faults), 1.0, seed=2)
        f0 = fault_lines(machine_geometry(m), rec.labels["speed_hz"])
        f, s = envelope_spectrum(rec.primary, rec.fs, envelope_band(rec.fs))
        return {k: line_prominence(f, s, f0[k]).prominence for k in ("bpfo", "bpfi")}

    both, only_outer, only_inner = lines(outer, inner), lines(outer), lines(inner)
    print(f"prominence both {both}, outer alone {only_outer}, inner alone {only_inner}")
    assert only_outer["bpfo"] > 8 and only_outer["bpfi"] < 5
    assert only_inner["bpfi"] > 8 and only_inner["bpfo"] < 5
    assert both["bpfo"] > 8 and both["bpfi"] > 8


def test_fluctuating_speed_drives_the_tacho_and_the_fault_kinematics():
    """Speed ``f0 (1 + a sin(2 pi fm t))``: the tacho's pulses fall at whole turns of the closed-form
    angle ``2 pi f0 (t + a (1 - cos(w t)) / w)`` (and not of ``2 pi f0 t``); resampled at equal angle
    steps, the outer-race spall's envelope has its line at the BPFO order, sharp, where the envelope
    spectrum in time smears it over the +-a swing (measured at a = 0.25: 86 against 11)."""
    from datagen.diagnostics import envelope_spectrum
    from datagen.diagnostics.realism import envelope_band, fault_lines, line_prominence, machine_geometry
    from datagen.sim.scenario import Scenario
    from training.data import order_resample, tacho_edges

    m = rig(**{"operating.fs_out": 24000})
    a, fm = 0.25, 1.0
    base = default_scenario(m, "bearing_outer_race", {"size": 0.356e-3})
    sc = Scenario(SpeedProfile(30.0, kind="fluctuating", amplitude=a, frequency_hz=fm), base.load, base.faults)
    rec = simulate(m, sc, 2.0, seed=1)
    t = tacho_edges(rec.tacho) / rec.fs  # output sample 0 is t = 0
    w = 2 * np.pi * fm
    turns = 30.0 * (t + a * (1 - np.cos(w * t)) / w)
    assert len(t) > 50
    np.testing.assert_allclose(np.diff(turns), 1.0, atol=2e-3)
    assert np.abs(np.diff(30.0 * t) - 1.0).max() > 0.1  # a constant speed would not place them
    order = fault_lines(machine_geometry(m), 1.0)["bpfo"]  # BPFO per revolution
    per_rev = 256
    x = order_resample([rec.primary], rec.tacho, per_rev)[0]
    f, s = envelope_spectrum(x, per_rev, (2000 / 30.0 * 1.2, 0.45 * per_rev))  # orders; band of about 2.4-4 kHz
    in_angle = line_prominence(f, s, order).prominence
    f, s = envelope_spectrum(rec.primary, rec.fs, envelope_band(rec.fs))
    in_time = line_prominence(f, s, 30.0 * order).prominence
    print(f"BPFO order line {in_angle:.1f} at equal angle steps, {in_time:.1f} in time")
    assert in_angle > 10 and in_angle > 4 * in_time


def test_housing_mode_carries_the_pedestal_force_as_its_modal_accelerance():
    """A housing mode driven by the force the de pedestal passes to its support: the sensor gains
    ``A(i w) F`` at 1X, ``A = -w^2 / (m (w_k^2 - w^2 + 2 i zeta w w_k))``, with ``F = (k + i w c)(q_p - q_c)``
    of the linearised model under the unbalance (independent of the filter's own rows)."""
    u, f_k, zeta, m_k = 500e-6, 36.0, 0.05, 10.0
    housing = {"sensors.de_accel.path.housing.n_modes": 1, "sensors.de_accel.path.housing.f_min": f_k,
               "sensors.de_accel.path.housing.f_max": f_k * (1 + 1e-9), "sensors.de_accel.path.housing.modal_mass": m_k,
               "sensors.de_accel.path.housing.mass_spread": 0, "sensors.de_accel.path.housing.damping_ratio": zeta,
               "sensors.de_accel.path.housing.damping_spread": 0}
    m = rig(**{"shafts.rotor.unbalance": u, **housing})
    rec = simulate(m, default_scenario(m), 1.0, seed=2)
    plain = simulate(rig(**{"shafts.rotor.unbalance": u}), default_scenario(m), 1.0, seed=2)
    op = rec.diagnostics["operating_point"]
    w = 2 * np.pi * 30.0
    fx, fy = (lever(op.model, m, "rotor", None, d) for d in "xy")
    M = np.diag(op.model.M) if op.model.M.ndim == 1 else op.model.M
    q = np.linalg.solve(op.K0 - w**2 * M + 1j * w * op.C0, u * w**2 * (fx - 1j * fy))
    ped = m.bearings["de"].pedestal
    force = (ped.stiffness + 1j * w * ped.damping) * (q[op.model.index("de.pedestal.y")] - q[op.model.index("casing.y")])
    wk = 2 * np.pi * f_k
    expected = abs(-w**2 / (m_k * (wk**2 - w**2 + 2j * zeta * w * wk)) * force)
    assert line(rec.primary - plain.primary, rec.fs, 30.0) == pytest.approx(expected, rel=0.02)
    assert expected > 0.3 * line(plain.primary, plain.fs, 30.0)  # a visible share of the line


def test_race_damage_is_the_race_roughness_of_the_faulty_bearing():
    """A defect's ``race_damage`` r is a race roughness of rms r on its bearing, attributed to the fault:
    a ball defect of no depth with r sounds as loud as the healthy bearing given that roughness (the
    same contact rule, other random draws; both Gaussian, kurtosis 3), its force is the fault's
    (visibility above 0) and grows linearly with r (small against the Hertz approach)."""
    from scipy.stats import kurtosis

    r = 0.02e-6
    healthy = simulate(rig(**{"bearings.de.surface.roughness": r}), default_scenario(rig()), 1.0, seed=5)

    def damaged(rms):
        m = rig()
        return simulate(m, default_scenario(m, "bearing_ball", {"depth": 0.0, "race_damage": rms}), 1.0, seed=5)

    one, two = damaged(r), damaged(2 * r)
    assert np.std(one.primary) == pytest.approx(np.std(healthy.primary), rel=0.1)
    assert kurtosis(one.primary, fisher=False) == pytest.approx(3.0, abs=0.3)
    assert one.checks["fault_visibility"] > 0.1 and damaged(0.0).checks["fault_visibility"] == 0.0
    assert np.std(two.primary) == pytest.approx(2 * np.std(one.primary), rel=0.05)


def test_an_oval_outer_race_makes_an_inner_race_defect_strike_twice_a_turn():
    """Under a clearance only the rotor's weight loads the balls, in one zone: the inner-race defect strikes
    once a turn and the squared envelope's shaft harmonics fall off alike, odd and even. An outer race oval
    by more than the clearance (``surface.ovality`` 8 um against 3 um) is proud, so loaded, at two places
    half a turn apart: strikes every half turn, whose envelope holds the even harmonics only. Measured
    (2X + 4X) / (1X + 3X): 0.72 round, 1.34 oval (the weight's zone still adds odd ones); a negative
    ovality is refused."""
    from datagen.diagnostics import band_amplitude, envelope_spectrum
    from datagen.diagnostics.realism import envelope_band, machine_geometry

    def even_over_odd(ovality):
        m = rig(**{"bearings.de.surface.ovality": ovality, "bearings.de.radial_clearance": 3e-6,
                   "operating.fs_out": 24000})
        rec = simulate(m, default_scenario(m, "bearing_inner_race", {"size": 0.356e-3}), 1.0, seed=1)
        fr = rec.labels["speed_hz"] * machine_geometry(m).shaft_ratio
        f, s = envelope_spectrum(rec.primary, rec.fs, envelope_band(rec.fs))
        h = [band_amplitude(f, s, k * fr) for k in (1, 2, 3, 4)]
        return (h[1] + h[3]) / (h[0] + h[2])

    round_, oval = even_over_odd(0.0), even_over_odd(8e-6)
    print(f"(2X + 4X) / (1X + 3X): round {round_:.2f}, oval {oval:.2f}")
    assert round_ < 0.9 and oval > 1.2
    with pytest.raises(ValueError, match="ovality"):
        rig(**{"bearings.de.surface.ovality": -1e-6})


@pytest.mark.parametrize("latitude_deg, strikes", [(3.0, True), (20.0, False), (-20.0, False)])
def test_a_ball_defect_off_the_rolling_track_never_strikes(latitude_deg, strikes):
    """A 0.5 mm pit held at ``latitude`` off the track (no wander): 3 deg (0.2 mm on the 7.94 mm ball) is
    within half its width plus the contact's, 20 deg (1.4 mm) beyond, where the signal is healthy."""
    m = rig()
    fault = {"size": 0.5e-3, "depth": 20e-6, "axis_wander": 0.0, "latitude": np.radians(latitude_deg), "race_damage": 0.0}
    rec = simulate(m, default_scenario(m, "bearing_ball", fault), 0.5, seed=2)
    assert (rec.checks["fault_visibility"] > 0.1) == strikes
    if not strikes:
        assert np.array_equal(rec.primary, simulate(m, default_scenario(m), 0.5, seed=2).primary)


def test_frame_background_gives_the_linearised_models_random_response():
    """White forces of density ``S`` (N/sqrt(Hz)) on the casing modes: the sensor's PSD is
    ``S^2 sum_j |w^2 c (K - w^2 M + i w C)^-1 e_j|^2`` over the casing DOFs ``j`` (random vibration of the
    linearised model), band by band."""
    from scipy.signal import welch
    density = 0.05
    m = rig(**{"background.frame_force_density": density})
    rec = simulate(m, default_scenario(m), 2.0, seed=4)
    op = rec.diagnostics["operating_point"]
    f, p = welch(rec.primary, rec.fs, nperseg=4096)
    M = np.diag(op.model.M) if op.model.M.ndim == 1 else op.model.M
    row = sensor_rows(m, op.model)[0]
    frame = [op.model.index(d) for d in op.model.dofs if d.startswith("casing.")]
    assert len(frame) == len(m.casing.modes) > 0
    for lo, hi in ((200, 400), (400, 800), (800, 1600)):
        band = (f >= lo) & (f < hi)
        expected = np.mean([density**2 * sum(abs(w**2 * (row @ np.linalg.solve(op.K0 - w**2 * M + 1j * w * op.C0,
                                                                               np.eye(len(M))[:, j]))) ** 2
                                              for j in frame) for w in 2 * np.pi * f[band]])
        assert np.mean(p[band]) == pytest.approx(expected, rel=0.15), (lo, hi)  # Welch: about 5 % rms per band
    flat = dataclasses.replace(m, casing=dataclasses.replace(m.casing, modes=()))
    with pytest.raises(ValueError, match="background.frame_force_density: the model has no casing modes"):
        simulate(flat, default_scenario(flat), 0.1)


def test_impacts_are_poisson_and_carry_their_impulses():
    """Over 10 s at 200 impacts a second per pedestal (blocks of any length, pulses running past a
    block's end): the force integrates to the impulses, whose sum of magnitudes is the Poisson count times
    the log-normal mean, N impulse e^(1/2), within 15 % (4 standard deviations)."""
    fs, rate, impulse = 100e3, 200.0, 1e-4
    process = Impacts(rate, impulse, fs, 2, np.random.default_rng(5))
    sizes = [1, 7, 333] + [50001] * 20
    x = np.vstack([process.block(n)[1:] for n in sizes])
    T = len(x) / fs
    for p in range(2):
        total = np.hypot(x[:, 2 * p], x[:, 2 * p + 1]).sum() / fs
        assert total == pytest.approx(rate * T * impulse * np.exp(0.5), rel=0.15)


def test_debris_impacts_make_a_healthy_machine_impulsive_at_random_times():
    """Impacts at random times raise a healthy recording's kurtosis (measured healthy bearings: 3.1-6.1)
    without a line at any bearing frequency in the squared envelope, unlike a defect's strikes; none
    drawn (rate 0) leaves the recording as it was."""
    from scipy.stats import kurtosis

    from datagen.diagnostics.realism import fault_lines, machine_geometry, recording_statistics

    def healthy(rate, impulse):
        m = load_machine("uestc_rig", {"background.impact_rate": rate, "background.impact_impulse": impulse})
        return m, simulate(m, default_scenario(m), 1.0, seed=2)

    _, quiet = healthy(0.0, 0.0)
    m, knocked = healthy(20.0, 1e-4)
    _, none = healthy(0.0, 1e-4)
    assert np.array_equal(none.primary, quiet.primary)
    assert kurtosis(quiet.primary) + 3 < 3.3 and kurtosis(knocked.primary) + 3 > 6
    g = machine_geometry(m)
    speed = knocked.labels["speed_hz"]
    stats = recording_statistics(knocked.primary, knocked.fs, fault_lines(g, speed), speed * g.shaft_ratio)
    assert max(stats["prominence_bpfo"], stats["prominence_bpfi"], stats["prominence_two_bsf"]) < 3

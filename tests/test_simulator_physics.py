"""The simulator against closed forms: bearing fault frequencies, gear mesh lines, static load balance,
housing resonance, operating-condition profiles, tacho and noise."""
import dataclasses

import numpy as np
import pytest
from scipy import signal

from datagen.diagnostics import bearing_frequencies, envelope_spectrum
from datagen.machines.load import load_machine
from idealised import ideal_machine
from datagen.sim.lpm import gear_geometry
from datagen.sim.scenario import LoadProfile, SpeedProfile
from datagen.sim.simulate import Settings, default_scenario, simulate

DURATION = 2.0  # s: 0.5 Hz envelope resolution, 1 % of the slowest fault line


def _machine(preset, speed_hz):
    return ideal_machine(preset, {"operating.speed_hz": speed_hz})


def _run(preset, speed_hz, fault, seed=1, **fault_fields):
    m = _machine(preset, speed_hz)
    rec = simulate(m, default_scenario(m, fault, fault_fields), DURATION, seed)
    return m, rec


def _fault_frequencies(machine, rec):
    """Shaft speed and characteristic frequencies of the faulty bearing (else the first bearing)."""
    name = rec.labels["fault_component"].split("/")[0]
    b = machine.bearings.get(name, next(iter(machine.bearings.values())))
    ratio = rec.diagnostics["operating_point"].model.line_ratio[b.shaft]
    shaft = machine.operating.speed_hz * ratio
    return shaft, bearing_frequencies(b.n_balls, b.ball_diameter, b.pitch_diameter, np.degrees(b.contact_angle), shaft)


def _envelope(rec, machine):
    f_res = next(iter(machine.bearings.values())).pedestal.resonator_frequency
    # flat-top window: line amplitudes without scalloping loss (lines fall between the 0.5 Hz bins)
    return envelope_spectrum(rec.primary, rec.fs, (0.6 * f_res, min(1.4 * f_res, 0.45 * rec.fs)), window="flattop")


CASES = [("unsw_spur_gearbox", 10.0), ("unsw_spur_gearbox", 17.0), ("bearing_rig", 20.0), ("bearing_rig", 35.0)]
FAULT_LINE = {"bearing_outer_race": "bpfo", "bearing_inner_race": "bpfi", "bearing_ball": "two_bsf"}


@pytest.fixture(scope="module")
def runs():
    out = {}
    for preset, speed in CASES:
        for fault in ["healthy", *FAULT_LINE]:  # the pit alone on the track, its own spin slip off (test_excitation)
            pit = {"spin_slip": 0.0, "latitude": 0.0, "race_damage": 0.0} if fault == "bearing_ball" else {}
            out[preset, speed, fault] = _run(preset, speed, fault, **pit)
    return out


@pytest.mark.parametrize("preset,speed", CASES)
@pytest.mark.parametrize("fault", list(FAULT_LINE))
def test_dominant_envelope_line_at_fault_frequency(runs, preset, speed, fault):
    """Localized faults: the largest envelope line between 0.5 and 1.5 times the characteristic
    frequency sits at BPFO / BPFI / 2 BSF within 2 %, slip included."""
    m, rec = runs[preset, speed, fault]
    shaft, bf = _fault_frequencies(m, rec)
    target = getattr(bf, FAULT_LINE[fault])
    f, a = _envelope(rec, m)
    band = (f > 0.5 * target) & (f < 1.5 * target)
    found = f[band][np.argmax(a[band])]
    assert found == pytest.approx(target, rel=0.02), (found, target)


@pytest.mark.parametrize("preset,speed", CASES)
def test_modulation_sidebands(runs, preset, speed):
    """Inner-race lines carry shaft-rate sidebands, ball lines cage-rate sidebands (the load zone
    sweeps past the defect once per shaft / cage revolution): both sidebands are a sizeable share of
    the carrier and far above the healthy bearing's envelope there."""
    m, healthy = runs[preset, speed, "healthy"]
    fh, ah = _envelope(healthy, m)
    for fault, line, mod in (("bearing_inner_race", "bpfi", "shaft"), ("bearing_ball", "two_bsf", "ftf")):
        _, rec = runs[preset, speed, fault]
        shaft, bf = _fault_frequencies(m, rec)
        f0, fm = getattr(bf, line), shaft if mod == "shaft" else bf.ftf
        f, a = _envelope(rec, m)
        at = lambda f1, ff=f, aa=a: aa[np.abs(ff - f1) <= 0.01 * f0].max()  # noqa: E731
        for side in (f0 - fm, f0 + fm):
            assert at(side) > 0.2 * at(f0), (fault, side)
            assert at(side) > 10 * at(side, fh, ah), (fault, side)


@pytest.mark.parametrize("preset,speed", CASES)
def test_healthy_bearing_has_no_fault_lines(runs, preset, speed):
    """A healthy bearing's envelope at BPFO, BPFI and 2 BSF is at most a few per cent of the faulty
    bearing's line (what remains is the varying-compliance vibration of the ball passes)."""
    m, healthy = runs[preset, speed, "healthy"]
    fh, ah = _envelope(healthy, m)
    for fault, line in FAULT_LINE.items():
        _, rec = runs[preset, speed, fault]
        _, bf = _fault_frequencies(m, rec)
        f0 = getattr(bf, line)
        near = lambda f: np.abs(f / f0 - 1) < 0.02  # noqa: E731
        ff, af = _envelope(rec, m)
        assert ah[near(fh)].max() < 0.05 * af[near(ff)].max(), fault


def _band_power(rec, lo, hi):
    f, p = signal.welch(rec.primary, rec.fs, nperseg=4096)
    return p[(f > lo) & (f < hi)].sum()


def test_faults_raise_high_frequency_energy(runs):
    """Spall impacts excite the housing resonance: the 10-20 kHz band power rises by > 6 dB."""
    for preset, speed in CASES:
        _, healthy = runs[preset, speed, "healthy"]
        for fault in FAULT_LINE:
            rise = 10 * np.log10(_band_power(runs[preset, speed, fault][1], 10e3, 20e3) / _band_power(healthy, 10e3, 20e3))
            assert rise > 6.0, (preset, speed, fault, rise)


def test_housing_resonance_in_the_psd(runs):
    """The impacts of a spall ring the 15 kHz housing resonance (the coupled mode tuned to it)."""
    m, rec = runs["unsw_spur_gearbox", 10.0, "bearing_outer_race"]
    f, p = signal.welch(rec.primary, rec.fs, nperseg=4096)
    band = (f > 10e3) & (f < 22e3)
    assert f[band][np.argmax(p[band])] == pytest.approx(15e3, rel=0.03)
    freqs = rec.diagnostics["operating_point"].natural_frequencies()
    assert np.min(np.abs(freqs - 15e3)) < 1.0


def test_static_load_balance():
    """Mean mesh force = T / r_b within 1 % (statics and the dynamic mean of the simulation); each
    bearing of a midspan gear carries half of it; static transmission error = F / k_mean."""
    m = ideal_machine("unsw_spur_gearbox")
    rec = simulate(m, default_scenario(m, "healthy"), 1.0, 0)
    op = rec.diagnostics["operating_point"]
    r_b = gear_geometry(m.gears["pinion"]).base_radius
    force = m.operating.load_nm / r_b
    assert op.mesh_force[0] == pytest.approx(force, rel=1e-6)
    mean = rec.diagnostics["mean_force"]
    assert mean[-1] == pytest.approx(force, rel=0.01)
    for i in range(4):
        assert np.hypot(*mean[2 * i:2 * i + 2]) == pytest.approx(force / 2, rel=0.01)
        assert np.hypot(*op.bearing_force[i]) == pytest.approx(force / 2, rel=1e-6)
    k_mean = rec.params["derived"]["mesh_k_mean"][0]
    q_s = op.q_s
    delta = r_b * (q_s[op.model.index("pinion.theta")] - q_s[op.model.index("wheel.theta")]) + \
        q_s[op.model.index("pinion.centre.y")] - q_s[op.model.index("wheel.centre.y")]
    assert delta == pytest.approx(force / k_mean, rel=1e-6)


def _spectrum(x, fs):
    w = np.hanning(len(x))
    return np.fft.rfftfreq(len(x), 1 / fs), np.abs(np.fft.rfft(x * w)) * 2 / w.sum()


@pytest.mark.parametrize("fault,fields", [("gear_crack", {"severity": 0.5}), ("gear_crack", {"crack_depth": "1.5 mm"}),
                                          ("gear_spall", {"severity": 0.6, "spall_length": "3 mm"}),
                                          ("gear_chipped_tooth", {"severity": 0.3}), ("gear_missing_tooth", {}),
                                          ("gear_crack", {"severity": 0.5, "n_teeth": 3})])
def test_gear_fault_sidebands(fault, fields):
    """Mesh lines at GMF and harmonics; a faulty tooth adds shaft-rate sidebands around them (sensor
    noise and slip off: the healthy sidebands are those of the bearings' varying compliance only, not
    the smeared high harmonics of BPFO near GMF, 6 and 7 BPFO = 293 and 342 Hz)."""
    m = ideal_machine("unsw_spur_gearbox", {"sensors.casing_above_output_de.noise_floor": 0.0,
                                            **{f"bearings.{b}.slip": 0 for b in ("input_de", "input_nde", "output_de",
                                                                                  "output_nde")}})
    x = {}
    for kind, flds in (("healthy", {}), (fault, fields)):
        rec = simulate(m, default_scenario(m, kind, flds), 1.0, 3)
        x[kind] = _spectrum(rec.primary, rec.fs)
    gmf = 32 * m.operating.speed_hz
    f, a = x["healthy"]
    at = lambda spec, f0: spec[1][np.argmin(np.abs(spec[0] - f0))]  # noqa: E731
    floor = np.median(a[(f > 100) & (f < 2000)])
    for k in (1, 2):
        assert at(x["healthy"], k * gmf) > 30 * floor
    side = lambda spec: sum(at(spec, gmf + s * m.operating.speed_hz) for s in (-2, -1, 1, 2))  # noqa: E731
    assert side(x[fault]) > 5 * side(x["healthy"])


def test_cracked_tooth_softens_once_per_revolution():
    from datagen.sim.gear_mesh import mesh_stiffness
    from datagen.sim.scenario import GearFault

    m = ideal_machine("unsw_spur_gearbox")
    g = m.gears
    healthy = mesh_stiffness(g["pinion"], g["wheel"])
    cracked = mesh_stiffness(g["pinion"], g["wheel"], driven_faults=(GearFault("gear_crack", "wheel", tooth=5, severity=0.4),))
    changed = np.flatnonzero(~np.isclose(cracked.k, healthy.k)) / healthy.samples_per_mesh
    assert changed.size and np.all((changed >= 5) & (changed < 5 + healthy.contact_ratio))
    assert np.all(cracked.k <= healthy.k + 1e-6)


def test_speed_ramp_and_tacho():
    """Tacho rising edges follow the nominal shaft angle: revolutions = integral of the speed."""
    m = ideal_machine("unsw_spur_gearbox")
    sc = default_scenario(m, "bearing_outer_race")
    sc = dataclasses.replace(sc, speed=SpeedProfile(10.0, kind="ramp", end_speed_hz=20.0))
    rec = simulate(m, sc, 2.0, 0)
    edges = np.flatnonzero((rec.tacho[1:] >= 0.5) & (rec.tacho[:-1] < 0.5)) / rec.fs
    assert len(edges) in (29, 30, 31)  # 2 s at 10 -> 20 Hz: 30 revolutions
    periods = np.diff(edges)
    mid = (edges[1:] + edges[:-1]) / 2
    assert np.allclose(1 / periods, 10 + 5 * mid, rtol=0.01)
    assert np.all(np.isfinite(rec.primary))


def test_fluctuating_load_moves_the_mesh_force():
    m = ideal_machine("unsw_spur_gearbox")
    sc = default_scenario(m, "healthy")
    sc = dataclasses.replace(sc, load=LoadProfile(50.0, kind="fluctuating", amplitude=0.2, frequency_hz=1.0))
    rec = simulate(m, sc, 2.0, 0, Settings(record_forces=True))
    t, f = rec.diagnostics["t_internal"], rec.diagnostics["forces"][:, -1]
    keep = t >= 0
    a, b = np.linalg.lstsq(np.column_stack([np.sin(2 * np.pi * t[keep]), np.cos(2 * np.pi * t[keep]), np.ones(keep.sum())]),
                           f[keep], rcond=None)[0][:2]
    r_b = gear_geometry(m.gears["pinion"]).base_radius
    # quasi-static below the 6 Hz drive-train mode: amplitude within 10 % of 0.2 T / r_b
    assert np.hypot(a, b) == pytest.approx(0.2 * 50 / r_b, rel=0.1)


@pytest.mark.parametrize("fs_out", [12e3, 25.6e3, 51.2e3])
def test_output_rates(fs_out):
    over = {"operating.fs_out": fs_out, "operating.speed_hz": 20.0}
    if fs_out < 34e3:
        over.update({f"bearings.{b}.pedestal.resonator_frequency": 0.3 * fs_out for b in ("de", "nde")})
    m = ideal_machine("bearing_rig", over)
    rec = simulate(m, default_scenario(m, "bearing_outer_race"), 1.0, 0)
    assert rec.fs == fs_out and len(rec.primary) == int(fs_out) and len(rec.tacho) == int(fs_out)
    shaft, bf = _fault_frequencies(m, rec)
    f, a = envelope_spectrum(rec.primary, rec.fs, (0.15 * fs_out, 0.45 * fs_out), window="flattop")
    band = (f > 0.5 * bf.bpfo) & (f < 1.5 * bf.bpfo)
    assert f[band][np.argmax(a[band])] == pytest.approx(bf.bpfo, rel=0.02)


def test_structure_above_the_output_band_is_simulated_and_anti_aliased():
    """A 15 kHz housing resonance with a 12 kHz output: it rings in the internal signal (the step
    follows the model, not the output rate) and its aliases stay out of the output band."""
    m = ideal_machine("bearing_rig", {"operating.fs_out": 12e3})
    rec = simulate(m, default_scenario(m, "bearing_outer_race"), 0.5, 5, Settings(record_forces=True))
    d = rec.diagnostics
    fs_int = 1 / (d["t_internal"][1] - d["t_internal"][0])
    f, p = signal.welch(d["accel_internal"][:, 0], fs_int, nperseg=4096)
    f_r = m.bearings["de"].pedestal.resonator_frequency
    band = (f > 5e3) & (f < 40e3)
    assert abs(f[band][np.argmax(p[band])] / f_r - 1) < 0.1  # the resonance is there, the strongest above 5 kHz
    fo, po = signal.welch(rec.primary, rec.fs, nperseg=1024)
    # where 15 kHz would fold to without the anti-alias filter, the output has the internal PSD, no more
    alias = lambda ff: np.abs(ff - (f_r - rec.fs)) < 500  # noqa: E731
    assert po[alias(fo)].mean() == pytest.approx(p[alias(f)].mean(), rel=0.2)


def test_extended_faults_raise_high_frequency_psd():
    """The first seed's observation: extended (rough, 1/8 of the circumference) race faults raise the
    high-frequency PSD over a healthy bearing by several dB, the outer race (always in the load
    zone) more than the inner race."""
    m = ideal_machine("unsw_spur_gearbox")
    healthy = _band_power(simulate(m, default_scenario(m, "healthy"), 1.0, 2), 10e3, 20e3)
    rise = {}
    for fault in ("bearing_outer_race", "bearing_inner_race"):
        rec = simulate(m, default_scenario(m, fault, {"extent": "extended"}), 1.0, 2)
        assert rec.labels["fault_extent"] == "extended"
        rise[fault] = 10 * np.log10(_band_power(rec, 10e3, 20e3) / healthy)
    assert rise["bearing_inner_race"] > 3.0
    assert rise["bearing_outer_race"] > rise["bearing_inner_race"]


def test_tooth_separation_and_back_flank_contact():
    """Healthy and loaded, the teeth never separate; with a missing tooth the pair loses all stiffness
    in single contact, the teeth part, cross the backlash and strike the back flank (negative mesh
    force), once per revolution."""
    m = ideal_machine("unsw_spur_gearbox")
    forces = {}
    for fault in ("healthy", "gear_missing_tooth"):
        rec = simulate(m, default_scenario(m, fault), 0.5, 0, Settings(record_forces=True))
        forces[fault] = rec.diagnostics["forces"][:, -1]
    assert np.all(forces["healthy"] > 0)
    f = forces["gear_missing_tooth"]
    assert np.any(f == 0) and np.any(f < 0)
    h = 1 / (4 * m.operating.fs_out)
    parted = np.flatnonzero(np.diff((f <= 0).astype(int)) == 1) * h  # start of each loss of contact
    revolutions = np.unique(np.floor(parted * m.operating.speed_hz))
    assert len(revolutions) >= 4  # in (nearly) every revolution of the 0.5 s record


def test_fault_on_another_bearing_and_row():
    m = ideal_machine("unsw_spur_gearbox")
    sc = default_scenario(m, "bearing_inner_race", {"bearing": "input_de", "row": 1, "angle": "30 deg"})
    rec = simulate(m, sc, 0.5, 0)
    assert rec.labels["fault_component"] == "input_de/row1"
    healthy = simulate(m, default_scenario(m, "healthy"), 0.5, 0)
    assert _band_power(rec, 10e3, 20e3) > _band_power(healthy, 10e3, 20e3)
    with pytest.raises(ValueError, match="row"):
        default_scenario(m, "bearing_inner_race", {"row": 2})


def spring_matrix(n: int, springs) -> np.ndarray:
    """Stiffness matrix of ``n`` coordinates joined by springs ``(i, j, k)``; ``j`` None grounds ``i``."""
    K = np.zeros((n, n))
    for i, j, k in springs:
        K[i, i] += k
        if j is not None:
            K[j, j] += k
            K[i, j] -= k
            K[j, i] -= k
    return K


def test_assembled_pedestals_have_the_hand_built_frequencies():
    """The lateral support assembled by the simulator against the one built by hand from the preset: per
    direction, the casing mode (m_c on m_c (2 pi f_c)^2 to ground) carrying each bearing's pedestal (m_p on
    k_p), and in y each pedestal's resonator (m_r on m_r (2 pi f_r)^2). Without the (nonlinear) bearings
    the shafts do not touch them, so each of these eigenfrequencies is one of the model's: on the bearing
    rig 82.2, 2516 and 2757 Hz in x; 122.7, 2048, 2336, 18,429 and 18,430 Hz in y."""
    from scipy.linalg import eigh

    from datagen.sim.lpm import assemble

    machine = load_machine("bearing_rig")
    casing = {m.direction: m for m in machine.casing.modes}
    expected = []
    for d in "xy":
        masses, springs = [casing[d].mass], [(0, None, casing[d].mass * (2 * np.pi * casing[d].frequency) ** 2)]
        for b in machine.bearings.values():
            p = b.pedestal
            masses.append(p.mass)
            springs.append((len(masses) - 1, 0, p.stiffness))
            if d == "y":
                masses.append(p.resonator_mass)
                springs.append((len(masses) - 1, len(masses) - 2, p.resonator_mass * (2 * np.pi * p.resonator_frequency) ** 2))
        expected += list(np.sqrt(eigh(spring_matrix(len(masses), springs), np.diag(masses), eigvals_only=True))
                         / (2 * np.pi))
    model = assemble(machine)
    mass = np.diag(model.M) if model.M.ndim == 1 else model.M
    full = np.sqrt(np.clip(eigh(model.K, mass, eigvals_only=True), 0, None)) / (2 * np.pi)
    print("hand-built:", np.round(expected, 1))
    assert len(expected) == 8 and 2000 < expected[1] < expected[2] < 3000 and expected[-1] > 15e3
    for f in expected:
        assert np.min(np.abs(full / f - 1)) < 1e-9, f


def test_assembled_drive_train_has_the_torsional_chain_frequencies():
    """The model's M and K, assembled by the simulator, against the drive train built by hand from
    the preset: the chain of rotor inertias J_i joined by links k_i, the motor rotor held by the
    speed controller's spring. On the bearing rig (no gears, so torsion is uncoupled from bending)
    each of the chain's eigenfrequencies (30.5, 87.3, 126.8 and 832 Hz) is one of the model's."""
    from scipy.linalg import eigh

    machine = load_machine("bearing_rig")
    tor = machine.torsion
    names = list(tor.rotors)
    K = spring_matrix(len(names), [(names.index(link.a), names.index(link.b), link.stiffness) for link in tor.links]
                      + [(names.index(tor.motor), None, tor.motor_stiffness)])
    chain = np.sqrt(eigh(K, np.diag([r.inertia for r in tor.rotors.values()]), eigvals_only=True)) / (2 * np.pi)
    model = simulate(machine, default_scenario(machine), 0.01, 0, Settings(record_forces=True)).diagnostics[
        "operating_point"].model
    mass = np.diag(model.M) if model.M.ndim == 1 else model.M
    full = np.sqrt(np.clip(eigh(model.K, mass, eigvals_only=True), 0, None)) / (2 * np.pi)
    assert len(chain) == 4 and chain[0] > 10
    for f in chain:
        assert np.min(np.abs(full / f - 1)) < 1e-9, f

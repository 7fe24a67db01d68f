"""What the presets' defaults must look like to be taken for a real machine (ranges from measured
recordings of public bearing rigs, see docs/realism.md), and faults visible where real ones are."""
import numpy as np
import pytest

from datagen.diagnostics.realism import envelope_band, fault_lines, line_prominence, machine_geometry
from datagen.diagnostics import envelope_spectrum
from datagen.machines.load import load_machine
from datagen.sim.simulate import default_scenario, simulate


def spectrum_prominence(x, fs, f0, tol=0.03):
    f = np.fft.rfftfreq(len(x), 1 / fs)
    s = np.abs(np.fft.rfft((x - x.mean()) * np.hanning(len(x))))
    return line_prominence(f, s, f0, tol).prominence


def envelope_lines(rec, machine):
    lines = fault_lines(machine_geometry(machine), rec.labels["speed_hz"])
    f, s = envelope_spectrum(rec.primary, rec.fs, envelope_band(rec.fs))
    return {name: line_prominence(f, s, f0).prominence for name, f0 in lines.items()}


@pytest.fixture(scope="module")
def rig_healthy():
    m = load_machine("bearing_rig")
    return m, simulate(m, default_scenario(m), 1.0, seed=5)


def test_healthy_rig_is_not_a_quiet_line_spectrum(rig_healthy):
    m, rec = rig_healthy
    assert spectrum_prominence(rec.primary, rec.fs, rec.labels["speed_hz"]) > 10  # 1X from unbalance
    from scipy.stats import kurtosis

    assert kurtosis(rec.primary, fisher=False) < 4.5  # near Gaussian, as measured healthy machines


@pytest.mark.parametrize("machine", ["bearing_rig", "unsw_spur_gearbox"])
def test_healthy_envelope_lines_stay_below_3(machine):
    m = load_machine(machine)
    rec = simulate(m, default_scenario(m), 1.0, seed=11)
    assert max(envelope_lines(rec, m).values()) < 3


@pytest.mark.parametrize("angle", [90, 180])
def test_outer_race_spall_away_from_the_load_zone_is_weaker_but_visible(rig_healthy, angle):
    m, healthy = rig_healthy
    fault = simulate(m, default_scenario(m, "bearing_outer_race", {"size": 0.178e-3, "angle": np.radians(angle)}),
                     1.0, seed=5)
    centred = simulate(m, default_scenario(m, "bearing_outer_race", {"size": 0.178e-3}), 1.0, seed=5)
    ratio = np.std(fault.primary) / np.std(healthy.primary)
    assert 1.5 < ratio < np.std(centred.primary) / np.std(healthy.primary)
    assert fault.checks["fault_visibility"] > 0.05


def test_a_spall_no_ball_reaches_has_zero_visibility():
    """With clearance and the rotor's weight only, the top of the outer race carries no ball: the
    label cannot be seen, and the self-check says so."""
    m = load_machine("bearing_rig", {"bearings.de.radial_clearance": "10 um"})
    healthy = simulate(m, default_scenario(m), 0.5, seed=5)
    top = simulate(m, default_scenario(m, "bearing_outer_race", {"angle": np.pi}), 0.5, seed=5)
    assert top.checks["fault_visibility"] < 1e-6
    assert np.std(top.primary) == pytest.approx(np.std(healthy.primary), rel=1e-3)
    assert healthy.checks["fault_visibility"] == 0.0


@pytest.mark.parametrize("fs_out", [12e3, 20e3])
def test_presets_simulate_at_the_common_public_rates(fs_out):
    m = load_machine("bearing_rig", {"operating.fs_out": fs_out})
    rec = simulate(m, default_scenario(m, "bearing_inner_race"), 0.2, seed=1)
    assert rec.fs == fs_out and len(rec.primary) == int(0.2 * fs_out)
    internal = rec.params["settings"]["oversampling"] * fs_out
    top = max(rec.params["derived"]["natural_frequencies_hz"])
    assert internal >= 10 * top  # the step follows the model, not the output rate

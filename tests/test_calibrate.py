"""datagen calibrate: its fits against closed forms and the simulator's own filters, and the whole
command on recordings simulated from a known machine (known path modes, background and speed), which
it must recover: resonance frequencies within 2 %, damping within 20 %, background level within 1 dB.
Bad input is one line on stderr, exit 2, nothing written. Synthetic data only."""
import dataclasses
import json
import os

import numpy as np
import pytest
import yaml
from scipy.signal import welch

from cli_runner import run
from datagen.calibrate.background import Background, background_psd, line_amplitudes
from datagen.calibrate.path import Spectra, fit_path, path_gain
from datagen.calibrate.speed import speed_from_spectrum, speed_from_tacho
from datagen.cli import main
from datagen.dataset.importers import Source, import_recordings
from datagen.machines.load import describe_machine, load_machine
from datagen.machines.schema import PathMode, Sensor, TransferPath
from datagen.sim.sensors import PathFilter, coloured_noise, tacho_pulses, tones
from datagen.sim.simulate import default_scenario, simulate
from test_cli_errors import assert_one_line_error, tree
from test_sensors import _response

MODES = (PathMode(1500.0, 0.03, 0.5), PathMode(3200.0, 0.02, 0.8), PathMode(5200.0, 0.04, 1.0))
LEVEL, EXPONENT = 0.3, 1.0  # the coloured background, m/s^2 rms and 1/f^a
BASE = ["--machine", "uestc_rig"]  # the known machine's preset, its drawn path and housing modes included


# ------------------------------------------------------------------------------------------ closed forms


def test_path_gain_is_the_simulators_path_filter():
    fs = 192e3
    path = PathFilter(Sensor("de.pedestal", path=TransferPath(modes=MODES)), fs, np.random.default_rng(0))
    freqs = np.array([200.0, 1500.0, 2500.0, 3200.0, 5200.0, 7000.0])
    assert np.allclose(_response(path, fs, freqs) ** 2, path_gain(freqs, MODES), rtol=0.03)


@pytest.mark.parametrize("exponent", [0.0, 0.7, 1.0, 2.0])
def test_background_psd_is_that_of_the_coloured_noise_and_floor(exponent):
    fs, n = 20e3, 400_000
    rng = np.random.default_rng(1)
    x = coloured_noise(rng, n, fs, 0.5, exponent) + rng.normal(0.0, 0.05, n)
    f, p = welch(x, fs, nperseg=4096)
    keep = (f > 50) & (f < 9e3)
    ratio = p[keep] / background_psd(f[keep], fs, Background(0.5, exponent, 0.05))
    blocks = ratio[:len(ratio) // 32 * 32].reshape(-1, 32).mean(axis=1)  # 32 bins each: 0.06 dB of scatter
    assert np.max(np.abs(10 * np.log10(blocks))) < 0.5  # 1/f^2: the realised variance and leakage, 0.4 dB


def test_speed_from_tacho_and_from_the_spectrum():
    fs = 20e3
    t = np.arange(int(4 * fs)) / fs
    assert speed_from_tacho(tacho_pulses(lambda tt: 23.71 * tt, t, fs), fs) == pytest.approx(23.71, rel=1e-6)
    with pytest.raises(ValueError, match="tacho: 0 pulse"):
        speed_from_tacho(np.zeros(1000), fs)
    rng = np.random.default_rng(2)
    # a stronger line at 1.08 x nominal has no 2X: the 1X (and its 2X) is found 6 % below the nominal
    x = (0.05 * np.sin(2 * np.pi * 15.04 * t) + 0.03 * np.sin(2 * np.pi * 30.08 * t) + 0.2 * np.sin(2 * np.pi * 17.28 * t)
         + rng.normal(0, 0.05, t.size))
    assert speed_from_spectrum(x, fs, 16.0) == pytest.approx(15.04, abs=0.02)
    with pytest.raises(ValueError, match="fewer than 10 revolutions"):
        speed_from_spectrum(x[:1000], fs, 16.0)


def test_line_amplitudes_between_bins():
    fs = 10e3
    t = np.arange(50_000) / fs
    x = tones(t, [50.07, 150.2], [0.2, 0.05], [0.3, 1.0]) + np.random.default_rng(3).normal(0, 0.01, t.size)
    lines = line_amplitudes(x, fs, [50.0, 150.0, 250.0])
    assert lines.amplitude[:2] == pytest.approx([0.2, 0.05], rel=0.005)
    assert lines.prominence[0] > 50 and lines.prominence[2] < 5


def test_fit_path_recovers_modes_and_background_of_a_synthetic_psd():
    """PSDs made by the model itself, with Welch-like scatter: the fit finds the modes, scales and levels."""
    fs = 20e3
    f = np.arange(4097) * fs / 8192
    structure = 1e-6 * (1 + (f / 2000.0) ** 2) / (1 + (f / 6000.0) ** 4)
    rng = np.random.default_rng(4)
    truth = [(1.0, Background(0.2, 1.2, 0.01)), (2.0, Background(0.3, 0.8, 0.01))]
    spectra = []
    for scale, b in truth:
        p = scale * path_gain(f, MODES) * structure + background_psd(f, fs, b)
        spectra.append(Spectra(f, p * rng.gamma(40, 1 / 40, f.size), structure, fs))
    fit = fit_path(spectra, (20.0, 8000.0))
    assert len(fit.modes) == 3
    for got, want in zip(fit.modes, MODES):
        assert got.frequency == pytest.approx(want.frequency, rel=0.005)
        assert got.damping_ratio == pytest.approx(want.damping_ratio, rel=0.1)
        assert got.participation == pytest.approx(want.participation, rel=0.1)
    assert fit.scales == pytest.approx([1.0, 2.0], rel=0.1)
    assert [b.level for b in fit.backgrounds] == pytest.approx([0.2, 0.3], rel=0.05)
    assert fit.residual_db < 0.5


# ------------------------------------------------------------------------------------------ the command


def known_machine():
    """uestc_rig without its drawn path and housing modes (a random draw in every recording), with the
    three known fixed ones: one machine, what is measured."""
    base = load_machine("uestc_rig", {"sensors.accel.path.n_modes": 0, "sensors.accel.path.housing.n_modes": 0})
    s = base.sensors["accel"]
    return dataclasses.replace(base, sensors={"accel": dataclasses.replace(s, path=dataclasses.replace(s.path,
                                                                                                      modes=MODES))})


@pytest.fixture(scope="module")
def measured(tmp_path_factory):
    """Two healthy recordings of the known machine (3 s, a measured tacho, a coloured background and a
    50 Hz line), labelled with a nominal speed 4 % off, and a noise recording labelled outer_race
    that calibration must leave out."""
    tmp = tmp_path_factory.mktemp("measured")
    machine = known_machine()
    sources = []
    for i in range(2):
        rec = simulate(machine, default_scenario(machine), 3.0, 10 + i)
        t = np.arange(len(rec.tacho)) / rec.fs
        x = (rec.accel["accel"] + coloured_noise(np.random.default_rng(i), len(t), rec.fs, LEVEL, EXPONENT)
             + tones(t, [50.0, 100.0, 150.0], [0.2, 0.1, 0.2 / 3], [0.0, 1.0, 2.0]))
        np.savez(tmp / f"healthy_{i}.npz", accel=x, tacho=rec.tacho)
        sources.append(Source(str(tmp / f"healthy_{i}.npz"), label="healthy", fs_hz=rec.fs, speed_hz=16.0,
                              load_nm=0.2, key="accel", tacho_key="tacho"))
    np.save(tmp / "outer.npy", np.random.default_rng(9).normal(0, 5.0, 60000))
    sources.append(Source(str(tmp / "outer.npy"), label="outer_race", fs_hz=20e3, speed_hz=16.0, load_nm=0.2))
    import_recordings(sources, str(tmp / "ds"), progress=False)
    return tmp / "ds"


@pytest.fixture(scope="module")
def calibrated(measured, tmp_path_factory):
    out = tmp_path_factory.mktemp("calibrated")
    argv = ["calibrate", str(measured), *BASE, "--out", str(out / "machine.yaml"), "--manifest-out",
            str(out / "faults.yaml"), "--report", str(out / "report"), "--margin", "0", "--jobs", "1"]
    assert main(argv) == 0
    return out


def test_calibration_recovers_the_known_machine(calibrated):
    machine = load_machine(str(calibrated / "machine.yaml"))
    path = machine.sensors["accel"].path
    assert path.n_modes == 0 and path.housing.n_modes == 0 and len(path.modes) == len(MODES)
    for got, want in zip(path.modes, MODES):
        assert got.frequency == pytest.approx(want.frequency, rel=0.02)
        assert got.damping_ratio == pytest.approx(want.damping_ratio, rel=0.2)
    truth = known_machine()
    assert machine.operating.speed_hz == pytest.approx(truth.operating.speed_hz, rel=1e-3)  # from the tacho
    manifest = yaml.safe_load((calibrated / "faults.yaml").read_text())
    lo, hi = manifest["noise"]["coloured"]["level"]["log_uniform"]  # margin 0: the two recordings' levels
    assert abs(20 * np.log10(lo / LEVEL)) < 1 and abs(20 * np.log10(hi / LEVEL)) < 1
    lo, hi = manifest["noise"]["coloured"]["exponent"]["uniform"]
    assert EXPONENT - 0.2 < lo <= hi < EXPONENT + 0.2
    assert manifest["noise"]["line"]["frequency_hz"] == 50.0 and manifest["noise"]["line"]["harmonics"] == 3
    assert manifest["noise"]["line"]["amplitude"]["log_uniform"] == pytest.approx([0.2, 0.2], rel=0.1)
    density = machine.background.force_density / truth.background.force_density
    assert abs(20 * np.log10(density)) < 1.5  # the structure's excitation: the same machine


def test_every_fitted_value_says_where_it_comes_from(calibrated):
    rows = {p: s for p, _, _, s in describe_machine(str(calibrated / "machine.yaml"))}
    fitted = [p for p in rows if ".path.modes." in p] + ["sensors.accel.noise_floor", "background.force_density",
                                                          "sensors.accel.path.n_modes",
                                                          "sensors.accel.path.housing.n_modes"]
    for p in fitted:
        assert rows[p].startswith("fitted to 2 recordings, ") and " dB (" in rows[p], (p, rows[p])
    assert rows["operating.speed_hz"].startswith("fitted to 2 recordings") and "from the tacho" in rows["operating.speed_hz"]
    assert rows["sensors.accel.path.n_modes"].count("replace") == 1
    assert rows["sensors.accel.path.housing.n_modes"].count("replace") == 1
    assert rows["operating.fs_out"].startswith("the recordings' sample rate")
    assert rows["bearings.test.n_balls"].startswith("[A] the envelope lines")  # the preset's, kept


def test_the_manifest_validates_and_builds(calibrated, capsys, tmp_path):
    code, out, err = run(capsys, "validate", str(calibrated / "faults.yaml"))
    assert code == 0, err
    assert "4 classes" in out and "randomized machine parameters" in out
    manifest = yaml.safe_load((calibrated / "faults.yaml").read_text())
    assert manifest["randomize"]["sensors.accel.path.modes.0.frequency"]["uniform"][0] == pytest.approx(1500, rel=0.02)
    manifest.update(samples_per_class=1, classes=manifest["classes"][:2], min_fault_visibility=None)
    manifest["signal"]["duration_s"] = 0.05
    manifest["machine"]["preset"] = str(calibrated / "machine.yaml")
    tiny = tmp_path / "tiny.yaml"
    tiny.write_text(yaml.safe_dump(manifest))
    code, out, err = run(capsys, "build", str(tiny), "--out", str(tmp_path / "ds"), "--jobs", "1", "--quiet")
    assert code == 0, err
    info = json.loads((tmp_path / "ds" / "dataset.json").read_text())
    assert info["n_errors"] == 0 and sum(n for split in info["counts"].values() for n in split.values()) == 2


def test_the_report_overlays_measured_and_simulated_healthy(calibrated):
    report = calibrated / "report"
    assert (report / "psd.png").stat().st_size > 10_000
    res = json.loads((report / "residuals.json").read_text())
    assert res["recordings"] == 2 and len(res["bands_hz"]) == len(res["fit_db"]) == len(res["simulated_db"])
    assert max(abs(v) for v in res["simulated_db"]) < 1.5 and res["simulated_rms_db"] < 2.0
    assert "| all (rms) |" in (report / "calibration.md").read_text()


# ------------------------------------------------------------------------------------------ bad input


def only_faults(tmp):
    np.save(tmp / "o.npy", np.random.default_rng(0).normal(size=30000))
    import_recordings([Source(str(tmp / "o.npy"), label="outer_race", fs_hz=20e3, speed_hz=16, load_nm=0)],
                      str(tmp / "faulty"), progress=False)
    return tmp / "faulty"


@pytest.mark.parametrize("case, message", [
    ("missing", "no such dataset folder"),
    ("no_healthy", "no recording labelled healthy (labels: outer_race); calibrate from all of them with --unlabelled"),
    ("unknown_key", "sensors.accel.path: unknown key 'nmodes'"),
    ("no_folder", "the folder"),
    ("out_is_folder", "--out"),
    ("out_extension", "--out"),
    ("report_is_file", "--report"),
    ("fault_field", "--set fault.size: calibration fits a machine"),
    ("no_permission", "--out: cannot write into"),
    ("no_excitation", "background.force_density: 0 in uestc_rig, and no race waviness, roughness or ball size spread"),
])
def test_bad_input_is_one_line_exit_2_and_nothing_written(case, message, capsys, tmp_path, monkeypatch):
    (tmp_path / "notes.txt").write_text("mine")
    data = str(only_faults(tmp_path)) if case == "no_healthy" else str(tmp_path / "nope")
    out = tmp_path / "m.yaml"
    extra = []
    if case == "unknown_key":
        extra = ["--set", "sensors.accel.path.nmodes=0"]
    elif case == "no_folder":
        out = tmp_path / "missing" / "m.yaml"
    elif case == "out_is_folder":
        (tmp_path / "folder.yaml").mkdir()
        out = tmp_path / "folder.yaml"
    elif case == "out_extension":
        out = tmp_path / "m.json"
    elif case == "report_is_file":
        extra = ["--report", str(tmp_path / "notes.txt")]
    elif case == "fault_field":
        extra = ["--set", "fault.size=1mm"]
    elif case == "no_permission":
        monkeypatch.setattr(os, "access", lambda path, mode: False)
    elif case == "no_excitation":
        for key in ["background.force_density"] + [f"bearings.{b}.surface.{f}" for b in ("test", "support")
                                                   for f in ("waviness", "roughness", "ball_size_spread")]:
            extra += ["--set", f"{key}=0"]
    before = tree(tmp_path)
    code, stdout, err = run(capsys, "calibrate", data, *BASE, *extra, "--out", str(out), "--manifest-out",
                            str(tmp_path / "f.yaml"))
    assert_one_line_error(code, err, message)
    assert stdout == "" and tree(tmp_path) == before
    if case == "missing":
        assert str(tmp_path / "nope") in err


def test_cli_calibrate_shows_its_progress(measured, tmp_path, capsys, monkeypatch):
    """A bar over the structure's simulations (two passes per recording) and the fits (the joint one and
    each recording's): 2 x 2 + 3 steps for two recordings."""
    from datagen import progress

    monkeypatch.setattr(progress, "DELAY_S", 0)  # the bar shows at once
    code, _, err = run(capsys, "calibrate", str(measured), *BASE, "--out", str(tmp_path / "m.yaml"), "--jobs", "2")
    assert code == 0 and "calibrate" in err and "7/7" in err

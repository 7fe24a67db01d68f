"""Realism statistics (closed-form checks), the per-class summary and comparison, and ``datagen realism``
end to end on two tiny datasets made here: a "simulated" one written with the bearing_rig machine in its
params, a "measured" one through ``datagen import`` of .npy files."""
import json

import numpy as np
import pandas as pd
import pytest
from cli_runner import run

from datagen.dataset import storage
from datagen.diagnostics.realism import (
    BANDS_HZ,
    BearingGeometry,
    band_shares,
    class_pairs,
    class_summary,
    compare,
    envelope_band,
    fault_lines,
    line_prominence,
    recording_statistics,
    shaft_modulation,
    spectral_flatness,
)
from datagen.diagnostics import envelope_spectrum
from datagen.machines.load import load_machine
from datagen.machines.schema import machine_to_dict

FS = 48000.0
N = 24000  # 0.5 s
SPEED_HZ = 30.0
RIG = BearingGeometry(9, 7.94e-3, 39.04e-3)  # the SKF 6205 of the bearing_rig preset
LINES = fault_lines(RIG, SPEED_HZ)


def tone(f, n=N, fs=FS):
    return np.sin(2 * np.pi * f * np.arange(n) / fs)


def impacts(rate, n=N, fs=FS, seed=0, amplitude=1.0, noise=0.05):
    """White noise plus a 6 kHz resonance struck ``rate`` times a second."""
    rng = np.random.default_rng(seed)
    t = np.arange(200) / fs
    ring = np.exp(-t / 5e-4) * np.sin(2 * np.pi * 6e3 * t)
    pulses = np.zeros(n)
    pulses[np.round(np.arange(0, n / fs, 1 / rate) * fs).astype(int)] = amplitude
    return np.convolve(pulses, ring)[:n] + noise * rng.normal(size=n)


# ------------------------------------------------------------------------------------------- statistics


def test_sine_crest_factor_and_kurtosis():
    s = recording_statistics(tone(50.0), FS)  # 25 whole periods, peaks sampled
    assert s["crest_factor"] == pytest.approx(np.sqrt(2), rel=1e-6)
    assert s["kurtosis"] == pytest.approx(1.5, rel=1e-6)
    assert s["rms"] == pytest.approx(1 / np.sqrt(2), rel=1e-6)
    assert not any(k.startswith("prominence") for k in s)


def test_spectral_flatness_of_noise_and_tone():
    assert spectral_flatness(np.random.default_rng(1).normal(size=2**16), FS) > 0.95
    assert spectral_flatness(tone(1234.5), FS) < 0.01
    with pytest.raises(ValueError, match="fewer than two Welch bins"):
        spectral_flatness(tone(100.0), FS, band=(100.0, 105.0))


def test_high_band_kurtosis_sees_impacts_not_the_low_band():
    """Gaussian vibration has kurtosis 3 in the demodulation band; a struck 6 kHz resonance far above
    it; a 50 Hz tone with the same noise is still 3 there (the tone alone would be 1.5 overall)."""
    rng = np.random.default_rng(3)
    noise = rng.normal(size=N)
    assert recording_statistics(noise, FS)["kurtosis_high"] == pytest.approx(3.0, abs=0.15)
    assert recording_statistics(impacts(40.0, noise=0.01), FS)["kurtosis_high"] > 30
    assert recording_statistics(100 * tone(50.0) + noise, FS)["kurtosis_high"] == pytest.approx(3.0, abs=0.15)
    assert "kurtosis_high" not in recording_statistics(noise, 4e3)  # no demodulation band below 4.44 kHz


def test_band_shares_of_a_tone():
    shares = band_shares(tone(7e3), FS)
    assert shares.sum() == pytest.approx(1.0) and shares[2] > 0.999
    low = band_shares(tone(3e3, fs=16e3), 16e3)  # limited to fs/2 = 8 kHz: the 10-20 kHz band does not exist
    assert low[1] > 0.999 and np.nansum(low) == pytest.approx(1.0) and np.isnan(low[3])
    keys = [k for k in recording_statistics(tone(7e3), FS) if k.startswith("band_")]
    assert keys == ["band_0-1kHz", "band_1-5kHz", "band_5-10kHz", "band_10-20kHz"] and len(keys) == len(BANDS_HZ)


def test_envelope_line_at_bpfo_and_not_at_bpfi():
    x = impacts(LINES["bpfo"], n=48000)
    s = recording_statistics(x, FS, LINES)
    assert s["prominence_bpfo"] > 20 and s["prominence_bpfi"] < 5 and s["prominence_two_bsf"] < 5
    freqs, ses = envelope_spectrum(x, FS, envelope_band(FS))
    line = line_prominence(freqs, ses, LINES["bpfo"])
    assert abs(line.frequency - LINES["bpfo"]) <= 1.0 and line.prominence == pytest.approx(s["prominence_bpfo"])
    with pytest.raises(ValueError, match="1.5 f0"):
        line_prominence(freqs, ses, 20e3)
    with pytest.raises(ValueError, match="fs > 4444"):
        envelope_band(4000.0)


@pytest.mark.parametrize("m", [0.1, 0.5, 1.0])
def test_shaft_modulation_of_an_am_carrier_is_its_closed_form(m):
    """(1 + m cos 2 pi fr t) cos 2 pi fc t: squared envelope 1 + m^2/2 + 2m cos ..., depth 2m / (1 + m^2/2);
    the same carrier unmodulated reads about 0 (the Hann-free spectrum's leakage only)."""
    t = np.arange(N) / FS
    carrier = np.sin(2 * np.pi * 6e3 * t)
    assert shaft_modulation((1 + m * np.cos(2 * np.pi * SPEED_HZ * t)) * carrier, FS, SPEED_HZ) == pytest.approx(
        2 * m / (1 + m * m / 2), rel=1e-3)
    assert shaft_modulation(carrier, FS, SPEED_HZ) < 1e-3


def test_shaft_modulation_tells_one_strike_a_revolution_from_a_steady_train():
    """One strike a revolution (an inner race with a narrow load zone) is deep: each harmonic of a train of
    short strikes is twice its mean, less the noise's share of the mean (1.34 here). A steady train at BPFO,
    whose rate is no shaft harmonic, reads about 0.01. recording_statistics reports it given the shaft rate."""
    steady = recording_statistics(impacts(LINES["bpfo"], n=48000), FS, LINES, SPEED_HZ)["modulation_shaft"]
    once = recording_statistics(impacts(SPEED_HZ, n=48000), FS, LINES, SPEED_HZ)["modulation_shaft"]
    assert steady < 0.1 < 0.8 < once
    assert "modulation_shaft" not in recording_statistics(impacts(SPEED_HZ), FS, LINES)
    with pytest.raises(ValueError, match="two periods"):
        shaft_modulation(tone(6e3, n=1000), FS, SPEED_HZ)


# ------------------------------------------------------------------------------------- summary, comparison


def test_class_pairs_accept_fault_types_and_short_names():
    sim = {"healthy": "healthy", "or_2mm": "bearing_outer_race", "ir": "bearing_inner_race", "crack": "gear_crack"}
    meas = {"normal": "unknown", "outer_race": "unknown", "IR7": "bearing_inner_race", "other": "unknown"}
    assert class_pairs(sim, meas) == [("healthy", "normal"), ("or_2mm", "outer_race"), ("ir", "IR7")]
    assert class_pairs({"x": "unknown"}, {"x": "unknown"}) == [("x", "x")]
    assert class_pairs({"x": "unknown"}, {"y": "unknown"}) == []


def test_summary_and_comparison_flags():
    sim = pd.DataFrame({"label_name": ["healthy"] * 3 + ["fault"] * 3,
                        "rms": [1.0, 2.0, 3.0, 4.0, 6.0, 8.0], "kurtosis": [3.0, 3.1, 3.2, 9.0, 10.0, 11.0]})
    s = class_summary(sim, healthy="healthy")
    assert list(s.loc["fault"].index) == ["rms", "kurtosis", "rms_re_healthy"]
    assert s.loc[("fault", "rms"), "median"] == 6.0 and s.loc[("fault", "rms_re_healthy"), "median"] == 3.0
    assert s.loc[("healthy", "kurtosis")].tolist() == [3.0, 3.1, 3.2]
    # measured: known ranges; the simulated fault median rms (6) is outside [10, 20], its kurtosis (10) inside [8, 12]
    meas = pd.DataFrame({"label_name": ["normal"] * 2 + ["outer_race"] * 2,
                         "rms": [5.0, 5.0, 10.0, 20.0], "kurtosis": [2.0, 4.0, 8.0, 12.0]})
    m = class_summary(meas, healthy="normal")
    table = compare(s, m, [("healthy", "normal"), ("fault", "outer_race")]).set_index(["simulated", "statistic"])
    assert table.loc[("fault", "rms"), ["meas_min", "meas_max"]].tolist() == [10.0, 20.0]
    assert table.loc[("fault", "rms"), "inside"] == False  # noqa: E712 (numpy bool)
    assert table.loc[("fault", "kurtosis"), "inside"] == True  # noqa: E712
    assert table.loc[("fault", "rms_re_healthy"), "inside"] == True  # noqa: E712 (3 in [2, 4])
    assert table.loc[("healthy", "kurtosis"), "inside"] == True  # noqa: E712
    with pytest.raises(ValueError, match="no class in common"):
        compare(s, m, [])
    with pytest.raises(ValueError, match="healthy class"):
        class_summary(sim, healthy="normal")


# ------------------------------------------------------------------------------------------------- CLI


def simulated_dataset(path, per_class=3):
    """Rows in the shard schema with the bearing_rig machine in params: healthy noise and outer-race impacts."""
    machine = machine_to_dict(load_machine("bearing_rig"))
    rows = []
    for label, (name, fault) in enumerate([("healthy", "healthy"), ("outer_race_1mm", "bearing_outer_race")]):
        for i in range(per_class):
            seed = 10 * label + i
            x = impacts(LINES["bpfo"], seed=seed) if label else 0.05 * np.random.default_rng(seed).normal(size=N)
            rows.append({"sample_id": f"{name}-{i}", "index": len(rows), "split": "train", "label": label,
                         "label_name": name, "fault_type": fault, "fault_component": "none", "fault_extent": "none",
                         "fault_size_mm": float(label), "fault_depth_mm": 0.0, "fault_severity": 0.0,
                         "speed_hz": SPEED_HZ, "load_nm": 0.0, "fs_hz": FS, "seed": seed,
                         "params": json.dumps({"machine": machine}), "accel": x.astype(np.float32),
                         "tacho": np.zeros(N, np.float32)})
    schema = storage.row_schema(N, ["de_accel"], label_names=["healthy", "outer_race_1mm"])
    storage.write_shard(path / "data" / "train-00000-of-00001.parquet", rows, schema)
    return path


def measured_dataset(capsys, tmp_path, name, labels=("normal", "outer_race")):
    """``datagen import`` of .npy files: two recordings per label, the outer race with impacts at BPFO."""
    out = tmp_path / name
    for k, label in enumerate(labels):
        files = []
        for i in range(2):
            x = (impacts(LINES["bpfo"], seed=100 + i, amplitude=1.5) if k
                 else 0.04 * np.random.default_rng(i).normal(size=N))
            files.append(tmp_path / f"{name}-{label}-{i}.npy")
            np.save(files[-1], x)
        code, _, err = run(capsys, "import", *map(str, files), "--label", label, "--fs", str(FS),
                           "--speed-hz", str(SPEED_HZ), "--load-nm", "0", "--out", str(out))
        assert code == 0, err
    return out


def test_cli_realism_end_to_end(tmp_path, capsys):
    sim = simulated_dataset(tmp_path / "sim")
    meas = measured_dataset(capsys, tmp_path, "meas")
    code, out, err = run(capsys, "realism", str(sim), str(meas), "--max-per-class", "2", "--out", str(tmp_path / "r"))
    assert code == 0, err
    assert "4 simulated and 4 measured recordings" in out and "9 balls" in out
    rows = {(c[0], c[2]): c for c in ([x.strip() for x in line.strip("|").split("|")]
                                      for line in out.splitlines() if line.startswith("| ") and "---" not in line)}
    assert rows[("outer_race_1mm", "prominence_bpfo")][1] == "outer_race"
    assert rows[("healthy", "kurtosis")][1] == "normal" and rows[("healthy", "kurtosis")][5] == "yes"
    assert rows[("outer_race_1mm", "rms_re_healthy")][5] == "no"  # simulated impacts weaker than the measured
    assert float(rows[("outer_race_1mm", "prominence_bpfo")][3].split(" / ")[1]) > 10
    assert (tmp_path / "r" / "realism.md").read_text().startswith(out)
    # the figure: a row of PSD and envelope panels per class pair, simulated (blue) over measured (black dashed)
    from matplotlib.image import imread
    img = imread(tmp_path / "r" / "realism.png")[..., :3]
    pairs = len({c[0] for c in rows.values()} - {"simulated"})
    assert img.shape[0] / img.shape[1] == pytest.approx((2.4 * pairs + 0.6) / 11, rel=0.02)
    blue = np.all(np.abs(img - np.array([0.122, 0.467, 0.706])) < 0.08, axis=-1)
    assert blue.sum() > 500 and (img.max(axis=-1) < 0.2).sum() > 500
    # the measured bearing given explicitly (here another one: the lines move)
    code, other, err = run(capsys, "realism", str(sim), str(meas), "--balls", "8", "--ball-diameter", "7.94",
                           "--pitch-diameter", "34.5", "--contact-angle", "0", "--quiet")
    assert code == 0 and err == ""
    assert "8 balls" in other and other != out


def test_cli_realism_shows_its_progress(tmp_path, capsys, monkeypatch):
    from datagen import progress

    monkeypatch.setattr(progress, "DELAY_S", 0)  # the bars show at once
    sim = simulated_dataset(tmp_path / "sim")
    meas = measured_dataset(capsys, tmp_path, "meas")
    code, _, err = run(capsys, "realism", str(sim), str(meas), "--max-per-class", "1")
    assert code == 0 and "statistics" in err and "rec/s" in err  # a bar per dataset


def test_cli_realism_errors_exit_2_and_write_nothing(tmp_path, capsys):
    sim = simulated_dataset(tmp_path / "sim", per_class=1)
    meas = measured_dataset(capsys, tmp_path, "meas")
    other = measured_dataset(capsys, tmp_path, "other", labels=("crack",))
    out = tmp_path / "r"
    cases = [((str(tmp_path / "missing"), str(meas)), "no such dataset folder"),
             ((str(sim), str(other)), "no class in common"),
             ((str(meas), str(meas)), "no bearing geometry"),  # imported: no machine, no options
             ((str(sim), str(meas), "--balls", "9"), "together")]
    for args, message in cases:
        code, stdout, err = run(capsys, "realism", *args, "--out", str(out))
        assert code == 2 and err.startswith("datagen: error: ") and message in err and err.count("\n") == 1, err
        assert stdout == "" and not out.exists()
    code, _, err = run(capsys, "realism", str(meas), str(meas), "--balls", "9", "--ball-diameter", "7.94",
                       "--pitch-diameter", "39.04")
    assert code == 0, err  # the options give both datasets the bearing

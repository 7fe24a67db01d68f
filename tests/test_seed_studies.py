"""The two seed studies, reproduced on small versions of the shipped manifests (docs/validation.md).

Each test simulates the first recordings of the manifest's plan, shortened to 1 s, exactly as
``datagen build`` makes their rows (with the indicator columns), and guards the direction and
rough size of each trend that the validation reports."""
import dataclasses
import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from scipy.signal import welch

from datagen.dataset.manifest import load_manifest
from datagen.dataset.rows import make_row
from datagen.dataset.sampling import plan
from datagen.diagnostics import run_indicators
from datagen.diagnostics.gear import fm4, tsa
from datagen.diagnostics.indicators import MachineInfo
from datagen.machines.load import machine_from_dict

MANIFESTS = Path(__file__).resolve().parents[1] / "manifests"
DURATION_S = 1.0
COARSE_CASING = {"cms.casing.element_size": 0.03, "cms.casing.element_order": 1, "cms.casing.n_modes": 60}  # test_cms's


def rows(manifest: str, n_per_class: int, fidelity: str = "lpm", overrides: dict | None = None):
    """Rows of the first ``n_per_class`` recordings of each class (whole runs for a progression),
    simulated with ``fidelity`` and the machine ``overrides`` added to the manifest's."""
    specs, seen = [], {}
    for spec in plan(load_manifest(MANIFESTS / manifest)):
        seen[spec.label] = seen.get(spec.label, 0) + 1
        if seen[spec.label] <= n_per_class:
            specs.append(dataclasses.replace(spec, duration_s=DURATION_S, fidelity=fidelity,
                                             machine_overrides={**spec.machine_overrides, **(overrides or {})}))
    return [make_row(s, indicators=True) for s in specs]


def band_rise_db(faulty, healthy, lo, hi, median=False):
    """Band power of the faulty recording over the healthy one, dB (Welch); with ``median``, the median
    over the band of the difference of the dB spectra (the level between the strong lines)."""
    f, p_f = welch(faulty["accel"], faulty["fs_hz"], nperseg=4096)
    _, p_h = welch(healthy["accel"], healthy["fs_hz"], nperseg=4096)
    band = (f >= lo) & (f < hi)
    if median:
        return np.median(10 * np.log10(p_f[band] / p_h[band]))
    return 10 * np.log10(p_f[band].mean() / p_h[band].mean())


def by_class(recordings):
    out = {}
    for r in recordings:
        out.setdefault(r["label_name"], []).append(r)
    return out


@pytest.fixture(scope="module")
def bearing_study():
    return by_class(rows("unsw_bearing_faults.yaml", 2))


def rises(study, fault, lo, hi, median=False):
    return [band_rise_db(f, h, lo, hi, median) for f, h in zip(study[fault], study["healthy"])]


def test_extended_race_faults_raise_the_high_frequency_psd(bearing_study):
    """Seed 1: both extended faults raise the PSD over the healthy bearing at high frequency, the
    outer-race fault (always in the load zone) more than the inner-race one."""
    inner_high = rises(bearing_study, "inner_race_extended", 10e3, 24e3)
    outer_high = rises(bearing_study, "outer_race_extended", 10e3, 24e3)
    assert min(inner_high) > 5.0  # several dB (measured 17-18 dB on these recordings)
    assert min(outer_high) > 15.0  # measured 28-30 dB
    assert min(outer_high) > max(inner_high) + 5.0
    # the inner-race rise is at high, not mid frequency (as the measured data of the seed paper; its
    # simulation models showed a mid-frequency rise instead)
    inner_mid = rises(bearing_study, "inner_race_extended", 2e3, 10e3)
    outer_mid = rises(bearing_study, "outer_race_extended", 2e3, 10e3)
    assert max(inner_mid) < min(inner_high) - 5.0
    # and the mid band's power barely moves: it is the gear-mesh harmonics' (measured 0.2-0.4 dB
    # inner, 1.9-2.6 dB outer; docs/validation.md: +0.1 / +0.6 on its recordings)
    assert max(inner_mid) < 1.0 and max(outer_mid) < 3.0


@pytest.mark.parametrize("snr_db, inner_max, outer_max", [(30.0, 8.0, 20.0), (20.0, 4.0, 10.0)])
def test_white_noise_relative_to_each_recording_shrinks_the_high_frequency_rises(bearing_study, snr_db, inner_max,
                                                                                  outer_max):
    """docs/validation.md: white noise at 30 / 20 dB below each recording's power (the former manifest
    option) leaves +4-6 / +1-3 dB of the inner race's rise above 10 kHz and +14-15 / +7-8 dB of the outer
    race's (17-18 and 28-30 dB clean): the noise grows with the faulty recording's power and buries the
    floor the fault raised."""
    rng = np.random.default_rng(0)

    def noisy(r):
        x = np.asarray(r["accel"])
        return {**r, "accel": x + rng.standard_normal(len(x)) * np.sqrt(np.mean(x**2) * 10 ** (-snr_db / 10))}

    study = {k: [noisy(r) for r in v] for k, v in bearing_study.items()}
    for fault, top in (("inner_race_extended", inner_max), ("outer_race_extended", outer_max)):
        clean, buried = rises(bearing_study, fault, 10e3, 24e3), rises(study, fault, 10e3, 24e3)
        assert 0.0 < min(buried) and max(buried) < top and max(b - c for b, c in zip(buried, clean)) < -10.0, buried
    assert min(rises(study, "outer_race_extended", 10e3, 24e3)) > max(rises(study, "inner_race_extended", 10e3, 24e3))


def test_envelope_lines_name_the_faulty_race(bearing_study):
    healthy = max(r["ses_bpfo"] for r in bearing_study["healthy"]) + max(r["ses_bpfi"] for r in bearing_study["healthy"])
    for r in bearing_study["outer_race_extended"]:  # BPFO 3.6-4x BPFI measured: the cage's random walk
        assert r["ses_bpfo"] > 100 * healthy and r["ses_bpfo"] > 2 * r["ses_bpfi"]  # smears the rough arc
    for r in bearing_study["inner_race_extended"]:  # 6-26x healthy, 2-4x BPFO measured on these 1-s rows
        assert r["ses_bpfi"] > 5 * healthy and r["ses_bpfi"] > 1.5 * r["ses_bpfo"]


def test_extended_race_faults_raise_the_low_band_and_the_kurtogram_as_documented(bearing_study):
    """docs/validation.md: a 0-2 kHz rise (+9 / +15 dB there; 6-12 and 15-16 dB measured here), the
    outer race's the larger; the kurtogram's maximum rises for the inner race (18-42 against 6.4
    healthy) but not for the outer race (4.5-8.5): a rough region on the stationary race excites
    continuously, not impulsively."""
    inner_low = rises(bearing_study, "inner_race_extended", 0.0, 2e3)
    outer_low = rises(bearing_study, "outer_race_extended", 0.0, 2e3)
    assert min(inner_low) > 3.0 and min(outer_low) > 10.0 and min(outer_low) > max(inner_low)
    healthy = max(r["sk_max"] for r in bearing_study["healthy"])
    assert min(r["sk_max"] for r in bearing_study["inner_race_extended"]) > 2 * healthy
    assert max(r["sk_max"] for r in bearing_study["outer_race_extended"]) < 2 * healthy


@pytest.fixture(scope="module")
def cms_bearing_study(tmp_path_factory):
    """The same recordings with ``fidelity: cms`` on the coarse casing of tests/test_cms.py (trilinear
    30 mm elements, 60 fixed-interface modes to 12.4 kHz; the recovered sensor is valid to about
    6 kHz), reduced into a temporary cache."""
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("GEARBOX_DATAGEN_CACHE", str(tmp_path_factory.mktemp("fe_cache")))
        return by_class(rows("unsw_bearing_faults.yaml", 2, "cms", COARSE_CASING))


def test_cms_bearing_study_as_documented(bearing_study, cms_bearing_study):
    """docs/validation.md, "The same study with fidelity: cms", on the coarse casing: the 0-2 kHz rise
    with an extended fault is larger than the lumped model's (measured cms 23-29 dB inner, 36-41 dB
    outer, against lpm's 6-12 and 15-16); the 2-10 kHz band power barely moves (0.1 and 0.3-0.5 dB,
    the mesh harmonics') while the level between the mesh lines rises (median 18-19 and 27 dB); the
    high-frequency rise is smaller than the lumped model's (median above 10 kHz 15 and 24-26 dB
    against 21 and 32-34); the envelope line at BPFO of the outer race is far above the healthy
    recordings' (20,000x measured)."""
    lpm, cms = bearing_study, cms_bearing_study
    for fault in ("inner_race_extended", "outer_race_extended"):
        assert min(rises(cms, fault, 0.0, 2e3)) > max(rises(lpm, fault, 0.0, 2e3)) + 5.0, fault
        assert max(abs(r) for r in rises(cms, fault, 2e3, 10e3)) < 1.0, fault
        assert min(rises(cms, fault, 2e3, 10e3, median=True)) > 10.0, fault
        assert max(rises(cms, fault, 10e3, 24e3, median=True)) < min(rises(lpm, fault, 10e3, 24e3, median=True)) - 3.0
    healthy = max(r["ses_bpfo"] for r in cms["healthy"])
    assert min(r["ses_bpfo"] for r in cms["outer_race_extended"]) > 1000 * healthy


@pytest.fixture(scope="module")
def crack_rows():
    return rows("tooth_crack_progression.yaml", 2)


@pytest.fixture(scope="module")
def crack_study(crack_rows):
    table = pd.DataFrame([{k: v for k, v in r.items() if not isinstance(v, np.ndarray)} for r in crack_rows])
    return run_indicators(table).groupby("step")[["fm4", "na4_run", "m6a", "m8a", "fm0"]].median()


@pytest.fixture(scope="module")
def crack_tsa(crack_rows):
    """Per profile, medians over the runs of what docs/validation.md reads off the TSA: its peak-to-peak,
    the FM0 denominator (mesh harmonics 1 and 2), the strongest of mesh harmonics 7-14, and FM4 with every
    mesh harmonic below the TSA's Nyquist order removed."""
    z = MachineInfo.from_machine(machine_from_dict(json.loads(crack_rows[0]["params"])["machine"])).n_teeth
    out = []
    for r in crack_rows:
        avg = tsa(r["accel"], r["fs_hz"], r["tacho"]).signal
        peak = 2 * np.abs(np.fft.rfft(avg)) / avg.size  # single-sided amplitude per order
        every = (avg.size // 2 - 2) // z  # harmonics whose first sideband stays below Nyquist
        out.append({"step": r["step"], "ptp": np.ptp(avg), "p1": peak[z], "p2": peak[2 * z],
                    "p7_14": max(peak[h * z] for h in range(7, 15)), "fm4_all": fm4(avg, z, n_harmonics=every)})
    return pd.DataFrame(out).groupby("step").median()


@pytest.mark.parametrize("name, factor", [("fm4", 2.5), ("na4_run", 3.0), ("m6a", 10.0), ("m8a", 50.0)])
def test_moment_indicators_rise_with_tooth_stiffness_loss(crack_study, name, factor):
    """Seed 2: FM4, NA4, M6A and M8A of the last profiles are clearly above those of the first ones."""
    values = crack_study[name]
    assert min(values[4], values[5]) > factor * max(values[0], values[1], values[2])
    assert values[5] > values[4] > values[3] > values[2]


def test_na4_grows_faster_than_fm4(crack_study):
    """Seed 2 and docs/validation.md: NA4, normalised by the run's first (healthy) records, grows
    faster with the crack than FM4 (31x against 6.7x from the first to the last profile measured)."""
    growth = crack_study.iloc[-1] / crack_study.iloc[0]
    assert growth["na4_run"] > 2 * growth["fm4"]


def test_first_profiles_barely_move_fm4(crack_study):
    """Seed 2: 'the results for the first 3 profiles did not show any significant increase'."""
    fm4 = crack_study["fm4"]
    assert all(abs(fm4[p] / fm4[0] - 1) < 0.2 for p in (1, 2))


def test_fm0_is_large_and_follows_the_compliance(crack_study):
    """Seed 2: the simulated FM0 takes large values and changes with the tooth compliance (mesh tones
    small against the peak-to-peak of the TSA)."""
    fm0 = crack_study["fm0"].to_numpy()
    assert fm0[0] > 100 and np.all(np.diff(fm0) > 0) and fm0[5] > 3 * fm0[0]


def test_fm0_denominator_barely_moves_while_the_tsa_grows(crack_tsa):
    """docs/validation.md: the first two mesh harmonics (FM0's denominator) grow by about 13 % from profile 0
    to 5 while the TSA's peak-to-peak grows sixfold, and they are about 100x weaker than the 7th-14th
    (measured here on 1-s runs: +15 %, 6.3x, 90x)."""
    first, last = crack_tsa.iloc[0], crack_tsa.iloc[-1]
    denominator = (last["p1"] + last["p2"]) / (first["p1"] + first["p2"])
    assert 1.0 < denominator < 1.3 and last["ptp"] / first["ptp"] > 4
    assert (crack_tsa["p7_14"] > 30 * crack_tsa[["p1", "p2"]].max(axis=1)).all()


def test_fm4_with_every_mesh_harmonic_removed_jumps_at_the_first_profile(crack_tsa):
    """docs/validation.md: removing every mesh harmonic leaves the noise when healthy (FM4 near 3; 4.1 on
    these 1-s runs, whose TSA averages fewer turns) and about 80 already at profile 1, unlike the default
    decomposition (5.5 at both)."""
    fm4_all = crack_tsa["fm4_all"]
    assert 2.5 < fm4_all.iloc[0] < 5 and fm4_all.iloc[1] > 10 * fm4_all.iloc[0]

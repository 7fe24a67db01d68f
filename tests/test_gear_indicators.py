"""Closed-form test vectors for the gear diagnostics: TSA, decomposition, FM0/FM4/M6A/M8A/ER, NA4/NB4,
and the per-recording indicators (notes TV1, TV2, TV4, TV10 and vectors derived by hand)."""
import numpy as np
import pandas as pd
import pytest
from scipy.optimize import brentq

from datagen.diagnostics import (
    NA4,
    NB4,
    MachineInfo,
    RunKurtosis,
    bearing_frequencies,
    difference,
    er,
    fm0,
    fm4,
    m6a,
    m8a,
    recording_indicators,
    regular,
    residual,
    run_indicators,
    tacho_edges,
    tsa,
)
from datagen.sim.sensors import tacho_pulses

Z = 32


def orders(amplitudes: dict, n=1024, phases=None):
    """One revolution of n points: sum of a cos(2 pi k theta + phase) over {order k: amplitude a}."""
    theta = np.arange(n) / n
    phases = phases or {}
    return sum(a * np.cos(2 * np.pi * k * theta + phases.get(k, 0.0)) for k, a in amplitudes.items())


def amplitudes(x):
    """Single-sided amplitude of every order of a one-revolution signal."""
    return 2 * np.abs(np.fft.rfft(x)) / x.size


# --- decomposition --------------------------------------------------------------------------------

MIXED = {1: 0.5, 2: 0.4, 3: 0.3, Z - 1: 0.2, Z: 1.0, Z + 1: 0.25, 2 * Z - 2: 0.15, 2 * Z: 0.5, 2 * Z + 1: 0.1,
         3 * Z: 0.05}


def present(x, tol=1e-9):
    return {int(k) for k in np.flatnonzero(amplitudes(x) > tol)}


def test_regular_residual_difference_keep_exactly_the_defined_orders():
    x = orders(MIXED) + 7.0  # with DC
    assert present(regular(x, Z)) == {1, 2, Z, 2 * Z}
    assert present(residual(x, Z)) == {3, Z - 1, Z + 1, 2 * Z - 2, 2 * Z + 1, 3 * Z}
    assert present(difference(x, Z)) == {3, 2 * Z - 2, 3 * Z}
    assert present(difference(x, Z, n_sidebands=2)) == {3, 3 * Z}
    assert present(difference(x, Z, n_harmonics=3)) == {2 * Z - 2}
    assert present(regular(x, Z, n_sidebands=1)) == {1, 2, Z - 1, Z, Z + 1, 2 * Z, 2 * Z + 1}
    # an exact split: regular + residual is the TSA without its mean, amplitudes untouched
    np.testing.assert_allclose(regular(x, Z) + residual(x, Z), x - 7.0, atol=1e-12)
    assert amplitudes(difference(x, Z))[2 * Z - 2] == pytest.approx(0.15, rel=1e-12)


def test_orders_above_nyquist_are_refused():
    x = orders({Z: 1.0}, n=128)  # Nyquist order 64 = 2Z: the second harmonic's sideband is not available
    with pytest.raises(ValueError, match="Nyquist"):
        difference(x, Z)
    assert fm4(orders({Z: 1.0, 5: 1.0}, n=256), Z) == pytest.approx(1.5)


# --- indicators on closed-form TSAs -----------------------------------------------------------------


def test_tv1_tone_in_the_difference_signal():
    x = orders({5: 2.0, Z: 3.0, 2 * Z: 1.0, Z + 1: 0.7}, n=1000)  # difference = the order-5 tone alone
    assert fm4(x, Z) == pytest.approx(1.5, rel=1e-12)
    assert m6a(x, Z) == pytest.approx(2.5, rel=1e-12)
    assert m8a(x, Z) == pytest.approx(4.375, rel=1e-12)


def test_tv2_gaussian_difference_signal():
    n = 2**16
    x = np.random.default_rng(0).standard_normal(n)
    assert abs(fm4(x, Z) - 3.0) < 4 * np.sqrt(24 / n)
    assert m6a(x, Z) == pytest.approx(15.0, rel=0.1)
    assert m8a(x, Z) == pytest.approx(105.0, rel=0.25)


def test_tv4_fm0_closed_form():
    assert fm0(orders({20: 1.0, 40: 0.5}, n=1200), 20) == pytest.approx(1.5, rel=1e-12)  # PP 2.25 / (1 + 0.5)
    assert fm0(orders({20: 1.0}, n=1200), 20) == pytest.approx(2.0, rel=1e-12)
    # a third harmonic counts in the denominator only with n_harmonics=3; shaft orders never do
    x = orders({20: 1.0, 60: 0.5}, n=1200, phases={60: np.pi})  # cos 3phi has its minima at the maxima of cos phi
    assert fm0(x, 20, n_harmonics=1) == pytest.approx(np.ptp(x) / 1.0, rel=1e-12)
    assert fm0(x, 20, n_harmonics=3) == pytest.approx(np.ptp(x) / 1.5, rel=1e-12)


def test_energy_ratio_closed_form():
    x = orders({1: 0.6, Z: 1.0, 2 * Z: 0.8, 7: 0.3, 40: 0.4})
    # RMS of a sum of tones: sqrt(sum a^2 / 2); regular = orders 1, Z, 2Z; difference = orders 7 and 40
    assert er(x, Z) == pytest.approx(np.sqrt((0.3**2 + 0.4**2) / (0.6**2 + 1.0 + 0.8**2)), rel=1e-12)


# --- NA4 and NB4 over a run built by hand ----------------------------------------------------------------


def test_na4_run_ensemble_by_hand():
    """Residual of record j is a_j cos(2 pi 5 theta) (m2 = a^2/2, m4 = 3 a^4/8); the mesh tones, which the
    residual removes, change from record to record and must not matter."""
    a = [1.0, 1.0, 2.0, 2.0]
    records = [orders({5: aj, Z: 3.0 + j, 2 * Z: 1.0 + 0.2 * j}) for j, aj in enumerate(a)]
    running = NA4(Z)
    got = [running.update(r) for r in records]
    m2 = [aj**2 / 2 for aj in a]
    want = [3 * a[k] ** 4 / 8 / np.mean(m2[:k + 1]) ** 2 for k in range(len(a))]
    np.testing.assert_allclose(got, want, rtol=1e-12)
    assert got[0] == pytest.approx(1.5) and got[2] == pytest.approx(6.0) and got[3] == pytest.approx(6 / 1.5625)
    frozen = NA4(Z, baseline=2)  # denominator frozen after the two healthy records
    np.testing.assert_allclose([frozen.update(r) for r in records], [1.5, 1.5, 24.0, 24.0], rtol=1e-12)
    running.reset()
    assert running.update(records[2]) == pytest.approx(1.5)
    with pytest.raises(ValueError):
        NA4(Z, baseline=0)


def test_nb4_envelope_of_an_am_mesh_tone():
    """(1 + m cos theta) cos(Z theta): the band Z +- 1 keeps it whole, its envelope is 1 + m cos theta."""
    theta = np.arange(2048) / 2048

    def record(m):
        return (1 + m * np.cos(2 * np.pi * theta)) * np.cos(2 * np.pi * Z * theta) + 0.5 * np.cos(2 * np.pi * 5 * theta)

    run = NB4(Z, n_sidebands=1)
    m2, m4 = run.moments(record(0.2))
    assert m2 == pytest.approx(0.2**2 / 2, rel=1e-9) and m4 == pytest.approx(3 * 0.2**4 / 8, rel=1e-9)
    assert run.update(record(0.2)) == pytest.approx(1.5, rel=1e-9)
    assert run.update(record(0.4)) == pytest.approx(3 * 0.4**4 / 8 / ((0.02 + 0.08) / 2) ** 2, rel=1e-9)  # 3.84


def test_run_indicators_replay_the_accumulator_on_stored_columns():
    steps = [orders({5: a, 9: b}) for a, b in ((1.0, 0.0), (1.0, 0.5), (3.0, 1.0))]
    live = NA4(Z)
    expected = [live.update(s) for s in steps]
    rows = []
    for j, s in enumerate(steps):
        m2, m4 = NA4(Z).moments(s)
        rows.append({"run_id": "run-0000", "step": j, "na4": m4 / m2**2, "residual_var": m2, "nb4": 1.5,
                     "envelope_var": 1.0})
    table = pd.DataFrame(rows[::-1] + [{"run_id": "none", "step": 0, "na4": 3.0, "residual_var": 1.0, "nb4": 3.0,
                                       "envelope_var": 1.0}])
    out = run_indicators(table)
    run = out[out["run_id"] == "run-0000"].sort_values("step")
    np.testing.assert_allclose(run["na4_run"], expected, rtol=1e-12)  # chronological, whatever the row order
    assert np.isnan(out["na4_run"].iloc[-1]) and (run["nb4_run"] == 1.5).all()
    assert RunKurtosis(1).update_moments(2.0, 4.0) == pytest.approx(1.0)


# --- TSA from the tacho -------------------------------------------------------------------------------------

FS = 20_000.0


def wobbling_shaft(duration=10.0, f0=10.0, depth=0.02, rate=0.5):
    t = np.arange(int(FS * duration)) / FS
    phase = lambda tt: f0 * (tt + depth * np.sin(2 * np.pi * rate * tt) / (2 * np.pi * rate))  # noqa: E731
    return t, phase


def test_tacho_edges_are_exact_for_sample_averaged_pulses():
    t, phase = wobbling_shaft(2.0)
    edges = tacho_edges(tacho_pulses(phase, t, FS), FS)
    true = [brentq(lambda tt, k=k: phase(tt) - k, (k - 0.5) / 10, (k + 0.5) / 10) for k in range(1, 20)]
    assert edges.size == 19
    np.testing.assert_allclose(edges, true, atol=1e-3 / FS)
    # a plain threshold on the samples would be off by up to half a sample
    assert np.max(np.abs(np.flatnonzero(np.diff((tacho_pulses(phase, t, FS) >= 0.5).astype(int)) == 1) / FS
                         - true)) > 0.2 / FS


@pytest.mark.parametrize("order", [20, 64, 200])  # 200: 10 samples per period, where linear interpolation loses 3 %
def test_tv10_tsa_under_speed_wobble(order):
    t, phase = wobbling_shaft()
    tacho = tacho_pulses(phase, t, FS)
    rng = np.random.default_rng(1)
    x = np.cos(2 * np.pi * order * phase(t)) + 0.3 * np.cos(2 * np.pi * phase(t)) + rng.standard_normal(t.size)
    avg = tsa(x, FS, tacho, samples_per_rev=2048)
    a = amplitudes(avg.signal)
    assert avg.n_revs == 98 and avg.signal.size == 2048 and avg.speed_hz == pytest.approx(10.0, rel=1e-3)
    assert a[order] == pytest.approx(1.0, rel=0.01)
    assert a[1] == pytest.approx(0.3, rel=0.01)
    noise = avg.signal - orders({order: a[order], 1: a[1]}, 2048, {k: np.angle(np.fft.rfft(avg.signal)[k])
                                                                  for k in (1, order)})
    assert noise.std() == pytest.approx(1 / np.sqrt(avg.n_revs), rel=0.2)  # white noise power / R
    # without angular resampling (fixed-length blocks at the mean speed) the order is smeared away
    blocks = x[: (x.size // 2000) * 2000].reshape(-1, 2000).mean(axis=0)
    assert amplitudes(blocks)[order] < 0.5


def test_tsa_options_and_errors():
    t, phase = wobbling_shaft(3.0, depth=0.0)
    tacho = tacho_pulses(phase, t, FS)
    slow = lambda tt: 0.5 * phase(tt)  # noqa: E731  a shaft at half the tacho shaft's speed
    x = np.cos(2 * np.pi * 3 * slow(t) + 0.4)
    avg = tsa(x, FS, tacho, ratio=0.5, samples_per_rev=1000)
    assert avg.n_revs == 14 and avg.speed_hz == pytest.approx(5.0, rel=1e-6)
    assert amplitudes(avg.signal)[3] == pytest.approx(1.0, rel=1e-4)
    first = 2 * np.pi * 3 * slow(avg.edges[0]) + 0.4  # angle 0 is the first tacho edge
    assert np.angle(np.fft.rfft(avg.signal)[3] * np.exp(-1j * first)) == pytest.approx(0.0, abs=1e-3)
    assert tsa(x, FS, tacho, n_revs=5).n_revs == 5 and tsa(x, FS, tacho).signal.size == 2000
    with pytest.raises(ValueError, match="n_revs"):
        tsa(x, FS, tacho, n_revs=40)
    with pytest.raises(ValueError, match="edge"):
        tsa(x, FS, np.zeros_like(x))
    with pytest.raises(ValueError, match="same length"):
        tsa(x, FS, tacho[:-1])


# --- one recording to indicators ----------------------------------------------------------------------------


def test_recording_indicators_on_a_synthetic_gear_and_bearing():
    fs, f0 = 48_000.0, 10.0
    t = np.arange(int(fs * 2.0)) / fs
    phase = lambda tt: f0 * tt  # noqa: E731
    info = MachineInfo(n_teeth=Z, n_balls=12, ball_d=7.12, pitch_d=38.5, contact_angle_deg=0.0, bearing_ratio=1.0)
    bpfo = bearing_frequencies(12, 7.12, 38.5, 0.0, f0).bpfo
    gear = np.cos(2 * np.pi * Z * phase(t)) + 0.5 * np.cos(2 * np.pi * 2 * Z * phase(t))
    impacts = np.zeros_like(t)
    for tk in np.arange(0.005, 2.0, 1 / bpfo):  # outer-race impacts ringing a 12 kHz resonance
        idx = np.arange(int(np.ceil(tk * fs)), min(int(np.ceil(tk * fs)) + 400, t.size))
        impacts[idx] += 3 * np.exp(-(idx / fs - tk) / 2e-4) * np.sin(2 * np.pi * 12e3 * (idx / fs - tk))
    x = gear + impacts + 0.05 * np.random.default_rng(2).standard_normal(t.size)
    got = recording_indicators(x, fs, tacho_pulses(phase, t, fs), info)
    assert list(got) == ["rms", "kurtosis", "crest_factor", "tsa_rms", "tsa_kurtosis", "tsa_crest_factor", "fm0",
                         "fm4", "m6a", "m8a", "er", "na4", "nb4", "residual_var", "envelope_var", "ses_bpfo",
                         "ses_bpfi", "ses_two_bsf", "sk_max", "sk_fc_hz", "sk_bandwidth_hz"]
    # the gear part: the closed forms of cos(Z a) + 0.5 cos(2 Z a), on its own
    pure = recording_indicators(gear, fs, tacho_pulses(phase, t, fs), info)
    a = np.linspace(0, 2 * np.pi, 1 << 16, endpoint=False)
    wave = np.cos(a) + 0.5 * np.cos(2 * a)
    assert pure["tsa_rms"] == pytest.approx(np.sqrt((1 + 0.25) / 2), rel=1e-3)
    assert pure["fm0"] == pytest.approx(2.25 / 1.5, rel=1e-3)  # peak-to-peak 1.5 - (-0.75) over 1 + 0.5
    assert pure["tsa_crest_factor"] == pytest.approx(1.5 / np.sqrt(0.625), rel=1e-3)
    assert pure["tsa_kurtosis"] == pytest.approx(np.mean(wave**4) / np.mean(wave**2) ** 2, rel=1e-3)
    # with the impacts and noise the TSA keeps the gear; what is left of the impacts after 20
    # revolutions (not shaft-synchronous) only adds to the peak-to-peak (1.67 measured)
    assert pure["fm0"] < got["fm0"] < 1.2 * pure["fm0"]
    assert got["ses_bpfo"] > 20 * max(got["ses_bpfi"], got["ses_two_bsf"])
    assert abs(got["sk_fc_hz"] - 12e3) < got["sk_bandwidth_hz"] / 2 and got["sk_max"] > 5
    assert set(recording_indicators(x, fs, tacho_pulses(phase, t, fs), MachineInfo(None))) == {
        "rms", "kurtosis", "crest_factor"}

"""The measurement chain against closed forms: decimation keeps in-band tones exactly (amplitude and
phase) and rejects the band above the output Nyquist frequency; tacho edges fall at the revolutions."""
import dataclasses

import numpy as np
import pytest
from scipy import signal

from datagen.machines.schema import HousingModes, PathMode, Sensor, TransferPath
from datagen.sim.sensors import Decimator, PathFilter, _biquad, acquire, antialias_filter, tacho_pulses

FS_OUT, Q = 48e3, 4


def _decimate(x, first, n_out, blocks):
    d = Decimator(antialias_filter(Q), Q, first, n_out, 1)
    for part in np.array_split(x[:, None], blocks):
        d.push(part)
    assert d.done == n_out
    return d.out[:, 0]


@pytest.mark.parametrize("f0", [100.0, 5e3, 15e3, 19e3])
def test_in_band_tone_is_kept_with_zero_phase(f0):
    fs = Q * FS_OUT
    g = np.arange(40000)
    x = np.sin(2 * np.pi * f0 * g / fs + 0.3)
    first, n_out = 500, 9000
    y = _decimate(x, first, n_out, blocks=7)
    expected = np.sin(2 * np.pi * f0 * (first + Q * np.arange(n_out)) / fs + 0.3)
    assert np.max(np.abs(y - expected)) < 1e-3


@pytest.mark.parametrize("f0", [26.5e3, 30e3, 60e3, 90e3])
def test_band_above_the_stopband_is_rejected(f0):
    fs = Q * FS_OUT
    x = np.sin(2 * np.pi * f0 * np.arange(40000) / fs)
    y = _decimate(x, 500, 9000, blocks=3)
    assert np.max(np.abs(y)) < 10 ** (-85 / 20)


def test_output_nyquist_is_at_half_amplitude_as_a_sigma_delta_converter():
    """Pass 0.45, stop 0.55 of the output rate: the transition is centred on Nyquist (gain 0.5),
    so a measured-like spectrum keeps its top band (a filter ending at Nyquist would take it to -90 dB)."""
    h = antialias_filter(Q)
    gain = lambda f: abs(np.sum(h * np.exp(-2j * np.pi * f / (Q * FS_OUT) * np.arange(len(h)))))  # noqa: E731
    assert gain(0.5 * FS_OUT) == pytest.approx(0.5, abs=0.01)
    assert gain(0.45 * FS_OUT) == pytest.approx(1.0, abs=1e-3)
    assert gain(0.55 * FS_OUT) < 10 ** (-85 / 20)


def test_blocks_do_not_change_the_result():
    x = np.random.default_rng(0).normal(size=30000)
    assert np.allclose(_decimate(x, 300, 7000, 1), _decimate(x, 300, 7000, 13), atol=1e-12)


def test_tacho_edges_at_each_revolution():
    fs = 48e3
    t = np.arange(48000) / fs
    pulses = tacho_pulses(lambda tt: 10.3 * tt + 0.25, t, fs)
    rising = np.flatnonzero((pulses[1:] >= 0.5) & (pulses[:-1] < 0.5))
    # sub-sample edge: interpolate the 0.5 crossing
    frac = (0.5 - pulses[rising]) / (pulses[rising + 1] - pulses[rising])
    edges = (rising + frac) / fs
    expected = (np.arange(1, 11) - 0.25) / 10.3
    assert np.allclose(edges, expected, atol=0.05 / fs)


def test_acquire_adds_an_absolute_floor_and_quantises():
    rng = np.random.default_rng(1)
    quiet, loud = np.zeros(200000), 5.0 * np.sin(np.linspace(0, 1000, 200000))
    sensor = Sensor("de.pedestal", noise_floor=0.2)
    # the floor is the same whatever the signal: no cue of the signal's power in the noise
    for y in (quiet, loud):
        assert np.std(acquire(y, sensor, 48e3, rng) - y) == pytest.approx(0.2, rel=0.02)
    adc = Sensor("de.pedestal", noise_floor=0.0, adc_bits=8, adc_range=4.0)
    q = acquire(loud, adc, 48e3, rng)
    lsb = 8.0 / 256
    assert np.allclose(q / lsb, np.round(q / lsb)) and q.max() == 4.0  # on the grid, clipped at full scale
    inside = np.abs(loud) < 3.9
    assert np.max(np.abs(q - loud)[inside]) <= lsb / 2 + 1e-12


def test_icp_highpass_corner():
    fs, fc = 2000.0, 2.0
    t = np.arange(200000) / fs
    sensor = Sensor("de.pedestal", noise_floor=0.0, highpass=fc)
    for f, gain in ((fc, 1 / np.sqrt(2)), (50 * fc, 1.0)):
        y = acquire(np.sin(2 * np.pi * f * t), sensor, fs, np.random.default_rng(0))
        assert np.std(y[len(y) // 2:]) * np.sqrt(2) == pytest.approx(gain, rel=0.01)


def _response(path, fs, freqs, n=2**16, cross=0.0):
    """Steady-state gain of a PathFilter at each frequency (a tone through it, after its transient)."""
    t = np.arange(n) / fs
    out = []
    for f in freqs:
        x = np.sin(2 * np.pi * f * t)
        y = path(x, cross * x)
        basis = np.column_stack([x, np.cos(2 * np.pi * f * t)])[n // 2:]
        out.append(np.hypot(*np.linalg.lstsq(basis, y[n // 2:], rcond=None)[0]))
    return np.array(out)


NUMERATORS = {"relative": lambda w, zeta: [1.0, 0.0, 0.0], "absolute": lambda w, zeta: [0.0, 2 * zeta * w, w * w],
              "compliance": lambda w, zeta: [0.0, 0.0, 1.0]}


def _analog_errors(sos, kind, f, zeta, fs):
    """Against the analog oscillator (:func:`scipy.signal.freqs`) up to 0.225 fs, the widest output band
    (0.45 fs_out at the least oversampling, 2): the largest relative gain error below 0.3 f, and the
    largest complex error over the band as a fraction of the analog peak."""
    w = 2 * np.pi * f
    freqs = np.linspace(20.0, 0.225 * fs, 4000)
    analog = signal.freqs(NUMERATORS[kind](w, zeta), [1.0, 2 * zeta * w, w * w], 2 * np.pi * freqs)[1]
    digital = signal.freqz(sos[:3], sos[3:], freqs, fs=fs)[1]
    below = freqs < 0.3 * f
    return (np.max(np.abs(np.abs(digital[below] / analog[below]) - 1)),
            np.max(np.abs(digital - analog)) / np.abs(analog).max())


@pytest.mark.parametrize("kind", NUMERATORS)
@pytest.mark.parametrize("f, zeta, gain_tol, band_tol", [
    (3000.0, 0.05, 1e-6, 2e-4), (3000.0, 0.3, 1e-4, 5e-3), (19.2e3, 0.05, 1e-4, 4e-3), (19.2e3, 0.3, 2e-3, 0.035),
    (43.2e3, 0.05, 2e-3, 0.03), (43.2e3, 0.3, 1e-2, 0.12)])
def test_biquad_matches_the_analog_oscillator(kind, f, zeta, gain_tol, band_tol):
    """Exact poles, and the analog response matched below the mode and over the band (fs = 192 kHz;
    modes to 0.225 fs: inside the widest output band), to the measured errors with a margin. Negative
    control: scipy's bilinear transform pre-warped at f, the biquad before, fails both bounds for a
    mode at fs / 10 (6.5 % low below a relative mode there; 3.5 % of the peak over the band)."""
    fs = 192e3
    sos = _biquad(f, zeta, fs, kind)
    gain, band = _analog_errors(sos, kind, f, zeta, fs)
    assert gain < gain_tol and band < band_tol, (gain, band)
    w = 2 * np.pi * f
    s_poles = w * (-zeta + np.array([1, -1]) * np.emath.sqrt(zeta**2 - 1))
    assert np.allclose(np.sort_complex(np.roots(sos[3:])), np.sort_complex(np.exp(s_poles / fs)), rtol=1e-12)
    if f == 19.2e3 and zeta == 0.05:
        wp = 2 * fs * np.tan(np.pi * f / fs)
        b, a = signal.bilinear(NUMERATORS[kind](wp, zeta), [1.0, 2 * zeta * wp, wp * wp], fs)
        gain, band = _analog_errors(np.concatenate([b, a]) / a[0], kind, f, zeta, fs)
        assert gain > gain_tol and band > band_tol, (gain, band)


def test_biquad_overdamped_has_its_two_real_poles():
    fs, f, zeta = 192e3, 5000.0, 2.0
    w = 2 * np.pi * f
    poles = np.sort(np.roots(_biquad(f, zeta, fs, "compliance")[3:]).real)
    assert np.allclose(poles, np.sort(np.exp(w * (-zeta + np.array([1, -1]) * np.sqrt(zeta**2 - 1)) / fs)), rtol=1e-12)
    assert _analog_errors(_biquad(f, zeta, fs, "compliance"), "compliance", f, zeta, fs)[1] < 1e-3


def test_path_mode_closed_form():
    """One mode of participation g: ``1 + g R(i w)`` with the relative motion of a base-excited
    oscillator ``R = -r^2 / (1 - r^2 + 2 i zeta r)``: rigid below the mode, 1 + g / (2 zeta) at it,
    1 - g ... 1 + g above it (the accelerance rises over the mode)."""
    fs, f_n, zeta, g = 192e3, 3000.0, 0.05, 2.0
    sensor = Sensor("de.pedestal", path=TransferPath(n_modes=1, f_min=f_n, f_max=f_n, damping_ratio=zeta,
                                                      damping_spread=0.0, participation_spread=0.0, gain=g))
    path = PathFilter(sensor, fs, np.random.default_rng(0))
    freqs = np.array([100.0, 2000.0, 3000.0, 12000.0])
    r = freqs / f_n
    expected = np.abs(1 - g * r**2 / (1 - r**2 + 2j * zeta * r))
    assert np.allclose(_response(path, fs, freqs), expected, rtol=0.01)
    assert expected[2] > 9 and expected[0] == pytest.approx(1.0, abs=0.01)


def test_fixed_path_modes_closed_form_and_the_draws_untouched():
    """Fixed modes add ``p R(i w)`` each, along the sensor axis, after the drawn ones: the drawn modes
    are those of the same seed without them, and the cross-axis motion does not reach a fixed mode."""
    fs = 192e3
    fixed = (PathMode(2000.0, 0.04, 0.5), PathMode(6000.0, 0.02, 1.5))
    path = PathFilter(Sensor("de.pedestal", path=TransferPath(modes=fixed)), fs, np.random.default_rng(0))
    freqs = np.array([100.0, 2000.0, 4000.0, 6000.0, 20000.0])
    h = 1 + sum(m.participation * -(freqs / m.frequency) ** 2
                / (1 - (freqs / m.frequency) ** 2 + 2j * m.damping_ratio * freqs / m.frequency) for m in fixed)
    assert np.allclose(_response(path, fs, freqs), np.abs(h), rtol=2e-3)
    x = np.sin(2 * np.pi * 2000.0 * np.arange(2**14) / fs)
    fresh = PathFilter(Sensor("de.pedestal", path=TransferPath(modes=fixed)), fs, np.random.default_rng(0))
    assert np.max(np.abs(fresh(np.zeros_like(x), x))) == 0.0
    drawn = TransferPath(n_modes=5, f_min=1e3, f_max=9e3, cross_coupling=0.5)
    a = PathFilter(Sensor("de.pedestal", path=drawn), fs, np.random.default_rng(3))
    b = PathFilter(Sensor("de.pedestal", path=dataclasses.replace(drawn, modes=fixed)), fs, np.random.default_rng(3))
    assert np.array_equal(b.freqs, np.append(a.freqs, [2000.0, 6000.0]))
    assert np.array_equal(b.shares[:5], a.shares) and np.array_equal(b.angles[:5], a.angles)


def test_mount_resonance_closed_form():
    """The mounting: the transmissibility ``|(1 + 2 i zeta r) / (1 - r^2 + 2 i zeta r)|``."""
    fs, f_m, zeta = 192e3, 8000.0, 0.05
    path = PathFilter(Sensor("de.pedestal", mount_frequency=f_m, mount_damping_ratio=zeta), fs,
                      np.random.default_rng(0))
    freqs = np.array([500.0, 8000.0, 20000.0])
    r = freqs / f_m
    expected = np.abs((1 + 2j * zeta * r) / (1 - r**2 + 2j * zeta * r))
    assert np.allclose(_response(path, fs, freqs), expected, rtol=2e-3)


def test_path_draws_per_recording_and_keeps_the_rigid_transmission():
    fs = 192e3
    sensor = Sensor("de.pedestal", path=TransferPath(n_modes=10, f_min=1e3, f_max=20e3, gain=3.0))
    a, b = PathFilter(sensor, fs, np.random.default_rng(1)), PathFilter(sensor, fs, np.random.default_rng(2))
    assert not np.allclose(a.freqs, b.freqs)
    assert np.all((a.freqs >= 1e3) & (a.freqs <= 20e3))
    assert a.shares.sum() == pytest.approx(3.0)
    assert _response(a, fs, [20.0])[0] == pytest.approx(1.0, rel=1e-3)  # 1 well below every mode
    gains = _response(a, fs, np.geomspace(1.2e3, 18e3, 40))
    assert gains.max() > 3 * gains.min()  # resonances and antiresonances: no flat path
    x = np.random.default_rng(3).standard_normal(5000)
    first, again = (PathFilter(sensor, fs, np.random.default_rng(1)) for _ in range(2))
    assert np.array_equal(first(x, 0 * x), again(x, 0 * x))  # deterministic in the seed


def test_path_cross_coupling_mixes_the_perpendicular_motion():
    fs = 192e3
    path = TransferPath(n_modes=4, f_min=2e3, f_max=2e3, damping_spread=0.0, cross_coupling=1.0)
    p = PathFilter(Sensor("de.pedestal", path=path), fs, np.random.default_rng(4))
    n = 2**15
    x = np.sin(2 * np.pi * 2e3 * np.arange(n) / fs)
    y = p(np.zeros(n), x)  # motion across the sensor axis only
    zeta = 0.03  # at resonance the relative motion is 1 / (2 zeta) of the base's
    expected = 1 / (2 * zeta) * abs(np.sum(p.shares * np.sin(p.angles)))
    assert np.std(y[n // 2:]) * np.sqrt(2) == pytest.approx(expected, rel=0.02)
    no_cross = PathFilter(Sensor("de.pedestal", path=TransferPath(n_modes=4, f_min=2e3, f_max=2e3)),
                          fs, np.random.default_rng(4))
    assert np.max(np.abs(no_cross(np.zeros(n), x))) == 0.0


@pytest.mark.parametrize("exponent", [0.0, 1.0, 2.0])
def test_coloured_noise_slope_and_level(exponent):
    from scipy import signal as sg

    from datagen.sim.sensors import coloured_noise

    x = coloured_noise(np.random.default_rng(2), 2**18, 48e3, 0.5, exponent)
    assert x.std() == pytest.approx(0.5)
    f, p = sg.welch(x, 48e3, nperseg=4096)
    band = (f > 100) & (f < 10e3)
    slope = np.polyfit(np.log10(f[band]), np.log10(p[band]), 1)[0]
    assert slope == pytest.approx(-exponent, abs=0.1)


def test_tones():
    from datagen.sim.sensors import tones

    t = np.arange(48000) / 48e3
    x = tones(t, [50.0, 1234.0], [1.0, 0.25], [0.0, 1.0])
    spec = np.abs(np.fft.rfft(x)) * 2 / len(x)
    assert spec[50] == pytest.approx(1.0, rel=1e-6) and spec[1234] == pytest.approx(0.25, rel=1e-6)


def _housing_path(**kw):
    return PathFilter(Sensor("de.pedestal", path=TransferPath(housing=HousingModes(**kw))), 192e3, np.random.default_rng(5))


def test_housing_mode_is_a_modal_accelerance():
    """Driven by ``F''`` of a force ``F = sin(w t)``: ``|A(i w)| = w^2 / (m |w_k^2 - w^2 + 2 i zeta w w_k|)``,
    ``1 / m`` far above the mode and ``1 / (2 zeta m)`` at it."""
    fs, f_k, zeta, m_k = 192e3, 2000.0, 0.04, 3.0
    path = _housing_path(n_modes=1, f_min=f_k, f_max=f_k, modal_mass=m_k, mass_spread=0.0, damping_ratio=zeta,
                         damping_spread=0.0)
    n = 2**16
    t = np.arange(n) / fs
    for f in (300.0, 2000.0, 15000.0):
        w, wk = 2 * np.pi * f, 2 * np.pi * f_k
        force_dd = -w**2 * np.sin(w * t)
        y = path(0 * t, 0 * t, force_dd, 0 * t)[n // 2:]
        basis = np.column_stack([np.sin(w * t), np.cos(w * t)])[n // 2:]
        got = np.hypot(*np.linalg.lstsq(basis, y, rcond=None)[0])
        assert got == pytest.approx(w**2 / (m_k * abs(wk**2 - w**2 + 2j * zeta * w * wk)), rel=1e-3)
    path.housing.zi[:] = 0.0
    assert np.array_equal(path(t, t), t)  # without the support force the housing is silent


@pytest.mark.parametrize("a", [0.0, 1.0, 2.0])
def test_housing_modal_density_and_masses(a):
    """``N(< f) ~ f^a`` between the limits (a = 0: log-uniform) and modal masses of the stated median."""
    lo, hi, n = 100.0, 20e3, 4000
    h = _housing_path(n_modes=n, f_min=lo, f_max=hi, density_exponent=a, modal_mass=7.0).housing
    f = np.array([300.0, 2e3, 8e3])
    cdf = np.log(f / lo) / np.log(hi / lo) if a == 0 else (f**a - lo**a) / (hi**a - lo**a)
    assert np.mean(h.freqs[:, None] < f, axis=0) == pytest.approx(cdf, abs=0.03)
    assert np.median(1 / h.inverse_masses) == pytest.approx(7.0, rel=0.1)


def test_housing_background_force_has_the_modal_psd():
    """Two white forces of one-sided density ``D`` on the housing, ``g_sk`` each source's amplitude in
    mode ``k`` over its mass: the sensor's PSD is ``D^2 sum_s |sum_k g_sk A_k(i w)|^2`` with
    ``A_k = s^2 / (s^2 + 2 zeta_k w_k s + w_k^2)``, in every octave of the band (statistical scatter
    about 2 %); processed in blocks (the states carried)."""
    fs, D = 192e3, 0.02
    path = _housing_path(n_modes=8, f_min=1000.0, f_max=8000.0, modal_mass=2.0, damping_ratio=0.05,
                         force_density=D)
    h, b = path.housing, path.background
    y = np.concatenate([path(np.zeros(2**18), np.zeros(2**18)) for _ in range(4)])
    f, p = signal.welch(y, fs, nperseg=4096)
    s = 2j * np.pi * f[:, None]
    A = s**2 / (s**2 + 2 * h.zetas * 2 * np.pi * h.freqs * s + (2 * np.pi * h.freqs) ** 2)
    expected = D**2 * np.sum(np.abs(A @ b.gains.T) ** 2, axis=1)
    for lo in 500.0 * 2.0 ** np.arange(6):
        band = (f >= lo) & (f < 2 * lo)
        assert p[band].mean() == pytest.approx(expected[band].mean(), rel=0.06), lo
    assert not np.any(path(np.zeros(1000), np.zeros(1000)) == 0.0)


def test_housing_without_background_force_is_silent():
    path = _housing_path(n_modes=8, f_min=1000.0, f_max=8000.0)
    assert path.background is None and np.array_equal(path(np.ones(100), np.zeros(100)), np.ones(100))

"""The measurement chain: transfer path and mounting, anti-alias filtering and decimation, the
accelerometer and converter, tacho pulses, background noise."""
from __future__ import annotations

import math

import numba
import numpy as np
from numpy.lib.stride_tricks import sliding_window_view
from scipy import signal


def antialias_filter(oversampling: int, passband: float = 0.4, attenuation_db: float = 90.0) -> np.ndarray:
    """Linear-phase Kaiser low-pass FIR for decimation by ``oversampling`` (Kaiser 1974; scipy.signal
    ``kaiserord``/``firwin``): flat to ``passband * fs_out``, at least ``attenuation_db`` down from the
    output Nyquist frequency ``fs_out / 2``. Odd length, unit DC gain."""
    width = (0.5 - passband) / oversampling  # transition band, in units of the internal rate
    numtaps, beta = signal.kaiserord(attenuation_db, 2 * width)
    cutoff = (passband + 0.5) / oversampling  # fraction of the internal Nyquist frequency
    return signal.firwin(numtaps | 1, cutoff, window=("kaiser", beta))


class Decimator:
    """Zero-phase FIR decimation of a signal that arrives in blocks, in memory proportional to the output.

    Output ``i`` is ``y_i = sum_k h_k x[g_i + D - k]`` with ``g_i = first + factor * i`` and ``D`` the
    filter's half length: the symmetric filter centred on internal sample ``g_i`` (no delay).
    ``x`` must extend ``D`` samples beyond the first and last centres.
    """

    def __init__(self, fir: np.ndarray, factor: int, first: int, n_out: int, n_channels: int):
        self.fir, self.factor, self.first, self.n_out = fir[::-1].copy(), factor, first, n_out
        self.half = (len(fir) - 1) // 2
        if first < self.half:
            raise ValueError(f"Decimator: the first centre {first} lies within the filter's half length {self.half} "
                             "of the start")
        self.buffer = np.zeros((0, n_channels))
        self.start = 0  # internal index of buffer[0]
        self.out = np.empty((n_out, n_channels))
        self.done = 0

    def push(self, block: np.ndarray) -> None:
        self.buffer = np.concatenate([self.buffer, block])
        end = self.start + len(self.buffer)  # one past the last internal sample held
        n_ready = min(self.n_out, (end - 1 - self.half - self.first) // self.factor + 1) - self.done
        if n_ready <= 0:
            return
        lo = self.first + self.factor * self.done - self.half - self.start
        span = self.factor * (n_ready - 1) + len(self.fir)
        windows = sliding_window_view(self.buffer[lo:lo + span], len(self.fir), axis=0)[::self.factor]
        self.out[self.done:self.done + n_ready] = windows @ self.fir
        self.done += n_ready
        keep = self.first + self.factor * self.done - self.half - self.start
        self.buffer = self.buffer[max(keep, 0):]
        self.start += max(keep, 0)


def tacho_pulses(revolutions, t: np.ndarray, fs: float, width: float = 1 / 32) -> np.ndarray:
    """Once-per-revolution pulse train: 1 while the shaft is within ``width`` of a revolution past
    angle 0, averaged over each sample interval, so that edges cross 0.5 at the exact instant.
    ``revolutions(t)`` is the shaft angle in turns."""
    high = lambda r: np.floor(r) * width + np.minimum(r - np.floor(r), width)  # noqa: E731
    r0, r1 = revolutions(t - 0.5 / fs), revolutions(t + 0.5 / fs)
    return (high(r1) - high(r0)) / (r1 - r0)


class PathFilter:
    """The structure between a node and its accelerometer and the accelerometer's mounting, as a
    linear filter at the internal rate ``fs``, applied block by block (state carried).

    ``y = H_mount(s) (x + sum_k p_k R_k(s) (cos b_k x + sin b_k x_cross))``: the node's motion
    ``x`` along the sensor axis reaches it rigidly, and each structural mode adds its motion relative
    to the node, ``R_k(s) = s^2 / (s^2 + 2 zeta_k w_k s + w_k^2)`` per unit of base acceleration
    (0 well below the mode, ``1 / (2 zeta_k)`` at it, 1 above it: the sensor's accelerance rises over
    the modes, as a measured housing's does), driven along its own direction ``b_k`` off the sensor
    axis (uniform within ``+-cross_coupling 90 deg``); the participations ``p_k`` add up to
    ``gain``. The mounting is a base-excited oscillator,
    ``H_mount(s) = (2 zeta w s + w^2) / (s^2 + 2 zeta w s + w^2)``. Modes are drawn per recording
    from the sensor's :class:`~datagen.machines.schema.TransferPath` ranges with ``rng``:
    frequencies log-uniform in ``[f_min, min(f_max, 0.45 fs)]``, damping ratios and participations
    log-normal. Each biquad is the bilinear transform pre-warped at its own frequency. The path is
    taken as light: it does not load the node (no reaction on the model)."""

    def __init__(self, sensor, fs: float, rng: np.random.Generator):
        path = sensor.path
        hi = min(path.f_max, 0.45 * fs)
        self.freqs = np.exp(rng.uniform(math.log(path.f_min), math.log(max(hi, path.f_min)), path.n_modes))
        self.zetas = np.clip(path.damping_ratio * np.exp(path.damping_spread * rng.standard_normal(path.n_modes)),
                             1e-3, 0.5)
        p = np.exp(path.participation_spread * rng.standard_normal(path.n_modes))
        self.shares = path.gain * p / p.sum() if path.n_modes else p
        self.modes = np.array([_biquad(f, z, fs, relative=True) for f, z in zip(self.freqs, self.zetas)]).reshape(-1, 1, 6)
        self.zi = np.zeros((path.n_modes, 1, 2))
        self.angles = rng.uniform(-1.0, 1.0, path.n_modes) * path.cross_coupling * math.pi / 2
        self.mount = None
        if sensor.mount_frequency is not None and sensor.mount_frequency < 0.45 * fs:
            self.mount = _biquad(sensor.mount_frequency, sensor.mount_damping_ratio, fs)[None]
            self.mount_zi = np.zeros((1, 2))

    def __call__(self, x: np.ndarray, cross: np.ndarray) -> np.ndarray:
        y = x + _parallel_modes(self.modes[:, 0], self.shares * np.cos(self.angles), self.shares * np.sin(self.angles),
                                x, cross, self.zi[:, 0])
        if self.mount is not None:
            y, self.mount_zi = signal.sosfilt(self.mount, y, zi=self.mount_zi)
        return y


@numba.njit(cache=True)
def _parallel_modes(sos, gx, gc, x, cross, zi):
    """``sum_k sosfilt(sos[k], gx[k] x + gc[k] cross)`` in one pass (transposed direct form II, as
    :func:`scipy.signal.sosfilt`), the states ``zi`` (n_modes, 2) carried. The modes advance together,
    sample by sample: their recursions are independent, so the core overlaps them."""
    b0, b1, b2, a1, a2 = sos[:, 0].copy(), sos[:, 1].copy(), sos[:, 2].copy(), sos[:, 4].copy(), sos[:, 5].copy()
    z0, z1 = zi[:, 0].copy(), zi[:, 1].copy()
    out = np.empty_like(x)
    for i in range(x.shape[0]):
        acc = 0.0
        for k in range(sos.shape[0]):
            u = gx[k] * x[i] + gc[k] * cross[i]
            y = b0[k] * u + z0[k]
            z0[k] = b1[k] * u - a1[k] * y + z1[k]
            z1[k] = b2[k] * u - a2[k] * y
            acc += y
        out[i] = acc
    zi[:, 0], zi[:, 1] = z0, z1
    return out


def _biquad(f: float, zeta: float, fs: float, relative: bool = False) -> np.ndarray:
    """One biquad (sos row), bilinear, pre-warped at ``f``, of a base-excited oscillator: its absolute
    motion ``(2 zeta w s + w^2) / (s^2 + 2 zeta w s + w^2)``, or with ``relative`` its motion relative to
    the base ``s^2 / (s^2 + 2 zeta w s + w^2)``. In closed form: ``s = k (z - 1) / (z + 1)``, ``k = 2 fs``,
    into ``(b0 s^2 + b1 s + b2) / (s^2 + a1 s + a2)`` (as :func:`scipy.signal.bilinear`, 100x faster)."""
    w = 2 * fs * math.tan(math.pi * f / fs)
    k = 2 * fs
    b0, b1, b2 = (1.0, 0.0, 0.0) if relative else (0.0, 2 * zeta * w, w * w)
    a1, a2 = 2 * zeta * w, w * w
    sos = np.array([b0 * k * k + b1 * k + b2, 2 * (b2 - b0 * k * k), b0 * k * k - b1 * k + b2,
                    k * k + a1 * k + a2, 2 * (a2 - k * k), k * k - a1 * k + a2])
    return sos / sos[3]


def acquire(y: np.ndarray, sensor, fs: float, rng: np.random.Generator) -> np.ndarray:
    """The accelerometer's output at the output rate ``fs``: the ICP coupler's first-order high-pass
    (causal, as the hardware), the sensor's white noise floor (absolute, m/s^2 rms) and the
    converter's quantisation to ``adc_bits`` over ``+-adc_range`` (clipped)."""
    if sensor.highpass > 0:
        y = signal.sosfilt(signal.butter(1, sensor.highpass, "highpass", fs=fs, output="sos"), y)
    y = y + rng.normal(0.0, sensor.noise_floor, len(y))
    if sensor.adc_bits:
        lsb = 2 * sensor.adc_range / 2**sensor.adc_bits
        y = np.clip(np.round(y / lsb) * lsb, -sensor.adc_range, sensor.adc_range)
    return y


def coloured_noise(rng: np.random.Generator, n: int, fs: float, rms: float, exponent: float,
                   f_min: float = 10.0) -> np.ndarray:
    """Gaussian noise of standard deviation ``rms`` whose PSD falls as ``1 / f^exponent`` (0 white,
    1 pink, 2 brown), flat below ``f_min``; shaped in the frequency domain (Timmer & Koenig 1995)."""
    if rms == 0.0 or n == 0:
        return np.zeros(n)
    f = np.fft.rfftfreq(n, 1.0 / fs)
    amp = np.maximum(f, f_min) ** (-exponent / 2.0)
    spec = amp * (rng.normal(size=len(f)) + 1j * rng.normal(size=len(f)))
    spec[0] = 0.0
    x = np.fft.irfft(spec, n)
    return x * (rms / x.std())


def tones(t: np.ndarray, frequencies, amplitudes, phases) -> np.ndarray:
    """Sum of sinusoids ``sum_k a_k sin(2 pi f_k t + phi_k)`` (narrowband interference)."""
    out = np.zeros_like(t)
    for f, a, p in zip(frequencies, amplitudes, phases):
        out += a * np.sin(2 * np.pi * f * t + p)
    return out

"""The measurement chain: anti-alias filtering and decimation, tacho pulses, sensor noise."""
from __future__ import annotations

import math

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


def sensor_noise(y: np.ndarray, floor_rms: float, snr_db: float | None, rng: np.random.Generator) -> np.ndarray:
    """White Gaussian noise: the sensor's floor plus, with ``snr_db``, noise of power var(y) / 10^(snr/10)."""
    var = floor_rms**2 + (np.var(y) / 10 ** (snr_db / 10) if snr_db is not None else 0.0)
    return rng.normal(0.0, math.sqrt(var), len(y))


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

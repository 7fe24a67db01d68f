"""The measurement chain: transfer path and mounting, anti-alias filtering and decimation, the
accelerometer and converter, tacho pulses, background noise."""
from __future__ import annotations

import cmath
import math
from typing import NamedTuple

import numba
import numpy as np
from numpy.lib.stride_tricks import sliding_window_view
from scipy import signal

from .excitation import white_std


def antialias_filter(oversampling: int, passband: float = 0.45, attenuation_db: float = 90.0,
                     stopband: float = 0.55) -> np.ndarray:
    """Linear-phase Kaiser low-pass FIR for decimation by ``oversampling`` (Kaiser 1974; scipy.signal
    ``kaiserord``/``firwin``): flat to ``passband * fs_out``, at least ``attenuation_db`` down from
    ``stopband * fs_out``, half amplitude midway. The defaults are a sigma-delta converter's decimation
    filter (pass 0.45, stop 0.55 of the output rate): the band up to the output Nyquist frequency keeps
    content, and what lies within 0.05 fs_out above it folds back attenuated, as in a measured
    spectrum. Odd length, unit DC gain."""
    width = (stopband - passband) / oversampling  # transition band, in units of the internal rate
    numtaps, beta = signal.kaiserord(attenuation_db, 2 * width)
    cutoff = (passband + stopband) / oversampling  # fraction of the internal Nyquist frequency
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

    ``y = H_mount(s) (x + sum_k p_k R_k(s) (cos b_k x + sin b_k x_cross) + sum_j A_j(s) (cos c_j F + sin c_j F_cross))``:
    the node's motion ``x`` along the sensor axis reaches it rigidly, and each structural mode adds its
    motion relative to the node, ``R_k(s) = s^2 / (s^2 + 2 zeta_k w_k s + w_k^2)`` per unit of base
    acceleration (0 well below the mode, ``1 / (2 zeta_k)`` at it, 1 above it: the sensor's accelerance
    rises over the modes, as a measured housing's does), driven along its own direction ``b_k`` off the
    sensor axis (uniform within ``+-cross_coupling 90 deg``); the participations ``p_k`` add up to
    ``gain``. The housing's modes (:class:`~datagen.machines.schema.HousingModes`) are driven by the
    force ``F`` the node's pedestal passes into its support, with the modal accelerance
    ``A_j(s) = s^2 / (m_j (s^2 + 2 zeta_j w_j s + w_j^2))``: they carry the bearing's force to the
    sensor below the pedestal's own mode too, where its motion ``x`` is small. They take ``F''`` (the
    model gives accelerations; ``s^2 F`` through ``1 / (m_j (s^2 + ...))`` is the same filter, proper).
    With the housing's ``force_density``, two white forces ``W_1, W_2`` of the machine around the housing
    add ``sum_j A_j(s) (g_1j W_1 + g_2j W_2)`` through the same modes (:func:`_background`;
    ``g`` standard normal per mode, drawn once): a broadband floor, the same for every class.
    The mounting is a base-excited oscillator, ``H_mount(s) = (2 zeta w s + w^2) / (s^2 + 2 zeta w s + w^2)``.
    Modes are drawn per recording from the sensor's :class:`~datagen.machines.schema.TransferPath`
    ranges with ``rng``, below ``0.45 fs``. The path's fixed ``modes``
    (:class:`~datagen.machines.schema.PathMode`, e.g. fitted by ``datagen calibrate``) follow, each
    along the sensor axis (``b_k = 0``) with its own participation. Each biquad has its mode's exact
    poles and matches the analog response below it (:func:`_biquad`). The path is taken as light: it does not load the node (no reaction on the model)."""

    def __init__(self, sensor, fs: float, rng: np.random.Generator):
        path, housing = sensor.path, sensor.path.housing
        self.freqs, self.zetas, self.shares = _draw_modes(
            rng, path.n_modes, path.f_min, min(path.f_max, 0.45 * fs), 0.0, path.damping_ratio,
            path.damping_spread, path.participation_spread, path.gain)
        self.modes = np.array([_biquad(f, z, fs, "relative") for f, z in zip(self.freqs, self.zetas)]).reshape(-1, 6)
        self.zi = np.zeros((path.n_modes, 2))
        self.angles = rng.uniform(-1.0, 1.0, path.n_modes) * path.cross_coupling * math.pi / 2
        self.housing = self.background = None
        if housing.n_modes:
            freqs, zetas, inverse_masses = _draw_modes(
                rng, housing.n_modes, housing.f_min, min(housing.f_max, 0.45 * fs), housing.density_exponent,
                housing.damping_ratio, housing.damping_spread, housing.mass_spread, None)
            inverse_masses /= housing.modal_mass
            angles = rng.uniform(-1.0, 1.0, housing.n_modes) * path.cross_coupling * math.pi / 2
            self.housing = _Modes(freqs, zetas, inverse_masses, angles,
                                  np.array([_biquad(f, z, fs, "compliance") for f, z in zip(freqs, zetas)]),
                                  np.zeros((housing.n_modes, 2)))
            if housing.force_density:
                self.background = _background(self.housing, housing.force_density, fs, rng)
        self.mount = None
        if sensor.mount_frequency is not None and sensor.mount_frequency < 0.45 * fs:
            self.mount = _biquad(sensor.mount_frequency, sensor.mount_damping_ratio, fs)[None]
            self.mount_zi = np.zeros((1, 2))
        self._add_fixed_modes(path.modes, fs)

    def _add_fixed_modes(self, modes, fs: float) -> None:
        """Append the fixed ``modes`` to the drawn ones (after every draw: ``rng`` is not touched)."""
        if not modes:
            return
        freqs, zetas = [m.frequency for m in modes], [m.damping_ratio for m in modes]
        self.freqs, self.zetas = np.append(self.freqs, freqs), np.append(self.zetas, zetas)
        self.shares = np.append(self.shares, [m.participation for m in modes])
        self.angles = np.append(self.angles, np.zeros(len(modes)))
        fixed = np.array([_biquad(f, z, fs, "relative") for f, z in zip(freqs, zetas)]).reshape(-1, 6)
        self.modes = np.concatenate([self.modes, fixed])
        self.zi = np.zeros((len(self.freqs), 2))

    def __call__(self, x: np.ndarray, cross: np.ndarray, support: np.ndarray | None = None,
                 support_cross: np.ndarray | None = None) -> np.ndarray:
        """The sensor's acceleration from the node's along- and cross-axis accelerations and, for the
        housing's modes, the second derivatives of the support force along and across (N/s^2)."""
        y = x + _parallel_modes(self.modes, self.shares * np.cos(self.angles), self.shares * np.sin(self.angles),
                                x, cross, self.zi)
        if self.housing is not None and support is not None:
            h = self.housing
            y += _parallel_modes(h.sos, h.inverse_masses * np.cos(h.angles), h.inverse_masses * np.sin(h.angles),
                                 support, support_cross, h.zi)
        if self.background is not None:
            b = self.background
            force = b.rng.standard_normal((2, len(x))) * b.std
            y += _parallel_modes(b.sos, b.gains[0], b.gains[1], force[0], force[1], b.zi)
        if self.mount is not None:
            y, self.mount_zi = signal.sosfilt(self.mount, y, zi=self.mount_zi)
        return y


class _Modes(NamedTuple):
    freqs: np.ndarray  # Hz
    zetas: np.ndarray
    inverse_masses: np.ndarray  # 1/kg
    angles: np.ndarray  # rad off the sensor axis
    sos: np.ndarray  # (n, 6)
    zi: np.ndarray  # (n, 2), carried between blocks


class _Sources(NamedTuple):
    sos: np.ndarray  # (n, 6) each mode's accelerance per unit modal force, s^2 / (s^2 + 2 zeta w s + w^2)
    gains: np.ndarray  # (2, n) each source's modal amplitude over the modal mass (1/kg)
    zi: np.ndarray  # (n, 2)
    std: float  # N, each source's force per internal sample
    rng: np.random.Generator


def _background(modes: _Modes, force_density: float, fs: float, rng: np.random.Generator) -> _Sources:
    """Two white forces of ``force_density`` (N/sqrt(Hz), one-sided, to ``fs / 2``) on the housing,
    through its ``modes``: each source drives mode ``k`` with a standard-normal amplitude over the
    mode's mass, independent of the bearing's."""
    gains = rng.standard_normal((2, len(modes.freqs))) * modes.inverse_masses
    sos = np.array([_biquad(f, z, fs, "relative") for f, z in zip(modes.freqs, modes.zetas)])
    return _Sources(sos, gains, np.zeros((len(modes.freqs), 2)), float(white_std(force_density, fs)),
                    np.random.default_rng(rng.integers(2**63)))


def _draw_modes(rng: np.random.Generator, n: int, f_min: float, f_max: float, density_exponent: float,
                damping_ratio: float, damping_spread: float, participation_spread: float, total: float):
    """``n`` modes of a randomized structure: frequencies in ``[f_min, f_max]`` with ``N(< f) ~ f^a``
    (``a = density_exponent``; 0: log-uniform), damping ratios log-normal about ``damping_ratio``
    (clipped to [1e-3, 0.5]), participations log-normal, of median 1 or adding up to ``total``."""
    hi = max(f_max, f_min)
    if density_exponent == 0.0:
        freqs = np.exp(rng.uniform(math.log(f_min), math.log(hi), n))
    else:
        a = density_exponent
        freqs = (f_min**a + rng.uniform(0.0, 1.0, n) * (hi**a - f_min**a)) ** (1.0 / a)
    zetas = np.clip(damping_ratio * np.exp(damping_spread * rng.standard_normal(n)), 1e-3, 0.5)
    p = np.exp(participation_spread * rng.standard_normal(n))
    return freqs, zetas, (total * p / p.sum() if n and total is not None else p)


@numba.njit(cache=True, fastmath=True)
def _parallel_modes(sos, gx, gc, x, cross, zi):
    """``sum_k sosfilt(sos[k], gx[k] x + gc[k] cross)`` in one pass (transposed direct form II, as
    :func:`scipy.signal.sosfilt`), the states ``zi`` (n_modes, 2) carried. The modes advance together,
    sample by sample: their recursions are independent, so the core overlaps them (fastmath lets the
    sum over the modes vectorize: 3.4x faster for 40 modes, rounding only)."""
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


def _biquad(f: float, zeta: float, fs: float, kind: str = "absolute") -> np.ndarray:
    """One biquad (sos row) at the rate ``fs`` of an oscillator of denominator ``s^2 + 2 zeta w s + w^2``
    (``w = 2 pi f``): a base-excited one's ``absolute`` motion (numerator ``2 zeta w s + w^2``) or its
    motion ``relative`` to the base (``s^2``), or a force-driven one's ``compliance`` (``1``).

    The poles are exact, ``z = exp(s T)`` (matched z-transform); the numerator matches the analog
    response where the machine's signal lies, below the mode: ``relative``, its double zero at
    ``z = 1`` scaled to the low-frequency asymptote ``s^2 / w^2``; ``absolute`` and ``compliance``, the
    gain at DC and the complex response at ``f`` (three real conditions, in closed form). Against the
    analog response up to ``0.225 fs`` (the widest output band: 0.45 ``fs_out`` at the least
    oversampling, 2), ``zeta = 0.05``: for a mode at ``fs / 10`` the gain is within 1e-4 below ``0.3 f``
    and the response within 0.4 % of its peak; at ``0.225 fs``, 2e-3 and 3 % (12 % for ``relative``
    at ``zeta = 0.3``). A mode above the output band reaches it only through its share below the mode,
    which the numerator keeps. The bilinear transform pre-warped at ``f``, used before, is exact at
    ``f`` only: it compresses the frequency axis, and a path mode's share below it, which falls as
    ``(f_signal / f)^2``, comes out 6.5 % low for a mode at ``fs / 10``, 32 % at ``0.225 fs``.
    """
    w, T = 2 * math.pi * f, 1.0 / fs
    root = cmath.sqrt(zeta * zeta - 1.0)
    p1, p2 = cmath.exp(w * (-zeta + root) * T), cmath.exp(w * (-zeta - root) * T)
    a = np.array([1.0, -(p1 + p2).real, (p1 * p2).real])
    if kind == "relative":
        b = np.array([1.0, -2.0, 1.0]) * a.sum() / (w * T) ** 2
    else:
        dc, at_f = {"absolute": (1.0, 1.0 + 1.0 / (2j * zeta)), "compliance": (1.0 / w**2, 1.0 / (2j * zeta * w**2))}[kind]
        c = cmath.exp(-1j * w * T)  # b0 + b1 + b2 = dc A(1), b0 + b1 c + b2 c^2 = at_f A(c)
        q = (dc * a.sum() - at_f * (a[0] + a[1] * c + a[2] * c * c)) / (1.0 - c)  # = b1 + b2 (1 + c)
        b2 = q.imag / c.imag
        b1 = q.real - b2 * (1.0 + c.real)
        b = np.array([dc * a.sum() - b1 - b2, b1, b2])
    return np.concatenate([b, a])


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


COLOURED_F_MIN = 10.0  # Hz, below it coloured noise is flat


def coloured_noise(rng: np.random.Generator, n: int, fs: float, rms: float, exponent: float,
                   f_min: float = COLOURED_F_MIN) -> np.ndarray:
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

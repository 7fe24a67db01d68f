r"""The shaft speed of a recording: from its tacho pulses, or from its spectrum when the tacho (and
the label) only repeats a nominal speed (public rigs' nominal rpm is often 5-8 % off)."""
from __future__ import annotations

import numpy as np

from ..diagnostics.gear import tacho_edges

SPECTRUM_SPREAD = 0.12  # the search window, a fraction of the nominal speed either side
GRID_HZ = 0.01  # search step
PADDING = 8  # the spectrum zero-padded to 8 times the record: read between its bins


def speed_from_tacho(tacho, fs):
    r"""Mean shaft speed from once-per-revolution pulses.

    Parameters
    ----------
    tacho : array_like
        Pulse train, 1-D (see :func:`datagen.diagnostics.gear.tacho_edges`), at least two edges.
    fs : float
        Sampling rate, Hz.

    Returns
    -------
    float
        :math:`(K - 1) / (t_K - t_1)`, Hz, over the :math:`K` rising edges: revolutions over the time
        they took (the mean speed, exact for any speed profile between the first and last edge).

    Examples
    --------
    >>> fs = 1000.0
    >>> tacho = (np.arange(2000) / fs * 12.5 % 1 < 0.1).astype(float)
    >>> round(speed_from_tacho(tacho, fs), 6)
    12.5
    """
    edges = tacho_edges(tacho, fs)
    if len(edges) < 2:
        raise ValueError(f"tacho: {len(edges)} pulse(s) found, at least 2 are needed for a speed")
    return float((len(edges) - 1) / (edges[-1] - edges[0]))


def speed_from_spectrum(x, fs, nominal_hz, spread=SPECTRUM_SPREAD):
    r"""The 1X of a recording near a nominal speed, from its 1X and 2X lines.

    Parameters
    ----------
    x : array_like
        Signal, 1-D; at least 10 revolutions at ``nominal_hz``.
    fs : float
        Sampling rate, Hz.
    nominal_hz : float
        Nominal shaft speed, Hz (> 0).
    spread : float, optional
        Half-width of the search window, a fraction of ``nominal_hz`` (default 0.12).

    Returns
    -------
    float
        The candidate :math:`f` on a 0.01 Hz grid within :math:`(1 \pm \mathrm{spread}) f_0` that
        maximises :math:`\ln A(f) + \tfrac12 \ln A(2f)`, :math:`A(f)` the magnitude of the
        Hann-windowed spectrum of the whole record at :math:`f` (zero-padded 8 times, nearest bin).

    Notes
    -----
    Unbalance puts a line at 1X and misalignment one at 2X; requiring both, the 2X at half weight,
    keeps a strong non-synchronous line near 1X (a line-frequency harmonic, a structural mode)
    from being taken for it. A line's peak is found to a fraction of the record's resolution
:math:`f_s / N` (the Hann main lobe is 4 bins wide), down to the 0.01 Hz grid.

    Examples
    --------
    >>> fs = 2000.0
    >>> t = np.arange(20000) / fs
    >>> x = np.sin(2 * np.pi * 26.3 * t) + 0.5 * np.sin(2 * np.pi * 52.6 * t)
    >>> round(speed_from_spectrum(x, fs, 25.0), 1)
    26.3
    """
    x = np.asarray(x, dtype=float)
    if not nominal_hz > 0:
        raise ValueError(f"nominal_hz: must be > 0, got {nominal_hz}")
    if not 0 < spread < 0.5:
        raise ValueError(f"spread: must be in (0, 0.5), got {spread}")
    if len(x) < 10 * fs / nominal_hz:
        raise ValueError(f"x: {len(x)} samples hold fewer than 10 revolutions at {nominal_hz:g} Hz")
    n = PADDING * len(x)
    spec = np.abs(np.fft.rfft((x - x.mean()) * np.hanning(len(x)), n))
    grid = np.arange(nominal_hz * (1 - spread), nominal_hz * (1 + spread), GRID_HZ)

    def level(f):
        return np.log(spec[np.clip(np.rint(f * n / fs).astype(int), 0, len(spec) - 1)] + 1e-30)

    return float(grid[np.argmax(level(grid) + 0.5 * level(2 * grid))])

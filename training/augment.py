"""Training-time augmentation of raw windows (``--augment``): nuisances a simulated machine cannot pin
down for a user's machine, drawn afresh for every window of every batch.

- ``path``: a random transfer path, a smooth gain over log-frequency (:func:`path_gain`) applied in
  the frequency domain. The accelerance between a bearing and a sensor on another machine differs
  from the simulated one by resonances and slopes of tens of dB, and the band below the bearing's
  resonances belongs to the machine (rotor and frame modes, shaft orders, the motor) more than to the
  bearing; a classifier that has only seen the simulated paths learns their spectral colour, not the
  fault's repetition and modulation.
- ``noise``: white measurement noise at a random signal-to-noise ratio.
- ``polarity``: the sign of the window (the sensor's mounting direction).

Each takes a batch ``(batch, channels, samples)`` and a ``torch.Generator`` and returns a new batch
(pure: the input is not modified); :func:`augment` applies them in that order and standardises the
result per window again when the windows were (``per_window``), so the model sees what it would see
without augmentation, apart from the nuisance. Frequencies are fractions of the Nyquist frequency: the
same draw means the same thing in Hz or in orders.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import torch

AUGMENTS = ("path", "noise", "polarity")


@dataclass(frozen=True)
class PathPrior:
    """The distribution of :func:`path_gain`: ``bumps`` Gaussian bumps in log2-frequency, centres
    log-uniform over ``[lowest, 1]`` of Nyquist, widths uniform in ``width_oct`` (standard deviation,
    octaves), heights uniform in ``±height_db``; a tilt uniform in ``±tilt_db_per_oct`` about the
    centre of the band (in octaves); and a low shelf, a gain uniform in ``±shelf_db`` below a corner
    log-uniform in ``shelf_corner`` (fractions of Nyquist), reached over an octave (logistic in
    log2-frequency). Default: ten resonances and anti-resonances of up to 20 dB, a slope of up to
    4 dB per octave, and a low band (below 1-10 % of Nyquist: 100-1000 Hz at 20 kHz) up to 30 dB
    louder or quieter than simulated: wider than the spread of housing accelerances alone, because
    measured rigs put a strike's power in bands the simulated paths rarely do (docs/realism.md: the
    UESTC bench rings at 0.75, 1.3 and 5 kHz), and the wider prior transfers better (docs/training.md).
    :data:`FIRST_PATH_PRIOR` is the narrower one runs used before the prior was stored with them."""

    bumps: int = 10
    lowest: float = 1e-3
    width_oct: tuple[float, float] = (0.1, 1.0)
    height_db: float = 20.0
    tilt_db_per_oct: float = 4.0
    shelf_db: float = 30.0
    shelf_corner: tuple[float, float] = (0.01, 0.1)

    @classmethod
    def from_dict(cls, fields: dict) -> "PathPrior":
        """The prior stored in a run's configuration (ranges may come back as lists)."""
        return cls(**{k: tuple(v) if isinstance(v, list) else v for k, v in fields.items()})


FIRST_PATH_PRIOR = PathPrior(bumps=6, height_db=12.0, tilt_db_per_oct=3.0, shelf_db=20.0)


def _uniform(lo, hi, shape, g: torch.Generator) -> torch.Tensor:
    return lo + (hi - lo) * torch.rand(shape, generator=g, dtype=torch.float64)


def path_gain(batch: int, bins: int, g: torch.Generator, prior: PathPrior = PathPrior()) -> torch.Tensor:
    r"""Random amplitude gains ``(batch, 1, bins)`` of the rfft bins of a window (bin 0 is DC, the last
    is Nyquist): :math:`10^{G(\nu)/20}` with

    .. math:: G(\nu) = s\,(\log_2\nu - c) + \sum_k a_k \exp\!\left(-\tfrac12\left(\frac{\log_2\nu - \log_2\nu_k}{w_k}\right)^2\right)
              + \frac{b}{1 + 2^{4 (\log_2\nu - \log_2\nu_b)}},

    :math:`\nu` the fraction of Nyquist (DC takes the first bin's gain), :math:`c` the middle of
    :math:`[\log_2 \nu_\mathrm{lowest}, 0]`, :math:`b` the shelf's gain and :math:`\nu_b` its corner.

    Examples
    --------
    >>> g = path_gain(4, 1025, torch.Generator().manual_seed(0))
    >>> tuple(g.shape), bool((g > 0).all())
    ((4, 1, 1025), True)
    """
    if bins < 2:
        raise ValueError(f"bins: at least 2 (DC and Nyquist), not {bins}")
    nu = torch.arange(bins, dtype=torch.float64) / (bins - 1)
    nu[0] = nu[1]
    lnu = torch.log2(nu.clamp(min=prior.lowest))
    lo = torch.log2(torch.tensor(prior.lowest, dtype=torch.float64))
    centres = _uniform(lo, 0.0, (batch, prior.bumps, 1), g)
    widths = _uniform(*prior.width_oct, (batch, prior.bumps, 1), g)
    heights = _uniform(-prior.height_db, prior.height_db, (batch, prior.bumps, 1), g)
    tilt = _uniform(-prior.tilt_db_per_oct, prior.tilt_db_per_oct, (batch, 1), g)
    shelf = _uniform(-prior.shelf_db, prior.shelf_db, (batch, 1), g)
    corner = _uniform(*(math.log2(c) for c in prior.shelf_corner), (batch, 1), g)
    db = ((heights * torch.exp(-0.5 * ((lnu - centres) / widths) ** 2)).sum(dim=1) + tilt * (lnu - lo / 2)
          + shelf / (1.0 + 2.0 ** (4.0 * (lnu - corner))))
    return (10.0 ** (db / 20.0))[:, None, :]


def random_path(x: torch.Tensor, g: torch.Generator, prior: PathPrior = PathPrior()) -> torch.Tensor:
    """``x`` ``(batch, channels, samples)`` through a random transfer path per window (the same for its
    channels, which share the machine): ``irfft(rfft(x) * path_gain)``."""
    n = x.shape[-1]
    spectrum = torch.fft.rfft(x.double(), dim=-1)
    return torch.fft.irfft(spectrum * path_gain(x.shape[0], spectrum.shape[-1], g, prior), n=n, dim=-1).to(x.dtype)


def add_noise(x: torch.Tensor, g: torch.Generator, snr_db: tuple[float, float] = (10.0, 40.0)) -> torch.Tensor:
    """``x`` plus white Gaussian noise whose power is the window's (per channel) divided by a ratio
    drawn uniform in ``snr_db`` (dB) per window."""
    snr = _uniform(*snr_db, (x.shape[0], 1, 1), g).to(x.dtype)
    power = x.pow(2).mean(dim=-1, keepdim=True)
    noise = torch.randn(x.shape, generator=g, dtype=x.dtype)
    return x + noise * torch.sqrt(power * 10.0 ** (-snr / 10.0))


def flip_polarity(x: torch.Tensor, g: torch.Generator) -> torch.Tensor:
    """``x`` with each window's sign drawn ±1 with equal probability."""
    sign = torch.where(torch.rand((x.shape[0], 1, 1), generator=g) < 0.5, -1.0, 1.0).to(x.dtype)
    return x * sign


def standardise(x: torch.Tensor) -> torch.Tensor:
    """Zero mean and unit variance per window and channel (as ``normalize: per_window``)."""
    centred = x - x.mean(dim=-1, keepdim=True)
    return centred / centred.std(dim=-1, keepdim=True).clamp(min=1e-12)


def check_augments(names) -> tuple[str, ...]:
    """The augmentations ``names`` in :data:`AUGMENTS` order; ``["none"]`` is none of them."""
    names = list(names)
    if "none" in names:
        if len(names) > 1:
            raise ValueError(f"augment: 'none' stands alone, not with {', '.join(n for n in names if n != 'none')}")
        return ()
    unknown = [n for n in names if n not in AUGMENTS]
    if unknown:
        raise ValueError(f"augment: unknown {', '.join(map(repr, unknown))} (known: {', '.join(AUGMENTS)}, or none)")
    return tuple(n for n in AUGMENTS if n in names)


def augment(x: torch.Tensor, names, g: torch.Generator, per_window: bool = True,
            prior: PathPrior = PathPrior()) -> torch.Tensor:
    """The augmentations ``names`` (of :data:`AUGMENTS`, applied in that order) of the batch ``x``,
    standardised again per window when ``per_window``; ``path`` draws from ``prior``.

    Examples
    --------
    >>> x = torch.randn(8, 1, 2048, generator=torch.Generator().manual_seed(1))
    >>> y = augment(x, ["path", "noise"], torch.Generator().manual_seed(0))
    >>> tuple(y.shape), round(float(y.std(dim=-1).mean()), 3)
    ((8, 1, 2048), 1.0)
    """
    names = check_augments(names)
    steps = {"path": lambda x, g: random_path(x, g, prior), "noise": add_noise, "polarity": flip_polarity}
    for name in names:
        x = steps[name](x, g)
    return standardise(x) if per_window and names else x

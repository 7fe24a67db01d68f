"""Time-domain statistical condition indicators.

All moments are population moments (divide by N). ``kurtosis`` is the Pearson
("non-excess") kurtosis, equal to 3 for Gaussian data, as MATLAB ``kurtosis``
with its default ``flag = 1``.
"""
from __future__ import annotations

import numpy as np

__all__ = ["rms", "peak", "crest_factor", "kurtosis"]


def rms(x, axis=-1):
    r"""Root mean square, without mean removal.

    Parameters
    ----------
    x : array_like
        Signal (any unit).
    axis : int, optional
        Axis along which to compute. Default is the last axis.

    Returns
    -------
    ndarray or float
        RMS value, in the unit of `x`.

    Notes
    -----
    .. math:: \mathrm{RMS}(x) = \sqrt{\frac{1}{N}\sum_{i=1}^{N} x_i^2}

    The mean is *not* removed (MATLAB ``rms``); for a signal with DC this
    differs from the standard deviation.

    References
    ----------
    .. [1] Lewicki, D.G. et al., "Gear Fault Detection Effectiveness as
           Applied to Tooth Surface Pitting Fatigue Damage", ARL-RP-0247,
           2009, Appendix A.

    Examples
    --------
    >>> float(rms([1.0, -1.0, 1.0, -1.0]))
    1.0
    """
    x = np.asarray(x, dtype=float)
    return np.sqrt(np.mean(x * x, axis=axis))


def peak(x, axis=-1):
    r"""Peak absolute value.

    Parameters
    ----------
    x : array_like
        Signal (any unit).
    axis : int, optional
        Axis along which to compute. Default is the last axis.

    Returns
    -------
    ndarray or float
        :math:`\max_i |x_i|`, in the unit of `x`.

    Examples
    --------
    >>> float(peak([1.0, -3.0, 2.0]))
    3.0
    """
    return np.max(np.abs(np.asarray(x, dtype=float)), axis=axis)


def crest_factor(x, axis=-1):
    r"""Crest factor: peak absolute value over RMS (MATLAB ``peak2rms``).

    Parameters
    ----------
    x : array_like
        Signal (any unit).
    axis : int, optional
        Axis along which to compute. Default is the last axis.

    Returns
    -------
    ndarray or float
        Dimensionless crest factor.

    Notes
    -----
    .. math:: \mathrm{CF}(x) = \frac{\max_i |x_i|}{\mathrm{RMS}(x)}

    A sinusoid sampled at its peaks gives :math:`\sqrt{2}`; a single unit
    impulse in N samples gives :math:`\sqrt{N}`. The numerator is the peak,
    not the peak-to-peak value.

    References
    ----------
    .. [1] Lebold, M. et al., "Review of Vibration Analysis Methods for
           Gearbox Diagnostics and Prognostics", Proc. 54th MFPT Meeting,
           2000, pp. 623-634.

    Examples
    --------
    >>> round(float(crest_factor(np.sin(2 * np.pi * np.arange(64) / 64))), 4)  # sqrt(2)
    1.4142
    """
    return peak(x, axis=axis) / rms(x, axis=axis)


def kurtosis(x, axis=-1):
    r"""Pearson kurtosis (Gaussian = 3), mean removed, population moments.

    Parameters
    ----------
    x : array_like
        Signal (any unit).
    axis : int, optional
        Axis along which to compute. Default is the last axis.

    Returns
    -------
    ndarray or float
        Dimensionless kurtosis; NaN for a constant signal.

    Notes
    -----
    .. math::

        K(x) = \frac{m_4}{m_2^2}
             = \frac{N\sum_i (x_i-\bar x)^4}{\left[\sum_i (x_i-\bar x)^2\right]^2},
        \qquad m_k = \frac{1}{N}\sum_i (x_i-\bar x)^k

    This is the biased (non bias-corrected), non-excess estimator: a sinusoid
    gives 1.5, Gaussian noise 3, a single impulse in N samples
    :math:`(N^2-3N+3)/(N-1)`. Subtract 3 for the excess (Fisher) kurtosis
    returned by ``scipy.stats.kurtosis``'s default. Applied to the difference
    signal of a TSA this is FM4.

    References
    ----------
    .. [1] Stewart, R.M., "Some useful data analysis techniques for gearbox
           diagnostics", Univ. of Southampton, Report MHM/R/10/77, 1977.
    .. [2] Lebold, M. et al., "Review of Vibration Analysis Methods for
           Gearbox Diagnostics and Prognostics", Proc. 54th MFPT Meeting,
           2000, pp. 623-634.

    Examples
    --------
    >>> round(float(kurtosis(np.sin(2 * np.pi * np.arange(64) / 64))), 3)  # a sinusoid
    1.5
    """
    x = np.asarray(x, dtype=float)
    dev = x - np.mean(x, axis=axis, keepdims=True)
    m2 = np.mean(dev**2, axis=axis)
    m4 = np.mean(dev**4, axis=axis)
    return m4 / m2**2

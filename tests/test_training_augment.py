"""Training-time augmentation (training.augment): the path gain is what its formula says at each bin
(a tone through it comes out scaled by the gain at its bin, the tilt is linear in log-frequency), the
noise has the drawn SNR, the polarity only flips signs; batches are standardised again, the input is
not modified, the draws are reproducible and differ between windows; train refuses it where it does not apply."""
import dataclasses
import math

import numpy as np
import pytest
import torch

from training import augment as au
from training import train as tr


def _g(seed=0):
    return torch.Generator().manual_seed(seed)


def test_a_tone_through_the_path_is_scaled_by_the_gain_at_its_bin():
    n, k = 2048, 137
    t = torch.arange(n, dtype=torch.float64)
    x = torch.sin(2 * math.pi * k * t / n).repeat(3, 1, 1)
    y = au.random_path(x, _g(4))
    gain = au.path_gain(3, n // 2 + 1, _g(4))[:, 0, k]
    amplitude = 2 * torch.fft.rfft(y[:, 0]).abs()[:, k] / n
    assert torch.allclose(amplitude, gain, rtol=1e-9)
    assert len(set(np.round(gain.numpy(), 6))) == 3  # each window its own path


def test_the_tilt_alone_is_a_constant_slope_per_octave_within_its_bound():
    prior = au.PathPrior(bumps=0, tilt_db_per_oct=3.0, shelf_db=0.0)
    bins = 1025
    db = 20 * torch.log10(au.path_gain(200, bins, _g(1), prior)[:, 0])
    octave = [64, 128, 256, 512, 1024]  # fractions of Nyquist 1/16 ... 1
    steps = db[:, octave[1:]] - db[:, octave[:-1]]
    assert torch.allclose(steps, steps[:, :1].expand_as(steps), atol=1e-9)
    assert steps.abs().max() <= 3.0 and steps.abs().max() > 2.5 and abs(float(steps.mean())) < 0.5


def test_the_bumps_stay_within_their_heights():
    prior = au.PathPrior(bumps=1, height_db=12.0, tilt_db_per_oct=0.0, shelf_db=0.0)
    db = 20 * torch.log10(au.path_gain(500, 1025, _g(2), prior))
    assert db.abs().max() <= 12.0 and db.max() > 10 and db.min() < -10


def test_the_shelf_is_its_logistic_in_log_frequency():
    """``b / (1 + 2^(4 log2(nu / nu_b)))``: the full gain an octave and more below the corner, half at it,
    nothing three octaves above."""
    corner = 0.05
    prior = au.PathPrior(bumps=0, tilt_db_per_oct=0.0, shelf_db=20.0, shelf_corner=(corner, corner))
    db = 20 * torch.log10(au.path_gain(300, 1025, _g(3), prior)[:, 0])
    shape = lambda k: 1 / (1 + 2.0 ** (4 * math.log2(k / 1024 / corner)))  # bin k is k/1024 of Nyquist
    b = db[:, 3] / shape(3)
    for k in (3, 51, 410):
        assert torch.allclose(db[:, k], b * shape(k), atol=1e-9)
    assert b.abs().max() <= 20 and b.max() > 15 and b.min() < -15 and db[:, 410].abs().max() < 0.01


def test_noise_at_the_drawn_snr():
    x = torch.randn(64, 1, 8192, generator=_g(3), dtype=torch.float64)
    y = au.add_noise(x, _g(5), snr_db=(20.0, 20.0))
    snr = 10 * torch.log10(x.pow(2).mean(-1) / (y - x).pow(2).mean(-1))
    assert torch.allclose(snr, torch.full_like(snr, 20.0), atol=0.3)
    spread = 10 * torch.log10(x.pow(2).mean(-1) / (au.add_noise(x, _g(6)) - x).pow(2).mean(-1))
    assert spread.min() > 9.5 and spread.max() < 40.5 and spread.max() - spread.min() > 15


def test_polarity_flips_signs_only():
    x = torch.randn(400, 2, 16, generator=_g(7))
    y = au.flip_polarity(x, _g(8))
    sign = (y / x)[:, :, 0]
    assert torch.equal(y.abs(), x.abs()) and torch.equal(sign[:, 0], sign[:, 1])
    assert 150 < int((sign[:, 0] < 0).sum()) < 250


def test_augment_is_pure_reproducible_and_standardised():
    x = torch.randn(8, 2, 2048, generator=_g(9)) * 5 + 1
    before = x.clone()
    a = au.augment(x, ["polarity", "path", "noise"], _g(10))
    b = au.augment(x, ["path", "noise", "polarity"], _g(10))  # applied in AUGMENTS order whatever the order given
    assert torch.equal(x, before) and torch.equal(a, b) and a.dtype == x.dtype
    assert torch.allclose(a.mean(-1), torch.zeros(8, 2), atol=1e-5)
    assert torch.allclose(a.std(-1), torch.ones(8, 2), atol=1e-5)
    assert not torch.equal(a, au.augment(x, ["path", "noise", "polarity"], _g(11)))
    assert torch.equal(au.augment(x, [], _g(0)), x)
    with pytest.raises(ValueError, match="augment: unknown 'eq'"):
        au.augment(x, ["eq"], _g(0))


def test_train_refuses_augment_where_it_does_not_apply(tmp_path):
    with pytest.raises(ValueError, match="augment: raw windows only"):
        tr.train(tmp_path / "r", data="unused", input="envelope", augment=["path"], progress=False)
    with pytest.raises(ValueError, match="augment: raw windows only"):
        tr.train(tmp_path / "r", data="unused", model="mlp", augment=["noise"], progress=False)
    with pytest.raises(ValueError, match="augment: unknown"):
        tr.train(tmp_path / "r", data="unused", augment=["tilt"], progress=False)
    with pytest.raises(ValueError, match="augment: 'none' stands alone"):
        tr.train(tmp_path / "r", data="unused", augment=["none", "path"], progress=False)


@pytest.mark.parametrize("options, expected", [
    ({}, ["path", "noise", "polarity"]),  # the default on raw windows with a signal model
    ({"augment": ["none"]}, []),
    ({"augment": ["polarity", "path"]}, ["path", "polarity"]),
    ({"input": "envelope"}, []),  # where it does not apply the default is none
    ({"model": "mlp"}, []),
])
def test_the_default_augments_raw_windows_only(tmp_path, options, expected):
    cfg, _ = tr._config(tmp_path / "r", False, {"data": "unused", **options})
    assert cfg["augment"] == expected


def test_a_run_stores_its_path_prior_and_augment_draws_from_it(tmp_path):
    """The prior is part of the run (a resumed run draws as it was trained); a flat prior leaves a window
    as it was, apart from the standardisation."""
    cfg, _ = tr._config(tmp_path / "r", False, {"data": "unused"})
    assert cfg["path_prior"] == dataclasses.asdict(au.PathPrior())
    cfg, _ = tr._config(tmp_path / "r", False, {"data": "unused", "path_prior": {"bumps": 2, "shelf_corner": [0.02, 0.05]}})
    assert au.PathPrior.from_dict(cfg["path_prior"]) == au.PathPrior(bumps=2, shelf_corner=(0.02, 0.05))
    x = torch.randn(4, 1, 1024, generator=torch.Generator().manual_seed(2))
    flat = au.PathPrior(bumps=0, tilt_db_per_oct=0.0, shelf_db=0.0)
    assert torch.allclose(au.augment(x, ["path"], torch.Generator().manual_seed(0), prior=flat), au.standardise(x), atol=1e-6)
    assert not torch.allclose(au.augment(x, ["path"], torch.Generator().manual_seed(0)), au.standardise(x), atol=1e-2)

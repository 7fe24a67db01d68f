"""Input representations against closed forms (envelope line at the modulation frequency, order line at
its order whatever the speed, log-spectrogram bins and gain invariance); training and evaluating on
them; domain adaptation (target labels never read, AdaBN's statistics, the CORAL loss); fault-size
regression; balanced accuracy; option errors."""
import doctest

import numpy as np
import pytest
import torch

import training.inputs
from training import evaluate as ev
from training import train as tr
from training.adapt import adabn, coral_loss, dann_lambda, grad_reverse
from training.data import StreamingDataset, WindowDataset, order_resample
from training.inputs import envelope_input, input_shape, kurtogram_band, log_spectrogram, model_input, order_spectrum
from training.metrics import classification_metrics
from training.models import SpecCNN, create_model, load_classifier
from training.regression import regression_metrics, targets

from figures import drawn, saved_figures
from test_training import tone, write_synthetic
from test_training_data import _pulses

FS = 20_000.0
pytestmark = pytest.mark.usefixtures("one_torch_thread")


def test_examples_run():
    result = doctest.testmod(training.inputs, optionflags=doctest.ELLIPSIS, report=False)
    assert result.attempted >= 4 and result.failed == 0


def impacts(n=4096, period=128, f_res=6000.0, noise=0.3, seed=0):
    """Impacts every ``period`` samples ringing a resonance at ``f_res``, in Gaussian noise."""
    rng = np.random.default_rng(seed)
    k = np.arange(120)
    ring = np.exp(-k / 12) * np.sin(2 * np.pi * f_res * k / FS)
    return np.convolve((np.arange(n) % period == 0).astype(float), ring)[:n] + rng.normal(0, noise, n)


def test_envelope_line_at_the_modulation_frequency():
    n, t = 4096, np.arange(4096) / FS
    for m, fc in [(0.5, 3000.0), (0.2, 7000.0)]:
        x = (1 + m * np.cos(2 * np.pi * FS / 128 * t)) * np.sin(2 * np.pi * fc * t)  # modulation on bin 32
        a = envelope_input(x, FS, (fc - 1000, fc + 1000))
        assert a.shape == (n // 2,) and a.dtype == np.float32
        assert np.argmax(a) + 1 == 32 and a[31] == pytest.approx(2 * m, rel=0.01)  # SES: 2m at f_m (filter edges: 0.3 %)
    # impacts at FS/128 ringing 6 kHz: the kurtogram finds the resonance, the spectrum the repetition rate
    x = impacts()
    lo, hi = kurtogram_band(x, FS)
    assert lo < 6000 < hi and hi - lo <= FS / 4
    a = envelope_input(x, FS)
    assert np.argmax(a) + 1 == 32 and a[31] > 5 * np.median(a)
    assert kurtogram_band(np.random.default_rng(1).normal(size=4096), FS) != (lo, hi)
    with pytest.raises(ValueError, match="at least 256"):
        kurtogram_band(x[:200], FS)


@pytest.mark.parametrize("profile", ["constant", "rising", "falling"])
def test_order_line_whatever_the_speed(profile):
    fs, n = 8000.0, 24000
    t = np.arange(n) / fs
    rev = {"constant": 12 * t, "rising": 10 * t + 5 * t**2, "falling": 30 * t - 4 * t**2}[profile] + 0.3
    accel = 0.8 * np.sin(2 * np.pi * 3 * rev)  # order 3 of the tacho shaft, its phase following the tacho
    (y,) = order_resample([accel], _pulses(rev), 64)
    for start in range(0, len(y) - 256, 256):  # windows of 4 revolutions
        a = order_spectrum(y[start:start + 256])
        assert np.argmax(a) + 1 == 12  # bin k is order k * 64 / 256: order 3
        assert a[11] == pytest.approx(0.8, rel=0.02)
    # in the time domain the line moves with the speed
    raw = [np.argmax(np.abs(np.fft.rfft(accel[s:s + 2048]))) for s in (0, n - 2048)]
    assert profile == "constant" or raw[0] != raw[1]


def test_log_spectrogram_bins_and_gain_invariance():
    x = np.sin(2 * np.pi * 20 * np.arange(2048) / 128) + 0.01 * np.random.default_rng(0).normal(size=2048)
    s = log_spectrogram(x, 128)
    assert s.shape == input_shape("logspec", 2048, 128) == (65, 31)
    assert (np.argmax(s, axis=0) == 20).all()  # 20 cycles per frame of 128 samples: bin 20 in every frame
    np.testing.assert_allclose(log_spectrogram(10 * x), s + 2, atol=1e-4)  # a gain is an offset of 2 log10(a)
    z = model_input(np.stack([x, 3 * x]).astype(np.float32), "logspec", FS)
    assert z.shape == (2, 65, 31)
    with pytest.raises(ValueError, match="nperseg"):
        log_spectrogram(x, 127)


def test_window_dataset_inputs(tmp_path):
    names = ["a", "b"]
    out = write_synthetic(tmp_path / "ds", {"train": [0, 1, 0]}, 24e3, names, tone(24e3))
    raw = WindowDataset(out, "train", window=2048, normalize=None)
    env = WindowDataset(out, "train", window=2048, input="envelope", band=(300, 3000))
    spec = WindowDataset(out, "train", window=2048, input="logspec", nperseg=256)
    assert len(env) == len(raw) == len(spec) == 12
    x = raw[5][0][0].numpy()
    e = envelope_input(x, 24e3, (300, 3000))
    np.testing.assert_allclose(env[5][0][0].numpy(), (e - e.mean()) / e.std(), rtol=1e-4, atol=1e-5)
    assert spec[5][0].shape == (1, 129, 15) and abs(float(spec[5][0].mean())) < 1e-5
    streamed = list(StreamingDataset(out, "train", window=2048, input="envelope", band=(300, 3000)))
    assert len(streamed) == len(env) and torch.equal(streamed[0][0], env[0][0])
    with pytest.raises(ValueError, match="order_domain"):
        WindowDataset(out, "train", input="order")
    with pytest.raises(ValueError, match="input"):
        WindowDataset(out, "train", input="wavelet")


# ------------------------------------------------------------------------------------------- training on them


LAYOUT = {"train": [0, 1, 2] * 8, "validation": [0, 1, 2] * 2, "test": [0, 1, 2] * 2}
NAMES = ["low", "mid", "high"]
QUICK = {"epochs": 4, "batch_size": 32, "patience": 100, "progress": False}


@pytest.fixture(scope="module")
def tones(tmp_path_factory):
    return write_synthetic(tmp_path_factory.mktemp("tones") / "ds", LAYOUT, 24e3, NAMES, tone(24e3))


@pytest.mark.parametrize("options, model", [({"input": "envelope", "band": [100, 11000]}, "WDCNN"),
                                            ({"input": "logspec"}, "SpecCNN")])
def test_train_and_evaluate_on_an_input(tones, tmp_path, options, model):
    m = tr.train(tmp_path / "run", data=str(tones), **QUICK, **options)
    assert m["input"] == options["input"] and m["balanced_accuracy"] is not None
    net, ckpt = load_classifier(tmp_path / "run" / "model.pt")
    assert type(net).__name__ == model and ckpt["preprocessing"]["input"] == options["input"]
    e = ev.evaluate(tmp_path / "run" / "model.pt", tones, split="test", progress=False)
    assert e["input"] == options["input"]
    for key in ("accuracy", "balanced_accuracy", "confusion_matrix"):
        assert e[key] == m[key], key


def test_speccnn_shapes():
    net = create_model("speccnn", in_channels=2, n_classes=4, input_shape=[65, 31]).eval()
    assert isinstance(net, SpecCNN) and net(torch.zeros(3, 2, 65, 31)).shape == (3, 4)
    assert net.embed(torch.zeros(3, 2, 65, 31)).shape == (3, 64)
    with pytest.raises(ValueError, match="too small"):
        create_model("speccnn", in_channels=1, n_classes=2, input_shape=[65, 8])


def shifted_tone(fs, gain, classes, n=8192):
    """The tones of ``classes`` (recording ``i`` is of class ``classes[i]``, whatever label it is stored
    with), louder and with more noise: a target domain."""
    base = tone(fs, n)

    def signal(i, label):
        return (gain * base(i + 1000, classes[i]) + np.random.default_rng(i).normal(0, 0.5, n)).astype(np.float32)
    return signal


@pytest.mark.parametrize("method", ["adabn", "coral", "dann"])
def test_target_labels_are_never_read(tones, tmp_path, method):
    """The same target recordings under two different labellings (and label names) give identical weights."""
    sig = shifted_tone(24e3, 3.0, [0, 1, 2, 0, 1, 2])
    a = write_synthetic(tmp_path / "ta", {"test": [0, 1, 2, 0, 1, 2]}, 24e3, NAMES, sig)
    b = write_synthetic(tmp_path / "tb", {"test": [2, 0, 1, 1, 1, 0]}, 24e3, ["x", "y", "z"], sig)
    runs = {}
    for name, target in (("a", a), ("b", b)):
        m = tr.train(tmp_path / name, data=str(tones), target=str(target), adapt=method, normalize="none",
                     seed=2, **QUICK)
        assert m["adaptation"]["method"] == method and m["adaptation"]["target_windows"] == 6 * 4
        runs[name] = torch.load(tmp_path / name / "model.pt", weights_only=True)
    assert runs["a"]["state_dict"].keys() == runs["b"]["state_dict"].keys()
    assert all(torch.equal(runs["a"]["state_dict"][k], runs["b"]["state_dict"][k]) for k in runs["a"]["state_dict"])
    source = tr.train(tmp_path / "source", data=str(tones), normalize="none", seed=2, **QUICK)
    plain = torch.load(tmp_path / "source" / "model.pt", weights_only=True)["state_dict"]
    mean = "features.1.running_mean"
    if method == "adabn":  # the same training; only the batch-norm statistics move to the target's
        assert all(torch.equal(plain[k], runs["a"]["source_state_dict"][k]) for k in plain)
        assert not torch.equal(plain[mean], runs["a"]["state_dict"][mean])
        assert torch.equal(plain["features.0.weight"], runs["a"]["state_dict"]["features.0.weight"])
        assert runs["a"]["adaptation"]["method"] == "adabn"
    else:
        assert not torch.equal(plain["features.0.weight"], runs["a"]["state_dict"]["features.0.weight"])
    assert source["accuracy"] is not None


def test_adabn_statistics_are_the_targets(tmp_path):
    """After AdaBN the first batch norm holds the mean and variance of the first convolution's outputs
    over the target windows (one batch: exactly)."""
    target = write_synthetic(tmp_path / "t", {"test": [0, 1, 2] * 3}, 24e3, NAMES, shifted_tone(24e3, 5.0, [0, 1, 2] * 3))
    items = WindowDataset(target, "test", window=2048, normalize=None, labelled=False)
    assert (items.labels == -1).all() and "label" not in items.recordings and "label_name" not in items.recordings
    torch.manual_seed(0)
    net = create_model("wdcnn", in_channels=1, n_classes=3, input_length=2048)
    assert adabn(net, items, "cpu") == len(items) == 36 and not net.training
    x = torch.stack([items[i][0] for i in range(len(items))])
    with torch.no_grad():
        h = net.features[0](x).transpose(0, 1).reshape(16, -1)
    bn = net.features[1]
    torch.testing.assert_close(bn.running_mean, h.mean(dim=1), rtol=1e-4, atol=1e-5)
    torch.testing.assert_close(bn.running_var, h.var(dim=1), rtol=1e-3, atol=1e-5)
    assert bn.momentum == 0.1


def test_gradient_reversal_and_its_ramp():
    x = torch.tensor([1.0, -2.0], requires_grad=True)
    y = grad_reverse(x, 0.25)
    (3 * y).sum().backward()
    assert torch.equal(y, x.detach()) and x.grad.tolist() == [-0.75, -0.75]
    assert dann_lambda(0.0) == 0.0 and dann_lambda(1.0) == pytest.approx(1.0, abs=1e-4)
    assert dann_lambda(0.5) == pytest.approx(2 / (1 + np.exp(-5)) - 1)


def test_dann_resume_equals_uninterrupted(tones, tmp_path, monkeypatch):
    """The target batches are seeded per epoch and the discriminator is in last.pt: a run interrupted in
    its third epoch and resumed is the run that was not interrupted (the reversal ramp follows the
    planned epochs, so the run is cut rather than extended)."""
    target = write_synthetic(tmp_path / "t", {"test": [0, 1, 2] * 2}, 24e3, NAMES, shifted_tone(24e3, 3.0, [0, 1, 2] * 2))
    opts = dict(data=str(tones), target=str(target), adapt="dann", batch_size=32, patience=100, progress=False)
    tr.train(tmp_path / "whole", epochs=3, **opts)
    calls, predict = [], tr.predict

    def interrupted(*args, **kwargs):
        calls.append(1)
        if len(calls) == 3:
            raise KeyboardInterrupt
        return predict(*args, **kwargs)

    monkeypatch.setattr(tr, "predict", interrupted)
    with pytest.raises(KeyboardInterrupt):
        tr.train(tmp_path / "cut", epochs=3, **opts)
    monkeypatch.setattr(tr, "predict", predict)
    assert len(torch.load(tmp_path / "cut" / "last.pt", weights_only=True)["history"]) == 2
    tr.train(tmp_path / "cut", resume=True, progress=False)
    a, b = (torch.load(tmp_path / d / "last.pt", weights_only=True) for d in ("whole", "cut"))
    for part in ("model", "discriminator"):
        assert all(torch.equal(a[part][k], b[part][k]) for k in a[part]), part


def test_coral_loss_closed_form():
    rng = np.random.default_rng(0)
    d = 4
    s = torch.tensor(rng.normal(size=(20000, d)), dtype=torch.float64)
    assert float(coral_loss(s, s + 3.0)) == pytest.approx(0.0, abs=1e-12)  # means do not count
    # covariances I and 4 I: ||3 I||_F^2 / (4 d^2) = 9 d / (4 d^2)
    assert float(coral_loss(s, 2 * s)) == pytest.approx(9 / (4 * d), rel=0.05)


# -------------------------------------------------------------------------------------------------- regression


SIZES = {0: 0.0, 1: 0.5, 2: 1.0, 3: 1.5, 4: 2.0}


def sized(i, label):
    """``label`` 0 is healthy; the others faulty of size ``SIZES[label]`` mm, except that every 7th
    faulty recording has an unknown size (0, as ``datagen import`` stores it)."""
    unknown = label and i % 7 == 3
    return {"fault_type": "healthy" if label == 0 else "bearing_outer_race",
            "fault_size_mm": 0.0 if unknown else SIZES[label]}


def amplitude(i, label):
    """A 2 kHz tone whose amplitude is proportional to 0.2 + the fault size."""
    rng = np.random.default_rng(i)
    t = np.arange(8192) / 24e3
    return ((0.2 + SIZES[label]) * np.sin(2 * np.pi * 2000 * t + rng.uniform(0, 6.3))
            + 0.02 * rng.normal(size=8192)).astype(np.float32)


def test_targets_healthy_and_unsized():
    import pandas as pd

    rec = pd.DataFrame({"fault_type": ["healthy", "healthy", "inner", "inner", "inner"],
                        "fault_size_mm": [0.0, np.nan, 0.7, 0.0, np.nan], "load_nm": [0.0, 1.0, 2.0, np.nan, 4.0]})
    np.testing.assert_array_equal(targets(rec, "fault_size_mm"), [0.0, 0.0, 0.7, np.nan, np.nan])
    np.testing.assert_array_equal(targets(rec, "load_nm"), [0.0, 1.0, 2.0, np.nan, 4.0])  # not a fault column
    m = regression_metrics([0, 0, 1, 2, 3], [0.1, -0.1, 1.2, 1.9, 3.0])
    assert m["mae"] == pytest.approx(0.1) and m["bias"] == pytest.approx(0.02) and m["spearman"] == pytest.approx(0.9747, abs=1e-4)  # tied zeros
    assert m["faulty"]["n"] == 3 and m["faulty"]["spearman"] == pytest.approx(1.0)
    with pytest.raises(ValueError, match="target_column"):
        targets(rec, "fault_width_mm")


def test_fault_size_regression(tmp_path):
    names = [f"c{k}" for k in SIZES]
    layout = {"train": list(SIZES) * 8, "validation": list(SIZES) * 2, "test": list(SIZES) * 3}
    out = write_synthetic(tmp_path / "ds", layout, 24e3, names, amplitude, features=sized)
    # no random path: its gain of up to +-20 dB hides the amplitude this synthetic set codes the size in
    m = tr.train(tmp_path / "run", data=str(out), task="regression", target_column="fault_size_mm", normalize="none",
                 epochs=25, batch_size=32, patience=100, lr=3e-3, augment=["noise", "polarity"], progress=False)
    assert m["task"] == "regression" and m["target_column"] == "fault_size_mm"
    test_ids = [f"syn-{i:04d}" for i in range(50, 65)]
    unsized = [s for s, i in zip(test_ids, range(50, 65)) if i % 5 and i % 7 == 3]
    assert m["unsized_recordings"] == unsized and m["recording"]["n"] == 15 - len(unsized)
    assert m["recording"]["mae"] < 0.25 and m["recording"]["faulty"]["spearman"] > 0.8, m["recording"]
    assert (tmp_path / "run" / "regression.png").exists() and not (tmp_path / "run" / "confusion.png").exists()
    with saved_figures() as figures:
        e = ev.evaluate(tmp_path / "run" / "model.pt", out, tmp_path / "eval", split="test", progress=False)
    assert e["mae"] == pytest.approx(m["mae"]) and e["recording"]["spearman"] == pytest.approx(m["recording"]["spearman"])
    assert "MAE" in ev.summary(e) and "unknown fault_size_mm" in ev.summary(e)
    lines = (tmp_path / "eval" / "predictions.csv").read_text().splitlines()
    assert lines[0] == "sample_id,split,true,predicted,windows" and len(lines) == 16
    # the figure: a point per sized recording at (true, predicted) as predictions.csv has them, the identity line
    ax, = drawn(figures, tmp_path / "eval" / "regression.png").axes
    known = [line.split(",") for line in lines[1:] if line.split(",")[2]]
    points = np.array([(float(t), float(p)) for _, _, t, p, _ in known])
    assert len(points) == e["recording"]["n"] == 15 - len(unsized)
    np.testing.assert_allclose(ax.collections[0].get_offsets(), points, rtol=1e-5)
    identity, = ax.get_lines()
    assert list(identity.get_xdata()) == list(identity.get_ydata()) == pytest.approx([0, 1.05 * points.max()], rel=1e-5)
    assert ax.get_xlabel() == "true" and "MAE" in ax.get_title()


# ----------------------------------------------------------------------------------------- metrics and errors


def test_balanced_accuracy():
    m = classification_metrics(["a"] * 8 + ["b"] * 2, np.array([0] * 8 + [0, 1]), ["a", "b", "c"])
    assert m["accuracy"] == pytest.approx(0.9) and m["balanced_accuracy"] == pytest.approx((1.0 + 0.5) / 2)


@pytest.mark.parametrize("argv, message", [
    (["--adapt", "adabn"], "adapt: --target DATA and --adapt METHOD go together"),
    (["--input", "order"], "input: order needs --order-domain"),
    (["--input", "logspec", "--model", "wdcnn"], "use --model speccnn"),
    (["--input", "envelope", "--band", "3000", "100"], "band: two edges"),
    (["--input", "envelope", "--band", "100", "13000"], "band: 13000 is not below half"),
    (["--task", "regression"], "target_column: --task regression needs"),
    (["--target-column", "fault_size_mm"], "target_column"),
    (["--task", "regression", "--target-column", "nope"], "target_column: no numeric column 'nope'"),
    (["--task", "regression", "--target-column", "fault_type"], "target_column: 'fault_type' is not numeric"),
    (["--model", "mlp", "--input", "envelope"], "input: the mlp baseline"),
])
def test_option_errors(tones, tmp_path, capsys, argv, message):
    out = tmp_path / "run"
    assert tr.main(["--data", str(tones), "--out", str(out), "--epochs", "1", "--quiet", *argv]) == 2
    err = capsys.readouterr().err
    assert err.startswith("train: error: ") and err.count("\n") == 1 and message in err, err
    assert not out.exists()

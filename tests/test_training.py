"""Training and evaluation: a short end-to-end run on a tiny built dataset reaches well above chance;
evaluate reproduces train's test metrics; checkpoints reload; resume equals an uninterrupted run; a
recording in two splits is refused; the indicator baselines; resampling and unknown labels in evaluate."""
import dataclasses
import json

import numpy as np
import pyarrow as pa
import pytest
import torch
from figures import drawn, saved_figures

from datagen.dataset import storage
from datagen.dataset.runner import build
from training import evaluate as ev
from training import train as tr
from training.augment import FIRST_PATH_PRIOR
from training.data import FeatureDataset, WindowDataset, feature_columns
from training.metrics import classification_metrics
from training.models import WDCNN, ResNet1D, create_model, load_classifier

TINY = """\
schema_version: 1
name: tiny_train
seed: 5
machine: {preset: bearing_rig}
fidelity: lpm
signal: {duration_s: 0.25, fs_out: 48000}
samples_per_class: 10
classes:
  - {name: healthy, type: healthy}
  - {name: inner_race, type: bearing_inner_race, bearing: de, size_mm: 1.0, depth_mm: 0.3}
  - {name: outer_race, type: bearing_outer_race, bearing: de, size_mm: 1.0, depth_mm: 0.3, angle_deg: 0}
operating_conditions: {speed_hz: {uniform: [25, 30]}, load_nm: {uniform: [1, 5]}}
noise: {coloured: {level: {log_uniform: [0.005, 0.05]}}}
splits: {fractions: {train: 0.6, val: 0.2, test: 0.2}}
"""
FAST = {"epochs": 6, "batch_size": 32, "patience": 100, "seed": 3}


pytestmark = pytest.mark.usefixtures("one_torch_thread")


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    """3 classes x 10 recordings of 0.25 s of the bearing rig (a few seconds to build)."""
    root = tmp_path_factory.mktemp("tiny")
    (root / "tiny.yaml").write_text(TINY)
    build(str(root / "tiny.yaml"), str(root / "ds"), jobs=2, progress=False)
    return root / "ds"


@pytest.fixture(scope="module")
def figures():
    """The figures saved while this module's training and evaluation run (tests/figures.py)."""
    with saved_figures() as saved:
        yield saved


@pytest.fixture(scope="module")
def trained(tiny, tmp_path_factory, figures):
    out = tmp_path_factory.mktemp("run") / "wdcnn"
    return out, tr.train(out, data=str(tiny), model="wdcnn", progress=False, **FAST)


def check_confusion(fig, m, title):
    """The confusion figure of metrics ``m``: row-normalised cells, the counts written in them, the
    class names on both axes, the scores in the title."""
    ax, = fig.axes
    counts = np.array(m["confusion_matrix"], dtype=float)
    np.testing.assert_allclose(ax.images[0].get_array(), counts / counts.sum(axis=1, keepdims=True))
    written = {(round(t.get_position()[1]), round(t.get_position()[0])): int(t.get_text()) for t in ax.texts}
    assert written == {(i, j): int(c) for (i, j), c in np.ndenumerate(counts) if c}
    assert [t.get_text() for t in ax.get_xticklabels()] == [t.get_text() for t in ax.get_yticklabels()] == m["label_names"]
    assert ax.get_title() == f"{title}\naccuracy {m['accuracy']:.3f}, balanced {m['balanced_accuracy']:.3f}, " \
                             f"macro-F1 {m['macro_f1']:.3f}, n = {m['n']}"


def test_end_to_end_well_above_chance(trained, tiny, figures):
    out, m = trained
    assert {"model.pt", "last.pt", "metrics.json", "confusion.png", "curves.png"} <= {p.name for p in out.iterdir()}
    assert m["split"] == "test" and m["label_names"] == ["healthy", "inner_race", "outer_race"]
    assert m["accuracy"] > 0.7 and m["macro_f1"] > 0.7, m["confusion_matrix"]  # chance: 1/3
    assert set(m["per_class_recall"]) == set(m["label_names"]) and np.sum(m["confusion_matrix"]) == m["n"]
    assert m["recording"]["n"] == m["conditions"]["test"]["recordings"] == 6
    assert len(m["history"]) == m["epochs_run"] == 6 and 1 <= m["best_epoch"] <= 6
    best = max(m["history"], key=lambda h: (h["val_macro_f1"], -h["val_loss"]))
    assert best["epoch"] == m["best_epoch"]
    assert m["swa"] == {"from_epoch": 5, "epochs": 2}  # by default the mean of the weights of epochs 5 and 6 is kept
    kept = torch.load(out / "model.pt", weights_only=True)
    assert kept["swa"] == m["swa"] and kept["val_metrics"]["macro_f1"] == pytest.approx(m["validation"]["macro_f1"])
    assert json.loads((out / "metrics.json").read_text())["confusion_matrix"] == m["confusion_matrix"]
    check_confusion(drawn(figures, out / "confusion.png"), m, f"wdcnn, test split of {tiny.name}")
    loss, scores = drawn(figures, out / "curves.png").axes
    epochs = [h["epoch"] for h in m["history"]]
    curves = {line.get_label(): line for ax in (loss, scores) for line in ax.get_lines()}
    assert set(curves) == {"train", "validation", "validation accuracy", "validation balanced accuracy",
                           "validation macro f1", f"selected (epoch {m['best_epoch']})"}
    for label, key in (("train", "train_loss"), ("validation", "val_loss"), ("validation accuracy", "val_accuracy"),
                       ("validation macro f1", "val_macro_f1")):
        np.testing.assert_array_equal(curves[label].get_xdata(), epochs)
        np.testing.assert_allclose(curves[label].get_ydata(), [h[key] for h in m["history"]], rtol=1e-12)
    assert list(curves[f"selected (epoch {m['best_epoch']})"].get_xdata()) == [m["best_epoch"]] * 2


def test_evaluate_reproduces_train_test_metrics(trained, tiny, tmp_path, figures):
    out, m = trained
    e = ev.evaluate(out / "model.pt", tiny, tmp_path / "eval", split="test", progress=False)
    for key in ("accuracy", "macro_f1", "per_class_recall", "confusion_matrix", "label_names", "n"):
        assert e[key] == m[key], key
    assert e["recording"]["confusion_matrix"] == m["recording"]["confusion_matrix"]
    assert not e["resampled"] and e["unknown_labels"] == {} and e["splits"] == ["test"]
    assert {"metrics.json", "confusion.png", "predictions.csv"} <= {p.name for p in (tmp_path / "eval").iterdir()}
    assert len((tmp_path / "eval" / "predictions.csv").read_text().splitlines()) == 1 + 6
    check_confusion(drawn(figures, tmp_path / "eval" / "confusion.png"), e, f"wdcnn on {tiny.name} [test]")


def test_checkpoint_reloads(trained, tiny):
    out, m = trained
    model, ckpt = load_classifier(out / "model.pt")
    assert isinstance(model, WDCNN) and not model.training
    assert ckpt["label_names"] == m["label_names"] and ckpt["fs_hz"] == 48000 and ckpt["best_epoch"] == m["best_epoch"]
    assert ckpt["preprocessing"] == {"window": 2048, "hop": 2048, "columns": ["accel"], "normalize": "per_window",
                                          "order_domain": None, "features": None, "input": "raw", "band": None,
                                          "nperseg": 128}
    items = WindowDataset(tiny, "test", window=2048)
    pred = ev.predict(model, items, "cpu").argmax(axis=1)
    names = np.array(m["label_names"], dtype=object)
    assert classification_metrics(names[items.labels], pred, m["label_names"])["confusion_matrix"] == m["confusion_matrix"]


def test_checkpoints_from_before_the_input_options_still_work(trained, tiny, tmp_path):
    """A model.pt without the input, band, nperseg and task keys (written before they existed) evaluates
    as the raw-window classifier it is, and a last.pt without the new config keys resumes."""
    out, m = trained
    ckpt = torch.load(out / "model.pt", weights_only=True)
    for key in ("input", "band", "nperseg"):
        del ckpt["preprocessing"][key]
    del ckpt["task"]
    torch.save(ckpt, tmp_path / "old.pt")
    e = ev.evaluate(tmp_path / "old.pt", tiny, split="test", progress=False)
    assert e["confusion_matrix"] == m["confusion_matrix"] and e["input"] == "raw"
    run = tmp_path / "run"
    tr.train(run, data=str(tiny), model="wdcnn", epochs=1, batch_size=32, progress=False)
    last = torch.load(run / "last.pt", weights_only=True)
    for key in ("input", "band", "nperseg", "target", "adapt", "adapt_weight", "task", "target_column", "augment",
                "path_prior"):
        del last["config"][key]
    torch.save(last, run / "last.pt")
    resumed = tr.train(run, resume=True, epochs=2, progress=False)
    assert resumed["epochs_run"] == 2 and resumed["config"]["augment"] == []  # as runs were before the option
    assert resumed["config"]["path_prior"] == dataclasses.asdict(FIRST_PATH_PRIOR)


def test_resume_equals_uninterrupted(tiny, tmp_path):
    """With augmentation, whose draws are seeded per epoch as the shuffling is."""
    opts = dict(data=str(tiny), model="wdcnn", batch_size=32, patience=100, seed=1, progress=False,
                augment=["path", "noise", "polarity"])  # the nuisance draws are seeded per epoch too
    whole = tr.train(tmp_path / "whole", epochs=4, **opts)
    tr.train(tmp_path / "cut", epochs=2, **opts)
    with pytest.raises(ValueError, match="holds a run already"):
        tr.train(tmp_path / "cut", epochs=4, **opts)
    with pytest.raises(ValueError, match="lr"):
        tr.train(tmp_path / "cut", resume=True, epochs=4, lr=0.5, progress=False)
    resumed = tr.train(tmp_path / "cut", resume=True, epochs=4, progress=False)
    strip = [{k: v for k, v in h.items() if k != "seconds"} for h in resumed["history"]]
    assert strip == [{k: v for k, v in h.items() if k != "seconds"} for h in whole["history"]]
    assert resumed["confusion_matrix"] == whole["confusion_matrix"]
    a, b = (torch.load(tmp_path / d / "model.pt", weights_only=True)["state_dict"] for d in ("whole", "cut"))
    assert all(torch.equal(a[k], b[k]) for k in a)
    with pytest.raises(FileNotFoundError, match="no run to resume"):
        tr.train(tmp_path / "none", resume=True, progress=False)


def test_swa_keeps_the_mean_of_the_epochs_weights(tiny, tmp_path):
    """The weights kept with ``swa=2`` over 4 epochs are the mean of the weights at the end of epochs 2, 3
    and 4 (each read from a run stopped there, which equals the uninterrupted one); its batch norm is
    re-estimated on the training batches; a resumed run keeps the same mean."""
    opts = dict(data=str(tiny), model="wdcnn", batch_size=32, patience=100, seed=1, progress=False,
                augment=["path", "noise", "polarity"])
    states = []
    for epochs in (2, 3, 4):
        tr.train(tmp_path / "steps", resume=epochs > 2, epochs=epochs, **(opts if epochs == 2 else {"progress": False}))
        states.append(torch.load(tmp_path / "steps" / "last.pt", weights_only=True)["model"])
    m = tr.train(tmp_path / "swa", epochs=4, swa=2, **opts)
    assert m["swa"] == {"from_epoch": 2, "epochs": 3} and m["selection"].startswith("weights averaged over epochs 2-4")
    kept = torch.load(tmp_path / "swa" / "model.pt", weights_only=True)["state_dict"]
    weights = [k for k, v in kept.items() if v.is_floating_point() and "running" not in k]
    for k in weights:
        torch.testing.assert_close(kept[k], sum(s[k].double() for s in states).float() / 3, rtol=1e-6, atol=1e-7)
    # batch norm: the first layer's mean is the mean of its input's batch means over the training batches
    model = create_model("wdcnn", **torch.load(tmp_path / "swa" / "model.pt", weights_only=True)["model_args"])
    model.load_state_dict(kept)
    cfg = {**tr.DEFAULTS, **opts, "swa": 2, "hop": 1024, "augment": ["path", "noise", "polarity"]}
    ckpt = torch.load(tmp_path / "swa" / "model.pt", weights_only=True)
    items = tr.dataset_for("wdcnn", ckpt["preprocessing"], ckpt["fs_hz"], tr.storage.open_dataset(str(tiny)), "train",
                           hop=1024)
    conv = model.features[0]
    means = [conv(x).mean(dim=(0, 2)) for x in tr._training_inputs(items, None, cfg, tr.PathPrior())]
    torch.testing.assert_close(kept["features.1.running_mean"], torch.stack(means).mean(0).detach(), rtol=1e-4, atol=1e-5)
    assert not torch.allclose(kept["features.1.running_mean"], sum(s["features.1.running_mean"] for s in states) / 3)
    # a last window alone (33 windows in batches of 32) is left out: batch norm cannot take its statistics
    odd = torch.utils.data.Subset(items, range(33))
    assert [len(x) for x in tr._training_inputs(odd, None, cfg, tr.PathPrior())] == [32]
    tr.batch_norm_statistics(model, tr._training_inputs(odd, None, cfg, tr.PathPrior()), "cpu")
    tr.train(tmp_path / "cut", epochs=3, swa=2, **opts)
    tr.train(tmp_path / "cut", resume=True, epochs=4, progress=False)
    cut = torch.load(tmp_path / "cut" / "model.pt", weights_only=True)["state_dict"]
    assert all(torch.equal(cut[k], kept[k]) for k in kept)
    late = tr.train(tmp_path / "late", epochs=1, swa=2, **opts)  # ended before epoch 2: the best epoch's weights
    assert late["swa"] is None and late["selection"].startswith("best validation macro-F1")
    with pytest.raises(ValueError, match="swa: the first epoch averaged, or 0 for none; not -1"):
        tr.train(tmp_path / "negative", epochs=4, swa=-1, **opts)


# ------------------------------------------------------------------------------------------------ synthetic data


def _row(i, split, label, names, x, fs, extra=None):
    return {"sample_id": f"syn-{i:04d}", "index": i, "split": split, "label": label, "label_name": names[label],
            "fault_type": names[label], "fault_component": "none", "fault_extent": "none", "fault_size_mm": 0.0,
            "fault_depth_mm": 0.0, "fault_severity": 0.0, "speed_hz": 10.0 + i % 3, "load_nm": 5.0, "fs_hz": fs,
            "seed": 0, "params": {}, "accel": x, "tacho": (np.arange(len(x)) % 1000 < 30).astype(np.float32),
            **(extra or {})}


def write_synthetic(out, layout, fs, names, signal, extra_columns=None, features=None):
    """A dataset of ``layout`` {split: [label of each recording]}: ``signal(i, label)`` gives the accel,
    ``features(i, label)`` the extra columns."""
    n = len(signal(0, 0))
    schema = storage.row_schema(n, ["a"], extra_columns, label_names=names)
    i = 0
    for split, labels in layout.items():
        rows = []
        for label in labels:
            rows.append(_row(i, split, label, names, signal(i, label), fs, features(i, label) if features else None))
            i += 1
        storage.write_shard(f"{out}/{storage.shard_name(split, 0, 1)}", rows, schema)
    storage.write_metadata(out, {"name": "syn"}, names, schema)
    return out


TONES = (800.0, 2000.0, 4500.0, 7000.0)  # Hz: the class of a recording


def tone(fs, n=8192):
    def signal(i, label):
        rng = np.random.default_rng(i)
        t = np.arange(n) / fs
        return (np.sin(2 * np.pi * TONES[label] * t + rng.uniform(0, 6.3)) + 0.3 * rng.normal(size=n)).astype(np.float32)
    return signal


def test_guard_refuses_a_recording_in_two_splits(tmp_path):
    names = ["a", "b"]
    out = write_synthetic(tmp_path / "ok", {"train": [0, 1, 0, 1], "validation": [0, 1], "test": [0, 1]}, 24e3, names, tone(24e3))
    tr.check_splits(storage.open_dataset(out))
    leak = tmp_path / "leak"
    schema = storage.row_schema(8192, ["a"], label_names=names)
    sig = tone(24e3)
    for split, ids in {"train": [0, 1, 2], "validation": [3], "test": [4, 1]}.items():  # syn-0001 in train and test
        rows = [_row(i, split, i % 2, names, sig(i, i % 2), 24e3) for i in ids]
        storage.write_shard(f"{leak}/{storage.shard_name(split, 0, 1)}", rows, schema)
    storage.write_metadata(leak, {"name": "leak"}, names, schema)
    with pytest.raises(tr.LeakageError, match=r"1 recording\(s\).*syn-0001 in test, train"):
        tr.train(tmp_path / "run", data=str(leak), epochs=1, progress=False)
    assert not (tmp_path / "run").exists()
    assert tr.main(["--data", str(leak), "--out", str(tmp_path / "run"), "--epochs", "1", "--quiet"]) == 2


def test_indicator_baselines(tmp_path, capsys):
    names = ["healthy", "inner", "outer"]
    extra = {"ind_rms": pa.float64(), "ind_kurtosis": pa.float64(), "n_peaks": pa.int64()}
    centre = np.array([[1.0, 3.0], [1.5, 6.0], [2.5, 4.0]])

    def features(i, label):
        rng = np.random.default_rng(100 + i)
        a, b = centre[label] + rng.normal(0, 0.15, 2)
        return {"ind_rms": a, "ind_kurtosis": b, "n_peaks": int(rng.integers(0, 5))}

    layout = {"train": [0, 1, 2] * 10, "validation": [0, 1, 2] * 3, "test": [0, 1, 2] * 4}
    out = write_synthetic(tmp_path / "ds", layout, 24e3, names, lambda i, label: np.zeros(64, np.float32), extra, features)
    schema = storage.open_dataset(out).schema
    assert feature_columns(schema) == ["ind_rms", "ind_kurtosis", "n_peaks"]
    assert feature_columns(schema, "ind_*") == ["ind_rms", "ind_kurtosis"]
    items = FeatureDataset(out, "test", ["ind_rms", "ind_kurtosis"])
    assert len(items) == 12 and items[0][0].shape == (2,) and items[0][0].dtype == torch.float32
    for model in ("logreg", "mlp"):
        m = tr.train(tmp_path / model, data=str(out), model=model, features="ind_*", epochs=60, batch_size=16,
                     lr=0.05, patience=100, progress=False)
        assert m["accuracy"] >= 0.9 and m["recording"]["accuracy"] == m["accuracy"], (model, m["confusion_matrix"])
        net, ckpt = load_classifier(tmp_path / model / "model.pt")
        assert ckpt["preprocessing"]["features"] == ["ind_rms", "ind_kurtosis"]
        assert net.mean.numpy() == pytest.approx(FeatureDataset(out, "train").features[:, :2].mean(axis=0), rel=1e-5)
    assert len([p for p in net.net if isinstance(p, torch.nn.Linear)]) == 2  # mlp: one hidden layer
    assert ev.main(["--checkpoint", str(tmp_path / "mlp" / "model.pt"), "--data", str(out), "--quiet"]) == 0
    assert "recordings (12): accuracy" in capsys.readouterr().out
    no_ind = write_synthetic(tmp_path / "plain", layout, 24e3, names, lambda i, label: np.zeros(64, np.float32))
    with pytest.raises(ValueError, match="no numeric indicator columns"):
        tr.train(tmp_path / "x", data=str(no_ind), model="logreg", epochs=1, progress=False)


def test_evaluate_resamples_and_reports_unknown_labels(tmp_path):
    """Trained at 24 kHz on tones; evaluated on the same classes recorded at 48 kHz plus a class the model
    never saw: the rate is converted (the tones stay where they were learned) and the new class is counted."""
    names = ["low", "mid", "high"]
    layout = {"train": [0, 1, 2] * 8, "validation": [0, 1, 2] * 2, "test": [0, 1, 2] * 2}
    slow = write_synthetic(tmp_path / "slow", layout, 24e3, names, tone(24e3))
    m = tr.train(tmp_path / "run", data=str(slow), model="wdcnn", epochs=6, patience=100, batch_size=32, progress=False)
    assert m["accuracy"] > 0.9
    fast = write_synthetic(tmp_path / "fast", {"test": [0, 1, 2, 3] * 2}, 48e3, names + ["mystery"], tone(48e3, 16384))
    e = ev.evaluate(tmp_path / "run" / "model.pt", fast, tmp_path / "eval", progress=False)
    assert e["resampled"] and e["data_fs_hz"] == [48e3] and e["model_fs_hz"] == 24e3
    assert e["accuracy"] > 0.9 and e["n"] == 6 * 4  # 16384 samples at 48 kHz -> 8192 at 24 kHz: 4 windows
    assert e["unknown_labels"]["mystery"]["count"] == 2 * 4
    assert sum(e["unknown_labels"]["mystery"]["predicted"].values()) == 8
    assert "mystery" in ev.summary(e) and "mystery" not in e["label_names"]
    with pytest.raises(KeyError, match="no split"):
        ev.evaluate(tmp_path / "run" / "model.pt", fast, split="dev", progress=False)


def test_metrics_unknown_and_absent_classes():
    m = classification_metrics(["a", "a", "b", "zz", "zz"], np.array([0, 1, 1, 2, 0]), ["a", "b", "c"])
    assert m["n"] == 3 and m["accuracy"] == pytest.approx(2 / 3)
    assert m["confusion_matrix"] == [[1, 1, 0], [0, 1, 0], [0, 0, 0]]
    assert m["per_class_recall"] == {"a": 0.5, "b": 1.0, "c": None}
    assert m["macro_f1"] == pytest.approx((2 / 3 + 2 / 3) / 2)  # c has no true items: not averaged
    assert m["unknown_labels"] == {"zz": {"count": 2, "predicted": {"a": 1, "c": 1}}}


@pytest.mark.parametrize("name, cls", [("wdcnn", WDCNN), ("resnet1d", ResNet1D)])
def test_signal_models_shapes(name, cls):
    model = create_model(name, in_channels=2, n_classes=5, input_length=2048).eval()
    assert isinstance(model, cls) and model(torch.zeros(3, 2, 2048)).shape == (3, 5)
    with pytest.raises(ValueError, match="too short"):
        create_model(name, in_channels=1, n_classes=2, input_length=16)

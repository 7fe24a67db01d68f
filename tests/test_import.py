"""datagen import: .mat (MFPT layout), WAV, CSV, .npy/.npz round trips into the shard schema; listings;
recordings of different lengths; adding to a dataset without ever putting one recording in two
splits; the CLI's exit codes. Synthetic files only (no measured data in the tests)."""
import json

import numpy as np
import pyarrow as pa
import pytest
import scipy.io
import scipy.io.wavfile

from datagen import progress
from datagen.cli import main
from datagen.dataset import storage
from datagen.dataset.importers import Source, import_recordings, pick_signal, read_listing, read_variables
from training.data import WindowDataset, tacho_edges
from training.train import check_splits

FS = 48828.0


def signal(n, seed=0):
    return np.random.default_rng(seed).normal(size=n)


def mat_file(path, n=5000, seed=0):
    x = signal(n, seed)
    scipy.io.savemat(path, {"bearing": {"gs": x.reshape(-1, 1), "sr": FS, "rate": 25.0, "load": "100"}})
    return x


def test_mat_mfpt_layout(tmp_path):
    x = mat_file(tmp_path / "OuterRace_1.mat")
    variables, fs, fmt = read_variables(tmp_path / "OuterRace_1.mat")
    assert fmt == "mat" and fs is None and {"bearing.gs", "bearing.sr", "bearing.rate", "bearing.load"} <= set(variables)
    out = tmp_path / "ds"
    s = import_recordings([Source(str(tmp_path / "OuterRace_1.mat"), label="outer_race", key="bearing.gs",
                                  fs_key="bearing.sr", speed_hz=25, load_nm=0, scale=9.80665)], out)
    assert s["imported"] == 1 and s["splits"] == {"test": 1}
    ds = storage.open_dataset(out)
    assert ds.splits == ["test"] and ds.label_names == ["outer_race"] and ds.sensors == ["measured"]
    assert ds.schema.field("accel").type == pa.list_(pa.float32())
    row = ds.row("OuterRace_1")
    np.testing.assert_array_equal(row["accel"], (x * 9.80665).astype(np.float32))
    assert row["fs_hz"] == FS and row["speed_hz"] == 25 and row["label"] == 0 and row["fault_type"] == "unknown"
    params = json.loads(row["params"])
    assert params["source"]["key"] == "bearing.gs" and params["source"]["samples"] == 5000
    edges = tacho_edges(row["tacho"])  # synthesised once-per-revolution pulses at 25 Hz
    np.testing.assert_allclose(np.diff(edges), FS / 25, rtol=1e-6)
    assert storage.verify_checksums(out) == [] and (out / "README.md").read_text().startswith("---\n")
    info = json.loads((out / "dataset.json").read_text())
    assert info["manifest"]["source"] == "datagen import" and info["manifest"]["imports"][0]["sha256"] == params["source"]["sha256"]
    # the key is found alone (the only numeric array of more than one element); the rate is required
    again = import_recordings([Source(str(tmp_path / "OuterRace_1.mat"), label="o", fs_hz=FS, speed_hz=25,
                                      load_nm=0, sample_id="x")], tmp_path / "ds2")
    assert again["imported"] == 1
    with pytest.raises(ValueError, match="no sample rate"):
        import_recordings([Source(str(tmp_path / "OuterRace_1.mat"), label="o", speed_hz=25, load_nm=0)], tmp_path / "d3")
    with pytest.raises(ValueError, match="contradicts"):
        import_recordings([Source(str(tmp_path / "OuterRace_1.mat"), label="o", fs_hz=48000, fs_key="bearing.sr",
                                  speed_hz=25, load_nm=0)], tmp_path / "d3")
    assert not (tmp_path / "d3").exists()


def test_wav_csv_npy_npz(tmp_path):
    pcm = (signal(3000, 1) * 3000).astype(np.int16)
    scipy.io.wavfile.write(tmp_path / "a.wav", 25600, pcm)
    x = signal(4000, 2)
    np.savetxt(tmp_path / "b.csv", np.column_stack([np.arange(4000) / FS, x]), delimiter=",", header="time,accel",
               comments="")
    np.savetxt(tmp_path / "c.txt", x[:1000])  # one column, no header
    two = np.column_stack([x, -x])
    np.save(tmp_path / "d.npy", two)
    np.savez(tmp_path / "e.npz", vib=x[:2500], fs=np.array(FS))
    common = dict(label="healthy", speed_hz=20, load_nm=1, fs_hz=None)
    srcs = [Source(str(tmp_path / "a.wav"), **common), Source(str(tmp_path / "b.csv"), key="accel", **common | {"fs_hz": FS}),
            Source(str(tmp_path / "c.txt"), **common | {"fs_hz": FS}), Source(str(tmp_path / "d.npy"), channel=1, **common | {"fs_hz": FS}),
            Source(str(tmp_path / "e.npz"), key="vib", fs_key="fs", **common)]
    import_recordings(srcs, tmp_path / "ds")
    ds = storage.open_dataset(tmp_path / "ds")
    a, b, c, d, e = (ds.row(i) for i in "abcde")
    np.testing.assert_allclose(a["accel"], pcm / 32768.0, rtol=1e-6)
    assert a["fs_hz"] == 25600 and b["fs_hz"] == FS and e["fs_hz"] == FS
    np.testing.assert_allclose(b["accel"], x, rtol=1e-6)
    np.testing.assert_allclose(c["accel"], x[:1000], rtol=1e-6)
    np.testing.assert_allclose(d["accel"], -x, rtol=1e-6)
    np.testing.assert_allclose(e["accel"], x[:2500], rtol=1e-6)
    with pytest.raises(ValueError, match=r"several numeric arrays \(time .*accel"):
        pick_signal(read_variables(tmp_path / "b.csv")[0], None, None, "b.csv")
    with pytest.raises(ValueError, match="2 channels; choose one with --channel"):
        pick_signal(read_variables(tmp_path / "d.npy")[0], None, None, "d.npy")
    with pytest.raises(ValueError, match="no variable 'nope'"):
        pick_signal(read_variables(tmp_path / "e.npz")[0], "nope", None, "e.npz")
    with pytest.raises(ValueError, match="unknown format"):
        read_variables(tmp_path / "x.flac")


def test_variable_lengths_listing_and_windows(tmp_path):
    lengths = {"r0": 5000, "r1": 9000, "r2": 1500}
    for i, (name, n) in enumerate(lengths.items()):
        np.save(tmp_path / f"{name}.npy", signal(n, i))
    (tmp_path / "list.csv").write_text("file,label,split,speed_hz,rig_note\nr0.npy,inner,train,25,a\n"
                                       "r1.npy,outer,train,30,b\nr2.npy,inner,val,,c\n")
    sources = read_listing(tmp_path / "list.csv", Source("", fs_hz=12800, speed_hz=20, load_nm=0))
    assert [s.speed_hz for s in sources] == [25, 30, 20] and sources[0].metadata == {"rig_note": "a"}
    (tmp_path / "list.yaml").write_text("- {file: r1.npy, label: outer, split: train, speed_hz: 30, rig_note: b}\n")
    (yml,) = read_listing(tmp_path / "list.yaml", Source("", fs_hz=12800, speed_hz=20, load_nm=0))
    assert yml == sources[1]
    (tmp_path / "bad.csv").write_text("file,label,speed_hz\nr0.npy,inner,fast\n")
    with pytest.raises(ValueError, match="recording 1: speed_hz: expected a number"):
        read_listing(tmp_path / "bad.csv", Source(""))
    s = import_recordings(sources, tmp_path / "ds")
    assert s["splits"] == {"train": 2, "validation": 1} and s["label_names"] == ["inner", "outer"]
    ds = storage.open_dataset(tmp_path / "ds")
    assert [len(ds.row(k)["accel"]) for k in lengths] == list(lengths.values())
    win = WindowDataset(tmp_path / "ds", "train", window=2048)  # variable-length lists
    assert len(win) == 2 + 4 and win[5][0].shape == (1, 2048)
    np.testing.assert_allclose(WindowDataset(tmp_path / "ds", "train", window=2048, normalize=None)[2][0][0].numpy(),
                               signal(9000, 1)[:2048], rtol=1e-6)
    assert len(WindowDataset(tmp_path / "ds", "val", window=2048)) == 0  # 1500 samples: no window
    assert len(WindowDataset(tmp_path / "ds", "train", window=256, order_domain=64)) > 0  # synthesised tacho
    fixed = import_recordings(read_listing(tmp_path / "list.csv", Source("", fs_hz=12800, load_nm=0, speed_hz=20)),
                              tmp_path / "fixed", length=4096)
    assert fixed["rows"] == 3
    fx = storage.open_dataset(tmp_path / "fixed")
    assert fx.schema.field("accel").type == pa.list_(pa.float32(), 4096)
    r2 = fx.row("r2")
    np.testing.assert_allclose(r2["accel"][:1500], signal(1500, 2), rtol=1e-6)
    assert not r2["accel"][1500:].any() and json.loads(r2["params"])["source"]["length"] == {"cut": 0, "padded": 2596}
    with pytest.raises(ValueError, match="same --length"):  # a fixed-length dataset takes fixed-length imports only
        import_recordings([Source(str(tmp_path / "r0.npy"), label="x", fs_hz=1e3, speed_hz=1, load_nm=0, sample_id="z")],
                          tmp_path / "fixed")


def test_adding_never_puts_a_recording_in_two_splits(tmp_path):
    for i in range(3):
        mat_file(tmp_path / f"f{i}.mat", 3000, seed=i)
    opts = dict(fs_key="bearing.sr", speed_hz=25, load_nm=0)
    out = tmp_path / "ds"
    import_recordings([Source(str(tmp_path / "f0.mat"), label="inner", split="train", **opts),
                       Source(str(tmp_path / "f1.mat"), label="outer", split="train", **opts)], out)
    import_recordings([Source(str(tmp_path / "f2.mat"), label="ball", split="test", **opts)], out)
    ds = storage.open_dataset(out)
    assert ds.label_names == ["inner", "outer", "ball"] and ds.counts() == {"train": {"inner": 1, "outer": 1}, "test": {"ball": 1}}
    assert sorted(ds.to_table(columns=["index"])["index"].to_pylist()) == [0, 1, 2]
    with pytest.raises(ValueError, match="already holds f1; --overwrite"):
        import_recordings([Source(str(tmp_path / "f1.mat"), label="outer", split="test", **opts)], out)
    with pytest.raises(ValueError, match="same content as f1"):
        import_recordings([Source(str(tmp_path / "f1.mat"), label="outer", split="test", sample_id="copy", **opts)], out)
    s = import_recordings([Source(str(tmp_path / "f1.mat"), label="outer", split="test", **opts)], out, overwrite=True)
    assert s["replaced"] == 1 and s["rows"] == 3
    ds = storage.open_dataset(out)
    assert ds.counts() == {"train": {"inner": 1}, "test": {"ball": 1, "outer": 1}}
    assert sorted(p.name for p in (out / "data").iterdir()) == ["test-00000-of-00001.parquet", "train-00000-of-00001.parquet"]
    check_splits(ds)
    assert storage.verify_checksums(out) == []
    assert len(json.loads((out / "dataset.json").read_text())["manifest"]["imports"]) == 3


def test_cli(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(progress, "DELAY_S", 0)  # the bars show at once
    for i in range(2):
        mat_file(tmp_path / f"OuterRaceFault_{i}.mat", 4000, seed=i)
    files = [str(tmp_path / f"OuterRaceFault_{i}.mat") for i in range(2)]
    out = str(tmp_path / "real")
    base = ["import", *files, "--key", "bearing.gs", "--fs-key", "bearing.sr", "--speed-hz", "25", "--load-nm", "0", "--out", out]
    assert main(base) == 2  # no label
    assert "no label" in capsys.readouterr().err and not (tmp_path / "real").exists()
    assert main(base[:1] + [str(tmp_path / "missing.mat")] + base[3:] + ["--label", "outer_race"]) == 2
    err = capsys.readouterr().err  # the bar stopped by the error clears its line: the error is the one line left
    assert err.count("\n") == 1 and err.split("\r")[-1].startswith("datagen: error: ") and "missing.mat" in err
    assert main(base + ["--label", "outer_race", "--fault-type", "bearing_outer_race", "--split", "test"]) == 0
    done = capsys.readouterr()
    assert "2 recording(s) imported" in done.out and "reading" in done.err and "file/s" in done.err  # the bar
    alias = str(tmp_path / "alias")
    assert main(base[:-1] + [alias, "--label", "outer_race", "--split", "val", "--quiet"]) == 0
    assert capsys.readouterr().err == "" and storage.open_dataset(alias).splits == ["validation"]
    ds = storage.open_dataset(out)
    assert ds.counts() == {"test": {"outer_race": 2}} and ds.row("OuterRaceFault_0")["fault_type"] == "bearing_outer_race"
    assert main(base + ["--label", "outer_race"]) == 2  # already there
    capsys.readouterr()
    assert main(["inspect", out]) == 0
    shown = capsys.readouterr().out  # what dataset.json does not say is unknown, not 'vNone' or 'size 0 mm'
    assert shown.startswith(f"{out}  (real version unknown, imported by gearbox-datagen ")
    assert "  outer_race  size unknown, severity unknown, speed 25 Hz, load 0 N·m" in shown
    assert "None" not in shown and "0 mm" not in shown
    with pytest.raises(SystemExit) as exit_:
        main(["import", files[0], "--label", "x", "--out", str(tmp_path / "bad"), "--fs", "-3"])
    assert exit_.value.code == 2


def test_refuses_to_mix_into_a_simulated_dataset(tmp_path):
    from test_storage import build

    build(tmp_path / "sim")
    mat_file(tmp_path / "f.mat")
    with pytest.raises(ValueError, match="not made by datagen import"):
        import_recordings([Source(str(tmp_path / "f.mat"), label="x", fs_key="bearing.sr", speed_hz=25, load_nm=0)],
                          tmp_path / "sim")

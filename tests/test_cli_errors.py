"""Every command fails cleanly: a path that is not a dataset, an unfinished build, a missing or altered shard,
an --out that holds something else, an unreadable checkpoint, a CSV value or listing column that is wrong is
one line on stderr naming the path and the reason, exit status 2 (verify: 1 for the problems it is there to
find), and nothing is written."""
import os
from pathlib import Path

import numpy as np
import pytest
import torch

from cli_runner import run
from datagen.dataset import rows, runner
from test_runner import TINY, corrupt_one_byte, fake_simulate
from test_storage import build as build_synthetic
from training import evaluate as ev
from training import train as tr


def tree(root: Path) -> dict[str, bytes]:
    """Every file under ``root`` (hidden ones too) -> its bytes; {} if there is nothing."""
    return {str(p.relative_to(root)): p.read_bytes() for p in sorted(Path(root).rglob("*")) if p.is_file()}


def assert_one_line_error(code, err, *messages, prog="datagen"):
    assert code == 2, err
    assert err.startswith(f"{prog}: error: ") and err.count("\n") == 1, err
    for m in messages:
        assert m in err, (m, err)


def first_shard(root: Path) -> Path:
    return sorted((root / "data").glob("*.parquet"))[0]


# ------------------------------------------------------------------------------------------ inspect, verify


def missing_folder(tmp):
    return tmp / "nope"


def yaml_file(tmp):
    (tmp / "x.yaml").write_text("a: 1\n")
    return tmp / "x.yaml"


def empty_folder(tmp):
    (tmp / "empty").mkdir()
    return tmp / "empty"


def data_without_shards(tmp):
    (tmp / "ds" / "data").mkdir(parents=True)
    (tmp / "ds" / "data" / "notes.txt").write_text("mine")
    return tmp / "ds"


def without_index(tmp):
    build_synthetic(tmp / "ds")
    (tmp / "ds" / "dataset.json").unlink()
    return tmp / "ds"


def missing_shard(tmp):
    build_synthetic(tmp / "ds")
    first_shard(tmp / "ds").unlink()
    return tmp / "ds"


def truncated_shard(tmp):
    build_synthetic(tmp / "ds")
    shard = first_shard(tmp / "ds")
    shard.write_bytes(shard.read_bytes()[:500])
    return tmp / "ds"


def flipped_byte(tmp):
    build_synthetic(tmp / "ds")
    corrupt_one_byte(first_shard(tmp / "ds"))
    return tmp / "ds"


def unreadable_index(tmp):
    build_synthetic(tmp / "ds")
    (tmp / "ds" / "dataset.json").write_text("{not json")
    return tmp / "ds"


NOT_A_DATASET = [(missing_folder, "no such dataset folder"), (yaml_file, "a file, not a dataset folder"),
                 (empty_folder, "no shards"), (data_without_shards, "no shards"),
                 (unreadable_index, "dataset.json: not JSON")]


@pytest.mark.parametrize("command", ["inspect", "verify"])
@pytest.mark.parametrize("make, message", NOT_A_DATASET + [(without_index, None)])
def test_not_a_dataset(capsys, tmp_path, command, make, message):
    path = make(tmp_path)
    before = tree(tmp_path)
    code, out, err = run(capsys, command, str(path))
    if message is None and command == "inspect":  # shards without an index: read from their names
        assert code == 0 and "total: 24 rows" in out
    else:
        assert_one_line_error(code, err, str(path), message or "no dataset.json, so nothing to check")
        assert out == ""
    assert tree(tmp_path) == before


@pytest.mark.parametrize("make, inspect_says, verify_says", [
    (missing_shard, "shard missing", "missing: data/test-00000-of-00001.parquet"),
    (truncated_shard, "corrupt or truncated Parquet shard", "modified: data/test-00000-of-00001.parquet (500 bytes, expected"),
    (flipped_byte, "sha256 differs", "modified: data/test-00000-of-00001.parquet (sha256 differs)"),
])
def test_a_missing_or_altered_shard(capsys, tmp_path, make, inspect_says, verify_says):
    """inspect refuses it (exit 2, the shard named); verify lists it as a problem (exit 1)."""
    path = make(tmp_path)
    before = tree(tmp_path)
    code, out, err = run(capsys, "inspect", str(path))
    assert_one_line_error(code, err, "test-00000-of-00001.parquet", inspect_says)
    code, out, err = run(capsys, "verify", str(path))
    assert code == 1 and err == "" and out.splitlines()[0].startswith(verify_says)
    assert out.splitlines()[-1] == f"{path}: 1 problem(s); checked checksums only: not built from a manifest, so " \
                                   "nothing to simulate again"
    assert tree(tmp_path) == before


def test_training_refuses_an_altered_shard(capsys, tmp_path):
    """A flipped byte does not train silently: the shard's sha256 is checked when it is first read."""
    path = flipped_byte(tmp_path)
    code = tr.main(["--data", str(path), "--out", str(tmp_path / "run"), "--quiet"])
    assert_one_line_error(code, capsys.readouterr().err, "test-00000-of-00001.parquet", "sha256 differs", prog="train")
    assert not (tmp_path / "run").exists()


def test_an_unfinished_build_says_how_to_finish_it(capsys, tmp_path, monkeypatch):
    """A build stopped after two of its nine parts: inspect and verify refuse it with the command that
    finishes it; that command does, and the dataset then inspects."""
    monkeypatch.setattr(rows, "simulate", fake_simulate(lambda t, s: np.sin(300 * t), lambda s: {}))
    real, done = runner.run_part, []

    def stopped_after_two(*args, **kwargs):
        if len(done) == 2:
            raise KeyboardInterrupt
        done.append(args[0].name)
        return real(*args, **kwargs)

    monkeypatch.setattr(runner, "run_part", stopped_after_two)
    out = tmp_path / "ds"
    build = ["build", str(TINY), "--out", str(out), "--jobs", "1", "--quiet"]
    assert run(capsys, *build)[0] == 130
    before = tree(out)
    for command in ("inspect", "verify"):
        code, stdout, err = run(capsys, command, str(out))
        assert_one_line_error(code, err, "an unfinished build (no dataset.json yet)",
                              f"run `datagen build {TINY} --out {out}` again to finish it")
        assert stdout == "" and tree(out) == before
    monkeypatch.setattr(runner, "run_part", real)
    assert run(capsys, *build)[0] == 0
    code, stdout, _ = run(capsys, "inspect", str(out))
    assert code == 0 and "total: 9 rows" in stdout


# ------------------------------------------------------------------------------------------ imported data, build


@pytest.fixture
def imported(tmp_path, capsys):
    np.save(tmp_path / "r1.npy", np.random.default_rng(0).normal(size=5000))
    out = tmp_path / "measured"
    code, _, err = run(capsys, "import", str(tmp_path / "r1.npy"), "--label", "healthy", "--fs", "48000",
                       "--speed-hz", "20", "--load-nm", "0", "--out", str(out))
    assert code == 0, err
    return out


def test_verify_checks_the_checksums_of_imported_data(capsys, imported):
    code, out, err = run(capsys, "verify", str(imported))
    assert (code, err) == (0, "") and out == f"{imported}: intact; checked checksums only: not built from a " \
                                             "manifest, so nothing to simulate again\n"
    corrupt_one_byte(first_shard(imported))
    code, out, _ = run(capsys, "verify", str(imported))
    assert code == 1 and "modified: data/test-00000-of-00001.parquet (sha256 differs)" in out


@pytest.mark.parametrize("overwrite", [[], ["--overwrite"]])
def test_build_refuses_a_file_as_out(capsys, tmp_path, overwrite):
    target = tmp_path / "notes.txt"
    target.write_text("mine")
    code, _, err = run(capsys, "build", str(TINY), "--out", str(target), "--quiet", *overwrite)
    assert_one_line_error(code, err, f"{target}: a file, not a folder")
    assert tree(tmp_path) == {"notes.txt": b"mine"}


def test_build_refuses_recordings_too_long_for_the_memory(capsys, tmp_path, monkeypatch):
    """A huge duration_s is refused with the memory estimate before anything is written or simulated,
    rather than a MemoryError in a worker; when one task fits but not the jobs at once, fewer --jobs."""
    huge = tmp_path / "huge.yaml"
    huge.write_text(TINY.read_text().replace("duration_s: 0.1", "duration_s: 100000"))
    monkeypatch.setattr(rows, "simulate", None)  # never reached
    code, _, err = run(capsys, "build", str(huge), "--out", str(tmp_path / "ds"), "--jobs", "2", "--quiet")
    assert_one_line_error(code, err, "signal.duration_s: 100000 s recordings need about", "GiB of memory for 2 task(s)",
                          "shorten signal.duration_s")
    assert tree(tmp_path) == {"huge.yaml": huge.read_bytes()}

    monkeypatch.setattr(runner.memory, "available_bytes", lambda: 1.5 * runner.memory.MODEL_BYTES)
    code, _, err = run(capsys, "build", str(TINY), "--out", str(tmp_path / "ds"), "--jobs", "2", "--quiet")
    assert_one_line_error(code, err, "0.8 GiB are available on this machine; use fewer --jobs")
    assert not (tmp_path / "ds").exists()
    monkeypatch.setattr(rows, "simulate", fake_simulate(lambda t, s: np.sin(300 * t), lambda s: {}))
    code, _, err = run(capsys, "build", str(TINY), "--out", str(tmp_path / "ds"), "--jobs", "1", "--quiet")
    assert code == 0, err


def test_build_refuses_an_imported_dataset_as_out(capsys, imported):
    before = tree(imported)
    code, _, err = run(capsys, "build", str(TINY), "--out", str(imported), "--quiet")
    assert_one_line_error(code, err, f"{imported} holds a dataset not built from a manifest", "--overwrite")
    assert tree(imported) == before


# ------------------------------------------------------------------------------------------ checkpoints


def random_bytes(path):
    path.write_bytes(np.random.default_rng(0).bytes(1000))


def truncated_checkpoint(path):
    torch.save({"format": "x", "state_dict": {"w": torch.zeros(1000)}}, path)
    path.write_bytes(path.read_bytes()[:600])


def a_tensor(path):
    torch.save(torch.zeros(3), path)


CHECKPOINTS = [(random_bytes, "not a readable gearbox-datagen checkpoint"),
               (truncated_checkpoint, "not a readable gearbox-datagen checkpoint"),
               (a_tensor, "not a gearbox-datagen checkpoint")]


@pytest.mark.parametrize("make, message", CHECKPOINTS)
def test_evaluate_refuses_a_bad_checkpoint(capsys, tmp_path, make, message):
    build_synthetic(tmp_path / "ds")
    make(tmp_path / "model.pt")
    code = ev.main(["--checkpoint", str(tmp_path / "model.pt"), "--data", str(tmp_path / "ds"),
                    "--out", str(tmp_path / "eval"), "--quiet"])
    err = capsys.readouterr().err
    assert_one_line_error(code, err, f"{tmp_path / 'model.pt'}: {message}", prog="evaluate")
    assert "weights_only" not in err and not (tmp_path / "eval").exists()


@pytest.mark.parametrize("make, message", CHECKPOINTS)
def test_train_resume_refuses_a_bad_checkpoint(capsys, tmp_path, make, message):
    (tmp_path / "run").mkdir()
    make(tmp_path / "run" / "last.pt")
    before = tree(tmp_path)
    code = tr.main(["--out", str(tmp_path / "run"), "--resume", "--quiet"])
    err = capsys.readouterr().err
    assert_one_line_error(code, err, f"{tmp_path / 'run' / 'last.pt'}: {message}", prog="train")
    assert "weights_only" not in err and tree(tmp_path) == before


# ------------------------------------------------------------------------------------------ import


def test_import_names_the_row_of_text_in_a_numeric_column(capsys, tmp_path):
    (tmp_path / "r.csv").write_text("t,accel\n0,0.1\n1,0.2\n2,abc\n3,0.4\n")
    for key in ([], ["--key", "accel"]):  # without --key, t is not taken silently as the only numeric column
        code, _, err = run(capsys, "import", str(tmp_path / "r.csv"), "--label", "h", "--fs", "1000", "--speed-hz",
                           "10", "--load-nm", "0", "--out", str(tmp_path / "out"), *key)
        assert_one_line_error(code, err, f"{tmp_path / 'r.csv'}: column 'accel', data row 3: 'abc' is not a number")
    assert sorted(os.listdir(tmp_path)) == ["r.csv"]


def test_import_refuses_a_misspelled_listing_column(capsys, tmp_path):
    np.save(tmp_path / "r1.npy", np.zeros(100))
    (tmp_path / "list.csv").write_text("file,lable,operator\nr1.npy,healthy,ann\n")
    code, _, err = run(capsys, "import", "--list", str(tmp_path / "list.csv"), "--fs", "1000", "--speed-hz", "10",
                       "--load-nm", "0", "--out", str(tmp_path / "out"))
    assert_one_line_error(code, err, "list.csv: unknown column 'lable': did you mean 'label'?")
    assert sorted(os.listdir(tmp_path)) == ["list.csv", "r1.npy"]

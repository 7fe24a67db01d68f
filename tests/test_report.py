"""Degradation runs and indicator columns in the dataset pipeline, and ``datagen report``."""
import copy
import re

import numpy as np
import pandas as pd
import pytest
import yaml
from cli_runner import run
from figures import drawn, saved_figures, visible_axes
from scipy.signal import welch

from datagen import progress
from datagen.dataset import runner, storage
from datagen.dataset.manifest import ManifestError, manifest_from_dict, manifest_hash
from datagen.dataset.rows import indicator_columns, make_row
from datagen.dataset.sampling import plan, sample
from datagen.diagnostics import (
    MachineInfo,
    bearing_frequencies,
    envelope_spectrum,
    indicator_names,
    recording_indicators,
)
from datagen.diagnostics.indicators import demodulation_band
from datagen.machines.load import load_machine
from datagen.report import write_report

RUNS = yaml.safe_load("""
schema_version: 1
name: tiny_runs
seed: 3
machine: {preset: unsw_spur_gearbox}
signal: {duration_s: 0.5, sensors: [casing_above_output_de]}
progression: {runs: 2}
indicators: true
classes:
  - {name: healthy, type: healthy}
  - {name: crack_40, type: gear_crack, gear: wheel, severity: 0.4}
  - {name: crack_80, type: gear_crack, gear: wheel, severity: 0.8}
operating_conditions: {load_nm: {uniform: [48, 52]}}
randomize:
  bearings.*.pedestal.resonator_frequency: {relative: 0.05}
splits: {fractions: {train: 0.5, test: 0.5}}
""")


def manifest(**changes):
    d = copy.deepcopy(RUNS)
    d.update(changes)
    return manifest_from_dict(d)


def test_progression_plans_runs_in_chronological_order():
    m = manifest(progression={"runs": 4})
    specs = plan(m)
    assert [(s.run_id, s.step, s.label_name) for s in specs[:4]] == [
        ("run-0000", 0, "healthy"), ("run-0000", 1, "crack_40"), ("run-0000", 2, "crack_80"), ("run-0001", 0, "healthy")]
    assert len(specs) == 12 and all(sample(m, i) == s for i, s in enumerate(specs))
    by_run = {}
    for s in specs:
        by_run.setdefault(s.run_id, []).append(s)
    for steps in by_run.values():  # one split and one machine per run, conditions drawn per recording
        assert len({s.split for s in steps}) == 1
        assert len({s.machine_overrides["bearings.output_de.pedestal.resonator_frequency"] for s in steps}) == 1
        assert len({s.scenario.load.load_nm for s in steps}) == 3
    assert sorted(s.split for s in specs if s.step == 0) == ["test", "test", "train", "train"]
    assert len({steps[0].machine_overrides["bearings.output_de.pedestal.resonator_frequency"]
                for steps in by_run.values()}) == 4
    assert {(s.run_id, s.step) for s in plan(manifest(progression=None, samples_per_class=2))} == {("none", 0)}


@pytest.mark.parametrize("change, where", [
    (lambda d: d.update(samples_per_class=3), "samples_per_class: with progression"),
    (lambda d: d["classes"][1].update(count=2), "classes[1].count: with progression"),
    (lambda d: d["splits"].update(held_out={"field": "load_nm", "range": [48, 50]}), "splits.held_out: a progression"),
    (lambda d: d.update(progression={"runs": 0}), "progression.runs: must be >= 1"),
    (lambda d: d.update(progression={"steps": 3}), "progression.steps"),
    (lambda d: d.update(indicators="yes"), "indicators: expected true or false"),
    (lambda d: d["signal"].update(tacho=False), "indicators: the indicators need the tacho"),
])
def test_progression_and_indicator_errors_name_the_field(change, where):
    d = copy.deepcopy(RUNS)
    change(d)
    with pytest.raises(ManifestError) as e:
        manifest_from_dict(d)
    assert any(p.startswith(where) for p in e.value.problems), e.value.problems


def test_new_options_change_the_hash_only_when_used():
    plain = {k: v for k, v in RUNS.items() if k not in ("indicators", "progression")} | {"samples_per_class": 2}
    h = manifest_hash(manifest_from_dict(plain))
    assert manifest_hash(manifest_from_dict(plain | {"indicators": False})) == h
    assert manifest_hash(manifest_from_dict(plain | {"indicators": True})) != h
    assert manifest_hash(manifest()) != manifest_hash(manifest(indicators=False))


def test_indicator_columns_are_stored_with_the_row(tmp_path):
    m = manifest()
    columns = indicator_columns(m)
    assert list(columns) == list(indicator_names(MachineInfo.from_machine(m.nominal_machine, m.sensors[0])))
    assert indicator_columns(manifest(indicators=False)) == {}
    spec = plan(m)[2]
    row = make_row(spec, m.sensors, indicators=True)
    again = recording_indicators(row["accel"].astype(np.float32), row["fs_hz"], row["tacho"].astype(np.float32),
                                 MachineInfo.from_machine(m.nominal_machine))
    assert {k: row[k] for k in columns} == again  # computed on the signals as stored (float32)
    schema = storage.row_schema(round(0.5 * 48000), m.sensors, extra_columns=columns, label_names=m.label_names)
    storage.write_shard(tmp_path / "ds" / "data" / "train-00000-of-00001.parquet", [row], schema)
    stored = storage.open_dataset(tmp_path / "ds").row(spec.sample_id)
    assert stored["fm4"] == row["fm4"] > 5 and stored["run_id"] == "run-0000" and stored["step"] == 2


def read_table(index, title):
    """The Markdown table under heading ``title`` of a report, as a DataFrame of strings."""
    text = index.read_text().split(f"## {title}")[1].split("\n## ")[0]
    lines = [line for line in text.splitlines() if line.startswith("|")]
    head = [c.strip() for c in lines[0].strip("|").split("|")]
    return pd.DataFrame([[c.strip() for c in line.strip("|").split("|")] for line in lines[2:]], columns=head)


@pytest.fixture(scope="module")
def runs_dataset(tmp_path_factory):
    root = tmp_path_factory.mktemp("runs")
    path = root / "tiny_runs.yaml"
    path.write_text(yaml.safe_dump(RUNS))
    runner.build(str(path), str(root / "ds"), jobs=1, progress=False)
    return root / "ds"


def check_report_figures(dataset, report, figures, gear):
    """Each figure of the report is drawn from the data: the curves from the stored signals and
    indicator columns, computed here, and the markers at the bearing's and the mesh's frequencies."""
    rows = storage.open_dataset(dataset).to_table().to_pandas().sort_values("index")
    fs = float(rows["fs_hz"].iloc[0])
    classes = list(rows.drop_duplicates("label").sort_values("label")["label_name"])
    accel = {c: np.stack(rows.loc[rows["label_name"] == c, "accel"].to_list()) for c in classes}

    axes = visible_axes(drawn(figures, report / "psd.png"))
    assert [ax.get_title() for ax in axes] == [f"{c} vs healthy" for c in classes[1:]]
    for ax, c in zip(axes, classes[1:]):
        (faulty, healthy), (f, _) = ax.get_lines(), welch(accel[c][0], fs, nperseg=4096)
        assert [faulty.get_label(), healthy.get_label()] == [c, "healthy"] and ax.get_xlim() == (0, fs / 2e3)
        for line, name in ((faulty, c), (healthy, "healthy")):
            np.testing.assert_allclose(line.get_xdata(), f / 1e3)
            mean = welch(accel[name], fs, nperseg=4096)[1].mean(axis=0)
            np.testing.assert_allclose(line.get_ydata(), 10 * np.log10(mean), rtol=1e-5, atol=1e-4)

    speed = float(rows["speed_hz"].iloc[0])  # 10 Hz, the input and output shafts alike (32:32)
    b = load_machine("unsw_spur_gearbox").bearings["output_de"]  # under the sensor
    bf = bearing_frequencies(b.n_balls, b.ball_diameter, b.pitch_diameter, np.degrees(b.contact_angle), speed)
    lines = {"shaft": speed, "FTF": bf.ftf, "BPFO": bf.bpfo, "BPFI": bf.bpfi, "2·BSF": bf.two_bsf, "GMF": 32 * speed}
    axes = visible_axes(drawn(figures, report / "envelope.png"))
    assert [ax.get_title() for ax in axes] == [f"{c}: mean squared-envelope spectrum" for c in classes]
    assert (rows["speed_hz"] == speed).all()
    for ax, c in zip(axes, classes):
        curve, *markers = ax.get_lines()
        drawn_at = {t.get_text(): m.get_xdata()[0] for t, m in zip(ax.texts, markers)}
        assert drawn_at == pytest.approx(lines, rel=1e-9) and ax.get_xlim()[1] == pytest.approx(1.15 * 32 * speed)
        spectra = [envelope_spectrum(r.accel, fs, demodulation_band(r.sk_fc_hz, r.sk_bandwidth_hz, fs))
                   for r in rows[rows["label_name"] == c].itertuples()]
        keep = spectra[0][0] <= ax.get_xlim()[1]
        np.testing.assert_allclose(curve.get_xdata(), spectra[0][0][keep])
        np.testing.assert_allclose(curve.get_ydata(), np.mean([e for _, e in spectra], axis=0)[keep], rtol=1e-6)

    axes = visible_axes(drawn(figures, report / "gear_indicators.png"))
    assert [ax.get_ylabel() for ax in axes] == ["FM4", "NA4 (run)", "FM0", "M6A", "M8A"]
    assert [t.get_text() for t in axes[-1].get_xticklabels()] == [f"{k}\n{c}" for k, c in enumerate(classes)]
    for ax, column in zip(axes, ("fm4", None, "fm0", "m6a", "m8a")):
        *runs, median = ax.get_lines()
        assert len(runs) == rows["run_id"].nunique() and median.get_label() == "median"
        np.testing.assert_array_equal(median.get_xdata(), [0, 1, 2])
        if column is None:  # NA4 over each run: the table's
            np.testing.assert_allclose(median.get_ydata(), gear["NA4"].astype(float), rtol=1e-3)
            continue
        np.testing.assert_allclose(median.get_ydata(), rows.groupby("step")[column].median(), rtol=1e-12)
        for line, (_, steps) in zip(runs, rows.sort_values("step").groupby("run_id")):
            np.testing.assert_array_equal(line.get_ydata(), steps[column])

    axes = visible_axes(drawn(figures, report / "bearing_indicators.png"))
    assert [ax.get_ylabel() for ax in axes] == ["SES at BPFO", "SES at BPFI", "SES at 2·BSF", "kurtogram maximum"]
    assert [t.get_text() for t in axes[-1].get_xticklabels()] == classes
    for ax, column in zip(axes, ("ses_bpfo", "ses_bpfi", "ses_two_bsf", "sk_max")):
        points, median = ax.get_lines()
        np.testing.assert_array_equal(points.get_ydata(), rows[column])
        np.testing.assert_array_equal(np.round(points.get_xdata()), rows["label"])  # jittered about the class
        np.testing.assert_allclose(median.get_ydata(), rows.groupby("label")[column].median(), rtol=1e-12)


def test_report_of_degradation_runs(runs_dataset, capsys, monkeypatch):
    monkeypatch.setattr(progress, "DELAY_S", 0)  # the bars show at once
    with saved_figures() as figures:
        code, out, err = run(capsys, "report", str(runs_dataset))
    assert code == 0, err
    assert "statistics" in err and "rec/s" in err  # the progress bars of the passes over the recordings
    report = runs_dataset / "report"
    assert "wrote" in out and (report / "index.md").is_file()
    code, _, err = run(capsys, "report", str(runs_dataset), "--out", str(runs_dataset.parent / "quiet"), "--quiet")
    assert code == 0 and err == ""
    gear = read_table(report / "index.md", "Gear indicators")
    assert list(gear.columns) == ["step", "FM4", "NA4", "FM0", "M6A", "M8A"] and list(gear["step"]) == ["0", "1", "2"]
    for col in ("FM4", "NA4", "M6A", "M8A"):
        values = gear[col].astype(float).to_numpy()
        assert values[2] > 2 * values[0] and values[2] > values[1] > values[0], col
    psd = read_table(report / "index.md", "Power spectral density")
    assert list(psd["class"]) == ["crack_40", "crack_80"]
    assert re.search(r"!\[.*\]\(envelope\.png\)", (report / "index.md").read_text())
    check_report_figures(runs_dataset, report, figures, gear)


def test_report_of_classes_uses_stored_indicators(tmp_path):
    """Rows written with indicator columns: the report takes them as stored (here a marked FM4) and
    plots against the class when there are no runs."""
    m = manifest(progression=None, samples_per_class=1)
    rows = [make_row(s, m.sensors, indicators=True) for s in plan(m)]
    rows[0]["fm4"] = 1234.0
    rows = [r | {"run_id": "none", "step": 0} for r in rows]
    schema = storage.row_schema(round(0.5 * 48000), m.sensors, extra_columns=indicator_columns(m))
    storage.write_shard(tmp_path / "ds" / "data" / "train-00000-of-00001.parquet", rows, schema)
    index = write_report(tmp_path / "ds", tmp_path / "out", max_per_class=1)
    gear = read_table(index, "Gear indicators")
    assert list(gear["label"]) == ["healthy", "crack_40", "crack_80"] and gear["FM4"].iloc[0] == "1234"
    assert list(read_table(index, "Bearing indicators").columns)[1:] == [
        "SES at BPFO", "SES at BPFI", "SES at 2·BSF", "kurtogram maximum"]


def test_report_errors_exit_2(capsys, tmp_path):
    code, _, err = run(capsys, "report", str(tmp_path / "missing"))
    assert code == 2 and "no such dataset folder" in err and not (tmp_path / "missing").exists()
    code, _, err = run(capsys, "report", "s3://bucket/ds")
    assert code == 2 and "output folder" in err

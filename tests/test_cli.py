"""The ``datagen`` command: help, argument and input errors (exit 2, nothing written), the success path with a
fake simulator, and the machine listing."""
import numpy as np
import pytest

import datagen
from datagen.cli import main
from datagen.io import read_recording
from datagen.machines.schema import machine_to_dict
from datagen.sim import simulate as sim
from datagen.sim.recording import Recording
from cli_runner import run


def fake_simulate(calls):
    def simulate(machine, scenario, duration_s, seed, settings=None):
        calls.append((machine, scenario, duration_s, seed))
        n = int(duration_s * machine.operating.fs_out)
        rng = np.random.default_rng(seed)
        labels = {"fault_type": scenario.fault_type, "fault_component": "none", "fault_extent": "none",
                  "fault_size_mm": 0.0, "fault_depth_mm": 0.0, "fault_severity": 0.0,
                  "speed_hz": scenario.speed.speed_hz, "load_nm": scenario.load.load_nm}
        tacho = (np.arange(n) % int(machine.operating.fs_out / scenario.speed.speed_hz) < 10).astype(float)
        return Recording(machine.operating.fs_out, {name: rng.normal(size=n) for name in machine.sensors}, tacho,
                         labels, {"machine": machine_to_dict(machine)}, seed)

    return simulate


@pytest.fixture
def calls(monkeypatch):
    calls = []
    monkeypatch.setattr(sim, "simulate", fake_simulate(calls))
    return calls




def test_help_documents_the_commands(capsys):
    code, out, _ = run(capsys, "--help")
    assert code == 0 and "simulate" in out and "machines" in out
    code, out, _ = run(capsys, "simulate", "--help")
    assert code == 0
    for text in ("--machine", "--fault", "--set", "--duration", "--seed", "--out", "--plot", "fault.size",
                 "gear_missing_tooth", "exit codes", "unsw_spur_gearbox"):
        assert text in out


@pytest.mark.parametrize(
    "argv, message",
    [
        (["simulate", "--duration", "-1"], "--duration: must be > 0"),
        (["simulate", "--seed", "x"], "--seed: expected an integer"),
        (["simulate", "--fault", "cracked"], "--fault: invalid choice: 'cracked'"),
        (["simulate", "--set", "bearings.input_de.n_balls"], "--set: expected KEY=VALUE"),
        (["simulate", "--machine", "nope"], "unknown machine preset 'nope'"),
        (["simulate", "--set", "bearings.input_de.n_balls=2"], "bearings.input_de.n_balls: must be >= 3"),
        (["simulate", "--set", "bearings.input_de.n_ball=9"], "bearings.input_de: unknown key 'n_ball'"),
        (["simulate", "--set", "operating.speed_hz=10 mm"], "operating.speed_hz: unit 'mm' is a length"),
        (["simulate", "--fault", "bearing_inner_race", "--set", "fault.sise=2mm"], "fault.sise: unknown field"),
        (["simulate", "--set", "scenario.snr_db=20"], "unknown key 'scenario' in override 'scenario.snr_db'"),
        (["simulate", "--out", "no/such/dir/x.parquet"], "the folder no/such/dir does not exist"),
        (["simulate", "--out", "x.csv"], "--out x.csv: the extension gives the file's format and must be .parquet, "
                                         "not '.csv'"),
        (["simulate", "--out", "."], "--out .: a folder; give a file name"),
        (["simulate", "--plot", "p.csv"], "--plot p.csv: the extension gives the file's format and must be e.g."),
        (["simulate", "--duration", "1e7"], "--duration 1e+07: a recording this long needs about 32187.0 GiB"),
        (["simulate", "--machine", "bearing_rig", "--fidelity", "cms"], "fidelity: machine 'bearing_rig' has no cms"),
        (["simulate", "--virtual-sensor", "impulse_response"], "--virtual-sensor: applies to --fidelity cms only"),
        ([], "required"),
    ],
)
def test_bad_input_exits_2_and_writes_nothing(capsys, tmp_path, monkeypatch, calls, argv, message):
    monkeypatch.chdir(tmp_path)
    code, out, err = run(capsys, *argv)
    assert code == 2
    assert message in err
    assert not calls and not list(tmp_path.iterdir())


def test_simulate_writes_recording_plot_and_summary(capsys, tmp_path, calls):
    out_file, plot_file = tmp_path / "or.parquet", tmp_path / "or.png"
    code, out, err = run(
        capsys, "simulate", "--fault", "bearing_outer_race", "--set", "fault.size=2mm", "--set",
        "operating.speed_hz=600 rpm", "--duration", "0.25", "--seed", "3",
        "--out", str(out_file), "--plot", str(plot_file),
    )
    assert (code, err) == (0, "")
    machine, scenario, duration, seed = calls[0]
    assert (duration, seed, machine.operating.speed_hz) == (0.25, 3, 10.0)
    (fault,) = scenario.faults
    assert (fault.type, fault.size, fault.bearing) == ("bearing_outer_race", 0.002, "output_de")
    rec = read_recording(out_file)
    assert rec.labels["fault_type"] == "bearing_outer_race" and rec.duration == 0.25
    assert plot_file.stat().st_size > 10_000
    for text in ("0.25 s", "unsw_spur_gearbox", "48000 Hz", "casing_above_output_de rms", "casing_x rms",
                 "wall time", str(out_file)):
        assert text in out


def test_simulation_failure_exits_1(capsys, tmp_path, monkeypatch):
    def diverge(*args):
        raise sim.SimulationError("integration diverged at t = 0.1 s")

    monkeypatch.setattr(sim, "simulate", diverge)
    code, _, err = run(capsys, "simulate", "--out", str(tmp_path / "x.parquet"))
    assert code == 1 and "integration diverged" in err
    assert not list(tmp_path.iterdir())


def test_machines_lists_and_shows(capsys):
    code, out, _ = run(capsys, "machines")
    assert code == 0 and "unsw_spur_gearbox\n    UNSW spur gearbox rig" in out and "bearing_rig" in out
    code, out, _ = run(capsys, "machines", "show", "bearing_rig")
    assert code == 0
    line = next(line for line in out.splitlines() if line.startswith("bearings.de.ball_diameter "))
    assert line.split()[1:4] == ["0.00794", "m", "CWRU"]
    code, _, err = run(capsys, "machines", "show", "nope")
    assert code == 2 and "unknown machine preset" in err


def test_version_and_the_training_commands_help(capsys):
    code, out, _ = run(capsys, "--version")
    assert code == 0 and out == f"datagen {datagen.__version__}\n"
    from training import evaluate, train

    for module, example in ((train, "python -m training.train --data datasets/quickstart --model wdcnn"),
                            (evaluate, "python -m training.evaluate --checkpoint runs/wdcnn/model.pt")):
        with pytest.raises(SystemExit) as done:
            module.main(["--help"])
        out = capsys.readouterr().out
        assert done.value.code == 0 and "::" not in out and "``" not in out
        assert f"examples:\n  {example}" in out and "\nexit codes: 0 done, 2 bad input" in out


def test_package_face():
    assert datagen.__version__ == "0.1.0"
    assert datagen.simulate is sim.simulate
    assert datagen.load_machine().name == "unsw_spur_gearbox"


def test_simulate_end_to_end(tmp_path):
    """The real simulator behind the command: the one-row Parquet file has the documented columns."""
    import pyarrow.parquet as pq

    out = tmp_path / "r.parquet"
    assert main(["simulate", "--fault", "bearing_inner_race", "--duration", "0.25", "--seed", "7",
                 "--set", "fault.size=1.5mm", "--out", str(out)]) == 0
    table = pq.read_table(out)
    assert table.column_names[:13] == ["fault_type", "fault_component", "fault_extent", "fault_size_mm",
                                       "fault_depth_mm", "fault_severity", "speed_hz", "load_nm", "fs_hz",
                                       "accel", "tacho", "params", "seed"]
    row = table.to_pylist()[0]
    assert row["fault_type"] == "bearing_inner_race" and row["fault_size_mm"] == pytest.approx(1.5)
    assert len(row["accel"]) == 12000 and table.schema.field("accel").type.value_type == "float"
    rec = read_recording(out)
    assert rec.seed == 7 and np.all(np.isfinite(rec.primary))
    assert rec.params["machine"]["bearings"]["output_de"]["n_balls"] == 12

"""Manifest validation: every shipped manifest validates and plans; each kind of error gives its field path
and reason, all at once; YAML is loaded safely; ``datagen validate`` exits 2 and writes nothing on a bad
manifest, 0 on a good one."""
import copy
from pathlib import Path

import numpy as np
import pytest
import yaml

from datagen.dataset.manifest import ManifestError, load_manifest, manifest_from_dict
from datagen.dataset.sampling import plan
from datagen.sim.scenario import BearingFault
from cli_runner import run

MANIFESTS = Path(__file__).resolve().parents[1] / "manifests"
SHIPPED = sorted(MANIFESTS.glob("*.yaml"))

BASE = yaml.safe_load("""
schema_version: 1
name: t
seed: 1
machine: {preset: unsw_spur_gearbox}
signal: {duration_s: 1.0}
samples_per_class: 4
classes:
  - {name: healthy, type: healthy}
  - {name: outer, type: bearing_outer_race, size_mm: 1.0}
  - {name: crack, type: gear_crack, severity: 0.3}
""")


def problems(change) -> list[str]:
    d = copy.deepcopy(BASE)
    change(d)
    with pytest.raises(ManifestError) as e:
        manifest_from_dict(d)
    assert str(e.value).count("\n  ") == len(e.value.problems)  # one line per problem
    return e.value.problems


def setter(path: str, value):
    """A change that sets ``d[a][b]...`` (list indices as ints), creating mappings on the way."""
    keys = [int(k) if k.isdigit() else k for k in path.split("/")]

    def change(d):
        node = d
        for k in keys[:-1]:
            node = node.setdefault(k, {}) if isinstance(k, str) else node[k]
        node[keys[-1]] = value
    return change


def test_shipped_manifests_are_there():
    assert {p.stem for p in SHIPPED} >= {"quickstart", "unsw_bearing_faults", "tooth_crack_progression",
                                         "bearing_rig_faults", "benchmark"}


@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: p.stem)
def test_shipped_manifest_validates_and_plans(path):
    m = load_manifest(path)
    specs = plan(m)
    assert len(specs) == m.n_samples > 0
    assert {s.split for s in specs} <= {"train", "validation", "test"} and "train" in {s.split for s in specs}
    assert path.read_text().lstrip().startswith("#")  # documented


def test_quickstart_has_all_main_classes_and_stays_small():
    m = load_manifest(MANIFESTS / "quickstart.yaml")
    types = {c.fault_type for c in m.classes}
    assert {"healthy", "bearing_outer_race", "bearing_inner_race", "bearing_ball", "gear_crack"} <= types
    assert types & {"gear_spall", "gear_missing_tooth"}
    assert any(f.extent == "extended" for c in m.classes for f in c.faults)
    assert all(10 <= c.count <= 12 for c in m.classes) and m.duration_s == 1.0
    assert m.randomize and m.noise.coloured_level is not None and m.noise.line_harmonics == 3
    assert m.n_samples * m.duration_s * 0.5 / 2 < 120  # at 0.5 s of a core per simulated second


def test_study_manifests_follow_the_seed_papers():
    unsw = load_manifest(MANIFESTS / "unsw_bearing_faults.yaml")
    assert [c.fault_type for c in unsw.classes] == ["healthy", "bearing_inner_race", "bearing_outer_race"]
    for s in plan(unsw):
        assert s.scenario.speed.speed_hz == 10 and s.scenario.load.load_nm == 50
        for f in s.scenario.faults:
            assert f.extent == "extended" and f.arc == pytest.approx(2 * 3.141592653589793 / 8)
            assert f.bearing == unsw.nominal_machine.sensors[unsw.sensors[0]].node.split(".")[0]
    crack = load_manifest(MANIFESTS / "tooth_crack_progression.yaml")
    sev = [c.faults[0].fields["severity"].value if c.faults else 0.0 for c in crack.classes]
    assert sev == [0.0, 0.1, 0.2, 0.35, 0.5, 0.7] and all(c.count >= 3 for c in crack.classes)
    rig = load_manifest(MANIFESTS / "bearing_rig_faults.yaml")
    assert rig.machine == "bearing_rig"
    assert {c.fault_type for c in rig.classes} == {"healthy", "bearing_inner_race", "bearing_outer_race",
                                                   "bearing_ball"}
    sizes = {c.faults[0].fields["size_mm"].value for c in rig.classes if c.faults}
    assert len(sizes) >= 3


# ------------------------------------------------------------------------------ errors

ERRORS = [
    # structure, types, typos
    (setter("clases", []), "clases", "did you mean 'classes'"),
    (setter("classes/1/sise_mm", 1.0), "classes[1].sise_mm", "did you mean 'size_mm'"),
    (setter("classes/1/size_mm", {"unifrom": [1, 2]}), "classes[1].size_mm", "did you mean 'uniform'"),
    (setter("classes/1/size_mm", "big"), "classes[1].size_mm", "expected a number"),
    (setter("classes/1/size_mm", [1, 2]), "classes[1].size_mm", "not a distribution"),
    (setter("seed", "one"), "seed", "expected an integer"),
    (setter("seed", -1), "seed", "must be in 0.."),
    (setter("schema_version", 2), "schema_version", "newer than this datagen"),
    (setter("signal/duration_s", 0), "signal.duration_s", "must be > 0"),
    (setter("signal/duration_s", -1.0), "signal.duration_s", "must be > 0"),
    (setter("signal/sensors", ["casing_y"]), "signal.sensors[0]", "not a sensor"),
    (setter("virtual_sensor", "impulse_response"), "virtual_sensor", "applies to fidelity cms only"),
    (setter("virtual_sensor", "laser"), "virtual_sensor", "unknown virtual sensor"),
    (lambda d: (d["machine"].update(preset="bearing_rig"), d.update(fidelity="cms"), d["classes"].pop(2)),
     "fidelity", "has no cms section"),
    (setter("fidelity", "fem"), "fidelity", "unknown fidelity"),
    (setter("classes/2/name", "healthy"), "classes[2].name", "already the name"),
    (setter("classes/1/type", "bearing_outer"), "classes[1].type", "did you mean 'bearing_outer_race'"),
    (setter("classes/0/size_mm", 1.0), "classes[0].size_mm", "a healthy class has no fault fields"),
    (setter("classes/2/tooth", {"uniform": [0, 3]}), "classes[2].tooth", "integer field takes fixed, choice or grid"),
    # physically impossible
    (setter("classes/1/size_mm", 40.0), "classes[1].size_mm", "longer than a quarter of the outer race circumference"),
    (setter("classes/1/size_mm", {"uniform": [1, 14]}), "classes[1].size_mm", "longer than the ball spacing"),
    (setter("classes/1/size_mm", {"uniform": [-1, 2]}), "classes[1].size_mm", "must be > 0"),
    (setter("classes/1/depth_mm", 4.0), "classes[1].depth_mm", "deeper than the ball can enter"),
    (setter("classes/1/bearing", "nope"), "classes[1].bearing", "not a bearing of unsw_spur_gearbox"),
    (setter("classes/1/row", 2), "classes[1].row", "2 rows"),
    (setter("classes/2/gear", "sun"), "classes[2].gear", "not a gear"),
    (setter("classes/2/tooth", 32), "classes[2].tooth", "32 teeth"),
    (setter("classes/2/n_teeth", 0), "classes[2].n_teeth", "0 outside 1..31"),
    (setter("classes/2/severity", {"uniform": [0.5, 1.2]}), "classes[2].severity",
     "1.2 outside [0, 1] (at the high end of uniform [0.5, 1.2])"),
    (setter("classes/2", {"name": "c", "type": "gear_crack", "crack_depth_mm": 6.0}), "classes[2].crack_depth_mm",
     "reaches the tooth centre line"),
    (setter("classes/2", {"name": "m", "type": "gear_missing_tooth", "severity": 1}), "classes[2].severity",
     "a missing tooth has severity 1"),
    (setter("classes/1", {"name": "b", "type": "bearing_ball", "ball": 12}), "classes[1].ball", "12 balls per row"),
    (setter("classes/1", {"name": "e", "type": "bearing_outer_race", "extent": "extended", "arc_deg": 400}),
     "classes[1].arc_deg", "must be in (0, 360) deg"),
    (setter("classes/1", {"name": "e", "type": "bearing_outer_race", "extent": "extended", "arc_deg": {"uniform": [
        45, 180]}}), "classes[1].arc_deg", "needs a table of"),  # the simulator's roughness table, at the high end
    (setter("classes/1", {"name": "e", "type": "bearing_ball", "extent": "extended"}), "classes[1].extent",
     "outer or inner race"),
    (setter("classes/1/faults", [{"type": "bearing_inner_race", "size_mm": 50}]), "classes[1].faults[0].size_mm",
     "longer than"),
    (setter("operating_conditions/speed_hz", 0), "operating_conditions.speed_hz", "must be > 0"),
    (setter("operating_conditions/speed_hz", {"uniform": [-1, 10]}), "operating_conditions.speed_hz", "reaches -1"),
    (setter("operating_conditions/load_nm", -5), "operating_conditions.load_nm", "must be >= 0"),
    (setter("operating_conditions/load_nm", {"truncated_normal": {"mean": 10, "std": 2, "low": -1, "high": 20}}),
     "operating_conditions.load_nm", "reaches -1"),  # the whole support, not the mean
    (setter("operating_conditions/load_nm", {"uniform": [50, 10]}), "operating_conditions.load_nm.uniform",
     "bounds reversed"),
    (setter("operating_conditions/load_nm", {"log_uniform": [0, 10]}), "operating_conditions.load_nm.log_uniform",
     "low > 0"),
    (setter("operating_conditions/speed_profile", {"kind": "ramp"}), "operating_conditions.speed_profile.end_speed_hz",
     "needs end_speed_hz"),
    (setter("operating_conditions/speed_hz", 1800), "signal.fs_out", "mesh frequency"),  # rpm given as Hz
    (setter("noise/gain", {"uniform": [1.2, 0.8]}), "noise.gain.uniform", "bounds reversed"),
    (setter("noise/gain", 0), "noise.gain", "must be > 0"),
    (setter("noise/interference", {"frequency_hz": 30000, "amplitude": 0.1}), "signal.fs_out",
     "noise.interference.frequency_hz"),
    (setter("noise/coloured", {"level": -1}), "noise.coloured.level", "must be >= 0"),
    (setter("noise/snr_db", {"uniform": [10, 30]}), "noise.snr_db",
     "noise relative to each recording's power grows with the fault and is a class cue; give an absolute "
     "background (noise.coloured.level in m/s^2, and the machine's sensors noise_floor) — SNR is now a derived "
     "column"),
    (setter("noise/line", {"frequency_hz": 50}), "noise.line.amplitude", "missing (required)"),
    (setter("noise/line", {"frequency_hz": {"choice": [0, 60]}, "amplitude": 0.001}), "noise.line.frequency_hz",
     "must be > 0 Hz"),
    (setter("noise/line", {"frequency_hz": 50, "amplitude": {"uniform": [-0.01, 0.01]}}), "noise.line.amplitude",
     "must be >= 0 m/s^2"),
    (setter("noise/line", {"frequency_hz": 50, "harmonics": 0, "amplitude": 0.001}), "noise.line.harmonics",
     "must be in 1..100"),
    (setter("noise/line", {"frequency_hz": 50, "harmonics": 2.5, "amplitude": 0.001}), "noise.line.harmonics",
     "expected an integer"),
    (setter("noise/line", {"frequency_hz": {"choice": [50, 480]}, "harmonics": 60, "amplitude": 0.001}),
     "signal.fs_out", "noise.line.harmonics (harmonic 60 of frequency_hz) up to 28800 Hz"),
    (setter("noise/line", {"frequency": 50, "amplitude": 0.001}), "noise.line.frequency", "unknown key"),
    (setter("noise/shaft_orders", {"orders": [1, 2]}), "noise.shaft_orders.amplitude", "missing (required)"),
    (setter("noise/shaft_orders", {"orders": [], "amplitude": 0.01}), "noise.shaft_orders.orders",
     "non-empty list"),
    (setter("noise/shaft_orders", {"orders": [1, -2], "amplitude": 0.01}), "noise.shaft_orders.orders[1]",
     "must be > 0"),
    (setter("noise/shaft_orders", {"orders": [1, 1], "amplitude": 0.01}), "noise.shaft_orders.orders", "repeat"),
    (setter("noise/shaft_orders", {"orders": [1], "amplitude": {"uniform": [-1, 1]}}),
     "noise.shaft_orders.amplitude", "must be >= 0 m/s^2"),
    (setter("noise/shaft_orders", {"orders": [1], "amplitude": {"grid": [0.1, 0.2]}}),
     "noise.shaft_orders.amplitude", "grid is not available"),
    (setter("noise/shaft_orders", {"orders": [3000], "amplitude": 0.01}), "signal.fs_out",
     "noise.shaft_orders.orders (order 3000 at speed up to 10 Hz) up to 30000 Hz"),
    (setter("min_fault_visibility", -0.1), "min_fault_visibility", "must be >= 0"),
    (setter("min_fault_visibility", "high"), "min_fault_visibility", "expected a number"),
    (setter("splits/held_out", {"field": "snr_db", "values": [20]}), "splits.held_out.field", "cannot hold out"),
    (setter("machine/preset", "no_such_machine"), "machine.preset", "unknown machine preset"),
    (setter("machine/overrides", {"bearings.output_de.n_balls": 2}), "machine.overrides.bearings.output_de.n_balls",
     "must be >= 3"),
    (setter("machine/overrides", {"bearings.nope.slip": 0.01}), "machine.overrides.bearings.nope.slip", "unknown"),
    (setter("randomize", {"bearings.*.pedestal.resonator_freq": {"relative": 0.1}}),
     "randomize.bearings.*.pedestal.resonator_freq", "matches no parameter"),
    (setter("randomize", {"sensors.*.path.f_min": {"uniform": ["10 kHz", "30 kHz"]}}),
     "randomize.sensors.*.path.f_min", "must lie below f_max"),
    (setter("randomize", {"bearings.*.slip": {"uniform": [0, 0.5]}}), "randomize.bearings.*.slip", "[0, 0.2]"),
    (setter("randomize", {"bearings.*.damping": {"relative": 1.5}}), "randomize.bearings.*.damping.relative",
     "[0, 1)"),
    (setter("randomize", {"bearings.*.n_balls": {"relative": 0.1}}), "randomize.bearings.*.n_balls", "integer"),
    (setter("randomize", {"operating.load_nm": {"uniform": [1, 2]}}), "randomize.operating.load_nm",
     "operating_conditions.load_nm"),
    # counts
    (setter("classes/1/count", 0), "classes[1].count", "must be >= 1"),
    (setter("total", 10), "total", "not both"),
    (setter("classes/1/weight", 2.0), "classes[1].weight", "give total"),
    # splits
    (setter("splits/fractions", {"train": 0.5, "val": 0.2}), "splits.fractions", "must sum to 1"),
    (setter("splits/fractions", {"train": 0.7, "validaton": 0.3}), "splits.fractions.validaton",
     "did you mean 'validation'"),
    (setter("splits/fractions", {"train": 0.5, "val": 0.25, "validation": 0.25}), "splits.fractions.validation",
     "the same split as validation"),
    (setter("splits/held_out", {"field": "load_nm", "values": [50], "split": "train"}), "splits.held_out.split",
     "validation or test"),
    (setter("splits/held_out", {"field": "load", "values": [50]}), "splits.held_out.field", "did you mean 'load_nm'"),
    (setter("splits/held_out", {"field": "load_nm", "values": [80]}), "splits.held_out.values", "selects no recording"),
    (setter("splits/held_out", {"field": "load_nm", "range": [0, 100]}), "splits.held_out",
     "would never be seen in training"),
    (setter("splits/held_out", {"field": "load_nm", "range": [100, 0]}), "splits.held_out.range", "reversed"),
]


@pytest.mark.parametrize("change, path, reason", ERRORS, ids=[f"{i}-{e[1]}" for i, e in enumerate(ERRORS)])
def test_error_names_its_field_path_and_reason(change, path, reason):
    found = problems(change)
    assert any(p.startswith(f"{path}: ") and reason in p for p in found), found


def test_held_out_values_of_a_continuous_distribution_are_refused():
    def change(d):
        d["operating_conditions"] = {"load_nm": {"uniform": [25, 75]}}
        d["splits"] = {"held_out": {"field": "load_nm", "values": [50]}}
    assert any("use range" in p for p in problems(change))


def test_every_problem_is_reported_at_once():
    def change(d):
        d["seed"] = -3
        d["signal"]["duration_s"] = 0
        d["fidelity"] = "fem"
        d["classes"][1]["size_mm"] = 40.0
        d["classes"][2]["tooth"] = 40
        d["operating_conditions"] = {"speed_hz": -1}
        d["noise"] = {"gain": {"uniform": [2, 1]}}
        d["randomize"] = {"bearings.*.nope": {"relative": 0.1}}
        d["splits"] = {"fractions": {"train": 0.9}}
    found = problems(change)
    for path in ("seed", "signal.duration_s", "fidelity", "classes[1].size_mm", "classes[2].tooth",
                 "operating_conditions.speed_hz", "noise.gain.uniform", "randomize.bearings.*.nope",
                 "splits.fractions"):
        assert any(p.startswith(path + ": ") for p in found), (path, found)


def test_validate_checks_both_ends_of_a_fault_distribution(tmp_path, monkeypatch, capsys):
    """n_teeth: {grid: [1, 32]} on a 32-tooth gear: its first sample (one tooth) simulates, its last
    (every tooth) does not. validate passed it (it checked the first sample only, and allowed n_teeth up
    to z) and the build failed; now validate refuses the grid's high end, and [1, 31] passes both."""
    from datagen.sim.simulate import check_scenario

    monkeypatch.chdir(tmp_path)
    d = copy.deepcopy(BASE)
    d["classes"][2]["n_teeth"] = {"grid": [1, 32]}
    (tmp_path / "m.yaml").write_text(yaml.safe_dump(d))
    code, _, err = run(capsys, "validate", "m.yaml")
    assert code == 2 and "classes[2].n_teeth: 32 outside 1..31 (a 32-tooth gear keeps a healthy tooth) " \
                         "(at the high end of grid" in err
    d["classes"][2]["n_teeth"] = {"grid": [1, 31]}
    m = manifest_from_dict(d)
    specs = [s for s in plan(m) if s.label_name == "crack"]
    assert {s.scenario.faults[0].n_teeth for s in specs} == {1, 31}
    for s in specs:
        check_scenario(m.nominal_machine, s.scenario)


def test_fault_rules_hold_on_every_gear_a_class_may_pick():
    found = problems(setter("classes/2", {"name": "c", "type": "gear_crack", "gear": {"choice": ["pinion", "wheel"]},
                                          "tooth": 32}))
    assert any(p.startswith("classes[2].tooth: 32 is not a tooth") and "on gear" in p for p in found), found


def test_fault_checks_go_on_when_the_machine_rejects_the_output_rate():
    def change(d):
        d["signal"]["fs_out"] = 500  # below the mesh frequency
        d["classes"][1]["size_mm"] = 40.0
    found = problems(change)
    assert any(p.startswith("signal.fs_out: ") for p in found)
    assert any(p.startswith("classes[1].size_mm: ") for p in found)


# --------------------------------------------------------------------------------- YAML


@pytest.mark.parametrize("text, reason", [
    ("", "empty"),
    ("# only a comment\n", "empty"),
    ("- a\n- b\n", "expected a mapping"),
    ("just text\n", "expected a mapping"),
    ("a: [1, 2\n", "not valid YAML"),
    ("name: x\nname: y\n", "duplicate key 'name'"),
    ("!!python/object/apply:os.system ['echo pwned > pwned.txt']\n", "cannot build Python objects"),
    ("name: !!python/object:datagen.dataset.manifest.Manifest {}\n", "cannot build Python objects"),
])
def test_bad_yaml_is_refused_safely(tmp_path, monkeypatch, text, reason):
    monkeypatch.chdir(tmp_path)
    path = tmp_path / "m.yaml"
    path.write_text(text)
    with pytest.raises(ManifestError) as e:
        load_manifest(path)
    assert reason in str(e.value)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["m.yaml"]  # nothing executed or written


def test_yaml_merge_keys_still_work(tmp_path):
    text = (MANIFESTS / "unsw_bearing_faults.yaml").read_text().replace(
        "  - name: outer_race_extended\n    type: bearing_outer_race\n    bearing: output_de\n    extent: extended\n"
        "    arc_deg: 45\n    depth_mm: 0.005\n    roughness_um: 3\n",
        "  - <<: *ext\n    name: outer_race_extended\n    type: bearing_outer_race\n")
    text = text.replace("  - name: inner_race_extended\n", "  - &ext\n    name: inner_race_extended\n")
    assert "<<: *ext" in text
    path = tmp_path / "m.yaml"
    path.write_text(text)
    m = load_manifest(path)
    assert m.classes[2].faults[0].fields["arc_deg"].value == 45 and m.classes[2].faults[0].type == "bearing_outer_race"


# ---------------------------------------------------------------------------------- CLI




def test_validate_exits_2_on_a_bad_manifest_and_writes_nothing(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    bad = copy.deepcopy(BASE)
    bad["classes"][1]["size_mm"] = 40.0
    bad["seed"] = -1
    (tmp_path / "bad.yaml").write_text(yaml.safe_dump(bad))
    code, out, err = run(capsys, "validate", "bad.yaml")
    assert code == 2 and out == ""
    assert "classes[1].size_mm:" in err and "seed:" in err and "2 problems" in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.yaml"]
    code, _, err = run(capsys, "validate", "missing.yaml")
    assert code == 2 and "cannot read" in err


def test_validate_exits_0_on_a_good_manifest(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    code, out, err = run(capsys, "validate", str(MANIFESTS / "quickstart.yaml"))
    assert code == 0 and err == ""
    assert "valid manifest 'quickstart'" in out and "gear_missing_tooth" in out and "manifest hash" in out
    assert list(tmp_path.iterdir()) == []
    code, out, _ = run(capsys, "--help")
    assert "validate" in out


def test_validate_refuses_relative_noise_in_one_line(capsys, tmp_path, monkeypatch):
    d = copy.deepcopy(BASE)
    d["noise"] = {"snr_db": {"uniform": [10, 30]}, "gain": 1.0}
    monkeypatch.chdir(tmp_path)
    (tmp_path / "rel.yaml").write_text(yaml.safe_dump(d))
    code, out, err = run(capsys, "validate", "rel.yaml")
    lines = [line.strip() for line in err.splitlines() if "noise" in line]
    assert code == 2 and out == "" and lines == [
        "noise.snr_db: noise relative to each recording's power grows with the fault and is a class cue; give an "
        "absolute background (noise.coloured.level in m/s^2, and the machine's sensors noise_floor) — SNR is now "
        "a derived column"]


def test_absolute_background_and_min_visibility_are_resolved():
    d = copy.deepcopy(BASE)
    d["noise"] = {"line": {"frequency_hz": {"choice": [50, 60]}, "harmonics": 3, "amplitude": "0.002 m/s^2"},
                  "shaft_orders": {"orders": [1, 2.5], "amplitude": {"uniform": [0.01, 0.02]}}}
    d["min_fault_visibility"] = 0.02
    m = manifest_from_dict(d)
    assert (m.noise.line_harmonics, m.noise.line_amplitude.support(), m.noise.shaft_orders) == (3, (0.002, 0.002),
                                                                                               (1.0, 2.5))
    resolved = m.to_dict()
    assert resolved["min_fault_visibility"] == 0.02 and resolved["noise"]["shaft_orders"] == [1.0, 2.5]
    assert manifest_from_dict(resolved["source_manifest"]).hash == m.hash
    del d["min_fault_visibility"]
    assert manifest_from_dict(d).hash != m.hash  # the threshold changes what is written


def test_defect_width_reaches_the_fault_and_is_checked():
    """``width_mm`` across the rolling direction: optional (no value, the physics' default), in mm,
    range-checked at both ends of its distribution, and the sampled fault carries it in m."""
    d = copy.deepcopy(BASE)
    d["classes"][1]["width_mm"] = {"uniform": [0.1, 0.3]}
    m = manifest_from_dict(d)
    widths = [s.scenario.faults[0].width for s in plan(m) if s.label_name == "outer"]
    assert widths and all(0.1e-3 <= w <= 0.3e-3 for w in widths) and len(set(widths)) > 1
    assert all(s.scenario.faults[0].width is None for s in plan(manifest_from_dict(BASE)) if s.label_name == "outer")
    assert problems(setter("classes/1/width_mm", {"uniform": [-0.1, 0.3]})) == [
        "classes[1].width_mm: must be > 0 (or none: the default), got -0.1 mm (at the low end of uniform [-0.1, 0.3])"]


def test_val_names_the_validation_split():
    spelled = {"train": 0.5, "validation": 0.25, "test": 0.25}
    alias = copy.deepcopy(BASE) | {"splits": {"fractions": {"train": 0.5, "val": 0.25, "test": 0.25}}}
    m = manifest_from_dict(alias)
    assert m.splits.fractions == spelled and m.split_names == ("train", "validation", "test")
    assert {s.split for s in plan(m)} == {"train", "validation", "test"}
    assert m.hash == manifest_from_dict(copy.deepcopy(BASE) | {"splits": {"fractions": spelled}}).hash
    assert manifest_from_dict(copy.deepcopy(BASE)).split_names == ("train", "validation", "test")  # the default


def test_ball_spin_fields_reach_the_fault_and_are_checked():
    """``axis_wander_deg`` and ``spin_slip`` of a ball fault: defaults of the physics when absent, in
    degrees and as a fraction, range-checked at both ends; race faults do not take them."""
    d = copy.deepcopy(BASE)
    d["classes"][1] = {"name": "ball", "type": "bearing_ball", "size_mm": 1.0, "axis_wander_deg": {"uniform": [5, 30]},
                       "spin_slip": {"uniform": [0.03, 0.3]}}
    faults = [s.scenario.faults[0] for s in plan(manifest_from_dict(d)) if s.label_name == "ball"]
    assert faults and all(np.radians(5) <= f.axis_wander <= np.radians(30) and 0.03 <= f.spin_slip <= 0.3
                          for f in faults)
    d["classes"][1] = {"name": "ball", "type": "bearing_ball", "size_mm": 1.0}
    plain = [s.scenario.faults[0] for s in plan(manifest_from_dict(d)) if s.label_name == "ball"]
    assert all(f.axis_wander == pytest.approx(BearingFault("bearing_ball", "x").axis_wander, rel=1e-9)
               and f.spin_slip == 0.1 for f in plain)
    assert problems(lambda b: b["classes"].__setitem__(1, {**d["classes"][1], "spin_slip": {"uniform": [0.1, 1.5]}})) == [
        "classes[1].spin_slip: must be in [0, 1), got 1.5 (at the high end of uniform [0.1, 1.5])"]
    assert any("spin_slip" in p for p in problems(setter("classes/1/spin_slip", 0.1)))  # an outer race takes none


def test_race_damage_reaches_every_bearing_fault_in_micrometres_and_is_checked():
    """``race_damage_um``: in um, on ball and race faults alike, 0 when absent, negative values refused
    at either end of a distribution."""
    d = copy.deepcopy(BASE)
    d["classes"][1] = {"name": "ball", "type": "bearing_ball", "size_mm": 1.0, "race_damage_um": {"log_uniform": [0.01, 0.05]}}
    faults = [s.scenario.faults[0] for s in plan(manifest_from_dict(d)) if s.label_name == "ball"]
    assert faults and all(0.01e-6 <= f.race_damage <= 0.05e-6 for f in faults)
    d["classes"][1] = {"name": "outer", "type": "bearing_outer_race", "race_damage_um": 0.02}
    assert {s.scenario.faults[0].race_damage for s in plan(manifest_from_dict(d)) if s.label_name == "outer"} == {0.02e-6}
    assert all(f.race_damage is None for s in plan(manifest_from_dict(copy.deepcopy(BASE))) for f in s.scenario.faults
               if isinstance(f, BearingFault))  # the physics' default
    assert problems(setter("classes/1/race_damage_um", {"uniform": [-0.01, 0.02]})) == [
        "classes[1].race_damage_um: must be >= 0, got -0.01 um (at the low end of uniform [-0.01, 0.02])"]


def test_a_ball_defect_latitude_in_degrees_within_the_hemisphere():
    d = copy.deepcopy(BASE)
    d["classes"][1] = {"name": "ball", "type": "bearing_ball", "size_mm": 1.0, "latitude_deg": {"uniform": [-60, 60]}}
    faults = [s.scenario.faults[0] for s in plan(manifest_from_dict(d)) if s.label_name == "ball"]
    assert faults and all(abs(f.latitude) <= np.radians(60) for f in faults) and len({f.latitude for f in faults}) > 1
    assert problems(lambda b: b["classes"].__setitem__(1, {**d["classes"][1], "latitude_deg": {"uniform": [0, 95]}})) == [
        "classes[1].latitude_deg: 95 deg must be within +-90 deg (at the high end of uniform [0, 95])"]


def test_validate_refuses_two_faults_on_one_tooth():
    """A class whose faults share a tooth passed validation and failed at build time."""
    two = {"schema_version": 1, "name": "ovl", "seed": 0, "machine": {"preset": "unsw_spur_gearbox"},
           "signal": {"duration_s": 0.1}, "samples_per_class": 1,
           "classes": [{"name": "two", "faults": [
               {"type": "gear_crack", "gear": "wheel", "tooth": 1, "n_teeth": 3, "severity": 0.3},
               {"type": "gear_spall", "gear": "wheel", "tooth": 3, "severity": 0.3}]}]}
    with pytest.raises(ManifestError, match=r"classes\[0\].*faults\[1\]\.tooth: tooth 3 already has a fault \(faults\[0\]\)"):
        manifest_from_dict(two)
    two["classes"][0]["faults"][1]["tooth"] = 4
    assert manifest_from_dict(two).classes[0].name == "two"

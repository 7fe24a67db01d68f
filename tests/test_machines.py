"""Machine presets, SI conversion, overrides and validation messages."""
import dataclasses
import json
import math
import typing

import pytest
import yaml

from datagen.machines import schema
from datagen.machines.load import (
    PRESET_DIR,
    SPEC,
    MachineError,
    describe_machine,
    list_presets,
    load_machine,
    machine_from_dict,
)
from datagen.machines.schema import machine_to_dict
from datagen.machines.write import machine_yaml
from datagen.units import parse_quantity


def write_variant(tmp_path, edit, preset="unsw_spur_gearbox"):
    """A copy of a preset (YAML anchors expanded) changed by ``edit(raw)``, as a file path."""
    raw = json.loads(json.dumps(yaml.safe_load((PRESET_DIR / f"{preset}.yaml").read_text(encoding="utf-8"))))
    edit(raw)
    path = tmp_path / "variant.yaml"
    path.write_text(yaml.safe_dump(raw), encoding="utf-8")
    return str(path)


def problems(excinfo) -> list[str]:
    return [line.strip() for line in str(excinfo.value).splitlines()[1:]]


@pytest.mark.parametrize("name", ["unsw_spur_gearbox", "bearing_rig"])
def test_presets_load(name):
    assert name in list_presets()
    m = load_machine(name)
    assert m.name == name and m.description
    assert all(len([b for b in m.bearings.values() if b.shaft == s]) == 2 for s in m.shafts)


def test_si_conversion():
    m = load_machine()
    b = m.bearings["input_de"]
    assert b.ball_diameter == 0.00712
    assert b.pitch_diameter == 0.0385
    assert b.radial_clearance == pytest.approx(5e-6)
    assert b.pedestal.resonator_frequency == 15e3
    assert m.gears["pinion"].pressure_angle == pytest.approx(math.radians(20))
    assert m.gears["pinion"].mass is None
    assert m.shafts["input"].material.young == 206e9
    assert m.meshes[0].backlash == pytest.approx(100e-6)
    assert m.sensors["casing_above_output_de"].sensitivity == pytest.approx(0.1 / 9.80665)
    assert m.casing.modes[0].frequency == 1200.0
    assert m.operating.fs_out == 48e3
    rig = load_machine("bearing_rig")
    assert rig.operating.speed_hz == pytest.approx(29.95)  # 1797 rpm
    assert rig.bearings["nde"].position == 0.25
    assert not rig.gears and not rig.meshes


def test_default_geometry_gives_the_published_bearing_frequencies():
    m = load_machine()
    b, fr = m.bearings["output_de"], m.operating.speed_hz
    r = b.ball_diameter / b.pitch_diameter * math.cos(b.contact_angle)
    assert b.n_balls * fr / 2 * (1 - r) == pytest.approx(48.90, abs=0.01)  # BPFO
    assert b.n_balls * fr / 2 * (1 + r) == pytest.approx(71.10, abs=0.01)  # BPFI, IMAC p.400
    assert m.gears["pinion"].n_teeth * fr == 320.0  # GMF


def test_every_float_field_has_a_dimension():
    for cls in SPEC | {schema.Machine: {}, schema.Casing: {}}:
        for f in dataclasses.fields(cls):
            hint = typing.get_type_hints(cls)[f.name]
            if hint in (float, float | None):
                assert SPEC[cls][f.name][0], f"{cls.__name__}.{f.name}"


def test_overrides_as_dict_and_strings():
    m = load_machine("unsw_spur_gearbox", {"bearings.input_de.n_balls": 9, "operating.speed_hz": "1800 rpm"})
    assert m.bearings["input_de"].n_balls == 9
    assert m.bearings["input_nde"].n_balls == 12  # anchors in the YAML do not share overrides
    assert m.operating.speed_hz == 30.0
    m = load_machine(
        "bearing_rig",
        [
            "bearings.de.ball_diameter=7.5 mm",
            "bearings.de.pedestal.mass=3",
            "bearings.de.self_aligning=true",
            "shafts.rotor.material.young=200 GPa",
            "torsion.links.1.stiffness=1e4",
            "sensors.de_accel.node=nde.resonator",
            "operating.radial_load_position=none",
        ],
    )
    de = m.bearings["de"]
    assert (de.ball_diameter, de.pedestal.mass, de.self_aligning) == (0.0075, 3.0, True)
    assert m.shafts["rotor"].material.young == 200e9
    assert m.bearings["nde"].material.young == 208e9  # the shared material itself is unchanged
    assert m.torsion.links[1].stiffness == 1e4
    assert m.sensors["de_accel"].node == "nde.resonator"
    assert m.operating.radial_load_position is None


def test_override_of_a_shared_material_and_of_a_default():
    m = load_machine("bearing_rig", {"materials.steel.density": 7800, "bearings.de.row_stagger": 0.5})
    assert {b.material.density for b in m.bearings.values()} == {7800.0}
    assert m.bearings["de"].row_stagger == 0.5


def test_unknown_override_path_lists_valid_keys():
    with pytest.raises(MachineError) as e:
        load_machine(overrides={"bearings.input_de.n_ball": 9})
    (msg,) = problems(e)
    assert msg.startswith("bearings.input_de: unknown key 'n_ball'")
    assert "n_balls" in msg and "pitch_diameter" in msg
    with pytest.raises(MachineError, match="bearings: unknown key 'de'.*input_de, input_nde"):
        load_machine(overrides={"bearings.de.n_balls": 9})
    with pytest.raises(MachineError, match=r"torsion.links: unknown key '9'.*valid: 0, 1, 2"):
        load_machine(overrides={"torsion.links.9.stiffness": 1.0})
    with pytest.raises(MachineError, match="bearings.input_de.pedestal: is a group"):
        load_machine(overrides={"bearings.input_de.pedestal": 1.0})


def test_override_type_and_unit_errors():
    with pytest.raises(MachineError) as e:
        load_machine(overrides=["bearings.input_de.n_balls=9.5", "operating.speed_hz=10 mm",
                                "bearings.input_de.self_aligning=maybe", "noequals"])
    assert problems(e) == [
        "overrides: expected KEY=VALUE, got 'noequals'",
        "bearings.input_de.n_balls: expected an integer, got '9.5'",
        "bearings.input_de.self_aligning: expected true or false, got 'maybe'",
        "operating.speed_hz: unit 'mm' is a length, expected a frequency (Hz, kHz, rpm)",
    ]


def test_out_of_range_values_name_their_path():
    cases = {
        "bearings.input_de.n_balls": (2, "must be >= 3"),
        "gears.pinion.n_teeth": (5, "must be >= 6"),
        "materials.steel.poisson": (0.5, "must be in [0, 0.5)"),
        "bearings.input_de.contact_angle": ("90 deg", "must be in [0, 90) deg"),
        "bearings.input_de.slip": (0.3, "must be in [0, 0.2]"),
        "operating.speed_hz": (0, "must be > 0"),
        "operating.load_nm": (-1, "must be >= 0"),
        "operating.radial_load_n": (-1, "must be >= 0"),
        "shafts.input.length": ("-1 mm", "must be > 0"),
        "shafts.input.unbalance": ("-1 g*mm", "must be >= 0"),
        "background.force_density": (-1, "must be >= 0"),
        "sensors.casing_x.path.gain": (-1, "must be >= 0"),
        "sensors.casing_x.adc_bits": (4, "must be 0 (off) or in [8, 32]"),
        "bearings.input_de.surface.waviness_orders": (1, "must be >= 2"),
        "sensors.casing_x.path.housing.density_exponent": (3, "must be in [0, 3)"),
        "sensors.casing_x.path.housing.modal_mass": ("0 kg", "must be > 0"),
        "sensors.casing_x.path.housing.force_density": (-0.1, "must be >= 0"),
    }
    for path, (value, reason) in cases.items():
        with pytest.raises(MachineError) as e:
            load_machine(overrides={path: value})
        assert problems(e)[0].startswith(f"{path}: {reason}"), problems(e)


def test_cross_checks():
    cases = [  # a list: one path may have several checks
        ("bearings.input_de.ball_diameter", "40 mm", "bearings.input_de.ball_diameter: must be smaller than pitch"),
        ("bearings.input_de.radial_clearance", "8 mm", "bearings.input_de.radial_clearance: must be smaller than ball"),
        ("bearings.input_de.shaft", "spindle", "bearings.input_de.shaft: unknown shaft 'spindle'"),
        ("bearings.input_nde.position", "0.2", "bearings.input_nde.position: 0.2 m lies beyond shaft 'input'"),
        ("gears.wheel.shaft", "input", "meshes.0: driver and driven are both on shaft 'input'"),
        ("gears.wheel.module", "4 mm", "meshes.0: pinion and wheel need equal module and pressure angle"),
        ("meshes.0.driven", "gear9", "meshes.0.driven: unknown gear 'gear9'"),
        ("torsion.links.0.a", "nowhere", "torsion.links.0.a: 'nowhere' is neither a rotor nor a gear"),
        ("torsion.motor", "pinion", "torsion.motor: unknown rotor 'pinion'"),
        ("sensors.casing_x.node", "input_de.race", "sensors.casing_x.node: 'input_de.race' is not"),
        ("sensors.casing_above_output_de.direction", "x", "sensors.casing_above_output_de.direction: a resonator"),
        ("casing.modes.0.direction", "y", "casing.modes.1.direction: a second mode in direction 'y'"),
        ("tacho_shaft", "motor", "tacho_shaft: unknown shaft 'motor'"),
        ("bearings.input_de.radial_clearance", "-10 um", "bearings.input_de.radial_clearance: a preload"),
        ("shafts.input.unbalance_position", "200 mm", "shafts.input.unbalance_position: 0.2 m lies beyond"),
        ("sensors.casing_x.path.f_min", "30 kHz", "sensors.casing_x.path.f_min: 30000 Hz must lie below f_max"),
        ("sensors.casing_x.path.housing.n_modes", 10, "sensors.casing_x.path.housing.n_modes: housing modes are "
         "driven by a bearing pedestal's force, and 'casing' is not a bearing's node"),
        ("sensors.casing_x.path.housing.force_density", 0.01, "sensors.casing_x.path.housing.force_density: drives "
         "the housing's modes, and n_modes is 0"),
    ]
    for path, value, start in cases:
        with pytest.raises(MachineError) as e:
            load_machine(overrides={path: value})
        assert any(p.startswith(start) for p in problems(e)), (path, problems(e))


def test_each_shaft_with_bearings_has_two(tmp_path):
    path = write_variant(tmp_path, lambda raw: raw["bearings"].pop("output_nde"))
    with pytest.raises(MachineError, match="shafts.output: has 1 bearing"):
        load_machine(path)


def test_unlinked_rotor_is_reported(tmp_path):
    path = write_variant(tmp_path, lambda raw: raw["torsion"]["links"].pop())
    with pytest.raises(MachineError, match="torsion: load not connected to the motor rotor 'motor'"):
        load_machine(path)


def test_yaml_problems_are_all_reported_at_once(tmp_path):
    def edit(raw):
        raw["bearings"]["input_de"]["ball_diameter"]["unit"] = "mmm"
        raw["bearings"]["input_de"]["balls"] = 12
        raw["shafts"]["input"]["length"] = 0.15
        del raw["gears"]["wheel"]["face_width"]["source"]
        del raw["operating"]["speed_hz"]
        raw["gears"]["pinion"]["material"] = "bronze"

    with pytest.raises(MachineError) as e:
        load_machine(write_variant(tmp_path, edit))
    found = problems(e)
    assert str(e.value).startswith(f"machine '{tmp_path / 'variant.yaml'}': 6 problems:")
    expected = [
        "shafts.input.length: a physical quantity needs {value, unit, source}",
        "gears.pinion.material: unknown material 'bronze'; materials: steel",
        "gears.wheel.face_width: a value is {value, unit, source}; missing source",
        "bearings.input_de.balls: unknown key; did you mean 'n_balls'? (valid: shaft, position, n_balls",
        "bearings.input_de.ball_diameter: unknown unit 'mmm'; known: m, mm",
        "operating.speed_hz: missing",
    ]
    assert len(found) == len(expected)
    for start in expected:
        assert any(p.startswith(start) for p in found), (start, found)


def test_safe_load_refuses_python_tags(tmp_path):
    path = tmp_path / "evil.yaml"
    path.write_text("name: !!python/object/apply:os.system ['echo hacked']\n", encoding="utf-8")
    with pytest.raises(MachineError, match="only plain YAML data is allowed"):
        load_machine(str(path))


def test_a_key_given_twice_in_a_preset_is_refused(tmp_path):
    """Presets were read by yaml.safe_load, which keeps the last of two equal keys: a copied block
    with one value changed silently won. Manifests and presets share one loader now."""
    text = (PRESET_DIR / "unsw_spur_gearbox.yaml").read_text(encoding="utf-8")
    path = tmp_path / "twice.yaml"
    path.write_text(text.replace("gears:\n", "gears:\n  wheel: {}\n", 1), encoding="utf-8")
    with pytest.raises(MachineError, match="found duplicate key 'wheel' at line"):
        load_machine(str(path))
    path.write_text(text, encoding="utf-8")
    assert load_machine(str(path)) == load_machine("unsw_spur_gearbox")  # anchors and merge keys still work


def test_unknown_preset_and_missing_file(tmp_path):
    with pytest.raises(MachineError, match="unknown machine preset 'nope'; presets: bearing_rig, mfpt_rig, uestc_rig, unsw_spur_gearbox"):
        load_machine("nope")
    with pytest.raises(MachineError, match="cannot read machine file"):
        load_machine(str(tmp_path / "missing.yaml"))


def test_machine_to_dict_round_trips_through_json():
    for name in list_presets():
        m = load_machine(name)
        d = machine_to_dict(m)
        assert json.loads(json.dumps(d)) == d
        assert d["bearings"][next(iter(m.bearings))]["ball_diameter"] == next(iter(m.bearings.values())).ball_diameter
        assert machine_from_dict(json.loads(json.dumps(d))) == m


def test_a_fixed_path_mode_lies_below_the_output_nyquist_frequency():
    d = machine_to_dict(load_machine())
    d["sensors"]["casing_x"]["path"]["modes"] = [{"frequency": 30e3, "damping_ratio": 0.02, "participation": 1.0}]
    with pytest.raises(MachineError, match="sensors.casing_x.path.modes.0.frequency: 30000 Hz must lie below the "
                                           "output Nyquist frequency"):
        machine_from_dict(d)


@pytest.mark.parametrize("name", list_presets())
def test_a_written_machine_loads_back_the_same_with_its_sources(name, tmp_path):
    d = machine_to_dict(load_machine(name))
    sensor = next(iter(d["sensors"]))
    d["sensors"][sensor]["path"]["modes"] = [{"frequency": 2e3, "damping_ratio": 0.02, "participation": 0.5}]
    machine = machine_from_dict(d)
    sources = {path: source for path, _, unit, source in describe_machine(name) if unit}  # quantities
    sources[f"sensors.{sensor}.path.modes.0.frequency"] = "fitted"
    path = tmp_path / "m.yaml"
    path.write_text(machine_yaml(machine, sources, "a machine\nwritten back"))
    assert path.read_text().startswith("# a machine\n# written back\n")
    assert load_machine(str(path)) == machine
    again = {p: source for p, _, _, source in describe_machine(str(path))}
    assert [p for p, s in sources.items() if s and again[p] != s] == []
    assert again[f"sensors.{sensor}.path.modes.0.damping_ratio"] == "schema default"


def test_machine_from_dict_validates():
    d = machine_to_dict(load_machine())
    d["bearings"]["input_de"]["n_balls"] = 1
    with pytest.raises(MachineError, match="bearings.input_de.n_balls: must be >= 3"):
        machine_from_dict(d)


def test_describe_machine_gives_units_and_sources():
    rows = {path: (value, unit, source) for path, value, unit, source in
            describe_machine("unsw_spur_gearbox", {"bearings.input_de.n_balls": 11})}
    assert rows["bearings.input_de.ball_diameter"] == (0.00712, "m", "[V] IMAC p.400")
    assert rows["bearings.input_de.n_balls"] == (11, "-", "override")
    assert rows["shafts.input.material.young"][1:] == ("Pa", "[A] through-hardened gear/bearing steel (notes 3.5)")
    assert rows["operating.gravity"] == (False, "", "schema default")
    assert rows["torsion.links.0.stiffness"][:2] == (1e3, "N*m/rad")


def test_parse_quantity():
    assert parse_quantity("7.12 mm") == 0.00712
    assert parse_quantity("1800rpm") == 30.0
    assert parse_quantity("0.5") == 0.5
    assert parse_quantity("2e3 N/mm", "stiffness") == 2e6
    with pytest.raises(ValueError, match="expected a length"):
        parse_quantity("3 Hz", "length")
    with pytest.raises(ValueError, match="unknown unit 'furlong'"):
        parse_quantity("3 furlong")

"""The pure parts of the scripts the docs run (docs/scripts): they need public data to run whole, which
users' clones do not have, so their pieces are checked on synthetic input."""
import csv
import importlib.util
from pathlib import Path

import numpy as np
import pytest
from scipy.io import savemat

SCRIPTS = Path(__file__).resolve().parents[1] / "docs" / "scripts"


def _script(name: str):
    spec = importlib.util.spec_from_file_location(name, SCRIPTS / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_calibrated_manifest_takes_the_classes_and_only_the_fault_side_ranges():
    cal = _script("calibrate_uestc")
    calibrated = {"name": "c", "seed": 0, "classes": [{"name": "healthy", "type": "healthy"}],
                  "operating_conditions": {"speed_hz": {"uniform": [12, 27]}, "load_nm": {"uniform": [0, 0.1]}},
                  "randomize": {"sensors.accel.path.modes.0.frequency": {"uniform": [700, 900]},
                                "background.force_density": {"log_uniform": [1e-4, 5e-4]}}}
    faults = {"seed": 2025, "samples_per_class": 80, "classes": [{"name": "ball", "type": "bearing_ball"}],
              "operating_conditions": {"speed_hz": {"uniform": [13, 25.5]}, "radial_load_n": {"log_uniform": [10, 400]}},
              "randomize": {"bearings.*.radial_clearance": {"uniform": ["-1 um", "5 um"]},
                            "bearings.test.slip": {"uniform": [0.005, 0.02]},
                            "sensors.*.path.n_modes": {"choice": [6, 9]},
                            "background.force_density": {"log_uniform": [3e-4, 3e-3]},
                            "bearings.*.surface.roughness": {"log_uniform": ["0.0003 um", "0.003 um"]}}}
    out = cal.with_classes(calibrated, faults)
    assert out["classes"] == faults["classes"] and out["seed"] == 2025 and out["samples_per_class"] == 80
    assert out["operating_conditions"] == {"speed_hz": {"uniform": [12, 27]}, "load_nm": {"uniform": [0, 0.1]},
                                           "radial_load_n": {"log_uniform": [10, 400]}}  # the fitted speeds stay
    assert out["randomize"] == {**calibrated["randomize"], "bearings.*.radial_clearance": {"uniform": ["-1 um", "5 um"]},
                                "bearings.test.slip": {"uniform": [0.005, 0.02]}}  # fitted values not overridden
    assert calibrated["classes"] == [{"name": "healthy", "type": "healthy"}]  # inputs untouched


@pytest.mark.parametrize("every", [False, True])
def test_the_test_set_holds_only_the_second_halves_the_calibration_did_not_see(tmp_path, every):
    """Healthy recordings' second halves (calibrate_uestc.py), or every one's (calibrate_mfpt.py, unlabelled)."""
    s2r = _script("sim_to_real")
    x = np.arange(1001.0)
    rows = []
    for name, label in (("N_1000_1", "healthy"), ("I_1000_1", "inner_race")):
        savemat(tmp_path / f"{name}.mat", {"Data": x[:, None], "SampleFrequency": 20000.0})
        rows.append({"file": str(tmp_path / f"{name}.mat"), "label": label, "fault_type": label, "speed_hz": "16.7"})
    listing = tmp_path / "listing.csv"
    with open(listing, "w", newline="") as f:
        w = csv.DictWriter(f, list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    out = list(csv.DictReader(open(s2r.second_half_listing(listing, tmp_path / "halves", "SampleFrequency", "Data",
                                                          every))))
    assert [r["sample_id"] for r in out] == ["N_1000_1", "I_1000_1"]
    healthy, inner = (np.load(r["file"]) for r in out)
    assert np.array_equal(healthy, x[500:]) and np.array_equal(inner, x[500:] if every else x)  # not [0, 500)
    assert float(out[0]["start_s"]) == pytest.approx(500 / 20000)
    assert float(out[1]["start_s"]) == pytest.approx(500 / 20000 if every else 0)


def test_the_mfpt_calibration_imports_the_first_halves_and_keeps_the_load_zone_ranges(tmp_path, monkeypatch):
    cal = _script("calibrate_mfpt")
    data = tmp_path / "data"
    data.mkdir()
    for name in ("InnerRaceFault_vload_1", "OuterRaceFault_vload_2"):
        savemat(data / f"{name}.mat", {"bearing": {"gs": np.arange(1001.0)[:, None], "sr": 48828.0}})
    calls = []
    monkeypatch.setattr(cal, "run", lambda cmd: calls.append([str(c) for c in cmd]))
    with pytest.raises(FileNotFoundError):  # the fake run writes no report
        cal.main(["--data", str(data), "--work", str(tmp_path / "work")])
    imported, calibrated = calls[0], calls[1]
    assert imported[imported.index("--length") + 1] == "500" and imported[imported.index("--scale") + 1] == "9.80665"
    assert "--unlabelled" in calibrated and calibrated[calibrated.index("--machine") + 1] == "mfpt_rig"
    labels = [r["label"] for r in csv.DictReader(open(tmp_path / "work" / "mfpt.csv"))]
    assert labels == ["inner_race", "outer_race"]
    assert any(r.match("bearings.test.surface.ovality") for r in cal.OVALITY_SIDE)


def test_a_manifest_variant_changes_only_its_rate_and_seed(tmp_path):
    import yaml

    s2r = _script("sim_to_real")
    source = SCRIPTS.parents[1] / "manifests" / "uestc_bearing_sim.yaml"
    original = yaml.safe_load(source.read_text())
    copy = yaml.safe_load(s2r.manifest_variant(source, tmp_path / "m.yaml", fs_out=12000.0).read_text())
    assert copy["signal"]["fs_out"] == 12000.0 and original["signal"]["fs_out"] == 20000
    redrawn = yaml.safe_load(s2r.manifest_variant(source, tmp_path / "m.yaml", seed=7).read_text())
    assert redrawn["seed"] == 7 != original["seed"]
    copy["signal"]["fs_out"], redrawn["seed"] = original["signal"]["fs_out"], original["seed"]
    assert copy == original == redrawn

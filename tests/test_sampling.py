"""The sample plan: distributions (support, mean, spread), grids, determinism, interleaving, counts and
splits (fractions per class, held-out conditions only in test)."""
import copy
import json
import math
from collections import Counter
from pathlib import Path

import numpy as np
import pytest
from scipy import stats

from datagen.dataset.manifest import load_manifest, manifest_from_dict, manifest_hash
from datagen.dataset.sampling import (Choice, Fixed, Grid, LogUniform, Scaled, TruncatedNormal, Uniform, apportion,
                                      plan, sample, split_counts)
from datagen.dataset.spec import SampleSpec

MANIFESTS = Path(__file__).resolve().parents[1] / "manifests"
N = 20000


def base(**changes) -> dict:
    d = {
        "schema_version": 1, "name": "t", "seed": 7,
        "machine": {"preset": "unsw_spur_gearbox"}, "signal": {"duration_s": 1.0},
        "samples_per_class": 6,
        "classes": [{"name": "healthy", "type": "healthy"},
                    {"name": "outer", "type": "bearing_outer_race", "size_mm": {"uniform": [0.5, 2.0]}},
                    {"name": "crack", "type": "gear_crack", "severity": {"choice": [0.2, 0.4]}}],
    }
    d.update(changes)
    return d


def draws(dist, n=N, seed=0):
    rng = np.random.default_rng(seed)
    return np.array([dist.draw(rng) for _ in range(n)])


# --------------------------------------------------------------------------- distributions


@pytest.mark.parametrize("dist, mean, std", [
    (Uniform(2.0, 5.0), 3.5, 3.0 / math.sqrt(12)),
    (LogUniform(1.0, 100.0), 99.0 / math.log(100.0), None),
    (TruncatedNormal(1.0, 0.5, 0.2, 1.3), stats.truncnorm.mean(-1.6, 0.6, 1.0, 0.5),
     stats.truncnorm.std(-1.6, 0.6, 1.0, 0.5)),
    (TruncatedNormal(0.0, 1.0, 3.0, 4.0), stats.truncnorm.mean(3, 4), stats.truncnorm.std(3, 4)),  # far tail
    (TruncatedNormal(10.0, 2.0), 10.0, 2.0),
    (Scaled(15e3, Uniform(0.9, 1.1)), 15e3, 15e3 * 0.2 / math.sqrt(12)),
])
def test_continuous_draws_lie_in_the_support_with_the_right_mean_and_spread(dist, mean, std):
    x = draws(dist)
    lo, hi = dist.support()
    assert x.min() >= lo and x.max() <= hi
    sem = x.std() / math.sqrt(len(x))
    assert abs(x.mean() - mean) < 5 * sem
    if std is not None:
        assert x.std() == pytest.approx(std, rel=0.03)


def test_log_uniform_is_uniform_in_the_logarithm():
    x = np.log10(draws(LogUniform(0.01, 100.0)))
    assert x.mean() == pytest.approx(0.0, abs=0.05) and x.std() == pytest.approx(4 / math.sqrt(12), rel=0.03)


def test_choice_frequencies_follow_the_weights_and_fixed_is_fixed():
    x = draws(Choice((1, 2, 3), (0.5, 0.3, 0.2)))
    freq = Counter(x.tolist())
    assert set(freq) == {1, 2, 3}
    for v, p in ((1, 0.5), (2, 0.3), (3, 0.2)):
        assert abs(freq[v] / N - p) < 5 * math.sqrt(p * (1 - p) / N)
    assert set(draws(Choice(("a", "b")), 2000).tolist()) == {"a", "b"}
    assert set(draws(Fixed(4.2), 10).tolist()) == {4.2}


def test_distributions_scale_to_si():
    assert Uniform(0.5, 2.0).scaled(1e-3) == Uniform(0.0005, 0.002)
    assert TruncatedNormal(1.0, 0.1, 0.5, 1.5).scaled(2.0) == TruncatedNormal(2.0, 0.2, 1.0, 3.0)
    assert Grid((1.0, 2.0)).scaled(1e-3).values == (0.001, 0.002)
    json.dumps([d.to_dict() for d in (Uniform(1, 2), TruncatedNormal(0, 1), Choice((1, 2), (0.5, 0.5)), Grid((1,)))],
               allow_nan=False)


def test_apportion_is_exact_and_proportional():
    assert apportion(10, [0.7, 0.15, 0.15]) == [7, 2, 1]
    assert apportion(100, [1, 1, 2]) == [25, 25, 50]
    assert sum(apportion(997, [0.3, 0.3, 0.4])) == 997


# ------------------------------------------------------------------------------------ plan


def test_plan_values_lie_in_the_manifest_supports():
    m = load_manifest(MANIFESTS / "quickstart.yaml")
    specs = plan(m)
    assert len(specs) == m.n_samples == 96 and all(isinstance(s, SampleSpec) for s in specs)
    speeds = np.array([s.scenario.speed.speed_hz for s in specs])
    loads = np.array([s.scenario.load.load_nm for s in specs])
    assert speeds.min() >= 8 and speeds.max() <= 12 and loads.min() >= 30 and loads.max() <= 70
    assert speeds.std() > 0.5  # actually spread, not stuck at one value
    res = [v for s in specs for k, v in s.machine_overrides.items() if k.endswith("resonator_frequency")]
    assert len(res) == 96 * 4 and min(res) >= 13.5e3 and max(res) <= 16.5e3
    for s in specs:
        assert s.machine_overrides["operating.fs_out"] == 48000.0
        assert 0.85 <= s.noise.gain <= 1.15 and 0.01 <= s.noise.coloured_level <= 0.2
        assert [t.frequency_hz / s.noise.line[0].frequency_hz for t in s.noise.line] == [1, 2, 3]
        assert len(s.noise.interference) <= 2 and all(45 <= t.frequency_hz <= 5000 for t in s.noise.interference)
        if s.label_name == "outer_race":
            f = s.scenario.faults[0]
            assert f.bearing == "output_de" and 0.5e-3 <= f.size <= 2e-3 and 0.05e-3 <= f.depth <= 0.2e-3
            assert -math.pi / 6 - 1e-12 <= f.angle <= math.pi / 6 + 1e-12
        if s.label_name == "outer_race_extended":
            f = s.scenario.faults[0]
            assert f.extent == "extended" and math.radians(30) <= f.arc <= math.radians(60)
        if s.label_name == "gear_missing_tooth":
            assert s.scenario.faults[0].gear == "wheel" and s.scenario.faults[0].tooth == 0


def test_plan_is_deterministic_and_any_sample_regenerates_alone():
    m1 = load_manifest(MANIFESTS / "quickstart.yaml")
    m2 = load_manifest(MANIFESTS / "quickstart.yaml")
    p = plan(m1)
    assert p == plan(m2) == plan(m1)
    for i in (0, 1, 17, 50, 95):
        fresh = load_manifest(MANIFESTS / "quickstart.yaml")  # nothing cached
        assert sample(fresh, i) == p[i]
    with pytest.raises(IndexError):
        sample(m1, 96)


def test_sample_streams_depend_on_the_seed_and_the_index():
    a = plan(manifest_from_dict(base()))
    b = plan(manifest_from_dict(base(seed=8)))
    assert a[1].scenario != b[1].scenario
    assert a[1].scenario.faults[0].size != a[4].scenario.faults[0].size
    assert [s.sample_id for s in a[:3]] == ["t-0000000", "t-0000001", "t-0000002"]


def test_classes_interleave_so_a_prefix_is_balanced():
    m = load_manifest(MANIFESTS / "quickstart.yaml")
    p = plan(m)
    assert [s.label for s in p[:8]] == list(range(8))
    assert [s.label_name for s in p[:8]] == list(m.label_names)
    assert m.label_map == {name: i for i, name in enumerate(m.label_names)}
    d = base(samples_per_class=None)
    d["classes"][0]["count"], d["classes"][1]["count"], d["classes"][2]["count"] = 10, 20, 30
    del d["samples_per_class"]
    labels = [s.label for s in plan(manifest_from_dict(d))]
    assert Counter(labels) == {0: 10, 1: 20, 2: 30}
    for n in (6, 12, 30):  # every prefix roughly proportional
        c = Counter(labels[:n])
        assert all(abs(c[k] - n * w) <= 1.5 for k, w in ((0, 1 / 6), (1, 2 / 6), (2, 3 / 6)))


def test_balanced_counts_and_weighted_totals():
    m = manifest_from_dict(base(samples_per_class=5))
    assert [c.count for c in m.classes] == [5, 5, 5]
    d = base(total=100)
    del d["samples_per_class"]
    d["classes"][0]["weight"] = 2.0
    m = manifest_from_dict(d)
    assert [c.count for c in m.classes] == [50, 25, 25] and len(plan(m)) == 100
    d["total"] = 7
    assert [c.count for c in manifest_from_dict(d).classes] == [3, 2, 2]  # quotas 3.5, 1.75, 1.75
    bench = load_manifest(MANIFESTS / "benchmark.yaml")
    assert bench.n_samples >= 2000 and len({c.count for c in bench.classes}) == 1


def test_grid_cycles_evenly_and_grids_form_a_product():
    d = base(samples_per_class=12, operating_conditions={"load_nm": {"grid": [10, 20, 30]}})
    d["classes"][1]["size_mm"] = {"grid": [1.0, 2.0]}
    specs = plan(manifest_from_dict(d))
    for label in range(3):
        loads = [s.scenario.load.load_nm for s in specs if s.label == label]
        assert Counter(loads) == {10: 4, 20: 4, 30: 4}
        assert loads[:3] == [10, 20, 30]  # the first grid varies fastest
    pairs = Counter((s.scenario.load.load_nm, s.scenario.faults[0].size) for s in specs if s.label == 1)
    assert pairs == {(l, z): 2 for l in (10, 20, 30) for z in (0.001, 0.002)}


def test_fractions_are_stratified_per_class():
    m = load_manifest(MANIFESTS / "benchmark.yaml")
    counts = split_counts(m)
    for name in m.label_names:
        assert counts[name] == {"train": 210, "validation": 45, "test": 45}
    p = plan(m)
    assert {s.split for s in p} == {"train", "validation", "test"}


def test_held_out_values_go_to_test_only():
    m = load_manifest(MANIFESTS / "bearing_rig_faults.yaml")
    p = plan(m)
    held = [s for s in p if math.isclose(s.scenario.load.load_nm, 12.4)]
    assert len(held) == m.n_samples // 4  # one of four grid loads
    assert all(s.split == "test" for s in held)
    assert all(not math.isclose(s.scenario.load.load_nm, 12.4) for s in p if s.split in ("train", "validation"))
    assert {s.split for s in p if s.split != "test"} == {"train", "validation"}


def test_held_out_range_on_a_fault_size():
    d = base(samples_per_class=40, splits={"fractions": {"train": 0.8, "validation": 0.1, "test": 0.1},
                                           "held_out": {"field": "size_mm", "range": [1.5, 2.0]}})
    specs = plan(manifest_from_dict(d))
    outer = [s for s in specs if s.label_name == "outer"]
    big = [s for s in outer if s.scenario.faults[0].size >= 1.5e-3]
    assert big and all(s.split == "test" for s in big)
    assert all(s.scenario.faults[0].size < 1.5e-3 for s in outer if s.split != "test")
    assert any(s.split == "test" for s in specs if s.label_name == "healthy")  # fractions for the others


def test_resolved_dict_is_json_and_replans_identically():
    m = load_manifest(MANIFESTS / "bearing_rig_faults.yaml")
    data = json.loads(json.dumps(m.to_dict(), allow_nan=False))
    assert data["label_map"]["healthy"] == 0 and data["machine"]["resolved"]["name"] == "bearing_rig"
    assert data["signal"]["fs_out"] == 48000.0
    fault = data["classes"][1]["faults"][0]
    assert fault["size"] == {"fixed": 0.000178} and fault["depth"] == {"fixed": 0.00028}
    again = manifest_from_dict(data)
    assert plan(again) == plan(m) and manifest_hash(again) == manifest_hash(m)


def test_hash_is_stable_and_tracks_content_not_output():
    d = base()
    h = manifest_hash(manifest_from_dict(d))
    assert h == manifest_hash(manifest_from_dict(copy.deepcopy(d))) and len(h) == 64
    assert manifest_hash(manifest_from_dict(base(output="elsewhere"))) == h
    assert manifest_hash(manifest_from_dict(base(seed=8))) != h
    d2 = base()
    d2["classes"][1]["size_mm"] = {"uniform": [0.5, 2.1]}
    assert manifest_hash(manifest_from_dict(d2)) != h
    d3 = base()
    d3["classes"][1]["size_mm"] = {"uniform": ["0.5 mm", "2 mm"]}  # the same manifest spelt otherwise
    assert manifest_hash(manifest_from_dict(d3)) == h


def test_line_harmonics_and_shaft_orders_are_drawn_per_recording():
    m = manifest_from_dict(base(noise={
        "line": {"frequency_hz": {"choice": [50, 60]}, "harmonics": 3, "amplitude": {"uniform": [0.001, 0.004]}},
        "shaft_orders": {"orders": [1, 2, 3], "amplitude": {"log_uniform": [0.01, 0.1]}}}))
    specs = plan(m)
    fundamentals = Counter(s.noise.line[0].frequency_hz for s in specs)
    assert set(fundamentals) == {50.0, 60.0}
    for s in specs:
        f, a = s.noise.line[0].frequency_hz, s.noise.line[0].amplitude
        assert 0.001 <= a <= 0.004
        assert [(t.frequency_hz, t.amplitude) for t in s.noise.line] == [(f, a), (2 * f, a / 2), (3 * f, a / 3)]
        assert [o.order for o in s.noise.shaft_orders] == [1.0, 2.0, 3.0]
        assert all(0.01 <= o.amplitude <= 0.1 for o in s.noise.shaft_orders)
    assert len({s.noise.line[0].amplitude for s in specs}) == len(specs)  # drawn, not fixed
    assert len({s.noise.line[0].phase for s in specs}) == len(specs)
    assert plan(m) == specs and sample(m, 5) == specs[5]

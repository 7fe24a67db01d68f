# Tiny bearing-rig manifest for tests/test_runner.py: 3 classes x 3 recordings of 0.1 s.
schema_version: 1
name: tiny_rig
seed: 7
machine:
  preset: bearing_rig
fidelity: lpm
signal:
  duration_s: 0.1
  fs_out: 48000
samples_per_class: 3
classes:
  - {name: healthy, type: healthy}
  - {name: inner_race, type: bearing_inner_race, bearing: de, size_mm: {uniform: [0.2, 0.5]}, depth_mm: 0.28}
  - {name: outer_race, type: bearing_outer_race, bearing: de, size_mm: {uniform: [0.2, 0.5]}, depth_mm: 0.28}
operating_conditions:
  speed_hz: {uniform: [28, 30]}
  load_nm: {uniform: [1, 5]}
noise:
  coloured: {level: {log_uniform: [0.005, 0.05]}, exponent: {uniform: [0.0, 1.5]}}
randomize:
  bearings.*.radial_clearance: {uniform: ["2 um", "8 um"]}
splits:
  fractions: {train: 0.67, test: 0.33}

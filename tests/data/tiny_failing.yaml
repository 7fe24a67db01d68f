# Tiny bearing-rig manifest for tests/test_runner.py whose stiff samples diverge: the Hertz constant
# is drawn from a normal value and an absurdly stiff one (no integration step below max_internal_hz
# can follow it).
schema_version: 1
name: tiny_failing
seed: 1
machine:
  preset: bearing_rig
fidelity: lpm
signal:
  duration_s: 0.1
  fs_out: 34000
samples_per_class: 4
classes:
  - {name: healthy, type: healthy}
  - {name: outer_race, type: bearing_outer_race, bearing: de, size_mm: 0.3, depth_mm: 0.28}
operating_conditions:
  speed_hz: 29
  load_nm: 2
randomize:
  bearings.de.hertz_constant: {choice: [5.0e9, 1.0e22]}
splits:
  fractions: {train: 0.5, test: 0.5}

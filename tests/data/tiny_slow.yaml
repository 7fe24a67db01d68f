# Small gearbox manifest for the interruption tests of tests/test_runner.py: 16 half-second
# recordings in 16 shards of one row (8 per split), each slow enough that a build can be killed
# half way through.
schema_version: 1
name: tiny_slow
seed: 3
machine:
  preset: unsw_spur_gearbox
fidelity: lpm
signal:
  duration_s: 0.5
  fs_out: 48000
  sensors: [casing_above_output_de]
samples_per_class: 8
classes:
  - {name: healthy, type: healthy}
  - {name: gear_crack, type: gear_crack, severity: {uniform: [0.2, 0.6]}}
operating_conditions:
  speed_hz: {uniform: [8, 12]}
  load_nm: {uniform: [30, 70]}
noise:
  coloured: {level: {log_uniform: [0.005, 0.05]}, exponent: {uniform: [0.0, 1.5]}}
splits:
  fractions: {train: 0.5, test: 0.5}

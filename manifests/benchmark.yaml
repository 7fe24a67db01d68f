# Throughput benchmark: 2400 one-second 48 kHz recordings of the default machine (8 classes x 300),
# with the quickstart's classes, randomization and noise. About 2400 x 0.2-0.4 s of one core:
# some 5-8 minutes on 2 cores. Used for recordings per hour, 1 -> 2 job scaling, peak memory per
# worker and the share of wall time spent outside simulation.
#
#   datagen build manifests/benchmark.yaml --jobs 2
schema_version: 1
name: benchmark
description: >-
  Throughput benchmark: 2400 one-second recordings of the UNSW spur gearbox, 8 classes, randomized.
version: "1.0"
seed: 42
output: datasets/benchmark

machine:
  preset: unsw_spur_gearbox
fidelity: lpm

signal:
  duration_s: 1.0
  fs_out: 48000
  sensors: [casing_above_output_de, casing_x]

total: 2400                           # shared by weight: equal weights, 300 per class
classes:
  - {name: healthy, type: healthy}
  - {name: outer_race, type: bearing_outer_race, size_mm: {uniform: [0.5, 2.0]}, depth_mm: {uniform: [0.05, 0.2]}, angle_deg: {uniform: [-30, 30]}}
  - {name: inner_race, type: bearing_inner_race, size_mm: {uniform: [0.5, 2.0]}, depth_mm: {uniform: [0.05, 0.2]}, angle_deg: {uniform: [0, 360]}}
  - {name: ball, type: bearing_ball, size_mm: {uniform: [0.5, 2.0]}, depth_mm: {uniform: [0.05, 0.2]}, row: {choice: [0, 1]}}
  - {name: outer_race_extended, type: bearing_outer_race, extent: extended, arc_deg: {uniform: [30, 60]}, depth_mm: {uniform: [0.003, 0.008]}}
  - {name: gear_crack, type: gear_crack, severity: {uniform: [0.2, 0.6]}}
  - {name: gear_spall, type: gear_spall, severity: {uniform: [0.3, 0.8]}, spall_length_mm: {uniform: [0.5, 2.0]}}
  - {name: gear_missing_tooth, type: gear_missing_tooth}

operating_conditions:
  speed_hz: {uniform: [8, 12]}
  load_nm: {uniform: [30, 70]}

noise:
  # absolute background in m/s^2, the same for every class (noise relative to each recording's power
  # grew with the fault and was a class cue); the SNR is a derived column (snr_db)
  gain: {truncated_normal: {mean: 1.0, std: 0.05, low: 0.85, high: 1.15}}
  coloured: {level: {log_uniform: [0.01, 0.2]}, exponent: {uniform: [0.5, 1.5]}}
  line: {frequency_hz: {choice: [50, 60]}, harmonics: 3, amplitude: {log_uniform: [0.0005, 0.005]}}   # m/s^2 peak of 50/60 Hz
  interference: {count: {choice: [0, 1, 2]}, frequency_hz: {log_uniform: [45, 5000]}, amplitude: {log_uniform: [0.01, 0.3]}}

randomize:
  bearings.*.pedestal.resonator_frequency: {relative: 0.1}
  bearings.*.pedestal.resonator_damping_ratio: {uniform: [0.03, 0.08]}
  bearings.*.pedestal.stiffness: {relative: 0.2}
  bearings.*.radial_clearance: {uniform: ["2 um", "8 um"]}
  bearings.*.slip: {uniform: [0.01, 0.02]}
  casing.modes.*.frequency: {relative: 0.1}
  meshes.0.damping_ratio: {uniform: [0.03, 0.08]}

splits:
  fractions: {train: 0.7, validation: 0.15, test: 0.15}

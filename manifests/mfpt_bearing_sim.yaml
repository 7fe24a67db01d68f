# A bearing rig mirroring the MFPT/NICE test bearing (8 rollers of 0.235 in on a 1.245 in pitch,
# 25 Hz, 48,828 Hz), outer- and inner-race spalls at 0-300 lbs of radial load, with the transfer
# path randomized a priori (no range fitted to measured data). A classifier trained on it alone is
# evaluated on the real MFPT recordings in docs/training.md ("Simulated to measured").
#
#   datagen build manifests/mfpt_bearing_sim.yaml
schema_version: 1
name: mfpt_bearing_sim
description: Bearing rig with the MFPT bearing geometry, outer and inner race spalls, for sim-to-real evaluation on MFPT data.
seed: 1245
machine:
  preset: bearing_rig
  overrides:
    bearings.*.n_balls: 8
    bearings.*.ball_diameter: "0.235 in"
    bearings.*.pitch_diameter: "1.245 in"
fidelity: lpm
signal:
  duration_s: 1.0
  fs_out: 48828
samples_per_class: 60
classes:
  - {name: inner_race, type: bearing_inner_race, bearing: de, size_mm: {uniform: [0.3, 2.0]}, depth_mm: {uniform: [0.05, 0.3]}, angle_deg: {uniform: [0, 360]}}
  - {name: outer_race, type: bearing_outer_race, bearing: de, size_mm: {uniform: [0.3, 2.0]}, depth_mm: {uniform: [0.05, 0.3]}, angle_deg: {uniform: [-30, 30]}}
operating_conditions:
  speed_hz: 25
  load_nm: {uniform: [0.5, 5]}
  radial_load_n: {uniform: [100, 1400]}     # 0-300 lbs
noise:
  # absolute background in m/s^2, the same for every class (noise relative to each recording's power
  # grew with the fault and was a class cue); the SNR is a derived column (snr_db)
  gain: {uniform: [0.8, 1.2]}
  coloured: {level: {log_uniform: [0.01, 1.0]}, exponent: {uniform: [0.5, 1.5]}}
  line: {frequency_hz: {choice: [50, 60]}, harmonics: 3, amplitude: {log_uniform: [0.0005, 0.005]}}   # m/s^2 peak of 50/60 Hz
randomize:
  bearings.*.pedestal.resonator_frequency: {uniform: [3000, 20000]}
  bearings.*.pedestal.resonator_damping_ratio: {uniform: [0.02, 0.1]}
  bearings.*.pedestal.stiffness: {relative: 0.5}
  bearings.*.radial_clearance: {uniform: ["2 um", "20 um"]}
  bearings.*.slip: {uniform: [0.005, 0.02]}
  casing.modes.*.frequency: {relative: 0.3}
splits:
  fractions: {train: 0.8, val: 0.2}

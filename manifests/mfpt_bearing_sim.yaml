# The MFPT rig (mfpt_rig preset: the NICE test bearing, 8 rollers of 0.235 in on a 1.245 in pitch,
# 25 Hz, 48,828 Hz) with outer- and inner-race spalls at 0-300 lbs of radial load, the machine and
# its transfer path randomized a priori (no range fitted to measured data, except the bearing clearance
# and the outer race's ovality, set after the UESTC comparison:
# see their comments). A classifier trained on
# it alone is evaluated on the real MFPT recordings in docs/realism.md ("MFPT"). There is no healthy
# class: the MFPT baseline recordings are at another rate and the comparison holds the two faults.
#
#   datagen build manifests/mfpt_bearing_sim.yaml --jobs 2
schema_version: 1
name: mfpt_bearing_sim
description: MFPT rig (NICE bearing), outer and inner race spalls at 0-300 lbs, for sim-to-real evaluation on MFPT data.
version: "2.0"
seed: 1245
output: datasets/mfpt_bearing_sim
machine:
  preset: mfpt_rig
fidelity: lpm
signal:
  duration_s: 1.0
  fs_out: 48828
samples_per_class: 60
classes:
  - {name: inner_race, type: bearing_inner_race, bearing: test, size_mm: {uniform: [0.3, 2.0]}, depth_mm: {uniform: [0.05, 0.3]}, angle_deg: {uniform: [0, 360]}}
  - {name: outer_race, type: bearing_outer_race, bearing: test, size_mm: {uniform: [0.3, 2.0]}, depth_mm: {uniform: [0.05, 0.3]}, angle_deg: {uniform: [-30, 30]}}
operating_conditions:
  speed_hz: 25
  load_nm: {uniform: [0.5, 5]}
  radial_load_n: {uniform: [0, 1335]}     # 0-300 lbs on the test bearing
noise:
  # absolute background in m/s^2, the same for every class (noise relative to each recording's power
  # grew with the fault and was a class cue); the SNR is a derived column (snr_db)
  gain: {uniform: [0.8, 1.2]}
  coloured: {level: {log_uniform: [0.01, 1.0]}, exponent: {uniform: [0.5, 1.5]}}
  line: {frequency_hz: {choice: [50, 60]}, harmonics: 3, amplitude: {log_uniform: [0.0005, 0.005]}}   # m/s^2 peak of 50/60 Hz
# every physical parameter of the machine and the transfer path varies per recording, a priori
randomize:
  bearings.*.pedestal.resonator_frequency: {uniform: [3000, 20000]}
  bearings.*.pedestal.resonator_damping_ratio: {uniform: [0.02, 0.1]}
  bearings.*.pedestal.stiffness: {relative: 0.5}
  # operating clearance after the interference fits: near zero, a light preload possible. Chosen after
  # the comparison in docs/realism.md (2-20 um, the unmounted clearance, called most measured inner-race
  # recordings at light load outer race: the simulated load zone was too narrow)
  bearings.*.radial_clearance: {uniform: ["-3 um", "5 um"]}
  bearings.*.slip: {uniform: [0.005, 0.02]}
  bearings.*.cage_slip: {uniform: [0.005, 0.02]}
  bearings.*.surface.roughness: {log_uniform: ["0.0003 um", "0.003 um"]}
  bearings.*.surface.waviness: {log_uniform: ["0.005 um", "0.05 um"]}
  # a housing bore out of round, which the thin outer ring follows: above the clearance it loads the balls
  # at two places half a turn apart. Added after the UESTC comparison in docs/realism.md (its inner races
  # strike twice a turn, as two such load zones give); on MFPT it raised sim-to-real from 0.969 to 0.999
  # per window over three seeds
  bearings.*.surface.ovality: {uniform: ["0 um", "8 um"]}
  shafts.*.unbalance: {log_uniform: ["10 g*mm", "200 g*mm"]}
  shafts.*.misalignment_force: {uniform: [0, 20]}
  motor.magnetic_pull: {log_uniform: [0.5, 10]}
  motor.bar_pass_force: {log_uniform: [0.1, 2]}
  casing.modes.*.frequency: {relative: 0.3}
  background.force_density: {log_uniform: [0.0003, 0.003]}
  sensors.*.path.n_modes: {choice: [6, 9, 12, 16, 20]}
  sensors.*.path.f_min: {uniform: [500, 1500]}
  sensors.*.path.damping_ratio: {uniform: [0.01, 0.06]}
  sensors.*.path.gain: {log_uniform: [0.5, 8]}
  sensors.*.path.cross_coupling: {uniform: [0.2, 1.0]}
  sensors.*.mount_frequency: {uniform: ["5 kHz", "30 kHz"]}
  # the housing's flexible modes between the bearing and the sensor, driven by the force the bearing passes
  # into it: they carry the bearing's force below the pedestal's own mode (the 0-1 kHz share of measured spectra)
  sensors.*.path.housing.n_modes: {choice: [20, 40, 80]}
  sensors.*.path.housing.f_min: {uniform: ["200 Hz", "500 Hz"]}
  sensors.*.path.housing.density_exponent: {uniform: [0.0, 1.0]}
  sensors.*.path.housing.modal_mass: {log_uniform: ["20 kg", "200 kg"]}
  sensors.*.path.housing.damping_ratio: {uniform: [0.01, 0.06]}
min_fault_visibility: 0.01   # a recording whose label the signal cannot show is not written
splits:
  fractions: {train: 0.8, validation: 0.2}

# The bearing rig (bearing_rig preset: one shaft on two SKF 6205 deep-groove ball bearings, in the
# layout of the CWRU and Paderborn rigs) with inner-race, outer-race and ball faults of three sizes
# each on the drive-end bearing, the classic 10-class set: the seeded fault diameters of the CWRU
# data, 0.007, 0.014 and 0.021 in (0.178, 0.356, 0.533 mm), 0.28 mm deep.
#
# Speeds and loads: the CWRU motor loads 0-3 hp at 1797-1730 rpm. The speed is drawn around that
# range; the load torque takes four values on a grid, so that every class sees each load equally
# often. The 3 hp load (12.4 N*m) is held out: the test split holds a load never seen in training
# (a condition-wise split; recordings are still assigned whole, never window by window). The
# static radial load on the shaft varies too.
schema_version: 1
name: bearing_rig_faults
description: >-
  Bearing rig, drive-end SKF 6205: healthy and inner race, outer race and ball faults of 0.178,
  0.356 and 0.533 mm at 1730-1800 rpm, 0-12.4 N*m (the 3 hp load held out for test) and 500-1500 N
  radial load, with randomized transfer path.
version: "1.0"
seed: 6205
output: datasets/bearing_rig_faults

machine:
  preset: bearing_rig
fidelity: lpm

signal:
  duration_s: 1.0
  fs_out: 48000                       # the CWRU 48 kHz drive-end data

samples_per_class: 16                 # a multiple of the 4 loads of the grid

classes:
  - {name: healthy, type: healthy}
  - {name: inner_race_0.178, type: bearing_inner_race, bearing: de, size_mm: 0.178, depth_mm: 0.28, angle_deg: {uniform: [0, 360]}}
  - {name: inner_race_0.356, type: bearing_inner_race, bearing: de, size_mm: 0.356, depth_mm: 0.28, angle_deg: {uniform: [0, 360]}}
  - {name: inner_race_0.533, type: bearing_inner_race, bearing: de, size_mm: 0.533, depth_mm: 0.28, angle_deg: {uniform: [0, 360]}}
  # CWRU outer-race faults sit at 3, 6 or 12 o'clock relative to the load zone
  - {name: outer_race_0.178, type: bearing_outer_race, bearing: de, size_mm: 0.178, depth_mm: 0.28, angle_deg: {choice: [0, 90, 180]}}
  - {name: outer_race_0.356, type: bearing_outer_race, bearing: de, size_mm: 0.356, depth_mm: 0.28, angle_deg: {choice: [0, 90, 180]}}
  - {name: outer_race_0.533, type: bearing_outer_race, bearing: de, size_mm: 0.533, depth_mm: 0.28, angle_deg: {choice: [0, 90, 180]}}
  # a ball's spin is less held than the cage: its strikes jitter by spin_slip, cumulatively (measured ball
  # faults show no clear 2 BSF line); the pit lies anywhere relative to the spin axis (the default latitude)
  # and its debris roughens both races (race_damage_um, 0.5-3x the default 0.01 um per mm of pit: measured
  # ball faults are a broadband rise)
  - {name: ball_0.178, type: bearing_ball, bearing: de, size_mm: 0.178, depth_mm: 0.28, spin_slip: {uniform: [0.03, 0.3]}, race_damage_um: {log_uniform: [0.001, 0.006]}}
  - {name: ball_0.356, type: bearing_ball, bearing: de, size_mm: 0.356, depth_mm: 0.28, spin_slip: {uniform: [0.03, 0.3]}, race_damage_um: {log_uniform: [0.002, 0.012]}}
  - {name: ball_0.533, type: bearing_ball, bearing: de, size_mm: 0.533, depth_mm: 0.28, spin_slip: {uniform: [0.03, 0.3]}, race_damage_um: {log_uniform: [0.003, 0.018]}}

operating_conditions:
  speed_hz: {uniform: ["1790 rpm", "1800 rpm"]}   # the no-load speed: the motor slows with load (1730 rpm at 3 hp)
  load_nm: {grid: [0.5, 4.0, 8.1, 12.4]}   # about 0, 1, 2, 3 hp of motor load
  radial_load_n: {uniform: [0, 200]}        # besides the rotor's weight: coupling and belt forces

noise:
  # absolute background in m/s^2, the same for every class (noise relative to each recording's power
  # grew with the fault and was a class cue); the SNR is a derived column (snr_db)
  coloured: {level: {log_uniform: [0.002, 0.02]}, exponent: {uniform: [0.0, 1.5]}}   # m/s^2 rms, 1/f^a
  line: {frequency_hz: {choice: [50, 60]}, harmonics: 3, amplitude: {log_uniform: [0.0005, 0.005]}}   # m/s^2 peak of 50/60 Hz
  gain: {uniform: [0.9, 1.1]}

# every physical parameter of the healthy machine and the transfer path varies per recording, a priori
randomize:
  bearings.*.pedestal.resonator_frequency: {relative: 0.3}
  bearings.*.pedestal.resonator_damping_ratio: {uniform: [0.03, 0.08]}
  bearings.*.radial_clearance: {uniform: ["-3 um", "0 um"]}   # operating clearance with the wave-spring preload
  bearings.*.slip: {uniform: [0.005, 0.02]}
  bearings.*.cage_slip: {uniform: [0.005, 0.02]}
  bearings.*.surface.roughness: {log_uniform: ["0.0003 um", "0.003 um"]}
  bearings.*.surface.waviness: {log_uniform: ["0.005 um", "0.05 um"]}
  # a housing bore out of round, which the thin outer ring follows: above the clearance it loads the balls
  # at two places half a turn apart. Added after the UESTC and MFPT comparisons in docs/realism.md (a priori
  # for this rig: no recording of it was compared)
  bearings.*.surface.ovality: {uniform: ["0 um", "8 um"]}
  shafts.*.unbalance: {log_uniform: ["30 g*mm", "300 g*mm"]}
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
  fractions: {train: 0.8, validation: 0.2}      # for the loads seen in training
  held_out: {field: load_nm, values: [12.4], split: test}

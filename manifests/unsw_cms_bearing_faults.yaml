# The first seed's high-fidelity model: the UNSW spur gearbox with its casing and shafts as
# Craig-Bampton reduced finite-element superelements (fidelity cms; 44 physical + 144 modal
# coordinates with the default casing of 140 fixed-interface modes), coupled to the nonlinear
# bearing and gear-mesh elements. Healthy vs localized inner- and outer-race spalls and a ball
# fault on the bearing under the accelerometer, across speed and load, with the reduced casing
# randomized (all its frequencies +-5 %, each fixed-interface frequency by a further 3 % rms, hub
# stiffness +-20 %, modal damping 1-4 %) so that a classifier does not learn one casing.
#
# The first build reduces the default casing (67,086 DOF; about 2 minutes, see docs/cms.md)
# and caches it under $GEARBOX_DATAGEN_CACHE (default ~/.cache/gearbox-datagen/fe); every worker
# and every later build reads it. virtual_sensor: impulse_response convolves the bearing forces
# with the full casing's impulse responses instead (Approach B; one more cached computation).
schema_version: 1
name: unsw_cms_bearing_faults
description: >-
  UNSW spur gearbox, fidelity cms (finite-element casing and shafts): healthy vs inner-race,
  outer-race and ball spalls on output_de, 8-12 Hz, 25-75 N*m, reduced casing randomized.
version: "1.0"
seed: 2011
output: datasets/unsw_cms_bearing_faults

machine:
  preset: unsw_spur_gearbox
fidelity: cms
virtual_sensor: recovery

signal:
  duration_s: 1.0
  sensors: [casing_above_output_de, casing_x]

samples_per_class: 40

classes:
  - {name: healthy, type: healthy}
  - name: inner_race
    type: bearing_inner_race
    bearing: output_de
    size_mm: {uniform: [0.5, 2.0]}
    angle_deg: {uniform: [0, 360]}
  - name: outer_race
    type: bearing_outer_race
    bearing: output_de
    size_mm: {uniform: [0.5, 2.0]}
    angle_deg: {uniform: [-30, 30]}
  - name: ball
    type: bearing_ball
    bearing: output_de
    size_mm: {uniform: [0.5, 1.5]}

operating_conditions:
  speed_hz: {uniform: [8, 12]}
  load_nm: {uniform: [25, 75]}

noise:
  # absolute background in m/s^2, the same for every class (noise relative to each recording's power
  # grew with the fault and was a class cue); the SNR is a derived column (snr_db)
  coloured: {level: {log_uniform: [0.005, 0.05]}, exponent: {uniform: [0.0, 1.5]}}   # m/s^2 rms, 1/f^a
  line: {frequency_hz: {choice: [50, 60]}, harmonics: 3, amplitude: {log_uniform: [0.0005, 0.005]}}   # m/s^2 peak of 50/60 Hz

randomize:
  cms.casing.frequency_scale: {uniform: [0.95, 1.05]}
  cms.casing.frequency_spread: 0.03
  cms.casing.boundary_stiffness_scale: {uniform: [0.8, 1.2]}
  cms.casing.damping_ratio: {uniform: [0.01, 0.04]}
  bearings.*.radial_clearance: {uniform: ["2 um", "8 um"]}

splits:
  fractions: {train: 0.6, validation: 0.2, test: 0.2}

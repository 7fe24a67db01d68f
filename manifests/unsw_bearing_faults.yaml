# The first seed's study (Deshpande, Sawalhi et al., "Gearbox fault simulation using finite
# element model reduction technique"; Sawalhi & Randall, MSSP 22, 2008, Part II): the UNSW spur
# gearbox with a healthy bearing and with extended inner- and outer-race faults, each a rough
# region ground over one eighth of the race circumference, at 50 N*m and 10 Hz shaft speed. The
# accelerometer sits on the casing above the defective bearing and records at 48 kHz; a once per
# revolution tacho is on the output shaft (the preset's tacho_shaft). BPFI is about 71.1 Hz and
# BPFO about 48.9 Hz at 10 Hz.
#
# Recordings of one class differ by the simulator's random streams only (ball slip, roughness of
# the ground region, initial angles, sensor noise floor): no domain randomization, as in the study.
# 2 s per recording (20 shaft turns) for envelope and cyclostationary analysis. The rows carry the
# condition indicators of the sensor (envelope amplitudes at BPFO, BPFI, 2 BSF, kurtogram band...).
schema_version: 1
name: unsw_bearing_faults
description: >-
  UNSW spur gearbox, 50 N*m at 10 Hz: healthy vs extended inner- and outer-race faults (one eighth
  of the circumference, rough and shallow) on the bearing under the accelerometer (output_de).
version: "1.0"
seed: 2008
output: datasets/unsw_bearing_faults

machine:
  preset: unsw_spur_gearbox
  overrides:  # the seed paper's idealised model: none of the preset's healthy-machine background
    background.force_density: 0
    bearings.*.surface.waviness: 0
    bearings.*.surface.roughness: 0
    bearings.*.surface.ball_size_spread: 0
    bearings.*.cage_slip: 0
    shafts.*.unbalance: 0
    shafts.*.misalignment_force: 0
    gears.*.eccentricity: 0
    sensors.*.path.n_modes: 0
    sensors.*.mount_frequency: none
    sensors.*.highpass: 0
fidelity: lpm

signal:
  duration_s: 2.0
  fs_out: 48000
  sensors: [casing_above_output_de]   # above the defective bearing

samples_per_class: 20
indicators: true

classes:
  - name: healthy
    type: healthy
  - name: inner_race_extended
    type: bearing_inner_race
    bearing: output_de                # the bearing under the sensor
    extent: extended
    arc_deg: 45                       # one eighth of the circumference
    depth_mm: 0.005                   # a ground, shallow region ...
    roughness_um: 3                   # ... with a rough surface
    angle_deg: {uniform: [0, 360]}    # the inner race turns: its position at t = 0
  - name: outer_race_extended
    type: bearing_outer_race
    bearing: output_de
    extent: extended
    arc_deg: 45
    depth_mm: 0.005
    roughness_um: 3
    angle_deg: 0                      # centred in the load zone: loaded all the time

operating_conditions:
  speed_hz: 10                        # shaft frequency
  load_nm: 50

splits:
  fractions: {train: 0.6, validation: 0.2, test: 0.2}

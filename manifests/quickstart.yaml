# Quickstart: every main fault class of the default machine (the UNSW spur gearbox), 12 one-second
# recordings per class with moderate domain randomization and measurement noise.
# 8 classes x 12 = 96 recordings; at 0.3-0.5 s of one core per simulated second this builds in
# well under 2 minutes on 2 cores:
#
#   datagen validate manifests/quickstart.yaml
#   datagen build manifests/quickstart.yaml
#
# Units are in the field names (_hz, _nm, _mm, _um, _deg, _db); strings with a unit also work
# ("600 rpm"). Every field is documented in docs/manifest.md.
schema_version: 1
name: quickstart
description: >-
  All main fault classes of the UNSW spur gearbox (healthy; localized outer race, inner race and
  ball spalls; an extended outer-race fault; a cracked, a spalled and a missing gear tooth) at
  8-12 Hz and 30-70 N*m, with domain randomization of the transfer path, clearance and slip.
version: "1.0"
seed: 20240601
output: datasets/quickstart

machine:
  preset: unsw_spur_gearbox      # `datagen machines show unsw_spur_gearbox` lists every parameter
fidelity: lpm                    # lumped-parameter model

signal:
  duration_s: 1.0
  fs_out: 48000                  # Hz, the machine's default; resonances must stay below 0.45 fs_out
  sensors: [casing_above_output_de, casing_x]   # primary first: the accelerometer above output_de

samples_per_class: 12            # balanced classes

classes:
  - name: healthy
    type: healthy
  # Bearing faults sit on the bearing under the primary sensor (output_de) unless `bearing:` says
  # otherwise; angle_deg is measured from the centre of the load zone.
  - name: outer_race
    type: bearing_outer_race
    size_mm: {uniform: [0.5, 2.0]}     # spall length along the race
    depth_mm: {uniform: [0.05, 0.2]}
    angle_deg: {uniform: [-30, 30]}    # in the load zone
  - name: inner_race
    type: bearing_inner_race
    size_mm: {uniform: [0.5, 2.0]}
    depth_mm: {uniform: [0.05, 0.2]}
    angle_deg: {uniform: [0, 360]}     # the inner race turns: its angle at t = 0
  - name: ball
    type: bearing_ball
    size_mm: {uniform: [0.5, 2.0]}
    depth_mm: {uniform: [0.05, 0.2]}
    row: {choice: [0, 1]}              # the Koyo 1205 has two rows
  - name: outer_race_extended
    type: bearing_outer_race
    extent: extended                   # a rough, shallow region of the race
    arc_deg: {uniform: [30, 60]}       # one twelfth to one sixth of the circumference
    depth_mm: {uniform: [0.003, 0.008]}
    roughness_um: {uniform: [2, 4]}
  # Gear faults sit on tooth 0 of the wheel (the first mesh's driven gear) unless told otherwise.
  - name: gear_crack
    type: gear_crack
    severity: {uniform: [0.2, 0.6]}    # fraction of the tooth's mesh stiffness lost
  - name: gear_spall
    type: gear_spall
    severity: {uniform: [0.3, 0.8]}    # fraction of the face width lost over the spall
    spall_length_mm: {uniform: [0.5, 2.0]}
    spall_position: {uniform: [0.3, 0.7]}
  - name: gear_missing_tooth
    type: gear_missing_tooth

operating_conditions:
  speed_hz: {uniform: [8, 12]}       # input shaft
  load_nm: {uniform: [30, 70]}

noise:
  # absolute background in m/s^2, the same for every class (noise relative to each recording's power
  # grew with the fault and was a class cue); the SNR is a derived column (snr_db)
  gain: {truncated_normal: {mean: 1.0, std: 0.05, low: 0.85, high: 1.15}}   # sensor calibration
  coloured: {level: {log_uniform: [0.01, 0.2]}, exponent: {uniform: [0.5, 1.5]}}   # m/s^2 rms, 1/f^a
  line: {frequency_hz: {choice: [50, 60]}, harmonics: 3, amplitude: {log_uniform: [0.0005, 0.005]}}   # m/s^2 peak of 50/60 Hz
  interference:                       # narrowband tones: electrical lines, other machinery
    count: {choice: [0, 1, 2], weights: [0.5, 0.3, 0.2]}
    frequency_hz: {log_uniform: [45, 5000]}
    amplitude: {log_uniform: [0.01, 0.3]}   # m/s^2 peak

# Domain randomization, drawn per recording: the classifier should learn the fault, not one exact
# machine. The transfer path to the sensor (resonances, their damping, the pedestal), clearance,
# slip and damping are the parameters real machines differ in most.
randomize:
  bearings.*.pedestal.resonator_frequency: {relative: 0.1}       # 13.5-16.5 kHz
  bearings.*.pedestal.resonator_damping_ratio: {uniform: [0.03, 0.08]}
  bearings.*.pedestal.stiffness: {relative: 0.2}
  bearings.*.radial_clearance: {uniform: ["2 um", "8 um"]}
  bearings.*.slip: {uniform: [0.01, 0.02]}
  bearings.*.damping: {relative: 0.3}
  casing.modes.*.frequency: {relative: 0.1}
  meshes.0.damping_ratio: {uniform: [0.03, 0.08]}

splits:
  fractions: {train: 0.7, validation: 0.15, test: 0.15}   # per recording, stratified per class

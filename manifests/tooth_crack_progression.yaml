# The second seed's study ("Diagnostic feature comparisons of gearbox failures", Penn State ARL
# MDTB): a gear tooth softened by a root crack in steps, stiffness profiles 1-5 of the paper's
# Figure 3, whose simulated FM4, NA4, FM0, M6A and M8A were set against a run to tooth breakage.
# Profile p loses the fraction `severity` of the cracked tooth's mesh stiffness over its whole
# engagement (the simplest form of the MDTB softened-tooth profile); profile 0 is healthy. The
# MDTB is a helical gearbox; here the same progression is applied to the UNSW spur gearbox, the
# project's default machine, at its nominal 10 Hz and 50 N*m.
#
# Labels follow the profile number (0 healthy ... 5 most severe), so the class label is ordinal.
# Each of the 8 degradation runs steps through the profiles in order (run_id, step = profile), as
# the MDTB run did, so NA4 and NB4 are computed over each run in chronological order; whole runs go
# to the splits. A small jitter of speed and load, and light measurement noise, keep recordings of
# one profile apart; the machine itself is fixed (the study follows one gearbox). The rows carry the
# condition indicators (FM0, FM4, NA4, M6A, M8A...) of the primary sensor.
schema_version: 1
name: tooth_crack_progression
description: >-
  Tooth stiffness softening profiles 1-5 (gear_crack severity 0.1, 0.2, 0.35, 0.5, 0.7 on tooth 0
  of the wheel) and healthy, UNSW spur gearbox at 10 Hz and 50 N*m, for gear indicators (FM4,
  NA4, M6A, M8A).
version: "1.0"
seed: 1998
output: datasets/tooth_crack_progression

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
  duration_s: 2.0                     # 20 turns of each shaft for time-synchronous averaging
  fs_out: 48000

progression:
  runs: 8                             # 8 runs x 6 profiles; one recording per profile and run
indicators: true

classes:
  - {name: profile_0, type: healthy}
  - {name: profile_1, type: gear_crack, gear: wheel, tooth: 0, severity: 0.10}
  - {name: profile_2, type: gear_crack, gear: wheel, tooth: 0, severity: 0.20}
  - {name: profile_3, type: gear_crack, gear: wheel, tooth: 0, severity: 0.35}
  - {name: profile_4, type: gear_crack, gear: wheel, tooth: 0, severity: 0.50}
  - {name: profile_5, type: gear_crack, gear: wheel, tooth: 0, severity: 0.70}

operating_conditions:
  speed_hz: {truncated_normal: {mean: 10.0, std: 0.05, low: 9.85, high: 10.15}}
  load_nm: {truncated_normal: {mean: 50.0, std: 1.0, low: 47, high: 53}}

noise:
  # absolute background in m/s^2, the same for every class (noise relative to each recording's power
  # grew with the fault and was a class cue); the SNR is a derived column (snr_db)
  coloured: {level: {log_uniform: [0.005, 0.05]}, exponent: {uniform: [0.0, 1.5]}}   # m/s^2 rms, 1/f^a
  line: {frequency_hz: {choice: [50, 60]}, harmonics: 3, amplitude: {log_uniform: [0.0005, 0.005]}}   # m/s^2 peak of 50/60 Hz

splits:
  fractions: {train: 0.5, validation: 0.25, test: 0.25}

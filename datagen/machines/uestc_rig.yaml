# A bearing test bench mirroring the UESTC bearing data set (C. Liu et al., UESTC Bearing Dataset,
# https://github.com/ChangLiu2024/UESTC-Bearing-Dataset): a motor-driven shaft on two insert
# bearings in housings, no load, one piezoelectric accelerometer, 20 kHz.
# What the data set states is quoted as "UESTC README: ..."; everything else is assumed ([A]),
# taken from the literature ([R]) or derived ([D]). The geometry is not published: the envelope
# lines of the recordings (outer race 3.0x, inner race 4.9x, ball 2.0x the shaft rate) point to
# 8 balls with d/D near 0.245; the diameters below are an assumed UC205-size insert with that ratio.
# Repeated blocks use YAML anchors (&name) and merge keys (<<: *name).

name: uestc_rig
description: >-
  UESTC bearing bench: a motor-driven 25 mm shaft on two UC205-size insert bearings (8 balls,
  d/D 0.245), the test bearing at the motor end, no load, 800-1400 rpm motor speed, 20 kHz.

materials:
  steel:
    young: {value: 208, unit: GPa, source: "[A] bearing steel"}
    poisson: {value: 0.3, unit: "-", source: "[A] steel"}
    density: {value: 7850, unit: kg/m^3, source: "[A] steel"}

shafts:
  rotor:
    length: {value: 300, unit: mm, source: "[A] distance between the two bearing housings of a small bench"}
    diameter: {value: 25, unit: mm, source: "[A] bore of a UC205 insert (UESTC README: 'ASAHI UCPH 20...', truncated)"}
    material: steel
    rotor_mass: {value: 3, unit: kg, source: "[A] 25 mm shaft with a hub or disk, no load rotor"}
    unbalance: {value: 50, unit: g*mm, source: "[A] ISO 21940-11 grade G6.3 on a 3 kg rotor at 1400 rpm"}
    misalignment_force: {value: 5, unit: N, source: "[A] coupling reaction of a small parallel offset"}
    misalignment_position: {value: 0, unit: mm, source: "[A] the coupling at the test bearing (motor end)"}

gears: {}
meshes: []

bearings:
  test: &uc205
    shaft: rotor
    position: {value: 0, unit: mm, source: "[A] test bearing at the motor end (position not stated)"}
    n_rows: {value: 1, unit: "-", source: "[A] insert bearing: single-row deep groove"}
    n_balls: {value: 8, unit: "-", source: "[A] the envelope lines of the recordings (outer 3.0x, inner 4.9x, ball 2.0x the 1X) fit 8 balls"}
    ball_diameter: {value: 9.43, unit: mm, source: "[A] UC205-like insert with d/D = 0.245 (the same lines fit d/D about 0.245)"}
    pitch_diameter: {value: 38.5, unit: mm, source: "[A] UC205-like insert, pitch about 38.5 mm"}
    contact_angle: {value: 0, unit: deg, source: "[A] deep groove, radial load only"}
    radial_clearance: {value: 5, unit: um, source: "[A] C0/normal clearance of an insert bearing with a set-screw (loose) fit"}
    self_aligning: false
    hertz_constant: {value: null, unit: N/m^1.5, source: "[D] from the ball and race geometry"}
    inner_groove_conformity: {value: 0.52, unit: "-", source: "[A] typical deep-groove ball bearing"}
    outer_groove_conformity: {value: 0.52, unit: "-", source: "[A] typical deep-groove ball bearing"}
    damping: {value: 500, unit: N*s/m, source: "[A] as bearing_rig"}
    slip: {value: 0.015, unit: "-", source: "[R] Antoni & Randall: ball-pass intervals jitter 1-2 %, cumulatively"}
    cage_slip: {value: 0.01, unit: "-", source: "[R] mean cage lag 0.5-2 % of the kinematic speed"}
    inner_ring_mass: {value: 0.06, unit: kg, source: "[A] wide insert inner ring, lumped with the shaft"}
    material: steel
    pedestal:
      mass: {value: 1.5, unit: kg, source: "[A] cast-iron pillow-block housing"}
      stiffness: {value: 3e8, unit: N/m, source: "[A] housing bolted to a bench plate, softer than a motor end shield"}
      damping: {value: 1e3, unit: N*s/m, source: "[A] as bearing_rig"}
      resonator_mass: {value: 0.5, unit: kg, source: "[A] housing wall"}
      resonator_frequency: {value: 6, unit: kHz, source: "[A] housing resonance below the 10 kHz Nyquist limit of 20 kHz sampling"}
      resonator_damping_ratio: {value: 0.05, unit: "-", source: "[A] as bearing_rig"}
    surface:
      waviness: {value: 0.02, unit: um, source: "[A] as bearing_rig"}
      waviness_orders: {value: 30, unit: "-", source: "[A]"}
      roughness: {value: 0.001, unit: um, source: "[A] as bearing_rig"}
      correlation_length: {value: 0.1, unit: mm, source: "[A] about the contact length along the rolling direction"}
      ball_size_spread: {value: 0.25, unit: um, source: "[R] ball grade G10-G16 of an insert bearing"}
      ovality: {value: 0, unit: um, source: "[A] round; the UESTC manifest draws 0-8 um, the measured inner races striking twice a turn (docs/realism.md)"}
  support:
    <<: *uc205
    position: {value: 300, unit: mm, source: "[A] support bearing at the free end"}

torsion:
  rotors:
    motor: {inertia: {value: 0.002, unit: kg*m^2, source: "[A] rotor of a 0.75 kW induction motor"}}
    coupling: {inertia: {value: 0.0005, unit: kg*m^2, source: "[A] coupling and shaft end"}}
    disk: {inertia: {value: 0.003, unit: kg*m^2, source: "[A] hub or disk on the shaft"}}
    load: {inertia: {value: 0.0005, unit: kg*m^2, source: "[A] free shaft end: no brake (UESTC README: no load)"}}
  links:
    - &coupling
      a: motor
      b: coupling
      stiffness: {value: 1e3, unit: N*m/rad, source: "[A] flexible jaw coupling"}
      damping: {value: 0.5, unit: N*m*s/rad, source: "[A] flexible coupling"}
    - a: coupling
      b: disk
      stiffness: {value: 2.0e4, unit: N*m/rad, source: "[D] G J / L of a 25 mm steel shaft, 0.15 m"}
      damping: {value: 1, unit: N*m*s/rad, source: "[A] structural damping"}
    - a: disk
      b: load
      stiffness: {value: 2.0e4, unit: N*m/rad, source: "[D] G J / L of a 25 mm steel shaft, 0.15 m"}
      damping: {value: 1, unit: N*m*s/rad, source: "[A] structural damping"}
  motor: motor
  load: load
  motor_stiffness: {value: 2e3, unit: N*m/rad, source: "[A] speed controller (inverter) to the nominal angle"}
  motor_damping: {value: 20, unit: N*m*s/rad, source: "[A] speed controller"}

casing:
  modes:  # the bench plate on its frame: the rigid-body modes that carry 1X and 2X
    - direction: x
      mass: {value: 15, unit: kg, source: "[A] bench plate with motor and housings"}
      frequency: {value: 80, unit: Hz, source: "[A] bolted plate on a frame, 50-200 Hz"}
      damping_ratio: {value: 0.05, unit: "-", source: "[A]"}
    - direction: y
      mass: {value: 15, unit: kg, source: "[A] bench plate with motor and housings"}
      frequency: {value: 120, unit: Hz, source: "[A] bolted plate on a frame, 50-200 Hz"}
      damping_ratio: {value: 0.05, unit: "-", source: "[A]"}

sensors:
  accel:
    node: test.resonator
    direction: y
    sensitivity: {value: 100.2, unit: mV/g, source: "UESTC README: VALENIAN piezoelectric accelerometer, 10.22 mV/(m/s^2)"}
    noise_floor: {value: 3e-3, unit: m/s^2, source: "[R] broadband resolution of a 100 mV/g ICP accelerometer, about 0.3 mg"}
    path:
      n_modes: {value: 12, unit: "-", source: "[A] housing modes between the bearing and the sensor"}
      f_min: {value: 0.8, unit: kHz, source: "[A]"}
      f_max: {value: 10, unit: kHz, source: "[A] up to the 10 kHz Nyquist limit"}
      damping_ratio: {value: 0.03, unit: "-", source: "[A] bolted cast-iron housing, 1-5 %"}
      damping_spread: {value: 0.4, unit: "-", source: "[A]"}
      participation_spread: {value: 1.0, unit: "-", source: "[A]"}
      gain: {value: 2, unit: "-", source: "[A] the housing's accelerance above its modes over the rigid transmission, minus 1 (measured housings rise 6-20 dB over 1-10 kHz)"}
      cross_coupling: {value: 0.5, unit: "-", source: "[A] single-axis sensor, direction not stated (UESTC README)"}
      housing:  # the housing's flexible modes, driven by the force the bearing passes into it
        n_modes: {value: 40, unit: "-", source: "[A] modes of the housing and frame between the bearing and the sensor below 20 kHz"}
        f_min: {value: 250, unit: Hz, source: "[A] first flexible mode of a small motor or bearing housing, 200-500 Hz"}
        f_max: {value: 20, unit: kHz, source: "[A]"}
        density_exponent: {value: 0.5, unit: "-", source: "[A] between log-uniform (0) and a plate's uniform density (1)"}
        modal_mass: {value: 50, unit: kg, source: "[A] effective modal mass at the sensor; calibrated so that below the pedestal's mode the housing carries the bearing's force at about the pedestal's own accelerance"}
        mass_spread: {value: 1.0, unit: "-", source: "[A] mode shapes' random amplitude at the bearing and the sensor"}
        damping_ratio: {value: 0.03, unit: "-", source: "[A] bolted steel housing, 1-5 %"}
        damping_spread: {value: 0.4, unit: "-", source: "[A]"}
    mount_frequency: {value: 9, unit: kHz, source: "[A] mounting not stated (UESTC README); stud or magnet, 5-30 kHz"}
    mount_damping_ratio: {value: 0.05, unit: "-", source: "[R] Q 10-30"}
    highpass: {value: 0.5, unit: Hz, source: "[R] ICP coupler corner, 0.3-3 Hz"}
    adc_bits: {value: 24, unit: "-", source: "[A] 24-bit acquisition (the recordings step by 20 V / 2^24)"}
    adc_range: {value: 978, unit: m/s^2, source: "[D] +-10 V at 10.22 mV/(m/s^2)"}

motor:
  line_frequency: {value: 50, unit: Hz, source: "[A] 50 Hz mains (China); the speeds suggest an inverter drive"}
  rotor_bars: {value: 26, unit: "-", source: "[A] typical for a small 4-pole motor"}
  rated_torque: {value: 5.1, unit: N*m, source: "[D] 0.75 kW at 1400 rpm, [A] motor size"}
  rated_speed_drop: {value: 0.04, unit: "-", source: "[A] slip of a small 4-pole motor at rated torque"}
  magnetic_pull: {value: 1, unit: N, source: "[A] unbalanced magnetic pull of a small static air-gap eccentricity"}
  bar_pass_force: {value: 0.3, unit: N, source: "[A]"}
  torque_ripple: {value: 0.01, unit: "-", source: "[A] of the load torque, at twice line frequency"}

background:
  force_density: {value: 0.001, unit: N/sqrt(Hz), source: "[A] as bearing_rig: fan, flow and foundation excitation"}
  impact_rate: {value: 0, unit: Hz, source: "[A] none (docs/realism.md: 1-30 per second tried on the UESTC bench)"}
  impact_impulse: {value: 0, unit: N*s, source: "[A] none (docs/realism.md: 1e-5-4e-5 N*s tried; 3e-5 at 20 per second gives a healthy kurtosis of 3.3, measured 3.1-6.1)"}

operating:
  speed_hz: {value: 1000, unit: rpm, source: "UESTC README: 800, 1000, 1200, 1400 rpm motor speed (the 1X is up to 8 % off)"}
  load_nm: {value: 0.2, unit: N*m, source: "[A] bearing and seal friction only (UESTC README: no load)"}
  radial_load_n: {value: 0, unit: N, source: "UESTC README: no load; the rotor's weight loads the bearings (gravity)"}
  radial_load_position: {value: 150, unit: mm, source: "[A] midspan"}
  fs_out: {value: 20, unit: kHz, source: "UESTC README: SampleFrequency 20000"}
  gravity: true

tacho_shaft: rotor

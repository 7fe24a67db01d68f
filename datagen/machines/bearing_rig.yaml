# A bearing test rig in the layout of most public bearing datasets (CWRU, Paderborn, ...): one
# motor-driven shaft on two deep-groove ball bearings, a disk at midspan, a radial load.
# Sources: bearing geometry of the SKF 6205-2RS JEM as published by the CWRU Bearing Data Center;
# everything else is assumed ([A]) and should be calibrated before a comparison with a real rig.
# Repeated blocks use YAML anchors (&name) and merge keys (<<: *name).

name: bearing_rig
description: >-
  Generic bearing test rig: one shaft on two 6205 deep-groove ball bearings, motor, coupling,
  midspan disk and load, the rotor's weight on the bearings, 1797 rpm at no load.

materials:
  steel:
    young: {value: 208, unit: GPa, source: "[A] bearing steel"}
    poisson: {value: 0.3, unit: "-", source: "[A] steel"}
    density: {value: 7850, unit: kg/m^3, source: "[A] steel"}

shafts:
  rotor:
    length: {value: 250, unit: mm, source: "[A] distance between bearing centres"}
    diameter: {value: 25, unit: mm, source: "6205 bore, SKF catalogue"}
    material: steel
    rotor_mass: {value: 8, unit: kg, source: "[A] rotor of a 2 hp induction motor, at midspan"}
    unbalance: {value: 100, unit: g*mm, source: "[A] ISO 21940-11 grade G2.5 on an 8 kg motor rotor at 1800 rpm"}
    misalignment_force: {value: 5, unit: N, source: "[A] coupling reaction of a small parallel offset"}
    misalignment_position: {value: 250, unit: mm, source: "[A] the coupling beyond the fan-end bearing"}

gears: {}
meshes: []

bearings:
  de: &skf6205
    shaft: rotor
    position: {value: 0, unit: mm, source: "[A] drive-end bearing"}
    n_rows: {value: 1, unit: "-", source: "SKF 6205-2RS: single-row deep groove"}
    n_balls: {value: 9, unit: "-", source: "CWRU Bearing Data Center, SKF 6205-2RS JEM"}
    ball_diameter: {value: 7.94, unit: mm, source: "CWRU Bearing Data Center, SKF 6205-2RS JEM"}
    pitch_diameter: {value: 39.04, unit: mm, source: "CWRU Bearing Data Center, SKF 6205-2RS JEM"}
    contact_angle: {value: 0, unit: deg, source: "deep groove, radial load only"}
    radial_clearance: {value: -2, unit: um, source: "[A] operating clearance: normal clearance taken up by the fits, and the wave-spring preload of a motor bearing as an equivalent radial preload (negative)"}
    self_aligning: false
    hertz_constant: {value: null, unit: N/m^1.5, source: "[D] from the ball and race geometry"}
    inner_groove_conformity: {value: 0.52, unit: "-", source: "[A] typical deep-groove ball bearing"}
    outer_groove_conformity: {value: 0.52, unit: "-", source: "[A] typical deep-groove ball bearing"}
    damping: {value: 500, unit: N*s/m, source: "[A] as the gearbox preset"}
    slip: {value: 0.015, unit: "-", source: "[R] Antoni & Randall: ball-pass intervals jitter 1-2 %, cumulatively"}
    cage_slip: {value: 0.01, unit: "-", source: "[R] mean cage lag 0.5-2 % of the kinematic speed"}
    inner_ring_mass: {value: 0.05, unit: kg, source: "[A] lumped with the shaft"}
    material: steel
    pedestal:
      mass: {value: 2, unit: kg, source: "[A] as the gearbox preset"}
      stiffness: {value: 5e8, unit: N/m, source: "[A] as the gearbox preset"}
      damping: {value: 1e3, unit: N*s/m, source: "[A] as the gearbox preset"}
      resonator_mass: {value: 1, unit: kg, source: "[A] as the gearbox preset"}
      resonator_frequency: {value: 15, unit: kHz, source: "[A] as the gearbox preset"}
      resonator_damping_ratio: {value: 0.05, unit: "-", source: "[A] as the gearbox preset"}
    surface:
      waviness: {value: 0.02, unit: um, source: "[A] new rings, rms of orders 2-30 (ISO 15242 classes), calibrated"}
      waviness_orders: {value: 30, unit: "-", source: "[A]"}
      roughness: {value: 0.001, unit: um, source: "[A] effective roughness through the contact and the oil film, calibrated against healthy recordings"}
      correlation_length: {value: 0.1, unit: mm, source: "[A] about the contact length along the rolling direction"}
      ball_size_spread: {value: 0.1, unit: um, source: "[R] ball grade G10: diameter variation 0.25 um per lot"}
      ovality: {value: 0, unit: um, source: "[A] a round motor end-shield bore; manifests draw 0-8 um (docs/realism.md)"}
  nde:
    <<: *skf6205
    position: {value: 250, unit: mm, source: "[A] fan-end bearing, at the shaft length"}

torsion:
  rotors:
    motor: {inertia: {value: 0.005, unit: kg*m^2, source: "[A] 2 hp induction motor rotor"}}
    coupling: {inertia: {value: 0.001, unit: kg*m^2, source: "[A] coupling and shaft end"}}
    disk: {inertia: {value: 0.01, unit: kg*m^2, source: "[A] midspan disk"}}
    load: {inertia: {value: 0.005, unit: kg*m^2, source: "[A] dynamometer rotor"}}
  links:
    - &coupling
      a: motor
      b: coupling
      stiffness: {value: 1e3, unit: N*m/rad, source: "[A] flexible coupling"}
      damping: {value: 0.5, unit: N*m*s/rad, source: "[A] flexible coupling"}
    - a: coupling
      b: disk
      stiffness: {value: 2.4e4, unit: N*m/rad, source: "[D] G J / L of a 25 mm steel shaft, 0.125 m to midspan"}
      damping: {value: 1, unit: N*m*s/rad, source: "[A] structural damping"}
    - {<<: *coupling, a: disk, b: load}
  motor: motor
  load: load
  motor_stiffness: {value: 2e3, unit: N*m/rad, source: "[A] speed controller to the nominal angle"}
  motor_damping: {value: 20, unit: N*m*s/rad, source: "[A] speed controller"}

casing:
  modes:  # the motor frame on its base plate: the rigid-body modes that carry 1X and 2X; the housing's own
          # modes are the sensor's randomized transfer path
    - direction: x
      mass: {value: 20, unit: kg, source: "[A] motor frame and base plate"}
      frequency: {value: 90, unit: Hz, source: "[A] bolted base on a bench, 50-200 Hz"}
      damping_ratio: {value: 0.05, unit: "-", source: "[A]"}
    - direction: y
      mass: {value: 20, unit: kg, source: "[A] motor frame and base plate"}
      frequency: {value: 140, unit: Hz, source: "[A] bolted base on a bench, 50-200 Hz"}
      damping_ratio: {value: 0.05, unit: "-", source: "[A]"}

sensors:
  de_accel:
    node: de.resonator
    direction: y
    sensitivity: {value: 100, unit: mV/g, source: "[A] typical ICP accelerometer"}
    noise_floor: {value: 3e-3, unit: m/s^2, source: "[R] broadband resolution of a 100 mV/g ICP accelerometer, about 0.3 mg"}
    path:
      n_modes: {value: 12, unit: "-", source: "[A] housing modes between the bearing and the sensor"}
      f_min: {value: 0.8, unit: kHz, source: "[A]"}
      f_max: {value: 20, unit: kHz, source: "[A]"}
      damping_ratio: {value: 0.03, unit: "-", source: "[A] bolted steel housing, 1-5 %"}
      damping_spread: {value: 0.4, unit: "-", source: "[A]"}
      participation_spread: {value: 1.0, unit: "-", source: "[A]"}
      gain: {value: 2, unit: "-", source: "[A] the housing's accelerance above its modes over the rigid transmission, minus 1 (measured housings rise 6-20 dB over 1-10 kHz)"}
      cross_coupling: {value: 0.5, unit: "-", source: "[A] housing modes are not aligned with the sensor axis"}
      housing:  # the housing's flexible modes, driven by the force the bearing passes into it
        n_modes: {value: 40, unit: "-", source: "[A] modes of the housing and frame between the bearing and the sensor below 20 kHz"}
        f_min: {value: 250, unit: Hz, source: "[A] first flexible mode of a small motor or bearing housing, 200-500 Hz"}
        f_max: {value: 20, unit: kHz, source: "[A]"}
        density_exponent: {value: 0.5, unit: "-", source: "[A] between log-uniform (0) and a plate's uniform density (1)"}
        modal_mass: {value: 50, unit: kg, source: "[A] effective modal mass at the sensor; calibrated so that below the pedestal's mode the housing carries the bearing's force at about the pedestal's own accelerance"}
        mass_spread: {value: 1.0, unit: "-", source: "[A] mode shapes' random amplitude at the bearing and the sensor"}
        damping_ratio: {value: 0.03, unit: "-", source: "[A] bolted steel housing, 1-5 %"}
        damping_spread: {value: 0.4, unit: "-", source: "[A]"}
    mount_frequency: {value: 9, unit: kHz, source: "[R] magnetic base, 5-10 kHz (the CWRU rig's sensors are on magnets)"}
    mount_damping_ratio: {value: 0.05, unit: "-", source: "[R] Q 10-30"}
    highpass: {value: 0.5, unit: Hz, source: "[R] ICP coupler corner, 0.3-3 Hz"}
    adc_bits: {value: 24, unit: "-", source: "[A] sigma-delta converter"}
    adc_range: {value: 500, unit: m/s^2, source: "[A] +-50 g input range"}

motor:
  line_frequency: {value: 60, unit: Hz, source: "CWRU Bearing Data Center: a 2 hp Reliance Electric motor on 60 Hz"}
  rotor_bars: {value: 28, unit: "-", source: "[A] typical for a 4-pole 2 hp motor"}
  rated_torque: {value: 8.1, unit: N*m, source: "[D] 2 hp at 1750 rpm"}
  rated_speed_drop: {value: 0.0243, unit: "-", source: "[D] CWRU: 1797 rpm at 0 hp to 1730 rpm at 3 hp (12.4 N*m)"}
  magnetic_pull: {value: 2, unit: N, source: "[A] unbalanced magnetic pull of a small static air-gap eccentricity"}
  bar_pass_force: {value: 0.5, unit: N, source: "[A]"}
  torque_ripple: {value: 0.01, unit: "-", source: "[A] of the load torque, at twice line frequency"}

background:
  force_density: {value: 0.001, unit: N/sqrt(Hz), source: "[A] fan, flow and foundation excitation, calibrated against healthy recordings"}
  impact_rate: {value: 0, unit: Hz, source: "[A] none (docs/realism.md: 1-30 per second tried on the UESTC bench)"}
  impact_impulse: {value: 0, unit: N*s, source: "[A] none (docs/realism.md: 1e-5-4e-5 N*s tried; 3e-5 at 20 per second gives a healthy kurtosis of 3.3, measured 3.1-6.1)"}

operating:
  speed_hz: {value: 1797, unit: rpm, source: "CWRU Bearing Data Center, 0 hp (29.95 Hz); the no-load speed (the motor slows with load)"}
  load_nm: {value: 1, unit: N*m, source: "[A] light load torque"}
  radial_load_n: {value: 0, unit: N, source: "[A] none applied: the rotor's weight loads the bearings (gravity)"}
  radial_load_position: {value: 125, unit: mm, source: "[A] midspan"}
  fs_out: {value: 48, unit: kHz, source: "CWRU Bearing Data Center, 48 kHz drive-end data"}
  gravity: true

tacho_shaft: rotor

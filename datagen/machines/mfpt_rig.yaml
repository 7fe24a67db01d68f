# A bearing test rig mirroring the MFPT bearing fault data set (Society for Machinery Failure
# Prevention Technology; data owner Eric Bechhoefer): a motor-driven shaft at a constant 25 Hz on
# the NICE test bearing and a support bearing, a radial load of 0-300 lbs on the test bearing,
# 48,828 Hz, acceleration in g.
# What the data set states is quoted as "MFPT: ..."; everything else is assumed ([A]), taken from
# the literature ([R]) or derived ([D]): the rig's layout, masses, motor and sensor are not published
# with the data.
# Repeated blocks use YAML anchors (&name) and merge keys (<<: *name).

name: mfpt_rig
description: >-
  MFPT bearing rig: the NICE test bearing (8 rolling elements of 0.235 in on a 1.245 in pitch) and
  a support bearing on one motor-driven shaft at 25 Hz, a radial load on the test bearing, 48,828 Hz.

materials:
  steel:
    young: {value: 208, unit: GPa, source: "[A] bearing steel"}
    poisson: {value: 0.3, unit: "-", source: "[A] steel"}
    density: {value: 7850, unit: kg/m^3, source: "[A] steel"}

shafts:
  rotor:
    length: {value: 250, unit: mm, source: "[A] distance between bearing centres"}
    diameter: {value: 20, unit: mm, source: "[A] about the bore of a bearing of 1.245 in pitch"}
    material: steel
    rotor_mass: {value: 4, unit: kg, source: "[A] shaft with hub and loading collar"}
    unbalance: {value: 40, unit: g*mm, source: "[A] ISO 21940-11 grade G6.3 on a 4 kg rotor at 1500 rpm"}
    misalignment_force: {value: 5, unit: N, source: "[A] coupling reaction of a small parallel offset"}
    misalignment_position: {value: 250, unit: mm, source: "[A] the coupling beyond the support bearing"}

gears: {}
meshes: []

bearings:
  test: &nice
    shaft: rotor
    position: {value: 0, unit: mm, source: "[A] test bearing at the shaft end, under the radial load"}
    n_rows: {value: 1, unit: "-", source: "[A] single row"}
    n_balls: {value: 8, unit: "-", source: "MFPT: NICE bearing, 8 rolling elements"}
    ball_diameter: {value: 0.235, unit: in, source: "MFPT: roller diameter 0.235 in"}
    pitch_diameter: {value: 1.245, unit: in, source: "MFPT: pitch diameter 1.245 in"}
    contact_angle: {value: 0, unit: deg, source: "MFPT: contact angle 0 deg"}
    radial_clearance: {value: 5, unit: um, source: "[A] normal clearance of a small ball bearing"}
    self_aligning: false
    hertz_constant: {value: null, unit: N/m^1.5, source: "[D] from the ball and race geometry"}
    inner_groove_conformity: {value: 0.52, unit: "-", source: "[A] typical deep-groove ball bearing"}
    outer_groove_conformity: {value: 0.52, unit: "-", source: "[A] typical deep-groove ball bearing"}
    damping: {value: 500, unit: N*s/m, source: "[A] as bearing_rig"}
    slip: {value: 0.015, unit: "-", source: "[R] Antoni & Randall: ball-pass intervals jitter 1-2 %, cumulatively"}
    cage_slip: {value: 0.01, unit: "-", source: "[R] mean cage lag 0.5-2 % of the kinematic speed"}
    inner_ring_mass: {value: 0.03, unit: kg, source: "[A] lumped with the shaft"}
    material: steel
    pedestal:
      mass: {value: 2, unit: kg, source: "[A] as bearing_rig"}
      stiffness: {value: 5e8, unit: N/m, source: "[A] as bearing_rig"}
      damping: {value: 1e3, unit: N*s/m, source: "[A] as bearing_rig"}
      resonator_mass: {value: 1, unit: kg, source: "[A] as bearing_rig"}
      resonator_frequency: {value: 8, unit: kHz, source: "[A] housing resonance inside the 24 kHz band"}
      resonator_damping_ratio: {value: 0.05, unit: "-", source: "[A] as bearing_rig"}
    surface:
      waviness: {value: 0.02, unit: um, source: "[A] as bearing_rig"}
      waviness_orders: {value: 30, unit: "-", source: "[A]"}
      roughness: {value: 0.001, unit: um, source: "[A] as bearing_rig"}
      correlation_length: {value: 0.1, unit: mm, source: "[A] about the contact length along the rolling direction"}
      ball_size_spread: {value: 0.1, unit: um, source: "[R] ball grade G10: diameter variation 0.25 um per lot"}
      ovality: {value: 0, unit: um, source: "[A] a round housing bore; the MFPT manifest draws 0-8 um (docs/realism.md)"}
  support:
    <<: *nice
    position: {value: 250, unit: mm, source: "[A] support bearing at the shaft length"}

torsion:
  rotors:
    motor: {inertia: {value: 0.005, unit: kg*m^2, source: "[A] rotor of a 1-2 hp induction motor"}}
    coupling: {inertia: {value: 0.001, unit: kg*m^2, source: "[A] coupling and shaft end"}}
    disk: {inertia: {value: 0.005, unit: kg*m^2, source: "[A] hub and loading collar"}}
    load: {inertia: {value: 0.001, unit: kg*m^2, source: "[A] free shaft end"}}
  links:
    - &coupling
      a: motor
      b: coupling
      stiffness: {value: 1e3, unit: N*m/rad, source: "[A] flexible coupling"}
      damping: {value: 0.5, unit: N*m*s/rad, source: "[A] flexible coupling"}
    - a: coupling
      b: disk
      stiffness: {value: 1.3e4, unit: N*m/rad, source: "[D] G J / L of a 20 mm steel shaft, 0.125 m"}
      damping: {value: 1, unit: N*m*s/rad, source: "[A] structural damping"}
    - a: disk
      b: load
      stiffness: {value: 1.3e4, unit: N*m/rad, source: "[D] G J / L of a 20 mm steel shaft, 0.125 m"}
      damping: {value: 1, unit: N*m*s/rad, source: "[A] structural damping"}
  motor: motor
  load: load
  motor_stiffness: {value: 2e3, unit: N*m/rad, source: "[A] speed controller to the nominal angle (MFPT: 25 Hz constant)"}
  motor_damping: {value: 20, unit: N*m*s/rad, source: "[A] speed controller"}

casing:
  modes:  # the rig's frame on its base: the rigid-body modes that carry 1X and 2X
    - direction: x
      mass: {value: 20, unit: kg, source: "[A] frame and base plate"}
      frequency: {value: 90, unit: Hz, source: "[A] bolted base on a bench, 50-200 Hz"}
      damping_ratio: {value: 0.05, unit: "-", source: "[A]"}
    - direction: y
      mass: {value: 20, unit: kg, source: "[A] frame and base plate"}
      frequency: {value: 140, unit: Hz, source: "[A] bolted base on a bench, 50-200 Hz"}
      damping_ratio: {value: 0.05, unit: "-", source: "[A]"}

sensors:
  accel:
    node: test.resonator
    direction: y
    sensitivity: {value: 100, unit: mV/g, source: "[A] typical ICP accelerometer (MFPT: signal in g)"}
    noise_floor: {value: 3e-3, unit: m/s^2, source: "[R] broadband resolution of a 100 mV/g ICP accelerometer, about 0.3 mg"}
    path:
      n_modes: {value: 12, unit: "-", source: "[A] housing modes between the bearing and the sensor"}
      f_min: {value: 0.8, unit: kHz, source: "[A]"}
      f_max: {value: 24, unit: kHz, source: "[A] up to the Nyquist limit of 48,828 Hz sampling"}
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
    mount_frequency: {value: 15, unit: kHz, source: "[A] mounting not stated; stud or magnet, 5-30 kHz"}
    mount_damping_ratio: {value: 0.05, unit: "-", source: "[R] Q 10-30"}
    highpass: {value: 0.5, unit: Hz, source: "[R] ICP coupler corner, 0.3-3 Hz"}
    adc_bits: {value: 24, unit: "-", source: "[A] sigma-delta converter"}
    adc_range: {value: 500, unit: m/s^2, source: "[A] +-50 g input range"}

motor:
  line_frequency: {value: 60, unit: Hz, source: "[A] US mains; 25 Hz (1500 rpm) implies an inverter or a belt"}
  rotor_bars: {value: 28, unit: "-", source: "[A] typical for a 4-pole motor"}
  rated_torque: {value: 8.1, unit: N*m, source: "[A] 2 hp motor, as bearing_rig"}
  rated_speed_drop: {value: 0.0, unit: "-", source: "MFPT: shaft speed 25 Hz, constant (speed-controlled)"}
  magnetic_pull: {value: 2, unit: N, source: "[A] as bearing_rig"}
  bar_pass_force: {value: 0.5, unit: N, source: "[A] as bearing_rig"}
  torque_ripple: {value: 0.01, unit: "-", source: "[A] of the load torque, at twice line frequency"}

background:
  force_density: {value: 0.001, unit: N/sqrt(Hz), source: "[A] as bearing_rig: fan, flow and foundation excitation"}
  impact_rate: {value: 0, unit: Hz, source: "[A] none (docs/realism.md: 1-30 per second tried on the UESTC bench)"}
  impact_impulse: {value: 0, unit: N*s, source: "[A] none (docs/realism.md: 1e-5-4e-5 N*s tried; 3e-5 at 20 per second gives a healthy kurtosis of 3.3, measured 3.1-6.1)"}

operating:
  speed_hz: {value: 25, unit: Hz, source: "MFPT: shaft speed 25 Hz (1500 rpm), constant"}
  load_nm: {value: 1, unit: N*m, source: "[A] light drive torque"}
  radial_load_n: {value: 445, unit: N, source: "[A] 100 lbs, inside the data set's 0-300 lbs"}
  radial_load_position: {value: 0, unit: mm, source: "[A] the radial load acts on the test bearing"}
  fs_out: {value: 48.828, unit: kHz, source: "MFPT: sampling rate 48,828 Hz"}
  gravity: true

tacho_shaft: rotor

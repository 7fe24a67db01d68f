# The UNSW single-stage spur gearbox test rig (Sawalhi & Randall, MSSP 22, 2008; IMAC XXIX 2011).
# Evidence tags in the sources, as in the project's physics notes:
#   [V] verified in IMAC XXIX (2011) "Linking Models and Experiments, Vol. 2", pp. 399-406
#   [S] given in the seed papers (Sawalhi & Randall 2008 and successors), not re-verified
#   [D] derived from the other values here
#   [A] assumed: a physically consistent default, to calibrate against the real rig
# Repeated blocks use YAML anchors (&name) and merge keys (<<: *name).

name: unsw_spur_gearbox
description: >-
  UNSW spur gearbox rig: 32:32 spur gears on two shafts, each shaft on two Koyo 1205
  double-row self-aligning ball bearings, flywheels and flexible couplings on both sides,
  10 Hz and 50 N*m.

materials:
  steel:
    young: {value: 206, unit: GPa, source: "[A] through-hardened gear/bearing steel (notes 3.5)"}
    poisson: {value: 0.3, unit: "-", source: "[A] steel"}
    density: {value: 7850, unit: kg/m^3, source: "[A] steel"}

shafts:
  input: &shaft
    length: {value: 150, unit: mm, source: "[A] distance between bearing centres (notes 7)"}
    diameter: {value: 25, unit: mm, source: "[V] Koyo 1205 bore, IMAC p.400 (notes 7)"}
    material: steel
    unbalance: {value: 200, unit: g*mm, source: "[A] ISO 21940-11 grade G2.5 on a 5 kg shaft assembly at 10 Hz"}
    misalignment_force: {value: 2, unit: N, source: "[A] reaction of the flexible coupling to a small parallel offset"}
    misalignment_position: {value: 0, unit: mm, source: "[A] the coupling end"}
  output: *shaft

gears:
  pinion: &gear
    shaft: input
    position: {value: 75, unit: mm, source: "[A] midspan"}
    n_teeth: {value: 32, unit: "-", source: "[V] IMAC p.400: 32 teeth on each gear"}
    module: {value: 3, unit: mm, source: "[A] to verify (notes 3.5)"}
    pressure_angle: {value: 20, unit: deg, source: "[A] standard (notes 7)"}
    face_width: {value: 20, unit: mm, source: "[A] to verify (notes 3.5)"}
    addendum_coeff: {value: 1.0, unit: "-", source: "[A] standard full-depth involute"}
    dedendum_coeff: {value: 1.25, unit: "-", source: "[A] standard full-depth involute"}
    bore_diameter: {value: 25, unit: mm, source: "[A] shaft diameter"}
    mass: {value: null, unit: kg, source: "[D] solid disc from the geometry"}
    inertia: {value: null, unit: kg*m^2, source: "[D] solid disc from the geometry"}
    eccentricity: {value: 2, unit: um, source: "[A] a precision ground gear (ISO 1328 grade 4-5), below the mesh deflection at 50 N*m (3.7 um); gives shaft-rate sidebands"}
    material: steel
  wheel:
    <<: *gear
    shaft: output

meshes:
  - driver: pinion
    driven: wheel
    backlash: {value: 100, unit: um, source: "[A] total, along the line of action (notes 7)"}
    damping_ratio: {value: 0.05, unit: "-", source: "[A] (notes 2.4, 7)"}
    profile_error_rms: {value: 0, unit: um, source: "[A] healthy gears without profile errors"}
    samples_per_mesh: 256

bearings:
  input_de: &koyo1205
    shaft: input
    position: {value: 0, unit: mm, source: "[A] first bearing of the shaft"}
    n_rows: {value: 2, unit: "-", source: "[V] Koyo 1205 double row, IMAC p.400"}
    n_balls: {value: 12, unit: "-", source: "[S] per row; consistent with BPFI 71.1 Hz of IMAC p.400 [D]"}
    ball_diameter: {value: 7.12, unit: mm, source: "[V] IMAC p.400"}
    pitch_diameter: {value: 38.5, unit: mm, source: "[V] IMAC p.400"}
    contact_angle: {value: 0, unit: deg, source: "[V] IMAC p.400"}
    radial_clearance: {value: 5, unit: um, source: "[A] half the diametral clearance (notes 7)"}
    self_aligning: true
    hertz_constant: {value: null, unit: N/m^1.5, source: "[D] from the ball and race geometry"}
    inner_groove_conformity: {value: 0.52, unit: "-", source: "[A] typical ball bearing"}
    damping: {value: 500, unit: N*s/m, source: "[A] contact damping per direction (notes 7)"}
    row_stagger: {value: 0, unit: "-", source: "[A] unverified for a real 1205 (notes 2.5)"}
    slip: {value: 0.015, unit: "-", source: "[S] random slip 1-2 % of the ball pitch (notes 2.5)"}
    cage_slip: {value: 0.01, unit: "-", source: "[R] mean cage lag 0.5-2 % of the kinematic speed"}
    inner_ring_mass: {value: 0.1, unit: kg, source: "[A] lumped with the shaft"}
    material: steel
    pedestal:
      mass: {value: 2, unit: kg, source: "[A] outer race and housing (notes 7)"}
      stiffness: {value: 5e8, unit: N/m, source: "[A] pedestal to casing (notes 7)"}
      damping: {value: 1e3, unit: N*s/m, source: "[A] (notes 7)"}
      resonator_mass: {value: 1, unit: kg, source: "[R] Sawalhi & Randall 2008 Part I as recalled (notes 2.2)"}
      resonator_frequency: {value: 15, unit: kHz, source: "[S] 15 kHz bearing resonance; coupled mode (notes 2.2)"}
      resonator_damping_ratio: {value: 0.05, unit: "-", source: "[R]/[D] notes 2.2"}
    surface:
      waviness: {value: 0.02, unit: um, source: "[A] as the bearing_rig preset (calibrated on healthy recordings)"}
      waviness_orders: {value: 30, unit: "-", source: "[A]"}
      roughness: {value: 0.001, unit: um, source: "[A] as the bearing_rig preset (calibrated on healthy recordings)"}
      correlation_length: {value: 0.1, unit: mm, source: "[A] about the contact length"}
      ball_size_spread: {value: 0.1, unit: um, source: "[R] ball grade G10"}
      ovality: {value: 0, unit: um, source: "[A] a round housing bore"}
  input_nde:
    <<: *koyo1205
    position: {value: 150, unit: mm, source: "[A] second bearing, at the shaft length"}
  output_de:
    <<: *koyo1205
    shaft: output
  output_nde:
    <<: *koyo1205
    shaft: output
    position: {value: 150, unit: mm, source: "[A] second bearing, at the shaft length"}

torsion:
  rotors:
    motor: {inertia: {value: 0.02, unit: kg*m^2, source: "[A] placeholder (notes 7)"}}
    coupling_in: {inertia: {value: 0.002, unit: kg*m^2, source: "[A] coupling and shaft end"}}
    flywheel_in: {inertia: {value: 0.2, unit: kg*m^2, source: "[A] placeholder; flywheels [V] IMAC p.400"}}
    flywheel_out: {inertia: {value: 0.2, unit: kg*m^2, source: "[A] placeholder; flywheels [V] IMAC p.400"}}
    coupling_out: {inertia: {value: 0.002, unit: kg*m^2, source: "[A] coupling and shaft end"}}
    load: {inertia: {value: 0.02, unit: kg*m^2, source: "[A] hydraulic pump placeholder (notes 7)"}}
  links:
    - &coupling
      a: motor
      b: coupling_in
      stiffness: {value: 1e3, unit: N*m/rad, source: "[A] flexible coupling (notes 7); [V] flexible in torsion, IMAC p.400"}
      damping: {value: 0.5, unit: N*m*s/rad, source: "[A] flexible coupling"}
    - &shaft_torsion
      a: coupling_in
      b: flywheel_in
      stiffness: {value: 2e4, unit: N*m/rad, source: "[D] G J / L of a 25 mm steel shaft, 0.15 m (notes 7)"}
      damping: {value: 1, unit: N*m*s/rad, source: "[A] structural damping"}
    - {<<: *shaft_torsion, a: flywheel_in, b: pinion}
    - {<<: *shaft_torsion, a: wheel, b: flywheel_out}
    - {<<: *shaft_torsion, a: flywheel_out, b: coupling_out}
    - {<<: *coupling, a: coupling_out, b: load}
  motor: motor
  load: load
  motor_stiffness: {value: 2e3, unit: N*m/rad, source: "[A] speed controller to the nominal angle"}
  motor_damping: {value: 20, unit: N*m*s/rad, source: "[A] speed controller"}

casing:
  modes:
    - direction: x
      mass: {value: 10, unit: kg, source: "[A] placeholder; tune to the casing FRF (notes 7)"}
      frequency: {value: 1.2, unit: kHz, source: "[A] placeholder; tune to the casing FRF (notes 7)"}
      damping_ratio: {value: 0.02, unit: "-", source: "[A] placeholder (notes 7)"}
    - direction: y
      mass: {value: 10, unit: kg, source: "[A] placeholder; tune to the casing FRF (notes 7)"}
      frequency: {value: 3.0, unit: kHz, source: "[A] placeholder; tune to the casing FRF (notes 7)"}
      damping_ratio: {value: 0.02, unit: "-", source: "[A] placeholder (notes 7)"}

sensors:
  casing_above_output_de: &accelerometer
    node: output_de.resonator
    direction: y
    sensitivity: {value: 100, unit: mV/g, source: "[A] typical ICP accelerometer"}
    noise_floor: {value: 3e-3, unit: m/s^2, source: "[R] broadband resolution of a 100 mV/g ICP accelerometer, about 0.3 mg"}
    path:
      n_modes: {value: 8, unit: "-", source: "[A] casing modes between the bearing housing and the sensor"}
      f_min: {value: 1, unit: kHz, source: "[A]"}
      f_max: {value: 20, unit: kHz, source: "[A]"}
      damping_ratio: {value: 0.02, unit: "-", source: "[A] as the casing modes"}
      damping_spread: {value: 0.4, unit: "-", source: "[A]"}
      participation_spread: {value: 1.0, unit: "-", source: "[A]"}
      gain: {value: 2, unit: "-", source: "[A] the housing's accelerance above its modes over the rigid transmission, minus 1 (measured housings rise 6-20 dB over 1-10 kHz)"}
      cross_coupling: {value: 0.5, unit: "-", source: "[A] casing modes are not aligned with the sensor axis"}
    mount_frequency: {value: 28, unit: kHz, source: "[R] stud mounting, 25-35 kHz"}
    mount_damping_ratio: {value: 0.03, unit: "-", source: "[R] Q 10-30"}
    highpass: {value: 0.5, unit: Hz, source: "[R] ICP coupler corner, 0.3-3 Hz"}
  casing_x:
    <<: *accelerometer
    node: casing
    direction: x

operating:
  speed_hz: {value: 10, unit: Hz, source: "[V] IMAC p.400"}
  load_nm: {value: 50, unit: N*m, source: "[S] seed paper"}
  radial_load_n: {value: 0, unit: N, source: "[A] no static radial load besides the mesh force"}
  fs_out: {value: 48, unit: kHz, source: "[S] measured at 48 kHz"}

tacho_shaft: output

background:
  force_density: {value: 0.01, unit: N/sqrt(Hz), source: "[A] pump, fan and flow excitation of the hydraulic rig; masks the bearings' varying compliance in healthy recordings (envelope lines below 3)"}
  impact_rate: {value: 0, unit: Hz, source: "[A] none (docs/realism.md: 1-30 per second tried on the UESTC bench)"}
  impact_impulse: {value: 0, unit: N*s, source: "[A] none (docs/realism.md: 1e-5-4e-5 N*s tried; 3e-5 at 20 per second gives a healthy kurtosis of 3.3, measured 3.1-6.1)"}

# Fidelity cms: finite-element casing and shafts, Craig-Bampton reduced (IMAC XXIX 2011; notes 4).
cms:
  casing:
    width: {value: 300, unit: mm, source: "[A] across the shafts; UNSW casing drawings not available"}
    height: {value: 250, unit: mm, source: "[A] base plate included"}
    wall: {value: 10, unit: mm, source: "[A]"}
    base: {value: 20, unit: mm, source: "[A] base plate"}
    flange: {value: 20, unit: mm, source: "[A] base plate overhang"}
    boss_length: {value: 15, unit: mm, source: "[A] bearing-housing boss outside the wall"}
    rib_thickness: {value: 0, unit: mm, source: "[A] no ribs"}
    material: steel
    bores:
      input:
        x: {value: 102, unit: mm, source: "[D] centre distance 96 mm (32 + 32 teeth, module 3), symmetric"}
        y: {value: 140, unit: mm, source: "[A] shaft height above the base"}
        radius: {value: 26, unit: mm, source: "[V] Koyo 1205 outer diameter 52 mm"}
        boss_radius: {value: 42, unit: mm, source: "[A]"}
      output:
        x: {value: 198, unit: mm, source: "[D] centre distance 96 mm"}
        y: {value: 140, unit: mm, source: "[A]"}
        radius: {value: 26, unit: mm, source: "[V] Koyo 1205 outer diameter 52 mm"}
        boss_radius: {value: 42, unit: mm, source: "[A]"}
    sensors:
      casing_above_output_de:
        x: {value: 198, unit: mm, source: "[A] above the output shaft"}
        y: {value: 250, unit: mm, source: "[A] on the top cover"}
        z: {value: 20, unit: mm, source: "[A] just inside the front (drive-end) bearing wall"}
        direction: y
      casing_x:
        x: {value: 300, unit: mm, source: "[A] on the side wall"}
        y: {value: 140, unit: mm, source: "[A] at shaft height"}
        z: {value: 72.5, unit: mm, source: "[A] mid-depth"}
        direction: x
    pads:
      vertical: {value: 5e5, unit: N/m, source: "[A] rubber pad, per corner"}
      shear: {value: 1.5e5, unit: N/m, source: "[A] rubber pad, per corner"}
      size: {value: 30, unit: mm, source: "[A] pad footprint"}
      damping_ratio: {value: 0.05, unit: "-", source: "[A] rubber"}
    element_size: {value: 12.5, unit: mm, source: "[A] ~6e4 DOF, order 2; UNSW model 104 340 DOF [V] IMAC p.402"}
    element_order: 2
    n_modes: 140
    damping_ratio: {value: 0.02, unit: "-", source: "[A] raised above a bare casing's, as IMAC p.405 had to [V]"}
    frequency_scale: {value: 1, unit: "-", source: "[A] nominal"}
    frequency_spread: {value: 0, unit: "-", source: "[A] nominal"}
    boundary_stiffness_scale: {value: 1, unit: "-", source: "[A] nominal"}
    impulse_response_f_max: {value: 25, unit: kHz, source: "[A] above the 19.2 kHz output band at 48 kHz"}
  shafts:
    element_length: {value: 10, unit: mm, source: "[A]"}
    n_modes: 2
    damping_ratio: {value: 0.01, unit: "-", source: "[A] steel shaft"}

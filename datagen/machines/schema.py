"""A machine as a tree of small frozen dataclasses, every quantity in SI units.

Angles are radians, lengths metres, masses kilograms, stiffnesses N/m (lateral) or N·m/rad
(torsional), damping N·s/m or N·m·s/rad, frequencies Hz. The YAML presets in this folder carry each
value with its unit and its source; :mod:`datagen.machines.load` converts them to these classes.

Lateral coordinates: ``y`` is vertical and parallel to the gear line of action, ``x`` horizontal.
"""
from __future__ import annotations

from dataclasses import asdict, dataclass, field


@dataclass(frozen=True)
class Material:
    young: float  # Pa
    poisson: float  # -
    density: float  # kg/m^3

    @property
    def shear_modulus(self) -> float:
        return self.young / (2.0 * (1.0 + self.poisson))


@dataclass(frozen=True)
class Shaft:
    """A shaft line between its bearings; lateral bending is lumped at bearings and gears."""

    length: float  # m, distance between the two bearing centres
    diameter: float  # m
    material: Material
    rotor_mass: float = 0.0  # kg carried by the shaft besides itself and its gears (a motor rotor, disks), lumped at the bearings
    rotor_position: float | None = None  # m from the first bearing; None: midspan
    unbalance: float = 0.0  # kg·m, mass times eccentricity (ISO 21940-11: m_rotor G / Omega)
    unbalance_position: float | None = None  # m from the first bearing; None: midspan
    misalignment_force: float = 0.0  # N, twice-per-revolution coupling reaction (parallel misalignment)
    misalignment_position: float = 0.0  # m from the first bearing: the coupling end


@dataclass(frozen=True)
class Gear:
    n_teeth: int
    module: float  # m
    pressure_angle: float  # rad
    face_width: float  # m
    material: Material
    shaft: str  # name in Machine.shafts
    position: float  # m from the shaft's first bearing
    addendum_coeff: float = 1.0  # addendum / module
    dedendum_coeff: float = 1.25  # dedendum / module
    bore_diameter: float = 0.025  # m
    mass: float | None = None  # kg; None: solid disc from geometry
    inertia: float | None = None  # kg·m^2 polar; None: solid disc from geometry
    eccentricity: float = 0.0  # m, runout of the pitch circle about the shaft axis


@dataclass(frozen=True)
class GearMesh:
    driver: str  # gear name on the driving shaft
    driven: str
    backlash: float = 100e-6  # m, total along the line of action
    damping_ratio: float = 0.05  # of the mean mesh stiffness and equivalent mass
    profile_error_rms: float = 0.0  # m, random tooth-to-tooth profile deviation
    samples_per_mesh: int = 256  # stiffness table resolution per mesh cycle


@dataclass(frozen=True)
class Pedestal:
    """Bearing housing (outer race) mass, its support on the casing, and the high-frequency resonator."""

    mass: float = 2.0  # kg
    stiffness: float = 5e8  # N/m, pedestal to casing, each direction
    damping: float = 1e3  # N·s/m
    resonator_mass: float = 1.0  # kg
    resonator_frequency: float = 15e3  # Hz, of the coupled pedestal-resonator mode (tuned at assembly)
    resonator_damping_ratio: float = 0.05


@dataclass(frozen=True)
class Surface:
    """Distributed surface deviations of a healthy bearing: race waviness (orders 2 to ``waviness_orders``,
    amplitude falling as 1/order), contact-filtered race roughness, ball diameter variation, and the
    outer race's ovality (an out-of-round housing bore that the thin ring follows)."""

    waviness: float = 0.0  # m rms of each race's waviness
    waviness_orders: int = 30
    roughness: float = 0.0  # m rms of each race's roughness as the contact and the oil film pass it on
    correlation_length: float = 0.1e-3  # m along the race (about the contact length)
    ball_size_spread: float = 0.0  # m, std of the ball diameter deviation
    ovality: float = 0.0  # m, amplitude of the outer race's order-2 out-of-roundness, oriented at random


@dataclass(frozen=True)
class Bearing:
    shaft: str
    position: float  # m from the shaft's first bearing
    n_balls: int  # per row
    ball_diameter: float  # m
    pitch_diameter: float  # m
    contact_angle: float = 0.0  # rad
    n_rows: int = 1
    radial_clearance: float = 5e-6  # m (half the diametral clearance)
    hertz_constant: float | None = None  # N/m^1.5 per ball, inner+outer; None: from geometry
    inner_groove_conformity: float = 0.52  # groove radius / ball diameter
    outer_groove_conformity: float = 0.52  # ignored when self_aligning
    self_aligning: bool = False  # spherical outer raceway
    material: Material = field(default_factory=lambda: Material(2.08e11, 0.3, 7850.0))
    damping: float = 500.0  # N·s/m, contact damping, each direction
    row_stagger: float = 0.0  # fraction of the ball pitch between rows
    slip: float = 0.015  # std of the ball-pass interval, fraction of it: the cage phase walks at random
    cage_slip: float = 0.0  # mean cage lag, fraction of the kinematic cage speed
    inner_ring_mass: float = 0.1  # kg, lumped with the shaft at the bearing
    pedestal: Pedestal = field(default_factory=Pedestal)
    surface: Surface = field(default_factory=Surface)


@dataclass(frozen=True)
class Rotor:
    """A torsional inertia; gears are rotors too, named after the gear."""

    inertia: float  # kg·m^2


@dataclass(frozen=True)
class TorsionalLink:
    a: str
    b: str
    stiffness: float  # N·m/rad
    damping: float  # N·m·s/rad


@dataclass(frozen=True)
class Torsion:
    """The drive train: rotors (gear inertias are added from the gears), links, motor and load."""

    rotors: dict[str, Rotor]
    links: tuple[TorsionalLink, ...]
    motor: str  # rotor held to the commanded speed
    load: str  # rotor the load torque acts on
    motor_stiffness: float = 2e3  # N·m/rad, speed controller to the nominal angle
    motor_damping: float = 20.0  # N·m·s/rad


@dataclass(frozen=True)
class CasingMode:
    mass: float  # kg modal mass
    frequency: float  # Hz
    damping_ratio: float = 0.02
    direction: str = "y"  # "x" or "y"


@dataclass(frozen=True)
class Casing:
    modes: tuple[CasingMode, ...]


@dataclass(frozen=True)
class HousingModes:
    """The housing's flexible modes between a bearing and the sensor, driven by the force the bearing's
    pedestal passes into its support: the sensor's accelerance adds
    ``sum_k s^2 / (m_k (s^2 + 2 zeta_k w_k s + w_k^2))`` (modal superposition: each mode adds ``1 / m_k``
    above its frequency and ``1 / (2 zeta_k m_k)`` at it, so the accelerance rises with the number of
    modes below a frequency, as a measured housing's does). Drawn per recording: ``n_modes`` frequencies
    in ``[f_min, f_max]`` with ``N(< f) ~ f^density_exponent`` (1: as many per hertz everywhere, as a
    plate; 2: density growing with frequency, as a solid; 0: log-uniform, as many per octave), damping
    ratios log-normal about ``damping_ratio``, effective modal masses at the sensor ``m_k`` log-normal
    about ``modal_mass`` (``mass_spread``: the mode shapes' random amplitude at the two points).
    ``force_density``: the machine around the housing (motor, coupling, foundation) shaking it with
    white forces at two points, whose modal amplitudes are drawn per mode (standard normal): the
    sensor's broadband floor, carried by the same modes (accelerance ``sum_k g_k / m_k`` above them).
    It is the same for every class, so it is no class cue."""

    n_modes: int = 0
    f_min: float = 200.0  # Hz
    f_max: float = 20e3  # Hz
    density_exponent: float = 1.0
    modal_mass: float = 20.0  # kg, median effective mass of a mode at the sensor
    mass_spread: float = 1.0  # std of ln(m_k)
    damping_ratio: float = 0.03  # median
    damping_spread: float = 0.4  # std of ln(damping ratio)
    force_density: float = 0.0  # N/sqrt(Hz), one-sided, per source


@dataclass(frozen=True)
class PathMode:
    """A fixed structural mode of a transfer path (fitted by ``datagen calibrate``), driven along the
    sensor's axis: it adds ``participation x`` the relative motion of an oscillator at ``frequency``."""

    frequency: float  # Hz
    damping_ratio: float = 0.03
    participation: float = 1.0  # the accelerance above the mode rises by this much


@dataclass(frozen=True)
class TransferPath:
    """Structural modes between the node and the accelerometer, drawn per recording from these ranges:
    ``n_modes`` frequencies log-uniform in ``[f_min, f_max]``, damping ratios log-normal about
    ``damping_ratio``, participations log-normal (``participation_spread``) adding up to ``gain``,
    each mode driven along a direction up to ``cross_coupling`` x 90 deg off the sensor's axis; and
    besides them the fixed ``modes`` (the same in every recording)."""

    n_modes: int = 0
    f_min: float = 1e3  # Hz
    f_max: float = 20e3  # Hz
    damping_ratio: float = 0.03  # median
    damping_spread: float = 0.4  # std of ln(damping ratio)
    participation_spread: float = 1.0  # std of ln(participation)
    gain: float = 1.0  # sum of the participations: the sensor's accelerance above the modes is 1 + gain
    cross_coupling: float = 0.0  # modes lean off the sensor axis by up to this fraction of 90 deg
    housing: HousingModes = field(default_factory=HousingModes)
    modes: tuple[PathMode, ...] = ()  # fixed modes, in addition to the n_modes drawn


@dataclass(frozen=True)
class Sensor:
    """An accelerometer on a node: ``<bearing>.resonator``, ``<bearing>.pedestal``, ``<bearing>.shaft``,
    ``<gear>.centre`` or ``casing``; ``direction`` is ``x`` or ``y``. The measurement chain: the
    structural ``path``, the mounting resonance, the ICP coupler's high-pass, the sensor's white
    noise floor and the converter's quantisation."""

    node: str
    direction: str = "y"
    sensitivity: float = 0.0102  # V/(m/s^2) (100 mV/g)
    noise_floor: float = 1e-3  # m/s^2 rms, white over the output band
    path: TransferPath = field(default_factory=TransferPath)
    mount_frequency: float | None = None  # Hz, mounting resonance (stud 25-35 kHz, magnet 5-10 kHz); None: rigid
    mount_damping_ratio: float = 0.03
    highpass: float = 0.0  # Hz, first-order corner of the ICP coupler; 0: DC coupled
    adc_bits: int = 0  # converter resolution; 0: no quantisation
    adc_range: float = 500.0  # m/s^2, full scale (+-)


@dataclass(frozen=True)
class Motor:
    """An induction motor driving the motor rotor's shaft line: its speed falls with load torque
    (slip), its magnetic field pulls the rotor radially at twice line frequency and at the rotor-bar
    passing order, and its torque ripples at twice line frequency."""

    line_frequency: float = 60.0  # Hz
    rotor_bars: int = 28
    rated_torque: float = 10.0  # N·m
    rated_speed_drop: float = 0.035  # fractional speed drop from no load to rated torque
    magnetic_pull: float = 0.0  # N amplitude at 2 f_L, vertical
    bar_pass_force: float = 0.0  # N amplitude at rotor_bars x shaft speed, vertical
    torque_ripple: float = 0.0  # amplitude at 2 f_L as a fraction of the load torque
    position: float | None = None  # m from the motor shaft's first bearing; None: midspan


@dataclass(frozen=True)
class Background:
    """Broadband structural excitation (flow, fans, foundation): white forces of ``force_density`` on
    each bearing pedestal, x and y, so that their spectrum carries the structure's resonances, and of
    ``frame_force_density`` on each casing (frame) mode: the motor, coupling and floor shaking the frame
    the housings stand on, which reaches the sensor through the pedestals below their resonance (its
    share of the spectrum falls above them, where the pedestal force's rises); and random impacts on
    each bearing pedestal, ``impact_rate`` a second, of log-normal impulses about ``impact_impulse``:
    debris and contamination over-rolled in a healthy bearing, which make a measured healthy signal
    mildly impulsive (kurtosis 3-6) at random times, unlike a defect's periodic strikes."""

    force_density: float = 0.0  # N/sqrt(Hz)
    frame_force_density: float = 0.0  # N/sqrt(Hz)
    impact_rate: float = 0.0  # 1/s per bearing, Poisson
    impact_impulse: float = 0.0  # N*s, median impulse of one impact (ln-std 1, random direction in the x-y plane)


@dataclass(frozen=True)
class Operating:
    speed_hz: float  # input (motor) shaft speed
    load_nm: float  # torque on the load rotor, resisting
    radial_load_n: float = 0.0  # static radial force on the first shaft, midway, along -y
    radial_load_position: float | None = None  # m from the first bearing; None: midspan
    fs_out: float = 48e3  # Hz output sample rate; the integration step follows from the model
    gravity: bool = False


@dataclass(frozen=True)
class CasingPads:
    """Rubber pads under the four corners of the casing base, springs to the ground."""

    vertical: float = 5e5  # N/m per pad
    shear: float = 1.5e5  # N/m per pad, each horizontal direction
    size: float = 0.03  # m, side of the square footprint
    damping_ratio: float = 0.05  # of the six rigid-body modes of the casing on its pads


@dataclass(frozen=True)
class CasingBore:
    """A shaft line through the casing: a bearing housing on each bearing wall."""

    x: float  # m, bore axis from the outer face x = 0
    y: float  # m, bore axis above the bottom of the base plate
    radius: float = 0.026  # m, bearing seat
    boss_radius: float = 0.042  # m


@dataclass(frozen=True)
class CasingSensor:
    """An accelerometer on the finite-element casing: the node nearest ``(x, y, z)`` of the built
    casing, or the named ``node`` of imported casing matrices."""

    x: float | None = None  # m
    y: float | None = None  # m
    z: float | None = None  # m, along the shafts from the outer face of the front bearing wall
    direction: str = "y"  # "x", "y" or "z"
    node: str | None = None


@dataclass(frozen=True)
class FECasing:
    """The solid housing of :mod:`datagen.fe.casing`, its Craig-Bampton reduction and its damping.

    Its depth follows from the shafts: the bearing centres sit at mid-length of the hubs. The
    ``*_scale`` and ``frequency_spread`` fields perturb the reduced model (domain randomization
    without reducing again). With ``matrices`` (a full FE model to reduce, or a Craig-Bampton
    superelement, in a format of :mod:`datagen.fe.matrices_io`, its hub centre nodes named
    ``<bearing>.pedestal``) the casing is imported and its geometry fields are not needed."""

    sensors: dict[str, CasingSensor]  # by machine sensor name
    width: float | None = None  # m, x
    height: float | None = None  # m, y, base plate included
    wall: float | None = None  # m
    base: float | None = None  # m
    material: Material | None = None
    bores: dict[str, CasingBore] = field(default_factory=dict)  # by shaft name
    matrices: str | None = None  # path of imported casing matrices, instead of the geometry
    flange: float = 0.02  # m, base plate overhang
    boss_length: float = 0.015  # m, boss protrusion outside a bearing wall
    rib_thickness: float = 0.0  # m; 0: no ribs
    pads: CasingPads = field(default_factory=CasingPads)  # imported matrices: only its damping_ratio applies
    element_size: float = 0.0125  # m, largest element edge
    element_order: int = 2  # 2: 20-node hexahedra, 1: trilinear
    n_modes: int = 140  # fixed-interface modes kept
    damping_ratio: float = 0.02  # of every elastic mode of the casing on its pads (imported C, if any, instead)
    frequency_scale: float = 1.0  # all casing frequencies scaled (stiffness by its square)
    frequency_spread: float = 0.0  # rms of a random relative change of each fixed-interface frequency
    boundary_stiffness_scale: float = 1.0  # the Guyan (hub) stiffness block scaled
    impulse_response_f_max: float = 25e3  # Hz, modes of the full casing kept for Approach B


@dataclass(frozen=True)
class FEShafts:
    """Timoshenko beam superelements of the shafts' bending (torsion stays lumped)."""

    element_length: float = 0.01  # m, longest beam element
    n_modes: int = 2  # fixed-interface modes kept per shaft
    damping_ratio: float = 0.01  # of every elastic free-free bending mode


@dataclass(frozen=True)
class Cms:
    """The ``cms`` fidelity: finite-element casing and shafts reduced by Craig-Bampton component
    mode synthesis, replacing the lumped casing, pedestals, resonators and shaft springs."""

    casing: FECasing
    shafts: FEShafts = field(default_factory=FEShafts)


@dataclass(frozen=True)
class Machine:
    name: str
    description: str
    shafts: dict[str, Shaft]
    bearings: dict[str, Bearing]
    gears: dict[str, Gear]
    meshes: tuple[GearMesh, ...]
    torsion: Torsion
    casing: Casing
    sensors: dict[str, Sensor]
    operating: Operating
    tacho_shaft: str  # shaft whose once-per-revolution pulse is recorded
    cms: Cms | None = None  # the finite-element model of fidelity cms; None: lpm only
    motor: Motor | None = None  # None: the motor rotor turns at the commanded speed, exciting nothing
    background: Background = field(default_factory=Background)


def machine_to_dict(machine: Machine) -> dict:
    """The machine as JSON-able data in SI units (tuples become lists)."""
    return _plain_data(asdict(machine))


def _plain_data(x):
    if isinstance(x, dict):
        return {k: _plain_data(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_plain_data(v) for v in x]
    return x

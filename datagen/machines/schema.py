"""A machine as a tree of small frozen dataclasses, every quantity in SI units.

Angles are radians, lengths metres, masses kilograms, stiffnesses N/m (lateral) or N·m/rad
(torsional), damping N·s/m or N·m·s/rad, frequencies Hz. The YAML presets in this folder carry each
value with its unit and its source; :mod:`datagen.machines.load` converts them to these classes.

Lateral coordinates: ``y`` is vertical and parallel to the gear line of action, ``x`` horizontal.
"""
from __future__ import annotations

from dataclasses import dataclass, field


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
    slip: float = 0.015  # std of random ball position jitter, fraction of the ball pitch
    cage_slip: float = 0.0  # mean cage lag, fraction of the kinematic cage speed
    inner_ring_mass: float = 0.1  # kg, lumped with the shaft at the bearing
    pedestal: Pedestal = field(default_factory=Pedestal)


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
class Sensor:
    """An accelerometer on a node: ``<bearing>.resonator``, ``<bearing>.pedestal``, ``<bearing>.shaft``,
    ``<gear>.centre`` or ``casing``; ``direction`` is ``x`` or ``y``."""

    node: str
    direction: str = "y"
    sensitivity: float = 0.0102  # V/(m/s^2) (100 mV/g)
    noise_floor: float = 1e-3  # m/s^2 rms broadband over the output band


@dataclass(frozen=True)
class Operating:
    speed_hz: float  # input (motor) shaft speed
    load_nm: float  # torque on the load rotor, resisting
    radial_load_n: float = 0.0  # static radial force on the first shaft, midway, along -y
    radial_load_position: float | None = None  # m from the first bearing; None: midspan
    fs_out: float = 48e3  # Hz output sample rate; integration runs at 4x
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

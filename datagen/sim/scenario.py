"""What a simulation run is asked to do: operating conditions and faults (SI units, angles in rad)."""
from __future__ import annotations

from dataclasses import dataclass

FAULT_TYPES = (
    "healthy",
    "bearing_outer_race",
    "bearing_inner_race",
    "bearing_ball",
    "gear_crack",
    "gear_spall",
    "gear_chipped_tooth",
    "gear_missing_tooth",
)
BEARING_FAULTS = FAULT_TYPES[1:4]
GEAR_FAULTS = FAULT_TYPES[4:]
EXTENTS = ("localized", "extended")
FIDELITIES = ("lpm", "cms")  # lumped-parameter model; finite-element casing and shafts (datagen.sim.cms)
VIRTUAL_SENSORS = ("recovery", "impulse_response")  # cms: Approach A (recovered), B (impulse responses)


@dataclass(frozen=True)
class SpeedProfile:
    """Input shaft speed: ``constant``; ``ramp`` from ``speed_hz`` to ``end_speed_hz`` over the record;
    ``fluctuating``: ``speed_hz * (1 + amplitude * sin(2 pi frequency_hz t))``."""

    speed_hz: float
    kind: str = "constant"
    end_speed_hz: float | None = None
    amplitude: float = 0.0
    frequency_hz: float = 0.0


@dataclass(frozen=True)
class LoadProfile:
    """Load torque: ``constant`` or ``fluctuating`` (``load_nm * (1 + amplitude * sin(2 pi f t))``)."""

    load_nm: float
    kind: str = "constant"
    amplitude: float = 0.0
    frequency_hz: float = 0.0


@dataclass(frozen=True)
class BearingFault:
    """A race or ball defect on one row of one bearing.

    ``size`` is the spall length along the race (m) for localized faults; ``arc`` the angular extent
    (rad) of an extended rough fault. ``angle`` is the angle of the defect's centre from the centre of
    the load zone: fixed for the outer race, at t = 0 for the inner race (which turns with the shaft).
    ``entry`` and ``exit`` are fractions of the length over which the depth ramps in (gradual) and out
    (abrupt). ``roughness`` is the rms depth variation of an extended fault. A ball defect meets a
    race only while the wandering spin axis brings it into the contact: its latitude off the rolling
    track is a random process about ``latitude`` (rad: where the spin axis leaves it; ``None``, the
    default: drawn per recording, anywhere on the sphere, ``sin(latitude)`` uniform) of standard
    deviation ``axis_wander``, and its strikes, half a spin
    turn apart, jitter by ``spin_slip`` cumulatively (a ball's spin is less held than the cage: strikes
    of measured ball faults rarely line up into a clear 2 BSF line). Across the rolling direction a
    defect covers ``width`` of the contact ellipse: that share of the contact's load (the Hertz
    pressure integrated over the strip, :func:`~datagen.sim.bearing.contact_share`) loses its
    depth, the rest keeps its approach. ``race_damage`` (m rms) is the roughness the defect adds to
    both races of its bearing, the debris of a pitted ball or spall rolled into them: a stationary
    broadband rise. Its default (``None``, :func:`~datagen.sim.bearing.race_damage_rms`) is 0 for
    race defects and grows with a ball defect's size: measured ball faults are a broadband rise with
    few clear impacts (UESTC: Gaussian above 3 kHz, kurtosis 3-4, while their race faults' is 16-180).
    """

    type: str
    bearing: str
    row: int = 0
    extent: str = "localized"
    size: float = 1e-3
    depth: float = 100e-6
    angle: float = 0.0
    entry: float = 0.5
    exit: float = 0.05
    arc: float = 0.0
    roughness: float = 3e-6
    ball: int = 0
    width: float | None = None  # m across the rolling direction; None: a race defect spans the contact, a ball defect's is its size
    axis_wander: float = 0.3  # rad, std of a ball defect's latitude from the rolling track (spin-axis wander)
    latitude: float | None = None  # rad, a ball defect's mean latitude from the rolling track (None: drawn)
    spin_slip: float = 0.1  # cumulative jitter of a ball defect's strike intervals (the cage's is the bearing's slip)
    race_damage: float | None = None  # m rms, roughness its debris adds to both races (None: the type's default)


@dataclass(frozen=True)
class GearFault:
    """A tooth fault on ``n_teeth`` adjacent teeth of ``gear`` starting at ``tooth``.

    ``severity`` in [0, 1] is the fraction of the faulty tooth's stiffness lost (crack, MDTB-style
    profiles), of the face width lost (spall), of the tooth height lost from the tip (chip); a missing
    tooth has severity 1. A crack given by ``crack_depth`` (m, at ``crack_angle`` from the tooth centre
    line) is computed by the potential-energy method instead and overrides ``severity``.
    """

    type: str
    gear: str
    tooth: int = 0
    n_teeth: int = 1
    severity: float = 0.5
    crack_depth: float | None = None
    crack_angle: float = 0.7854
    spall_length: float = 1e-3  # m, along the profile
    spall_position: float = 0.5  # centre of the spall as a fraction of the active profile, root to tip
    spall_depth: float = 0.0  # m, optional profile deviation (transmission error) in the spall


@dataclass(frozen=True)
class Scenario:
    speed: SpeedProfile
    load: LoadProfile
    faults: tuple = ()

    @property
    def fault_type(self) -> str:
        return self.faults[0].type if self.faults else "healthy"

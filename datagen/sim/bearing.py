"""Rolling-element bearing set-up physics: Hertzian ball contacts, kinematics, defects, statics, slip.

Pure functions of a :class:`datagen.machines.schema.Bearing` (SI units, angles in rad) that the
time-stepping kernel evaluates once per run. Conventions:

* the outer ring is fixed, the inner ring turns with the shaft;
* ball ``j`` of row ``r`` sits at the cage angle
  ``phi = cage_angle + 2 pi (j + r * row_stagger) / n_balls`` and every per-ball array is ordered
  row by row, index ``r * n_balls + j``;
* the radial approach of ball ``j`` is ``delta_j = dx cos(phi) + dy sin(phi) - radial_clearance`` with
  ``(dx, dy)`` the inner-ring displacement relative to the outer ring; a defect adds clearance
  (its depth) where it lies under the ball.

References
----------
.. [Harris] T. A. Harris, M. N. Kotzalas, *Rolling Bearing Analysis*, 5th ed., CRC Press, 2007:
   curvature sums and differences of ball-raceway contacts, Hertz point contact, Stribeck load
   distribution, rolling kinematics.
.. [Hamrock] B. J. Hamrock, D. E. Brewe, "Simplified solution for stresses and deformations",
   J. Lubrication Technology 105 (1983) 171-177: load-deflection relation of an elliptical contact
   in terms of the complete elliptic integrals.
.. [ISO16281] ISO/TS 16281:2008, *Rolling bearings - Methods for calculating the modified reference
   rating life for universally loaded bearings*: ellipticity equation and contact spring constant.
.. [Sawalhi] N. Sawalhi, R. B. Randall, "Simulating gear and bearing interactions in the presence
   of faults, Part I", Mech. Syst. Signal Process. 22 (2008) 1924-1951; "Vibration response of
   spalled rolling element bearings", MSSP 25 (2011) 846-870: spall depth profiles, ball drop,
   random slip.
"""
from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq
from scipy.special import ellipe, ellipk

from datagen.machines.rules import bearing_problems, field_problems
from datagen.machines.schema import Bearing
from datagen.sim.scenario import BEARING_FAULTS, EXTENTS, BearingFault

__all__ = [
    "BearingStatics",
    "DefectProfile",
    "ball_angles",
    "bearing_statics",
    "cage_ratio",
    "defect_profile",
    "hertz_constant",
    "inner_race_radius",
    "max_ball_drop",
    "outer_race_radius",
    "contact_ellipse",
    "contact_share",
    "race_surface",
    "ovality_depth",
    "spin_ratio",
]


# --------------------------------------------------------------------------------------------
# Hertzian contact constant
# --------------------------------------------------------------------------------------------


def _ellipticity_parameter(curvature_difference: float) -> float:
    """Parameter ``m = 1 - (b/a)^2`` of the contact ellipse for a curvature difference F(rho).

    Solves ``F(rho) = ((kappa^2 + 1) E(m) - 2 K(m)) / ((kappa^2 - 1) E(m))`` with
    ``kappa = a/b = (1 - m)^(-1/2)`` ([Harris], [ISO16281] eq. 2). Below ``F = 4e-5`` the closed
    form loses digits to cancellation and its expansion ``F = 3m/8 (1 + m/2) + O(m^3)`` is inverted
    instead (relative error < 1e-8).
    """
    if curvature_difference < 4e-5:
        return 8.0 * curvature_difference / 3.0 * (1.0 - 4.0 * curvature_difference / 3.0)

    def residual(m: float) -> float:
        k, e = ellipk(m), ellipe(m)
        return ((2.0 - m) * e - 2.0 * (1.0 - m) * k) / (m * e) - curvature_difference

    return brentq(residual, 1e-4, 1.0 - 1e-14, xtol=1e-16, rtol=1e-13)


def _contact_constant(sum_rho: float, diff_rho: float, reduced_modulus: float) -> float:
    """Load-deflection constant ``Q = K delta^1.5`` (N/m^1.5) of one elliptical point contact.

    ``K = pi kappa E' sqrt(2 E(m) R / (9 K(m)^3))`` with ``R = 1 / sum_rho`` ([Hamrock] eq. for the
    approach ``delta = K(m) [9 / (2 E(m) R) (Q / (pi kappa E'))^2]^(1/3)``; identical to
    [ISO16281] ``c_p = 1.48 E' ...`` since ``pi sqrt(2) / 3 = 1.481``).
    """
    m = _ellipticity_parameter(diff_rho)
    kappa = 1.0 / math.sqrt(1.0 - m)
    first, second = ellipk(m), ellipe(m)
    return math.pi * kappa * reduced_modulus * math.sqrt(2.0 * second / (9.0 * first**3 * sum_rho))


def _outer_conformity(bearing: Bearing) -> float:
    """Outer groove radius over ball diameter; for a self-aligning bearing the sphere radius.

    The spherical outer raceway of a self-aligning ball bearing is centred on the bearing centre,
    so its contact normal passes through that centre; with the ball centre on the pitch circle
    (radius D/2) at contact angle alpha the sphere radius is ``D / (2 cos alpha) + d / 2``
    (``(D + d) / 2`` for alpha = 0).
    """
    if bearing.self_aligning:
        sphere = bearing.pitch_diameter / (2.0 * math.cos(bearing.contact_angle))
        return (sphere + 0.5 * bearing.ball_diameter) / bearing.ball_diameter
    return bearing.outer_groove_conformity


def _check_geometry(bearing: Bearing) -> None:
    problems = _problems(bearing)
    if problems:
        raise ValueError("; ".join(problems))


@functools.lru_cache(maxsize=64)
def _problems(bearing: Bearing) -> tuple[str, ...]:
    """The machine's own rules on ``bearing``, once per bearing (the statics ask for it about 20 times a
    recording; a Bearing is frozen, so hashable)."""
    return tuple(field_problems(bearing, "bearing") + bearing_problems(bearing, "bearing"))


def hertz_constant(bearing: Bearing) -> float:
    """Combined inner + outer ball contact constant K (N/m^1.5), ``Q = K delta^1.5``.

    Parameters
    ----------
    bearing : Bearing
        Geometry and material. ``bearing.hertz_constant`` is returned unchanged when not None.

    Returns
    -------
    float
        K of one ball, ``delta`` being the total elastic approach of inner and outer ring along
        the contact normal.

    Notes
    -----
    With ``gamma = d cos(alpha) / D`` and conformities ``f = r_groove / d`` the curvature sums
    and differences are ([Harris] ch. 2)::

        sum_rho_i = (4 - 1/f_i + 2 gamma / (1 - gamma)) / d
        F_i       = (1/f_i + 2 gamma / (1 - gamma)) / (4 - 1/f_i + 2 gamma / (1 - gamma))
        sum_rho_o = (4 - 1/f_o - 2 gamma / (1 + gamma)) / d
        F_o       = |1/f_o - 2 gamma / (1 + gamma)| / (4 - 1/f_o - 2 gamma / (1 + gamma))

    For a self-aligning bearing ``f_o = (D / cos(alpha) + d) / (2 d)`` (the sphere radius, see
    :func:`_outer_conformity`): the sphere's curvature along the rolling direction equals the
    ``2 gamma / (d (1 + gamma))`` term, so ``F_o = 0`` and the outer contact is circular.
    The ellipticity follows exactly from the complete elliptic integrals
    (:func:`scipy.special.ellipk`, :func:`scipy.special.ellipe`), each contact constant from
    [Hamrock] with ``E' = E / (1 - nu^2)`` (ball and rings of the same material), and the two
    contacts in series combine as ``K^(-2/3) = K_i^(-2/3) + K_o^(-2/3)``.
    """
    if bearing.hertz_constant is not None:
        return float(bearing.hertz_constant)
    _check_geometry(bearing)
    f_i, f_o = bearing.inner_groove_conformity, _outer_conformity(bearing)
    if not f_i > 0.5:
        raise ValueError("inner_groove_conformity: must exceed 0.5")
    if not f_o > 0.5:
        raise ValueError("outer_groove_conformity: must exceed 0.5")
    reduced_modulus = bearing.material.young / (1.0 - bearing.material.poisson**2)
    k_i, k_o = (_contact_constant(*_curvatures(bearing, race), reduced_modulus) for race in ("inner", "outer"))
    return (k_i ** (-2.0 / 3.0) + k_o ** (-2.0 / 3.0)) ** -1.5


def _curvatures(bearing: Bearing, race: str) -> tuple[float, float]:
    """Curvature sum (1/m) and difference F(rho) of the ball's contact with the ``race`` ("inner" or
    "outer"), as in :func:`hertz_constant`."""
    d = bearing.ball_diameter
    gamma = d * math.cos(bearing.contact_angle) / bearing.pitch_diameter
    groove = bearing.inner_groove_conformity if race == "inner" else _outer_conformity(bearing)
    along = 2.0 * gamma / (1.0 - gamma) if race == "inner" else -2.0 * gamma / (1.0 + gamma)
    denominator = 4.0 - 1.0 / groove + along
    return denominator / d, abs(1.0 / groove + along) / denominator


def contact_ellipse(bearing: Bearing) -> np.ndarray:
    """Squared semi-axes of the ball's contact ellipses per metre of the ball's total elastic approach:
    ``[[a_o^2, b_o^2], [a_i^2, b_i^2]] / delta`` (m), outer race then inner race; ``a`` across the
    rolling direction, ``b`` along it.

    Notes
    -----
    For one contact of curvature sum ``1/R`` and ellipticity ``kappa = a/b`` (:func:`_ellipticity_parameter`),
    [Hamrock]'s semi-axis ``a = (6 kappa^2 E(m) Q R / (pi E'))^(1/3)`` and approach
    ``delta_r = K(m) (9/(2 E(m) R) (Q / (pi kappa E'))^2)^(1/3)`` give ``a^2 = 2 kappa^2 E(m) R delta_r / K(m)``,
    ``b = a / kappa``. The two contacts in series share the total approach as
    ``delta_r / delta = K_r^(-2/3) / (K_i^(-2/3) + K_o^(-2/3))``.

    >>> from datagen.machines.load import load_machine
    >>> ab = contact_ellipse(load_machine("bearing_rig").bearings["de"])
    >>> [round(float(v) * 1e3, 2) for v in np.sqrt(ab[:, 0] * 3e-6)]  # a (mm) at 3 um approach, outer and inner
    [0.46, 0.48]
    """
    _check_geometry(bearing)
    reduced_modulus = bearing.material.young / (1.0 - bearing.material.poisson**2)
    out, compliance = np.zeros((2, 2)), np.zeros(2)
    for r, race in enumerate(("outer", "inner")):
        sum_rho, diff_rho = _curvatures(bearing, race)
        m = _ellipticity_parameter(diff_rho)
        kappa = 1.0 / math.sqrt(1.0 - m)
        compliance[r] = _contact_constant(sum_rho, diff_rho, reduced_modulus) ** (-2.0 / 3.0)
        a2 = 2.0 * kappa**2 * ellipe(m) / (ellipk(m) * sum_rho)
        out[r] = a2, a2 / kappa**2
    return out * (compliance / compliance.sum())[:, None]


# --------------------------------------------------------------------------------------------
# Kinematics
# --------------------------------------------------------------------------------------------


def cage_ratio(bearing: Bearing) -> float:
    """Cage speed over shaft speed, outer ring fixed: ``(1 - (d/D) cos(alpha)) / 2`` ([Harris]).

    ``BPFO = n_balls * cage_ratio * f_shaft``, ``BPFI = n_balls * (1 - cage_ratio) * f_shaft``.
    """
    return 0.5 * (1.0 - bearing.ball_diameter / bearing.pitch_diameter * math.cos(bearing.contact_angle))


def spin_ratio(bearing: Bearing) -> float:
    """Ball spin speed relative to the cage over shaft speed: ``D/(2d) (1 - ((d/D) cos(alpha))^2)``.

    ``BSF = spin_ratio * f_shaft`` ([Harris]); a ball defect meets a race twice per spin turn.
    """
    ratio = bearing.ball_diameter / bearing.pitch_diameter * math.cos(bearing.contact_angle)
    return bearing.pitch_diameter / (2.0 * bearing.ball_diameter) * (1.0 - ratio**2)


def outer_race_radius(bearing: Bearing) -> float:
    """Radius of the outer-race contact circle (m): ``D/2 + (d/2) cos(alpha)``."""
    return 0.5 * (bearing.pitch_diameter + bearing.ball_diameter * math.cos(bearing.contact_angle))


def inner_race_radius(bearing: Bearing) -> float:
    """Radius of the inner-race contact circle (m): ``D/2 - (d/2) cos(alpha)``."""
    return 0.5 * (bearing.pitch_diameter - bearing.ball_diameter * math.cos(bearing.contact_angle))


# --------------------------------------------------------------------------------------------
# Defects
# --------------------------------------------------------------------------------------------


def max_ball_drop(ball_diameter: float, length: float, race_radius: float = math.inf, convex: bool = False) -> float:
    """Deepest the ball centre can drop into a gap of arc ``length`` (m) in a race of ``race_radius``.

    The ball of radius ``R = d/2`` rests on the gap's two edges. On a flat race
    ``C = R - sqrt(R^2 - (L/2)^2)`` ([Sawalhi]); on a curved one, with the edges at half-angle
    ``a = L / (2 r)`` on the race circle, the ball centre sits at
    ``rho = r cos(a) -+ sqrt(R^2 - r^2 sin(a)^2)`` from the bearing axis (``-`` inside a concave
    outer race, ``+`` outside a ``convex`` inner race), ``C = |rho - (r -+ R)|``: about
    ``(L^2 / 8) (1/R -+ 1/r)``, less on the outer race and more on the inner one
    (Sawalhi & Randall 2011; Moazen-Ahmadi & Howard). ``R`` when the ball fits in the gap.

    >>> round(max_ball_drop(7.94e-3, 0.5e-3) * 1e6, 2), round(max_ball_drop(7.94e-3, 0.5e-3, 23.5e-3) * 1e6, 2)
    (7.88, 6.55)
    """
    radius = 0.5 * ball_diameter
    if length >= ball_diameter:
        return radius
    if math.isinf(race_radius):
        return radius - math.sqrt(radius**2 - (0.5 * length) ** 2)
    half = 0.5 * length / race_radius
    chord = race_radius * math.sin(half)
    if chord >= radius:
        return radius
    root = math.sqrt(radius**2 - chord**2)
    if convex:
        return race_radius + radius - (race_radius * math.cos(half) + root)
    return race_radius * math.cos(half) - root - (race_radius - radius)


@dataclass(frozen=True)
class DefectProfile:
    """Depth of a defect tabulated on ``len(depth)`` uniform points over ``[0, extent]``.

    ``extent`` (rad) is the angular extent on the defective surface: race angle about the bearing
    axis for a race fault, angle on the ball about its spin axis for a ball fault. ``depth`` (m) is
    the extra clearance (loss of contact deflection), ``depth[0] = depth[-1] = 0``; the first point
    is the leading edge (where the ball enters).
    """

    extent: float
    depth: np.ndarray


def _ramp(s: np.ndarray, length: float, entry: float, exit: float) -> np.ndarray:
    """Weight in [0, 1] along the defect: half-cosine in over ``entry``, out over ``exit`` (m)."""
    if entry > 0.0:
        rise = 0.5 * (1.0 - np.cos(np.pi * np.clip(s / entry, 0.0, 1.0)))
    else:
        rise = (s > 0.0).astype(float)
    if exit > 0.0:
        fall = 0.5 * (1.0 - np.cos(np.pi * np.clip((length - s) / exit, 0.0, 1.0)))
    else:
        fall = (s < length).astype(float)
    return np.minimum(rise, fall)


def _ball_envelope(depth: np.ndarray, spacing: float, radius: float) -> np.ndarray:
    """Drop of a ball of ``radius`` rolling over a surface ``depth`` sampled every ``spacing`` m.

    ``c(s) = min_u [depth(u) + R - sqrt(R^2 - (u - s)^2)]`` over ``|u - s| <= R``, the surface
    being undamaged (depth 0) beyond the table: the ball rests on the highest points within its
    reach and cannot follow pits narrower than its curvature allows (flat race approximation, the
    same as :func:`max_ball_drop`). Beyond the table's length the undamaged surface is never closer
    than its ends, so the reach stops there.
    """
    n = depth.size
    reach = min(int(radius // spacing), n)
    padded = np.concatenate([np.zeros(reach), depth, np.zeros(reach)])
    drop = depth.copy()
    for k in range(1, reach + 1):
        cap = radius - math.sqrt(radius**2 - (k * spacing) ** 2)
        drop = np.minimum(drop, padded[reach + k : reach + k + n] + cap)
        drop = np.minimum(drop, padded[reach - k : reach - k + n] + cap)
    return drop


def contact_share(offset: float, width: float, half_width: float) -> float:
    """Share of a contact's load over a defect strip of ``width`` (m) across the rolling direction,
    centred ``offset`` off the contact's centre, for a Hertz contact of ``half_width`` a.

    Integrated along the rolling direction the Hertz pressure gives the line load ``1 - (x/a)^2``
    across; its share over ``[lo, hi]`` is ``F(hi/a) - F(lo/a)``, ``F(t) = (3t - t^3)/4`` with
    ``t`` clipped to [-1, 1]: ``1.5 u - 0.5 u^3`` for a centred strip of ``u = width / 2a < 1``, 1
    for one wider than the contact. An unloaded contact (``a = 0``) counts as covered. Plain float
    arithmetic, so that the compiled loop uses this same function.

    >>> contact_share(0.0, 1e-3, 0.5e-3), contact_share(0.0, 0.5e-3, 0.5e-3), contact_share(1e-3, 0.2e-3, 0.5e-3)
    (1.0, 0.6875, 0.0)
    """
    if not half_width > 0.0:
        return 1.0
    hi = min(max((offset + 0.5 * width) / half_width, -1.0), 1.0)
    lo = min(max((offset - 0.5 * width) / half_width, -1.0), 1.0)
    return 0.25 * (3.0 * (hi - lo) - (hi**3 - lo**3))


def _gaussian_roughness(
    rng: np.random.Generator, n: int, spacing: float, correlation_length: float
) -> np.ndarray:
    """Zero-mean, unit-rms Gaussian field with autocorrelation ``exp(-(tau / l)^2)``.

    White noise convolved with a Gaussian kernel of standard deviation ``l / 2`` (truncated at 4
    standard deviations, drawn beyond the ends so the field is stationary up to the edges), then
    normalised to exactly zero sample mean and unit sample rms.
    """
    sigma = 0.5 * correlation_length / spacing
    half = int(math.ceil(4.0 * sigma))
    offsets = np.arange(-half, half + 1)
    kernel = np.exp(-0.5 * (offsets / sigma) ** 2)
    field = np.convolve(rng.standard_normal(n + 2 * half), kernel, mode="valid")
    field -= field.mean()
    return field / field.std()


def defect_surface(fault_type: str, bearing: Bearing) -> tuple[float, str]:
    """Radius (m) and name of the surface a defect of ``fault_type`` lies on."""
    if fault_type == "bearing_outer_race":
        return outer_race_radius(bearing), "outer race"
    if fault_type == "bearing_inner_race":
        return inner_race_radius(bearing), "inner race"
    return 0.5 * bearing.ball_diameter, "ball"


_TABLE_POINTS = 512  # defect table of a simulation
BALL_DAMAGE_PER_SIZE = 1e-5  # m rms of race damage per m of ball-defect size, [A] (a 3 mm pit: 0.03 um)


def race_damage_rms(fault: BearingFault) -> float:
    """The roughness (m rms) a defect's debris adds to both races of its bearing: ``fault.race_damage``,
    or by default none for a race defect and ``BALL_DAMAGE_PER_SIZE x size`` for a ball defect.

    Measured ball faults are a Gaussian broadband rise, stronger for larger pits (UESTC, a 3 mm pit:
    6.5x the healthy rms, kurtosis above 3 kHz 3-4; a 0.2-0.5 mm EDM pit on a motor bearing: about
    2x); the default, an assumption to calibrate, makes a 3 mm pit's damage 0.03 um (30x the presets'
    healthy roughness) and a 0.18 mm pit's 0.0018 um.

    >>> race_damage_rms(BearingFault("bearing_ball", "de", size=0.5e-3)), race_damage_rms(BearingFault("bearing_outer_race", "de"))
    (5e-09, 0.0)
    """
    if fault.race_damage is not None:
        return fault.race_damage
    return BALL_DAMAGE_PER_SIZE * fault.size if fault.type == "bearing_ball" else 0.0
_CORRELATION_LENGTH = 0.3e-3  # m, of an extended fault's roughness in a simulation


def fault_problems(fault: BearingFault, bearing: Bearing, n_points: int = _TABLE_POINTS,
                   correlation_length: float = _CORRELATION_LENGTH) -> list[str]:
    """``"<field>: <reason>"`` for every rule ``fault`` breaks on ``bearing`` (with the table of
    :func:`defect_profile`); none: it can be simulated.

    Each rule bounds one field (or entry + exit) from one side, so a range of faults is valid if its
    lowest and its highest fault are.

    >>> b = Bearing("shaft", 0.0, n_balls=9, ball_diameter=7.94e-3, pitch_diameter=39.04e-3)
    >>> fault_problems(BearingFault("bearing_outer_race", "de", row=1, depth=-1e-6), b)
    ['row: 1 outside 0..0 (the bearing has 1 row)', 'depth: must be >= 0, got -0.001 mm']
    """
    if fault.type not in BEARING_FAULTS:
        return [f"type: {fault.type!r} is not one of {', '.join(BEARING_FAULTS)}"]
    if fault.extent not in EXTENTS:
        return [f"extent: {fault.extent!r} is not one of {', '.join(EXTENTS)}"]
    if fault.extent == "extended" and fault.type == "bearing_ball":
        return ["extent: an extended fault must be on the outer or inner race"]
    out = []
    rows, balls = bearing.n_rows, bearing.n_balls
    if not 0 <= fault.row < rows:
        out.append(f"row: {fault.row} outside 0..{rows - 1} (the bearing has {rows} row{'s' * (rows > 1)})")
    if not 0 <= fault.ball < balls:
        out.append(f"ball: {fault.ball} outside 0..{balls - 1} (the bearing has {balls} balls per row)")
    radius, surface = defect_surface(fault.type, bearing)
    if fault.extent == "localized":
        limit, what = ((math.pi * radius, "half the ball circumference") if fault.type == "bearing_ball" else
                       (0.5 * math.pi * radius, f"a quarter of the {surface} circumference"))
        spacing = 2.0 * math.pi * radius / balls
        if not fault.size > 0.0:
            out.append(f"size: must be > 0, got {fault.size * 1e3:g} mm")
        elif fault.size > limit:
            out.append(f"size: {fault.size * 1e3:g} mm is longer than {what} ({limit * 1e3:.3g} mm), the longest "
                       "localized defect")
        elif fault.type != "bearing_ball" and fault.size >= spacing:
            out.append(f"size: {fault.size * 1e3:g} mm is longer than the ball spacing on the {surface} "
                       f"({spacing * 1e3:.3g} mm): more than one ball would be in the spall; make it an extended fault")
    else:
        if not 0.0 < fault.arc < 2.0 * math.pi:
            out.append(f"arc: {math.degrees(fault.arc):g} deg must be in (0, 360) deg")
        elif (needed := int(math.ceil(4.0 * fault.arc * radius / correlation_length)) + 1) > n_points:
            out.append(f"arc: {math.degrees(fault.arc):g} deg needs a table of {needed} points (a quarter of the "
                       f"{correlation_length * 1e3:g} mm roughness correlation length apart); it has {n_points}")
        if not fault.roughness >= 0.0:
            out.append(f"roughness: must be >= 0, got {fault.roughness * 1e6:g} um")
    if not fault.depth >= 0.0:
        out.append(f"depth: must be >= 0, got {fault.depth * 1e3:g} mm")
    elif fault.depth > 0.5 * bearing.ball_diameter:
        out.append(f"depth: {fault.depth * 1e3:g} mm is deeper than the ball can enter (at most its radius, "
                   f"{0.5e3 * bearing.ball_diameter:.3g} mm, into a spall longer than the ball diameter)")
    for name in ("entry", "exit"):
        if not getattr(fault, name) >= 0.0:
            out.append(f"{name}: must be >= 0, got {getattr(fault, name):g}")
    if fault.entry + fault.exit > 1.0:
        out.append(f"entry: entry + exit = {fault.entry + fault.exit:g} must not exceed 1")
    if fault.width is not None and not fault.width > 0.0:
        out.append(f"width: must be > 0 (or none: the default), got {fault.width * 1e3:g} mm")
    if not fault.axis_wander >= 0.0:
        out.append(f"axis_wander: must be >= 0, got {fault.axis_wander:g} rad")
    if fault.latitude is not None and not abs(fault.latitude) <= 0.5 * math.pi * (1 + 1e-12):  # +-90 deg in degrees
        out.append(f"latitude: {math.degrees(fault.latitude):g} deg must be within +-90 deg")
    if not 0.0 <= fault.spin_slip < 1.0:
        out.append(f"spin_slip: must be in [0, 1), got {fault.spin_slip:g}")
    if fault.race_damage is not None and not fault.race_damage >= 0.0:
        out.append(f"race_damage: must be >= 0, got {fault.race_damage * 1e6:g} um")
    return out


def defect_profile(
    fault: BearingFault,
    bearing: Bearing,
    rng: np.random.Generator,
    n_points: int = _TABLE_POINTS,
    *,
    correlation_length: float = _CORRELATION_LENGTH,
) -> DefectProfile:
    """Depth profile of a race or ball defect on a uniform angular grid.

    Parameters
    ----------
    fault : BearingFault
        ``type`` selects the surface: outer race (radius :func:`outer_race_radius`), inner race
        (:func:`inner_race_radius`) or ball (radius d/2).
    bearing : Bearing
    rng : numpy.random.Generator
        Draws the roughness of an extended fault (a localized fault uses no randomness).
    n_points : int
        Table length, >= 3.
    correlation_length : float
        1/e correlation length (m) of the roughness of an extended fault along the race. The
        default 0.3 mm sits in the 0.2-0.5 mm range chosen for this project (random depths
        sampled every 0.1-0.5 mm of arc in the notes, physics.md section 2.5): long enough for the
        ball to follow most of the roughness, short enough to be broadband. The grid spacing must
        not exceed a quarter of it.

    Returns
    -------
    DefectProfile

    Notes
    -----
    *Localized* (spall of length ``L = size`` along the surface, angular extent ``L / r``): the
    effective depth is ``C = min(depth, max_ball_drop(d, L, r))`` over the curved race (a flat one
    under a ball defect); along ``s`` in [0, L] the profile
    is ``C w(s)`` with ``w`` rising as a half-cosine ``(1 - cos(pi s / s_e)) / 2`` over
    ``s_e = entry L`` (the ball de-stresses gradually as it rolls over the leading edge), flat, and
    falling as a half-cosine over ``s_x = exit L`` (the abrupt re-stress on the trailing edge that
    excites the resonances) ([Sawalhi] 2011). ``entry = 0`` or ``exit = 0`` gives a rectangular
    edge (one grid step).

    *Extended* (outer or inner race): a rough surface over ``arc`` rad, length ``L = arc r``,
    ``depth(s) = w(s) max(depth + roughness g(s), 0)`` with ``g`` from
    :func:`_gaussian_roughness` (the arc's sample mean and rms are exactly ``depth`` and
    ``roughness`` before clipping and ramps), ``w`` the ramps above with ``s_e = entry L`` and
    ``s_x = exit L``. The ball cannot follow narrow pits: the table is the drop of the ball centre,
    ``min_u [depth(u) + R - sqrt(R^2 - (u - s)^2)]`` (:func:`_ball_envelope`), which caps every
    bump at the ball-drop geometry of its width, so the rms seen by the ball is below
    ``roughness`` when pits are narrow compared with the ball.

    Raises
    ------
    ValueError
        ``"<field>: <reason>"`` for an invalid fault (the rules of :func:`fault_problems`),
        ``n_points`` or ``correlation_length``.
    """
    _check_geometry(bearing)
    if n_points < 3:
        raise ValueError("n_points: need at least 3 points")
    if not correlation_length > 0.0:
        raise ValueError("correlation_length: must be > 0")
    problems = fault_problems(fault, bearing, n_points, correlation_length)
    if problems:
        raise ValueError("; ".join(problems))
    d = bearing.ball_diameter
    radius = defect_surface(fault.type, bearing)[0]

    if fault.extent == "localized":
        length = fault.size
        s = np.linspace(0.0, length, n_points)
        race = math.inf if fault.type == "bearing_ball" else radius
        drop = max_ball_drop(d, length, race, convex=fault.type == "bearing_inner_race")
        depth = min(fault.depth, drop) * _ramp(s, length, fault.entry * length, fault.exit * length)
        return DefectProfile(extent=length / radius, depth=depth)

    length = fault.arc * radius
    spacing = length / (n_points - 1)
    s = np.linspace(0.0, length, n_points)
    surface = fault.depth + fault.roughness * _gaussian_roughness(rng, n_points, spacing, correlation_length)
    raw = _ramp(s, length, fault.entry * length, fault.exit * length) * np.maximum(surface, 0.0)
    return DefectProfile(extent=fault.arc, depth=_ball_envelope(raw, spacing, 0.5 * d))


# --------------------------------------------------------------------------------------------
# Statics
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class BearingStatics:
    """Static equilibrium of a bearing under a radial load (see :func:`bearing_statics`)."""

    displacement: np.ndarray  # (2,) inner-ring displacement relative to the outer ring (m), x and y
    ball_loads: np.ndarray  # (n_rows * n_balls,) normal contact loads (N)
    stiffness: np.ndarray  # (2, 2) tangent stiffness dF/d(displacement) (N/m)
    load_angle: float  # rad, direction of the applied load (centre of the load zone)
    load_zone_half_angle: float  # rad


def ball_angles(bearing: Bearing, cage_angle: float = 0.0) -> np.ndarray:
    """Angular positions (rad) of all balls, ``cage_angle + 2 pi (j + r row_stagger) / n_balls``.

    Ordered row by row (index ``r * n_balls + j``), shape ``(n_rows * n_balls,)``.
    """
    pitch = 2.0 * math.pi / bearing.n_balls
    j = np.arange(bearing.n_balls)
    rows = np.arange(bearing.n_rows)[:, None]
    return (cage_angle + pitch * (j[None, :] + rows * bearing.row_stagger)).ravel()


def bearing_statics(
    bearing: Bearing, force: np.ndarray, K: float | None = None, cage_angle: float = 0.0
) -> BearingStatics:
    """Inner-ring displacement, ball loads and tangent stiffness under a static radial load.

    Parameters
    ----------
    bearing : Bearing
    force : array_like, shape (2,)
        Radial load (N) the shaft applies on the bearing, x and y.
    K : float, optional
        Ball contact constant (N/m^1.5); :func:`hertz_constant` by default.
    cage_angle : float
        Angle (rad) of ball 0 of row 0.

    Returns
    -------
    BearingStatics

    Notes
    -----
    Ball ``j`` at angle ``phi_j`` (:func:`ball_angles`) has the radial approach
    ``delta_j = dx cos(phi_j) + dy sin(phi_j) - c_r``. With a contact angle the rows are taken
    axially located (symmetric double row, or an axially fixed single row): the normal approach is
    ``delta_j cos(alpha)``, the normal load ``Q_j = K max(delta_j cos(alpha), 0)^1.5`` and its
    radial component ``Q_j cos(alpha) = K cos(alpha)^2.5 max(delta_j, 0)^1.5``; the kernel must use
    the same radial constant ``K cos(alpha)^2.5`` (``K`` for alpha = 0). Equilibrium
    ``sum_j Q_j cos(alpha) (cos(phi_j), sin(phi_j)) = force`` ([Harris] ch. 7) is the minimum of the
    convex potential ``sum_j 0.4 K_r max(delta_j, 0)^2.5 - force . (dx, dy)``, found by Newton
    steps (Hessian regularised by 1e-9 of its trace) with a backtracking line search on that
    potential, started from Stribeck's estimate ``Q_max = 5 F / N`` so that at least one ball is
    loaded; it stops at a force residual of 1e-13 of the load (or of the sum of the ball loads, when
    a preload makes them larger), or when the Newton step falls below
    1e-15 of the displacement (the floating-point limit when a tiny load sits on a large
    clearance). The stiffness is
    ``sum_j 1.5 K_r max(delta_j, 0)^0.5 n_j n_j^T`` with ``n_j = (cos(phi_j), sin(phi_j))``, and the
    load zone half angle ``arccos(c_r / |d|)`` (``pi/2`` at zero clearance, up to ``pi`` with a
    preload, a negative ``c_r``, that loads every ball).

    A zero force has no unique equilibrium inside the clearance: the centred, unloaded solution
    (zero displacement, loads, stiffness, load angle and load zone) is returned.
    """
    _check_geometry(bearing)
    force = np.asarray(force, dtype=float)
    if force.shape != (2,) or not np.all(np.isfinite(force)):
        raise ValueError("force: must be a finite (2,) array")
    k_ball = hertz_constant(bearing) if K is None else float(K)
    if not k_ball > 0.0:
        raise ValueError("K: must be > 0")
    n = bearing.n_rows * bearing.n_balls
    magnitude = float(np.hypot(*force))
    if magnitude == 0.0:
        return BearingStatics(np.zeros(2), np.zeros(n), np.zeros((2, 2)), 0.0, 0.0)

    cos_alpha = math.cos(bearing.contact_angle)
    k_radial = k_ball * cos_alpha**2.5
    clearance = bearing.radial_clearance
    phi = ball_angles(bearing, cage_angle)
    normals = np.column_stack([np.cos(phi), np.sin(phi)])

    def approach(x: np.ndarray) -> np.ndarray:
        return np.maximum(normals @ x - clearance, 0.0)

    def potential(x: np.ndarray) -> float:
        return 0.4 * k_radial * float(np.sum(approach(x) ** 2.5)) - float(force @ x)

    def residual(x: np.ndarray) -> np.ndarray:
        return k_radial * (approach(x) ** 1.5) @ normals - force

    def hessian(x: np.ndarray) -> np.ndarray:
        h = 1.5 * k_radial * (normals.T * approach(x) ** 0.5) @ normals
        return 0.5 * (h + h.T)

    elastic = (5.0 * magnitude / (n * k_radial)) ** (2.0 / 3.0)
    x = force / magnitude * (max(clearance, 0.0) + elastic) / math.cos(math.pi / bearing.n_balls)
    g = residual(x)
    for _ in range(200):
        # the balance of the ball loads, which a preload makes far larger than the applied force
        if np.linalg.norm(g) <= 1e-13 * max(magnitude, k_radial * float(np.sum(approach(x) ** 1.5))):
            break
        h = hessian(x)
        step = np.linalg.solve(h + 1e-9 * np.trace(h) * np.eye(2), -g)
        if np.linalg.norm(step) <= 1e-15 * np.linalg.norm(x):
            break
        p0, slope, t = potential(x), float(g @ step), 1.0
        while True:
            trial = x + t * step
            g_trial = residual(trial)
            if potential(trial) <= p0 + 1e-4 * t * slope or np.linalg.norm(g_trial) < np.linalg.norm(g):
                break
            t *= 0.5
            if t < 1e-30:
                raise RuntimeError("bearing_statics: line search failed")
        x, g = trial, g_trial
    else:
        raise RuntimeError("bearing_statics: Newton iteration did not converge")

    radial = approach(x)
    loads = k_ball * (radial * cos_alpha) ** 1.5
    half_angle = math.acos(min(max(clearance / float(np.hypot(*x)), -1.0), 1.0))
    return BearingStatics(
        displacement=x,
        ball_loads=loads,
        stiffness=hessian(x),
        load_angle=math.atan2(force[1], force[0]),
        load_zone_half_angle=half_angle,
    )


# --------------------------------------------------------------------------------------------
# Healthy surfaces and contacts
# --------------------------------------------------------------------------------------------


def race_surface(rng: np.random.Generator, n: int, circumference: float, waviness: float, orders: int,
                 roughness: float, correlation_length: float) -> np.ndarray:
    """Depth (m) of a healthy race surface at ``n`` points over one turn: waviness plus roughness.

    Waviness: orders ``q = 2 .. orders`` with amplitudes proportional to ``1/q`` and random phases,
    scaled to rms ``waviness`` (order 1 is an eccentricity, taken up by the fit). Roughness: a
    periodic Gaussian field with autocorrelation ``exp(-(tau / l)^2)``, ``l = correlation_length``
    (its power spectrum ``exp(-(pi k l / C)^2)`` at wavenumber ``k/C``), scaled to rms ``roughness``. A
    correlation length near the contact length stands for the contact's own filtering of finer
    roughness. Both have zero mean; ``n`` must resolve ``orders``.

    >>> x = race_surface(np.random.default_rng(0), 4096, 0.1, 0.1e-6, 20, 0.05e-6, 0.3e-3)
    >>> bool(abs(x.std() - np.hypot(0.1e-6, 0.05e-6)) < 0.02e-6)
    True
    """
    if not n > 2 * orders:
        raise ValueError(f"n: {n} points cannot resolve waviness order {orders}")
    k = np.arange(n // 2 + 1)
    out = np.zeros(n)
    if waviness > 0:
        q = np.arange(2, orders + 1)
        spec = np.zeros(len(k), complex)
        spec[q] = np.exp(2j * np.pi * rng.random(len(q))) / q
        w = np.fft.irfft(spec, n)
        out += waviness * w / w.std()
    if roughness > 0:
        spec = np.exp(-0.5 * (np.pi * k * correlation_length / circumference) ** 2) * (
            rng.standard_normal(len(k)) + 1j * rng.standard_normal(len(k)))
        spec[0] = 0.0
        r = np.fft.irfft(spec, n)
        out += roughness * r / r.std()
    return out


def ovality_depth(n: int, amplitude: float, orientation: float) -> np.ndarray:
    r"""Depth (m) of an oval race at ``n`` points over one turn: :math:`-a\cos 2(\psi - \psi_0)`.

    A housing bore out of round by :math:`2a` across (squeezed along :math:`\psi_0`, as a pillow block
    clamped on its base or a bore machined oval) bends the thin outer ring with it: the race stands
    proud (negative depth, more approach) at :math:`\psi_0` and :math:`\psi_0 + \pi` and recedes between.
    Where :math:`a` exceeds the clearance, the balls there are loaded whatever the external load: two
    load zones half a turn apart, so an inner-race defect strikes twice a revolution.

    >>> (ovality_depth(8, 2e-6, 0.0)[:4] * 1e6).round(6) + 0.0  # um, every eighth of a turn
    array([-2.,  0.,  2.,  0.])
    """
    psi = 2 * np.pi * np.arange(n) / n
    return -amplitude * np.cos(2 * (psi - orientation))

"""Involute spur-gear geometry and time-varying mesh stiffness by the potential-energy method.

Each tooth is a non-uniform cantilever on the gear body (Yang & Lin 1987; Tian 2004). Its compliance
along the line of action is the sum of bending, shear and axial-compression terms integrated over the
tooth sections (Tian 2004; Wu, Zuo & Parey 2008), a constant-section segment between the root and base
circles when the root circle lies below the base circle, and the fillet-foundation term of Sainsot,
Velex & Duverger (2004). A tooth pair adds the load-independent Hertzian compliance (Yang & Lin 1987):

    1/k_pair = 1/k_h + sum over both teeth of (1/k_b + 1/k_s + 1/k_a + 1/k_f)

and the mesh stiffness is the sum of ``k_pair`` over the pairs in contact.

Conventions
-----------
* Standard gears (no profile shift) at the standard centre distance; SI units, angles in radians.
* The mesh phase ``u`` counts mesh cycles: at phase ``u`` the driver has turned ``2 pi u / z1``.
  The pair that enters contact at the start of the path of contact at the integer phase ``u = c`` is
  driver tooth ``c mod z1`` with driven tooth ``c mod z2`` (teeth are numbered in the order in which
  they enter the mesh). It stays in contact while ``u - c`` is in ``[0, eps)`` and its contact point
  lies at the roll distance ``s = (u - c) p_b`` from the start of active contact. The table is
  periodic over ``lcm(z1, z2)`` mesh cycles.
* Roll distance ``rho`` of a contact point on one gear: its distance along the line of action from
  that gear's base-circle tangency point, ``rho = r_b tan(alpha_c)`` with ``alpha_c`` the pressure
  angle at the contact radius. On the driver ``rho1 = rho1_start + s``; on the driven gear
  ``rho2 = a sin(alpha0) - rho1``.
* Profile deviation ``e`` (m, along the line of action) is positive where material is missing, so it
  reduces the mesh compression ``delta = r_b1 theta1 - r_b2 theta2 + y1 - y2 - e``.
* Tooth faults (``GearFault``) are passed per side; ``fault.gear`` is not checked here. A fault covers
  teeth ``tooth, tooth + 1, ..., tooth + n_teeth - 1`` (mod z), at most z - 1 of them; one fault
  per tooth. :func:`fault_problems` gives the rules of a fault.

References
----------
Yang, D. C. H., Lin, J. Y. (1987). Hertzian damping, tooth friction and bending elasticity in gear
impact dynamics. J. Mech. Trans. Autom. Des. 109(2), 189-196.
Tian, X. (2004). Dynamic simulation for system response of gearbox including localized gear faults.
MSc thesis, University of Alberta.
Sainsot, P., Velex, P., Duverger, O. (2004). Contribution of gear body to tooth deflections - a new
bidimensional analytical formula. J. Mech. Des. 126(4), 748-752.
Wu, S., Zuo, M. J., Parey, A. (2008). Simulation of spur gear dynamics and estimation of fault growth.
J. Sound Vib. 317, 608-624.
Chaari, F., Baccar, W., Abbes, M. S., Haddar, M. (2008). Effect of spalling or tooth breakage on
gearmesh stiffness and dynamic response of a one-stage spur gear transmission. Eur. J. Mech. A/Solids
27, 691-705.
Chaari, F., Fakhfakh, T., Haddar, M. (2009). Analytical modelling of spur gear tooth crack and
influence on gearmesh stiffness. Eur. J. Mech. A/Solids 28, 461-468.
Ma, H., Pang, X., Song, R., Yang, J. (2014). Time-varying mesh stiffness calculation of spur gears
based on improved energy method. J. Northeastern Univ. (Nat. Sci.) 35(6), 863-867.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from datagen.machines.rules import field_problems, gear_problems
from datagen.machines.schema import Gear, Material
from datagen.sim.scenario import GEAR_FAULTS, GearFault

__all__ = [
    "MeshGeometry",
    "MeshStiffness",
    "ToothCompliance",
    "ToothGeometry",
    "hertz_compliance",
    "involute",
    "mesh_geometry",
    "fault_problems",
    "mesh_stiffness",
    "pair_stiffness",
    "tooth_compliance",
    "tooth_geometry",
]

_GL_NODES, _GL_WEIGHTS = np.polynomial.legendre.leggauss(32)

# Sainsot et al. (2004) fillet-foundation coefficients X* = A/theta_f^2 + B h_f^2 + C h_f/theta_f
# + D/theta_f + E h_f + F; rows L*, M*, P*, Q*, columns A..F.
_SAINSOT = np.array(
    [
        [-5.574e-5, -1.9986e-3, -2.3015e-4, 4.7702e-3, 0.0271, 6.8045],
        [60.111e-5, 28.100e-3, -83.431e-4, -9.9256e-3, 0.1624, 0.9086],
        [-50.952e-5, 185.50e-3, 0.0538e-4, 53.300e-3, 0.2895, 0.9236],
        [-6.2042e-5, 9.0889e-3, -4.0964e-4, 7.8297e-3, -0.1472, 0.6904],
    ]
)


def involute(x):
    """Involute function ``inv x = tan x - x``."""
    return np.tan(x) - x


@dataclass(frozen=True)
class ToothGeometry:
    """Radii (m) and angles (rad) of a standard involute spur tooth and its beam model.

    ``half_angle`` is alpha_2 = pi/(2z) + inv(alpha0), the half tooth angle on the base circle.
    The involute flank is parametrised by the angle alpha of its base-circle tangency point from the
    tooth centre line: half thickness h(alpha) = r_b [sin a + (alpha_2 - a) cos a] and height along
    the centre line y(alpha) = r_b [cos a + (a - alpha_2) sin a] (Tian 2004).
    ``involute_end`` is the alpha of the lowest involute section (alpha_2 at the base circle, or where
    the involute meets the root circle when r_f > r_b); ``root_half_thickness`` and ``root_height``
    are h and y of the root section; the segment between ``root_height`` and the base circle (only
    when r_f < r_b) has the constant half thickness r_b sin(alpha_2).
    ``fillet_angle`` theta_f (see :func:`tooth_geometry`) and ``hub_ratio`` h_f = r_f / r_int, with
    r_int the bore radius, are the inputs of the Sainsot fillet-foundation formula.
    """

    n_teeth: int
    module: float
    pressure_angle: float
    pitch_radius: float
    base_radius: float
    tip_radius: float
    root_radius: float
    half_angle: float
    involute_end: float
    root_half_thickness: float
    root_height: float
    fillet_angle: float
    hub_ratio: float

    def half_thickness(self, alpha):
        """Half tooth thickness h(alpha) of the involute section (m)."""
        a2 = self.half_angle
        return self.base_radius * (np.sin(alpha) + (a2 - alpha) * np.cos(alpha))

    def height(self, alpha):
        """Height y(alpha) of the involute section along the tooth centre line from the gear centre."""
        a2 = self.half_angle
        return self.base_radius * (np.cos(alpha) + (alpha - a2) * np.sin(alpha))


@dataclass(frozen=True)
class MeshGeometry:
    """Geometry of a standard pair at the standard centre distance (m).

    ``roll_start``/``roll_end`` are the driver roll distances at the start and end of active contact;
    ``tangent_length`` = a sin(alpha0) is the distance between the base-circle tangency points, so the
    driven roll distance is ``tangent_length - rho1``.
    """

    driver: ToothGeometry
    driven: ToothGeometry
    centre_distance: float
    base_pitch: float
    contact_ratio: float
    roll_start: float
    roll_end: float
    tangent_length: float

    @property
    def path_length(self) -> float:
        return self.roll_end - self.roll_start


@dataclass(frozen=True)
class ToothCompliance:
    """Compliances (m/N) of one tooth at each contact position: 1/k_b, 1/k_s, 1/k_a, 1/k_f."""

    bending: np.ndarray
    shear: np.ndarray
    axial: np.ndarray
    foundation: np.ndarray

    @property
    def total(self) -> np.ndarray:
        return self.bending + self.shear + self.axial + self.foundation


@dataclass(frozen=True)
class MeshStiffness:
    """Mesh stiffness table over one hunting period on the grid u = i / samples_per_mesh."""

    k: np.ndarray  # N/m, total mesh stiffness
    e: np.ndarray  # m, stiffness-weighted mean profile deviation of the pairs in contact
    pairs: np.ndarray  # int8, tooth pairs in contact with nonzero stiffness
    n_cycles: int  # mesh cycles in one period = lcm(z1, z2)
    samples_per_mesh: int
    contact_ratio: float
    k_mean: float  # N/m, mean of k over the period


def tooth_geometry(gear: Gear, name: str = "gear", fillet: str = "generated") -> ToothGeometry:
    """Radii and beam-model angles of a standard involute tooth of ``gear``.

    r_p = m z / 2, r_b = r_p cos(alpha0), r_a = r_p + h_a* m, r_f = r_p - h_f* m. With 20 deg,
    h_a* = 1, h_f* = 1.25 the root circle lies below the base circle for z < 42.

    ``fillet`` selects theta_f for the Sainsot formula: ``"generated"``, the junction with the root
    circle of the fillet cut by a rack of tip radius rho* m, rho* = c*/(1 - sin alpha0),
    theta_f = [pi/2 + 2 tan(alpha0)(h_a* - rho*) + 2 rho*/cos(alpha0)] / z (Sainsot et al. 2004;
    as coded in petrobras/ross after Ma et al. 2014), or ``"beam"``, theta_f = arcsin(h_root / r_f),
    where the beam model's root section meets the root circle.
    """
    _check_gear(gear, name)
    if fillet not in ("generated", "beam"):
        raise ValueError(f"fillet: {fillet!r} must be 'generated' or 'beam'")
    z, m, a0 = gear.n_teeth, gear.module, gear.pressure_angle
    r_p = 0.5 * m * z
    r_b = r_p * math.cos(a0)
    r_a = r_p + gear.addendum_coeff * m
    r_f = r_p - gear.dedendum_coeff * m
    a2 = math.pi / (2 * z) + float(involute(a0))
    if r_f < r_b:
        a_end = a2
        h_root = r_b * math.sin(a2)
        y_root = math.sqrt(r_f**2 - h_root**2)
    else:
        a_end = a2 - math.sqrt((r_f / r_b) ** 2 - 1.0)
        h_root = r_b * (math.sin(a_end) + (a2 - a_end) * math.cos(a_end))
        y_root = r_b * (math.cos(a_end) + (a_end - a2) * math.sin(a_end))
    rho_tip = (gear.dedendum_coeff - gear.addendum_coeff) / (1.0 - math.sin(a0))
    if fillet == "generated":
        theta_f = (
            math.pi / 2 + 2 * math.tan(a0) * (gear.addendum_coeff - rho_tip) + 2 * rho_tip / math.cos(a0)
        ) / z
    else:
        theta_f = math.asin(h_root / r_f)
    return ToothGeometry(
        n_teeth=z,
        module=m,
        pressure_angle=a0,
        pitch_radius=r_p,
        base_radius=r_b,
        tip_radius=r_a,
        root_radius=r_f,
        half_angle=a2,
        involute_end=a_end,
        root_half_thickness=h_root,
        root_height=y_root,
        fillet_angle=theta_f,
        hub_ratio=r_f / (0.5 * gear.bore_diameter),
    )


def mesh_geometry(driver: Gear, driven: Gear) -> MeshGeometry:
    """Centre distance, base pitch, contact ratio and path of contact of a standard pair.

    a = m (z1 + z2) / 2, p_b = pi m cos(alpha0), and

        eps = [sqrt(r_a1^2 - r_b1^2) + sqrt(r_a2^2 - r_b2^2) - a sin(alpha0)] / (pi m cos(alpha0)).

    Active contact runs over the driver roll distances [a sin(alpha0) - sqrt(r_a2^2 - r_b2^2),
    sqrt(r_a1^2 - r_b1^2)].

    Raises
    ------
    ValueError
        If the gears do not share module and pressure angle, if the path of contact starts inside a
        base circle (interference) or if the contact ratio is below 1.
    """
    g1 = tooth_geometry(driver, "driver")
    g2 = tooth_geometry(driven, "driven")
    if not math.isclose(driver.module, driven.module, rel_tol=1e-9):
        raise ValueError(f"driven.module: {driven.module} differs from driver.module {driver.module}")
    if not math.isclose(driver.pressure_angle, driven.pressure_angle, rel_tol=1e-9):
        raise ValueError("driven.pressure_angle: differs from driver.pressure_angle")
    a = g1.pitch_radius + g2.pitch_radius
    tangent = a * math.sin(g1.pressure_angle)
    roll_end = math.sqrt(g1.tip_radius**2 - g1.base_radius**2)
    roll_start = tangent - math.sqrt(g2.tip_radius**2 - g2.base_radius**2)
    if roll_start <= 0:
        raise ValueError("driven.addendum_coeff: the driven tip reaches inside the driver base circle")
    if roll_end >= tangent:
        raise ValueError("driver.addendum_coeff: the driver tip reaches inside the driven base circle")
    p_b = math.pi * g1.module * math.cos(g1.pressure_angle)
    eps = (roll_end - roll_start) / p_b
    if eps < 1.0:
        raise ValueError(f"contact_ratio: {eps:.4f} < 1, the gears lose contact between pairs")
    return MeshGeometry(g1, g2, a, p_b, eps, roll_start, roll_end, tangent)


def hertz_compliance(material1: Material, material2: Material, face_width: float) -> float:
    """Hertzian contact compliance of a tooth pair (m/N), independent of load and position.

    1/k_h = 2/(pi L) [(1 - nu1^2)/E1 + (1 - nu2^2)/E2], which is 4 (1 - nu^2)/(pi E L) for one
    material (Yang & Lin 1987).
    """
    if face_width <= 0:
        raise ValueError(f"face_width: {face_width} must be positive")
    return 2.0 / (math.pi * face_width) * sum(
        (1.0 - mat.poisson**2) / mat.young for mat in (material1, material2)
    )


def tooth_compliance(
    gear: Gear,
    roll,
    face_width: float | None = None,
    crack_depth: float | None = None,
    crack_angle: float = 0.7854,
    fillet: str = "generated",
) -> ToothCompliance:
    """Bending, shear, axial and fillet-foundation compliance of one tooth along the line of action.

    With the contact at roll distance ``rho`` (``alpha_1 = rho / r_b - alpha_2`` the angle between
    the load and the normal to the tooth centre line, contact point (h_c, y_c)) and the tooth
    sections of thickness t(y) and area moment I = t^3 L / 12, A = t L (Tian 2004; Wu et al. 2008):

        1/k_b = int [cos(a1)(y_c - y) - h_c sin(a1)]^2 / (E I) dy
        1/k_s = int 1.2 cos^2(a1) / (G A) dy
        1/k_a = int sin^2(a1) / (E A) dy

    from the root section to the contact point, over the involute (dy = r_b (alpha_2 - a) cos a da)
    and, when r_f < r_b, the segment of constant thickness 2 r_b sin(alpha_2) down to the root
    circle. The fillet foundation (Sainsot et al. 2004) is

        1/k_f = cos^2(a1)/(E L) [L* (u_f/S_f)^2 + M* (u_f/S_f) + P* (1 + Q* tan^2(a1))]

    with S_f = 2 r_f theta_f and u_f = r_b / cos(a1) - y_root the height of the intersection of the
    load line with the centre line above the root section. Sainsot's fit covers about
    1.4 <= h_f <= 7 and 0.01 <= theta_f <= 0.12; it is used as is outside.

    A straight root crack of depth q at ``crack_angle`` v from the centre line starts at the root on
    the loaded flank; every section thicker than h_q = h_root - q sin v carries only h + h_q
    (Tian 2004; Wu et al. 2008, crack tip short of the centre line; Chaari et al. 2009). k_f is kept.

    Parameters
    ----------
    gear : Gear
    roll : array_like
        Roll distances of the contact point (m), above the base and root circles and at most the tip.
    face_width : float, optional
        Loaded width (m); ``gear.face_width`` by default.
    crack_depth : float, optional
        Crack length q (m).
    crack_angle : float
        Crack angle v (rad) from the tooth centre line, in (0, pi/2].
    fillet : {"generated", "beam"}
        theta_f of the fillet-foundation term, see :func:`tooth_geometry`.

    Raises
    ------
    ValueError
        For a contact off the flank or a crack whose tip would reach the tooth centre line
        (q sin v >= h_root), which is beyond this model.
    """
    g = tooth_geometry(gear, fillet=fillet)
    width = gear.face_width if face_width is None else face_width
    if width <= 0:
        raise ValueError(f"face_width: {width} must be positive")
    rho = np.atleast_1d(np.asarray(roll, dtype=float))
    r_b, a2 = g.base_radius, g.half_angle
    rho_lo, rho_tip = max(r_b * (a2 - g.involute_end), 0.0), math.sqrt(g.tip_radius**2 - r_b**2)
    if np.any(rho <= rho_lo) or np.any(rho > rho_tip * (1 + 1e-12)):
        raise ValueError(f"roll: contact must lie on the flank, roll in ({rho_lo:.6g}, {rho_tip:.6g}] m")
    young, shear_mod = gear.material.young, gear.material.shear_modulus
    a1 = rho / r_b - a2
    cos1, sin1 = np.cos(a1)[:, None], np.sin(a1)[:, None]
    y_c, h_c = g.height(-a1)[:, None], g.half_thickness(-a1)[:, None]

    def integrands(t, y, dy):
        """Bending, shear, axial integrands (points, nodes) for sections of thickness t at height y."""
        arm = cos1 * (y_c - y) - h_c * sin1
        return (
            12.0 * arm**2 / (young * t**3 * width) * dy,
            1.2 * cos1**2 / (shear_mod * t * width) * dy,
            sin1**2 / (young * t * width) * dy,
        )

    def involute_part(lo, hi, cracked):
        """Gauss-Legendre integral over the involute sections alpha in [lo, hi] (per point)."""
        half = 0.5 * (hi - lo)[:, None]
        alpha = 0.5 * (hi + lo)[:, None] + half * _GL_NODES
        h = g.half_thickness(alpha)
        t = h + h_q if cracked else 2.0 * h
        dy = r_b * (a2 - alpha) * np.cos(alpha)
        return [(half * f) @ _GL_WEIGHTS for f in integrands(t, g.height(alpha), dy)]

    h_q, a_crack = _crack_section(g, crack_depth, crack_angle)
    top = -a1
    parts = [involute_part(top, np.maximum(top, a_crack), False)]
    if crack_depth is not None:
        parts.append(involute_part(np.maximum(top, a_crack), np.full_like(top, g.involute_end), True))
    if g.root_radius < r_b:
        length = r_b * math.cos(a2) - g.root_height
        t_root = g.root_half_thickness + h_q if crack_depth is not None else 2.0 * g.root_half_thickness
        y = g.root_height + 0.5 * length * (1.0 + _GL_NODES)
        parts.append([f @ _GL_WEIGHTS for f in integrands(np.full_like(y, t_root), y, 0.5 * length)])
    bending, shear, axial = (sum(terms) for terms in zip(*parts))
    return ToothCompliance(bending, shear, axial, _foundation_compliance(g, young, width, a1))


def pair_stiffness(
    driver: Gear,
    driven: Gear,
    s,
    driver_fault: GearFault | None = None,
    driven_fault: GearFault | None = None,
    fillet: str = "generated",
) -> np.ndarray:
    """Stiffness (N/m) of one tooth pair at roll distance ``s`` from the start of active contact.

    k_pair = 1 / (1/k_h + sum over both teeth of (1/k_b + 1/k_s + 1/k_a + 1/k_f)), with the faults
    of the two teeth applied as in :func:`mesh_stiffness` (their ``tooth`` and ``n_teeth`` must fit
    the gear but are not used here). ``s`` must lie in [0, eps p_b].
    """
    geo = mesh_geometry(driver, driven)
    s = np.atleast_1d(np.asarray(s, dtype=float))
    if np.any(s < 0) or np.any(s > geo.path_length * (1 + 1e-12)):
        raise ValueError(f"s: roll distance must lie in [0, {geo.path_length:.6g}] m")
    width = min(driver.face_width, driven.face_width)
    teeth = []
    names = ("driver_fault", "driven_fault")
    for gear, roll, span, fault, name in zip(
        (driver, driven), _rolls(geo, s), _profiles(geo), (driver_fault, driven_fault), names
    ):
        if fault is not None:
            _refuse(fault_problems(fault, gear), name)
        state = None if fault is None else _fault_state(fault)
        teeth.append(_tooth_terms(gear, width, roll, span, state, fillet))
    return _pair(teeth[0], teeth[1], hertz_compliance(driver.material, driven.material, width))[0]


def mesh_stiffness(
    driver: Gear,
    driven: Gear,
    driver_faults=(),
    driven_faults=(),
    samples_per_mesh: int = 256,
    profile_error_rms: float = 0.0,
    rng: np.random.Generator | None = None,
    fillet: str = "generated",
) -> MeshStiffness:
    """Mesh stiffness and equivalent profile deviation over one hunting period (see module docstring).

    Faults, by ``fault.type``:

    * ``gear_crack`` with ``crack_depth``: potential-energy cracked tooth (:func:`tooth_compliance`).
      Without it, the pair stiffness of the faulty tooth is multiplied by ``1 - severity`` over its
      whole engagement (the simplest form of the MDTB softened tooth profile).
    * ``gear_spall``: while the contact point on the faulty tooth lies within ``spall_length`` (along
      the involute, arc length rho^2 / (2 r_b) from the base circle) of the spall centre at
      ``spall_position`` of its active profile, the loaded width is ``(1 - severity) L`` in the
      Hertz term and in the faulty tooth's bending, shear and axial terms (slice model of Chaari et
      al. 2008; the fillet foundation and the mating tooth keep the full width), and the pair
      deviation gains ``spall_depth``. Spalls on both teeth of a pair multiply their width factors.
    * ``gear_chipped_tooth``: the tip radius becomes r_a - severity (r_a - r_f); the pair carries
      nothing while the contact on the faulty tooth lies above it. The remaining cantilever is
      unchanged (beam compliance depends only on the sections below the load).
    * ``gear_missing_tooth``: the pair carries nothing over the whole engagement.

    ``profile_error_rms`` gives each tooth a constant deviation drawn from N(0, rms^2) by ``rng``
    (driver teeth 0..z1-1, then driven teeth); a pair's deviation is the sum of its two teeth's.
    The mesh deviation is e = sum(k_p e_p) / sum(k_p) over the pairs in contact (0 where k = 0).
    ``fillet`` is passed to :func:`tooth_compliance`.

    Raises
    ------
    ValueError
        For invalid gears or faults (field and reason in the message), contact ratio below 1,
        ``samples_per_mesh`` < 2, negative ``profile_error_rms`` or a missing ``rng``.
    """
    geo = mesh_geometry(driver, driven)
    if not isinstance(samples_per_mesh, (int, np.integer)) or samples_per_mesh < 2:
        raise ValueError(f"samples_per_mesh: {samples_per_mesh} must be an integer >= 2")
    if profile_error_rms < 0:
        raise ValueError(f"profile_error_rms: {profile_error_rms} must be >= 0")
    if profile_error_rms > 0 and rng is None:
        raise ValueError("rng: a numpy Generator is required when profile_error_rms > 0")
    n = int(samples_per_mesh)
    z1, z2 = driver.n_teeth, driven.n_teeth
    n_cycles = math.lcm(z1, z2)
    k_idx = np.arange(int(math.ceil(geo.contact_ratio * n)) + 1)
    k_idx = k_idx[k_idx / n < geo.contact_ratio]
    rolls, spans = _rolls(geo, k_idx * (geo.base_pitch / n)), _profiles(geo)
    width = min(driver.face_width, driven.face_width)
    c_h = hertz_compliance(driver.material, driven.material, width)

    sides = []
    for gear, faults, roll, span, name in zip(
        (driver, driven), (driver_faults, driven_faults), rolls, spans, ("driver_faults", "driven_faults")
    ):
        states = _tooth_states(gear, faults, name)
        faulty = {i: _tooth_terms(gear, width, roll, span, st, fillet) for i, st in states.items()}
        sides.append((_tooth_terms(gear, width, roll, span, None, fillet), faulty))
    (healthy1, faulty1), (healthy2, faulty2) = sides
    k_pair, e_pair = _pair(healthy1, healthy2, c_h)
    kp = np.tile(k_pair, (n_cycles, 1))
    ep = np.tile(e_pair, (n_cycles, 1))
    cycles = np.arange(n_cycles)
    for c in cycles[np.isin(cycles % z1, list(faulty1)) | np.isin(cycles % z2, list(faulty2))]:
        t1 = faulty1.get(c % z1, healthy1)
        t2 = faulty2.get(c % z2, healthy2)
        kp[c], ep[c] = _pair(t1, t2, c_h)
    if profile_error_rms > 0:
        dev1 = rng.normal(0.0, profile_error_rms, z1)
        dev2 = rng.normal(0.0, profile_error_rms, z2)
        ep += (dev1[cycles % z1] + dev2[cycles % z2])[:, None]

    k, ke, pairs = _fold(kp, n), _fold(kp * ep, n), _fold((kp > 0).astype(np.int8), n)
    e = np.divide(ke, k, out=np.zeros_like(k), where=k > 0)
    e += _runout(driver, driven, n_cycles, n, rng)
    return MeshStiffness(k, e, pairs, n_cycles, n, geo.contact_ratio, float(k.mean()))


def _runout(driver: Gear, driven: Gear, n_cycles: int, n: int, rng) -> np.ndarray:
    """Transmission error of the gears' eccentricities on the grid u = i / n (mesh cycles): each gear's
    runout ``e_g sin(2 pi u / z_g + phi_g)`` projected on the line of action, so that the mesh lines
    carry sidebands at both shaft rates (phases from ``rng``)."""
    u = np.arange(n_cycles * n) / n
    out = np.zeros_like(u)
    for gear in (driver, driven):
        if gear.eccentricity > 0:
            if rng is None:
                raise ValueError("rng: a numpy Generator is required when a gear has an eccentricity")
            out += gear.eccentricity * np.sin(2 * np.pi * u / gear.n_teeth + rng.uniform(0, 2 * np.pi))
    return out


@dataclass(frozen=True)
class _ToothState:
    """A fault of one tooth, in the quantities the pair model uses."""

    crack_depth: float | None = None
    crack_angle: float = 0.7854
    factor: float = 1.0  # multiplies the pair stiffness
    missing: bool = False
    chip: float = 0.0  # fraction of the tooth height lost from the tip
    spall: tuple[float, float, float, float] | None = None  # position, length, width factor, depth


@dataclass(frozen=True)
class _ToothTerms:
    """One tooth on the roll grid: compliances, loaded-width factor, contact mask, deviation."""

    c_width: np.ndarray  # bending + shear + axial at full width (m/N)
    c_foundation: np.ndarray
    width: np.ndarray  # loaded width / L
    contact: np.ndarray  # bool
    factor: float
    deviation: np.ndarray  # m


def _fold(per_pair: np.ndarray, n: int) -> np.ndarray:
    """Sum a (cycle of entry, sample since entry) pair table onto the periodic grid u = i / n."""
    layers = -(-per_pair.shape[1] // n)
    padded = np.pad(per_pair, ((0, 0), (0, layers * n - per_pair.shape[1])))
    return sum(np.roll(padded[:, p * n : (p + 1) * n], p, axis=0) for p in range(layers)).ravel()


def _check_gear(gear: Gear, name: str) -> None:
    problems = field_problems(gear, name) + gear_problems(gear, name)  # the machine's own rules
    if problems:
        raise ValueError("; ".join(problems))


def _crack_problems(g: ToothGeometry, depth: float, angle: float) -> list[str]:
    if not depth > 0:
        return [f"crack_depth: {depth:g} m must be positive"]
    if not 0 < angle <= math.pi / 2:
        return [f"crack_angle: {math.degrees(angle):g} deg must be in (0, 90] deg"]
    limit = g.root_half_thickness / math.sin(angle)  # where the crack reaches the tooth centre line
    if not depth < limit:
        return [f"crack_depth: {depth * 1e3:.4g} mm reaches the tooth centre line at crack_angle "
                f"{math.degrees(angle):.4g} deg (limit {limit * 1e3:.4g} mm); deeper cracks are beyond the model"]
    return []


def _crack_section(g: ToothGeometry, depth: float | None, angle: float) -> tuple[float, float]:
    """h_q and the alpha below which (towards the root) involute sections are cracked.

    Without a crack: (0, involute_end). The sections thicker than h_q lie between the alpha where
    h(alpha) = h_q (h grows from the tip to alpha = 0) and the root; at the tip alpha if all do.
    """
    if depth is None:
        return 0.0, g.involute_end
    _refuse(_crack_problems(g, depth, angle))
    a_tip = g.half_angle - math.sqrt((g.tip_radius / g.base_radius) ** 2 - 1.0)
    h_q = g.root_half_thickness - depth * math.sin(angle)
    top = min(0.0, g.involute_end)
    if g.half_thickness(a_tip) >= h_q:
        return h_q, a_tip
    return h_q, brentq(lambda a: g.half_thickness(a) - h_q, a_tip, top)


def _foundation_compliance(g: ToothGeometry, young: float, width: float, a1: np.ndarray) -> np.ndarray:
    th, hf = g.fillet_angle, g.hub_ratio
    lstar, mstar, pstar, qstar = _SAINSOT @ np.array([1 / th**2, hf**2, hf / th, 1 / th, hf, 1.0])
    ratio = (g.base_radius / np.cos(a1) - g.root_height) / (2.0 * g.root_radius * th)
    bracket = lstar * ratio**2 + mstar * ratio + pstar * (1 + qstar * np.tan(a1) ** 2)
    return np.cos(a1) ** 2 / (young * width) * bracket


def _rolls(geo: MeshGeometry, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    roll1 = geo.roll_start + s
    return roll1, geo.tangent_length - roll1


def _profiles(geo: MeshGeometry) -> tuple[tuple[float, float], tuple[float, float]]:
    """Active-profile roll ranges (root to tip) of the driver and the driven tooth."""
    driven = (geo.tangent_length - geo.roll_end, geo.tangent_length - geo.roll_start)
    return (geo.roll_start, geo.roll_end), driven


def fault_problems(fault: GearFault, gear: Gear) -> list[str]:
    """``"<field>: <reason>"`` for every rule ``fault`` breaks on ``gear``; none: it can be simulated.

    Each rule bounds one field from one side (the crack depth's limit falls as its angle grows), so
    a range of faults is valid if its lowest and its highest fault are.

    >>> gear = Gear(32, 3e-3, math.radians(20), 0.02, Material(200e9, 0.3, 7850), "shaft", 0.0)
    >>> fault_problems(GearFault("gear_crack", "g", tooth=31, n_teeth=32), gear)
    ['n_teeth: 32 outside 1..31 (a 32-tooth gear keeps a healthy tooth)']
    """
    if fault.type not in GEAR_FAULTS:
        return [f"type: {fault.type!r} is not one of {', '.join(GEAR_FAULTS)}"]
    z = gear.n_teeth
    out = []
    if not 0 <= fault.tooth < z:
        out.append(f"tooth: {fault.tooth} is not a tooth of the gear (0..{z - 1}, {z} teeth)")
    if not 1 <= fault.n_teeth < z:
        out.append(f"n_teeth: {fault.n_teeth} outside 1..{z - 1} (a {z}-tooth gear keeps a healthy tooth)")
    if not 0.0 <= fault.severity <= 1.0:
        out.append(f"severity: {fault.severity:g} outside [0, 1]")
    if fault.type == "gear_crack" and fault.crack_depth is not None:
        out += _crack_problems(tooth_geometry(gear), fault.crack_depth, fault.crack_angle)
    if fault.type == "gear_spall":
        if not 0.0 <= fault.spall_position <= 1.0:
            out.append(f"spall_position: {fault.spall_position:g} outside [0, 1]")
        if not fault.spall_length > 0:
            out.append(f"spall_length: {fault.spall_length * 1e3:g} mm must be > 0")
        if not fault.spall_depth >= 0:
            out.append(f"spall_depth: {fault.spall_depth * 1e3:g} mm must be >= 0")
    return out


def _refuse(problems: list[str], where: str = "") -> None:
    if problems:
        raise ValueError("; ".join(f"{where}.{p}" if where else p for p in problems))


def _fault_state(fault: GearFault) -> _ToothState:
    if fault.type == "gear_crack":
        if fault.crack_depth is not None:
            return _ToothState(crack_depth=fault.crack_depth, crack_angle=fault.crack_angle)
        return _ToothState(factor=1.0 - fault.severity)
    if fault.type == "gear_spall":
        spall = (fault.spall_position, fault.spall_length, 1.0 - fault.severity, fault.spall_depth)
        return _ToothState(spall=spall)
    if fault.type == "gear_chipped_tooth":
        return _ToothState(chip=fault.severity)
    return _ToothState(missing=True)


def overlap_problems(faults, gear: Gear) -> list[str]:
    """``"<label>.tooth: <reason>"`` for every tooth that two of ``faults`` (``(label, fault)`` pairs,
    all on ``gear``) both claim: a tooth has one state.

    >>> gear = Gear(32, 3e-3, math.radians(20), 0.02, Material(200e9, 0.3, 7850), "shaft", 0.0)
    >>> overlap_problems([("a", GearFault("gear_crack", "g", tooth=30, n_teeth=3)),
    ...                   ("b", GearFault("gear_spall", "g", tooth=0))], gear)
    ['b.tooth: tooth 0 already has a fault (a)']
    """
    owner, out = {}, []
    for label, fault in faults:
        for tooth in (fault.tooth + np.arange(fault.n_teeth)) % gear.n_teeth:
            if int(tooth) in owner:
                out.append(f"{label}.tooth: tooth {int(tooth)} already has a fault ({owner[int(tooth)]})")
            else:
                owner[int(tooth)] = label
    return out


def _tooth_states(gear: Gear, faults, name: str) -> dict[int, _ToothState]:
    labelled = [(f"{name}[{index}]", fault) for index, fault in enumerate(faults)]
    for label, fault in labelled:
        _refuse(fault_problems(fault, gear), label)
    _refuse(overlap_problems(labelled, gear))
    return {int(tooth) % gear.n_teeth: _fault_state(fault) for fault in faults
            for tooth in fault.tooth + np.arange(fault.n_teeth)}


def _tooth_terms(
    gear: Gear,
    width: float,
    roll: np.ndarray,
    span: tuple[float, float],
    state: _ToothState | None,
    fillet: str,
) -> _ToothTerms:
    state = state or _ToothState()
    comp = tooth_compliance(gear, roll, width, state.crack_depth, state.crack_angle, fillet)
    g = tooth_geometry(gear)
    factor_width = np.ones_like(roll)
    contact = np.full(roll.shape, not state.missing)
    deviation = np.zeros_like(roll)
    if state.chip > 0:
        tip = g.tip_radius - state.chip * (g.tip_radius - g.root_radius)
        contact &= np.hypot(g.base_radius, roll) <= tip
    if state.spall is not None:
        position, length, remaining, depth = state.spall
        arc = lambda r: r**2 / (2.0 * g.base_radius)  # noqa: E731  involute arc length from r_b
        centre = arc(span[0]) + position * (arc(span[1]) - arc(span[0]))
        inside = np.abs(arc(roll) - centre) <= 0.5 * length
        factor_width[inside] = remaining
        deviation[inside] = depth
    c_width = comp.bending + comp.shear + comp.axial
    return _ToothTerms(c_width, comp.foundation, factor_width, contact, state.factor, deviation)


def _pair(t1: _ToothTerms, t2: _ToothTerms, c_hertz: float) -> tuple[np.ndarray, np.ndarray]:
    """Pair stiffness and deviation on the roll grid from the two teeth's terms."""
    carries = t1.contact & t2.contact & (t1.width > 0) & (t2.width > 0) & (t1.factor * t2.factor > 0)
    w1 = np.where(carries, t1.width, 1.0)
    w2 = np.where(carries, t2.width, 1.0)
    compliance = c_hertz / (w1 * w2) + t1.c_width / w1 + t1.c_foundation + t2.c_width / w2 + t2.c_foundation
    k = np.where(carries, t1.factor * t2.factor / compliance, 0.0)
    return k, t1.deviation + t2.deviation

"""Checks of datagen.sim.gear_mesh against closed forms, published numbers and fault kinematics."""
import dataclasses
import math
import re

import numpy as np
import pytest
from scipy.integrate import quad

from datagen.machines.schema import Gear, Material
from datagen.sim.gear_mesh import (
    hertz_compliance,
    mesh_geometry,
    mesh_stiffness,
    pair_stiffness,
    tooth_compliance,
    tooth_geometry,
)
from datagen.sim.scenario import GearFault

STEEL = Material(206e9, 0.3, 7850.0)
ALPHA = math.radians(20.0)
N = 64  # samples per mesh cycle for the fault tests


def spur(z, module=3e-3, width=0.02, material=STEEL, bore=0.025, **kwargs):
    return Gear(z, module, ALPHA, width, material, "shaft", 0.0, bore_diameter=bore, **kwargs)


UNSW = spur(32)
PINION, WHEEL = spur(19, 3.2e-3, 0.016), spur(48, 3.2e-3, 0.016)


def closed_form_contact_ratio(z1, z2, m, ha=1.0):
    rb1, rb2 = 0.5 * m * z1 * math.cos(ALPHA), 0.5 * m * z2 * math.cos(ALPHA)
    ra1, ra2 = 0.5 * m * z1 + ha * m, 0.5 * m * z2 + ha * m
    a = 0.5 * m * (z1 + z2)
    return (math.sqrt(ra1**2 - rb1**2) + math.sqrt(ra2**2 - rb2**2) - a * math.sin(ALPHA)) / (
        math.pi * m * math.cos(ALPHA)
    )


def engagement(cycle, n, n_samples, n_cycles):
    """Grid indices where the pair that entered at ``cycle`` is in contact."""
    return (cycle * n + np.arange(n_samples)) % (n_cycles * n)


def samples_per_engagement(eps, n):
    k = np.arange(int(math.ceil(eps * n)) + 1)
    return int(np.count_nonzero(k / n < eps))


def test_contact_ratio_and_geometry_closed_form():
    """eps = [sqrt(ra1^2-rb1^2) + sqrt(ra2^2-rb2^2) - a sin a0] / (pi m cos a0).

    32:32, m = 3 mm: 1.668 (physics notes 3.5); 19:48, m = 3.2 mm (Wu et al. 2008 pair) against the
    formula evaluated here; 55:75, m = 2 mm: 1.7939883590132295 (petrobras/ross ``Mesh.contact_ratio``).
    """
    geo = mesh_geometry(UNSW, UNSW)
    assert abs(geo.contact_ratio - 1.668) < 5e-4
    assert geo.centre_distance == pytest.approx(0.096, rel=1e-12)
    assert geo.base_pitch == pytest.approx(math.pi * 3e-3 * math.cos(ALPHA), rel=1e-12)
    assert geo.path_length == pytest.approx(geo.contact_ratio * geo.base_pitch, rel=1e-12)
    g = tooth_geometry(UNSW)
    assert (g.pitch_radius, g.base_radius, g.tip_radius, g.root_radius) == pytest.approx(
        (0.048, 0.045105, 0.051, 0.04425), abs=1e-6
    )
    assert g.half_angle == pytest.approx(math.pi / 64 + math.tan(ALPHA) - ALPHA, rel=1e-12)
    assert mesh_geometry(PINION, WHEEL).contact_ratio == pytest.approx(
        closed_form_contact_ratio(19, 48, 3.2e-3), rel=1e-12
    )
    ross = spur(55, 2e-3), spur(75, 2e-3)
    assert mesh_geometry(*ross).contact_ratio == pytest.approx(1.7939883590132295, rel=1e-9)


@pytest.mark.parametrize("pair", [(UNSW, UNSW), (PINION, WHEEL)])
def test_single_and_double_contact(pair):
    """One or two pairs; two pairs over a fraction eps - 1 of every mesh cycle (to 1/n)."""
    mesh = mesh_stiffness(*pair, samples_per_mesh=N)
    assert mesh.pairs.dtype == np.int8 and set(np.unique(mesh.pairs)) == {1, 2}
    double = (mesh.pairs.reshape(mesh.n_cycles, N) == 2).mean(axis=1)
    assert np.all(np.abs(double - (mesh.contact_ratio - 1.0)) <= 1.0 / N)
    assert np.all(mesh.k > 0)
    single = mesh.pairs == 1
    assert mesh.k[~single].min() > mesh.k[single].max()


def test_worked_example_petrobras_ross():
    """Single-pair stiffness of the petrobras/ross TVMS example, reproduced within 5 %.

    Source: petrobras/ross ``ross/gear_mesh_TVMS.py`` (potential energy after Ma et al. 2014 with the
    Sainsot 2004 fillet foundation). Its ``gearMeshStiffnessExample`` gears: 55:75 teeth, m = 2 mm,
    20 deg, face width 20 mm, hub bore radius 17.5 mm, default steel E = 211 GPa, G = 81.2 GPa
    (nu = E/2G - 1). ``Mesh._time_equivalent_stiffness`` at t = 0 documents 167970095.70859054 N/m:
    pinion contact at its involute start point r_c = sqrt((r_b tan a0 - h_a m / sin a0)^2 + r_b^2),
    wheel contact at its tip. Like for like: same geometry, material, Hertz term and theta_f from the
    rack cutter (``fillet="generated"``). Remaining differences: ROSS integrates a trochoidal
    fillet and measures u_f from the contact point, we extend the involute to the root circle and
    measure u_f at the load line. Measured: 1.7107e8 N/m, +1.8 %.
    """
    steel = Material(211e9, 211e9 / (2 * 81.2e9) - 1.0, 7810.0)
    pinion, wheel = spur(55, 2e-3, material=steel, bore=0.035), spur(75, 2e-3, material=steel, bore=0.035)
    gp, gw = tooth_geometry(pinion), tooth_geometry(wheel)
    r_c = math.hypot(gp.base_radius * math.tan(ALPHA) - 2e-3 / math.sin(ALPHA), gp.base_radius)
    compliance = (
        hertz_compliance(steel, steel, 0.02)
        + tooth_compliance(pinion, math.sqrt(r_c**2 - gp.base_radius**2)).total
        + tooth_compliance(wheel, math.sqrt(gw.tip_radius**2 - gw.base_radius**2)).total
    )
    assert 1.0 / compliance[0] == pytest.approx(167970095.70859054, rel=0.025)


def test_notes_estimate_unsw_pair():
    """Physics notes 3.5 (32:32, m 3 mm, b 20 mm, E 206 GPa, nu 0.3, bore 25 mm): k_h = 3.56e9 N/m,
    k_m in [1.97, 3.54]e8 N/m, mean 3.0e8 N/m.

    The notes' numbers come back with theta_f where the beam's root section meets the root circle
    (``fillet="beam"``); the default rack-generated fillet gives a ~13 % stiffer mesh (mean 3.38e8).
    """
    assert 1.0 / hertz_compliance(STEEL, STEEL, 0.02) == pytest.approx(3.56e9, rel=5e-3)
    mesh = mesh_stiffness(UNSW, UNSW, fillet="beam")
    assert mesh.k.min() == pytest.approx(1.97e8, rel=0.01)  # the notes' three digits (measured 1.971e8)
    assert mesh.k.max() == pytest.approx(3.54e8, rel=0.01)  # 3.537e8
    assert mesh.k_mean == pytest.approx(3.0e8, rel=0.01)  # 2.990e8
    # the generated fillet is stiffer by the 13 % the two models differ (1.132 measured)
    assert mesh_stiffness(UNSW, UNSW).k_mean / mesh.k_mean == pytest.approx(1.13, abs=0.02)


def test_tooth_terms_match_tian_integrals():
    """19 teeth (root circle below base circle): Tian's alpha-integrals over the involute plus the
    constant-section root segment (physics notes 3.1), evaluated here with adaptive quadrature."""
    g = tooth_geometry(PINION)
    rb, a2, E, L = g.base_radius, g.half_angle, 206e9, 0.016
    G = E / (2 * 1.3)
    rho = np.array([0.004, 0.008, math.sqrt(g.tip_radius**2 - rb**2)])
    got = tooth_compliance(PINION, rho)
    hr = rb * math.sin(a2)
    d1 = rb * math.cos(a2) - math.sqrt(g.root_radius**2 - hr**2)
    for i, a1 in enumerate(rho / rb - a2):
        c1, s1 = math.cos(a1), math.sin(a1)
        lever = lambda a: 1 + c1 * ((a2 - a) * math.sin(a) - math.cos(a))  # noqa: E731
        h = lambda a: math.sin(a) + (a2 - a) * math.cos(a)  # noqa: E731
        kb = quad(lambda a: 3 * lever(a) ** 2 * (a2 - a) * math.cos(a) / (2 * E * L * h(a) ** 3), -a1, a2)[0]
        ks = quad(lambda a: 1.2 * 1.3 * (a2 - a) * math.cos(a) * c1**2 / (E * L * h(a)), -a1, a2)[0]
        ka = quad(lambda a: (a2 - a) * math.cos(a) * s1**2 / (2 * E * L * h(a)), -a1, a2)[0]
        y_c, h_c = rb * (c1 + (a1 + a2) * s1), rb * ((a1 + a2) * c1 - s1)
        arm0 = (y_c - rb * math.cos(a2)) * c1 - h_c * s1
        inertia, area = (2 * hr) ** 3 * L / 12, 2 * hr * L
        kb += ((arm0 + d1 * c1) ** 3 - arm0**3) / (3 * c1 * E * inertia)
        ks += 1.2 * c1**2 * d1 / (G * area)
        ka += s1**2 * d1 / (E * area)
        assert (got.bending[i], got.shear[i], got.axial[i]) == pytest.approx((kb, ks, ka), rel=1e-9)


def test_fillet_foundation_matches_sainsot():
    """1/k_f = cos^2(a1)/(E L) [L*(u/S)^2 + M*(u/S) + P*(1 + Q* tan^2 a1)], coefficients as tabulated
    in the physics notes 3.1, theta_f of the rack-cut fillet (Sainsot 2004 / Ma 2014 form)."""
    table = {
        "L": (-5.574e-5, -1.9986e-3, -2.3015e-4, 4.7702e-3, 0.0271, 6.8045),
        "M": (60.111e-5, 28.100e-3, -83.431e-4, -9.9256e-3, 0.1624, 0.9086),
        "P": (-50.952e-5, 185.50e-3, 0.0538e-4, 53.300e-3, 0.2895, 0.9236),
        "Q": (-6.2042e-5, 9.0889e-3, -4.0964e-4, 7.8297e-3, -0.1472, 0.6904),
    }
    g = tooth_geometry(UNSW)
    rho_star = 0.25 / (1 - math.sin(ALPHA))
    theta = (math.pi / 2 + 2 * math.tan(ALPHA) * (1 - rho_star) + 2 * rho_star / math.cos(ALPHA)) / 32
    assert g.fillet_angle == pytest.approx(theta, rel=1e-12)
    hf = g.root_radius / 0.0125
    X = {
        k: A / theta**2 + B * hf**2 + C * hf / theta + D / theta + E * hf + F
        for k, (A, B, C, D, E, F) in table.items()
    }
    rho = np.linspace(0.006, 0.0238, 5)
    a1 = rho / g.base_radius - g.half_angle
    u = g.base_radius / np.cos(a1) - g.root_height
    ratio = u / (2 * g.root_radius * theta)
    bracket = X["L"] * ratio**2 + X["M"] * ratio + X["P"] * (1 + X["Q"] * np.tan(a1) ** 2)
    expected = np.cos(a1) ** 2 / (206e9 * 0.02) * bracket
    assert tooth_compliance(UNSW, rho).foundation == pytest.approx(expected, rel=1e-12)


def test_hertz_term_is_yang_lin_compliance():
    """1/k_h = 4 (1 - nu^2) / (pi E L), and it is exactly what the pair adds to both teeth."""
    expected = 4 * (1 - 0.3**2) / (math.pi * 206e9 * 0.02)
    assert hertz_compliance(STEEL, STEEL, 0.02) == pytest.approx(expected, rel=1e-14)
    alu = Material(70e9, 0.33, 2700.0)
    mixed = 2 / (math.pi * 0.02) * ((1 - 0.3**2) / 206e9 + (1 - 0.33**2) / 70e9)
    assert hertz_compliance(STEEL, alu, 0.02) == pytest.approx(mixed, rel=1e-14)
    geo = mesh_geometry(PINION, WHEEL)
    s = np.linspace(0.0, geo.path_length, 7)
    roll1 = geo.roll_start + s
    teeth = tooth_compliance(PINION, roll1).total + tooth_compliance(WHEEL, geo.tangent_length - roll1).total
    added = 1.0 / pair_stiffness(PINION, WHEEL, s) - teeth
    assert added == pytest.approx(np.full(s.shape, 4 * (1 - 0.3**2) / (math.pi * 206e9 * 0.016)), rel=1e-9)


@pytest.mark.parametrize("side", ["driver", "driven"])
def test_crack_changes_k_only_while_the_tooth_is_in_mesh(side):
    """19:48: a cracked tooth meets the mesh once per revolution of its gear, nowhere else."""
    crack = GearFault("gear_crack", "g", tooth=5, crack_depth=1.0e-3)
    faults = {f"{side}_faults": (crack,)}
    healthy = mesh_stiffness(PINION, WHEEL, samples_per_mesh=N)
    cracked = mesh_stiffness(PINION, WHEEL, samples_per_mesh=N, **faults)
    z = 19 if side == "driver" else 48
    assert healthy.n_cycles == 912
    cycles = [c for c in range(912) if c % z == 5]
    assert len(cycles) == 912 // z  # revolutions of the faulty gear in the hunting period
    n_samples = samples_per_engagement(healthy.contact_ratio, N)
    inside = np.zeros(healthy.k.size, bool)
    for c in cycles:
        inside[engagement(c, N, n_samples, 912)] = True
    assert np.all(cracked.k[inside] < healthy.k[inside])
    assert np.array_equal(cracked.k[~inside], healthy.k[~inside])


def test_pairing_of_non_coprime_teeth():
    """20:30: pair of cycle c is (c mod 20, c mod 30); driven tooth 10 meets the mesh at c = 10, 40."""
    driver, driven = spur(20), spur(30)
    healthy = mesh_stiffness(driver, driven, samples_per_mesh=N)
    soft = GearFault("gear_crack", "g", 10, severity=0.5)
    faulty = mesh_stiffness(driver, driven, samples_per_mesh=N, driven_faults=(soft,))
    assert healthy.n_cycles == 60 and healthy.k.size == 60 * N
    changed = np.flatnonzero(faulty.k != healthy.k)
    assert set(changed // N) == {10, 11, 40, 41}
    assert changed.min() == 10 * N and (changed // N == 40).sum() == N


def test_crack_depth_lowers_pair_stiffness_monotonically():
    geo = mesh_geometry(UNSW, UNSW)
    s = np.linspace(0.0, geo.path_length, 41)
    k = [pair_stiffness(UNSW, UNSW, s)] + [
        pair_stiffness(UNSW, UNSW, s, driver_fault=GearFault("gear_crack", "g", crack_depth=q))
        for q in (0.5e-3, 1.0e-3, 2.0e-3, 3.0e-3, 3.9e-3)
    ]
    assert np.all(np.diff(np.array(k), axis=0) < 0)
    with pytest.raises(ValueError, match="crack_depth"):
        pair_stiffness(UNSW, UNSW, s, driver_fault=GearFault("gear_crack", "g", crack_depth=4.2e-3))


def test_crack_severity_multiplies_the_pair_stiffness():
    geo = mesh_geometry(UNSW, UNSW)
    s = np.linspace(0.0, geo.path_length, 11)
    soft = GearFault("gear_crack", "g", tooth=7, severity=0.3)
    healthy_pair = pair_stiffness(UNSW, UNSW, s)
    assert pair_stiffness(UNSW, UNSW, s, driven_fault=soft) == pytest.approx(0.7 * healthy_pair, rel=1e-12)
    healthy = mesh_stiffness(UNSW, UNSW, samples_per_mesh=N)
    faulty = mesh_stiffness(UNSW, UNSW, samples_per_mesh=N, driven_faults=(soft,))
    alone = (healthy.pairs == 1) & (np.arange(healthy.k.size) // N == 7)
    assert alone.any()
    assert faulty.k[alone] == pytest.approx(0.7 * healthy.k[alone], rel=1e-12)


def test_missing_tooth_leaves_only_the_other_pair():
    healthy = mesh_stiffness(UNSW, UNSW, samples_per_mesh=N)
    n_samples = samples_per_engagement(healthy.contact_ratio, N)
    pair = np.zeros(32 * N)
    s = np.arange(n_samples) * mesh_geometry(UNSW, UNSW).base_pitch / N
    pair[engagement(3, N, n_samples, 32)] = pair_stiffness(UNSW, UNSW, s)
    gone = GearFault("gear_missing_tooth", "g", 3)
    missing = mesh_stiffness(UNSW, UNSW, samples_per_mesh=N, driver_faults=(gone,))
    assert missing.k == pytest.approx(healthy.k - pair, rel=1e-12, abs=1e-3)
    inside = pair > 0
    assert np.array_equal(missing.pairs[inside], healthy.pairs[inside] - 1)
    single = inside & (healthy.pairs == 1)
    assert single.sum() == N - (n_samples - N) and np.all(missing.k[single] == 0)
    assert np.array_equal(missing.k[~inside], healthy.k[~inside])


def test_two_adjacent_missing_teeth_open_a_gap():
    """Teeth 5 and 6 missing (eps < 2): nothing carries load from u = 4 + eps (pair 4 leaves) to u = 7."""
    gone = GearFault("gear_missing_tooth", "g", 5, n_teeth=2)
    mesh = mesh_stiffness(UNSW, UNSW, samples_per_mesh=N, driver_faults=(gone,))
    u = np.arange(mesh.k.size) / N
    gap = (u - 4 >= mesh.contact_ratio) & (u < 7)
    assert np.all(mesh.k[gap] == 0) and np.all(mesh.pairs[gap] == 0)
    assert np.all(mesh.k[~gap] > 0)


def test_adjacent_teeth_wrap_around():
    healthy = mesh_stiffness(UNSW, UNSW, samples_per_mesh=N)
    soft = GearFault("gear_crack", "g", 31, n_teeth=3, severity=0.4)
    faulty = mesh_stiffness(UNSW, UNSW, samples_per_mesh=N, driver_faults=(soft,))
    n_samples = samples_per_engagement(healthy.contact_ratio, N)
    inside = np.zeros(healthy.k.size, bool)
    for c in (31, 0, 1):
        inside[engagement(c, N, n_samples, 32)] = True
    assert np.all(faulty.k[inside] < healthy.k[inside])
    assert np.array_equal(faulty.k[~inside], healthy.k[~inside])


@pytest.mark.parametrize("side", ["driver", "driven"])
def test_chipped_tooth_loses_contact_near_its_tip(side):
    """Driver chip: contact ends early; driven chip (its tip meets first): contact starts late."""
    geo = mesh_geometry(UNSW, UNSW)
    g = tooth_geometry(UNSW)
    tip = g.tip_radius - 0.3 * (g.tip_radius - g.root_radius)
    roll_chip = math.sqrt(tip**2 - g.base_radius**2)
    s = np.linspace(0.0, geo.path_length, 400)
    roll = geo.roll_start + s if side == "driver" else geo.tangent_length - geo.roll_start - s
    fault = {f"{side}_fault": GearFault("gear_chipped_tooth", "g", severity=0.3)}
    k = pair_stiffness(UNSW, UNSW, s, **fault)
    healthy = pair_stiffness(UNSW, UNSW, s)
    on_tooth = roll <= roll_chip
    assert 0 < on_tooth.sum() < s.size
    assert np.all(k[~on_tooth] == 0)
    assert np.array_equal(k[on_tooth], healthy[on_tooth])


def test_spall_acts_only_within_its_roll_range():
    geo = mesh_geometry(UNSW, UNSW)
    g = tooth_geometry(UNSW)
    spall = GearFault(
        "gear_spall", "g", severity=0.5, spall_position=0.4, spall_length=1.5e-3, spall_depth=5e-6
    )
    arc = lambda rho: rho**2 / (2 * g.base_radius)  # noqa: E731  involute arc length from r_b
    centre = arc(geo.roll_start) + 0.4 * (arc(geo.roll_end) - arc(geo.roll_start))
    lo, hi = (math.sqrt(2 * g.base_radius * (centre + d)) - geo.roll_start for d in (-0.75e-3, 0.75e-3))
    s = np.linspace(0.0, geo.path_length, 500)
    inside = (s >= lo) & (s <= hi)
    healthy = pair_stiffness(UNSW, UNSW, s)
    k = pair_stiffness(UNSW, UNSW, s, driver_fault=spall)
    assert 10 < inside.sum() < 200
    assert np.array_equal(k[~inside], healthy[~inside])
    roll1 = geo.roll_start + s[inside]
    t1 = tooth_compliance(UNSW, roll1)
    t2 = tooth_compliance(UNSW, geo.tangent_length - roll1).total
    narrowed = (hertz_compliance(STEEL, STEEL, 0.02) + t1.bending + t1.shear + t1.axial) / 0.5
    expected = 1 / (narrowed + t1.foundation + t2)
    assert k[inside] == pytest.approx(expected, rel=1e-12)

    spall_2 = dataclasses.replace(spall, tooth=2)
    mesh = mesh_stiffness(UNSW, UNSW, samples_per_mesh=N, driver_faults=(spall_2,))
    plain = mesh_stiffness(UNSW, UNSW, samples_per_mesh=N)
    s_grid = (np.arange(mesh.k.size) - 2 * N) * geo.base_pitch / N
    in_spall = (s_grid >= lo) & (s_grid <= hi)
    assert np.all(mesh.e[~in_spall] == 0) and np.all(mesh.k[~in_spall] == plain.k[~in_spall])
    assert np.all(mesh.e[in_spall & (mesh.pairs == 1)] == pytest.approx(5e-6, rel=1e-12))
    both = in_spall & (mesh.pairs == 2)
    assert np.all((mesh.e[both] > 0) & (mesh.e[both] < 5e-6))


def test_hunting_period():
    periods = {(32, 32): 32, (19, 48): 912, (20, 30): 60, (24, 36): 72, (17, 23): 391}
    for (z1, z2), expected in periods.items():
        mesh = mesh_stiffness(spur(z1), spur(z2), samples_per_mesh=8)
        assert mesh.n_cycles == expected == math.lcm(z1, z2)
        assert mesh.k.size == mesh.e.size == mesh.pairs.size == expected * 8
        assert mesh.k_mean == pytest.approx(mesh.k.mean())


def test_healthy_mesh_repeats_every_cycle():
    mesh = mesh_stiffness(PINION, WHEEL, samples_per_mesh=N)
    cycles = mesh.k.reshape(mesh.n_cycles, N)
    assert np.array_equal(cycles, np.broadcast_to(cycles[0], cycles.shape))


def test_profile_errors():
    assert np.all(mesh_stiffness(UNSW, UNSW, samples_per_mesh=N).e == 0)
    assert np.all(mesh_stiffness(UNSW, UNSW, samples_per_mesh=N, rng=np.random.default_rng(1)).e == 0)
    def rough(seed):
        return mesh_stiffness(
            PINION, WHEEL, samples_per_mesh=N, profile_error_rms=2e-6, rng=np.random.default_rng(seed)
        )

    a, b, c = rough(7), rough(7), rough(8)
    assert np.array_equal(a.e, b.e) and not np.array_equal(a.e, c.e)
    assert np.array_equal(a.k, b.k)
    rng = np.random.default_rng(7)
    dev1, dev2 = rng.normal(0, 2e-6, 19), rng.normal(0, 2e-6, 48)
    cycle = np.arange(a.k.size) // N
    last_entered = dev1[cycle % 19] + dev2[cycle % 48]
    single = a.pairs == 1
    assert a.e[single] == pytest.approx(last_entered[single], rel=1e-12)
    previous = dev1[(cycle - 1) % 19] + dev2[(cycle - 1) % 48]
    two = a.pairs == 2
    lo, hi = np.minimum(last_entered, previous), np.maximum(last_entered, previous)
    assert np.all((a.e[two] >= lo[two] - 1e-18) & (a.e[two] <= hi[two] + 1e-18))
    assert a.e.std() == pytest.approx(2e-6 * math.sqrt(2), rel=0.5)
    with pytest.raises(ValueError, match="rng"):
        mesh_stiffness(UNSW, UNSW, profile_error_rms=1e-6)


@pytest.mark.parametrize(
    "kwargs, field",
    [
        ({"driver_faults": (GearFault("gear_crack", "g", tooth=32),)}, "tooth"),
        ({"driver_faults": (GearFault("gear_crack", "g", tooth=-1),)}, "tooth"),
        ({"driven_faults": (GearFault("gear_spall", "g", severity=1.2),)}, "severity"),
        ({"driven_faults": (GearFault("gear_crack", "g", crack_depth=5e-3),)}, "crack_depth"),
        ({"driven_faults": (GearFault("gear_crack", "g", crack_depth=1e-3, crack_angle=0),)}, "crack_angle"),
        ({"driver_faults": (GearFault("bearing_ball", "g"),)}, "type"),
        (
            {"driver_faults": (GearFault("gear_crack", "g", 1, n_teeth=3), GearFault("gear_spall", "g", 3))},
            "already has a fault",
        ),
        ({"driver_faults": (GearFault("gear_spall", "g", spall_position=1.5),)}, "spall_position"),
        ({"samples_per_mesh": 1}, "samples_per_mesh"),
        ({"profile_error_rms": -1e-6}, "profile_error_rms"),
        ({"fillet": "trochoid"}, "fillet"),
    ],
)
def test_invalid_inputs_name_the_field(kwargs, field):
    with pytest.raises(ValueError, match=field):
        mesh_stiffness(UNSW, UNSW, **{"samples_per_mesh": 16, **kwargs})


def test_invalid_geometry_names_the_field():
    stubby = spur(32, addendum_coeff=0.5, dedendum_coeff=0.75)
    with pytest.raises(ValueError, match="contact_ratio"):
        mesh_stiffness(stubby, stubby)
    with pytest.raises(ValueError, match="module"):
        mesh_stiffness(UNSW, spur(32, module=2e-3))
    with pytest.raises(ValueError, match="bore_diameter"):
        mesh_stiffness(UNSW, spur(32, bore=0.1))
    with pytest.raises(ValueError, match="roll"):
        tooth_compliance(UNSW, 0.03)


@pytest.mark.parametrize("n_teeth, valid", [(31, True), (32, False)])
def test_the_simulator_and_the_mesh_agree_on_the_faulty_teeth(n_teeth, valid):
    """check_scenario refused a fault on every tooth of a gear (n_teeth = z) that mesh_stiffness took;
    both apply gear_mesh.fault_problems now."""
    from datagen.machines.load import load_machine
    from datagen.sim.simulate import check_scenario, default_scenario

    machine = load_machine("unsw_spur_gearbox")
    scenario = default_scenario(machine, "gear_crack")
    fault = dataclasses.replace(scenario.faults[0], n_teeth=n_teeth)
    gear = machine.gears[fault.gear]
    outcomes = []
    for attempt in (lambda: check_scenario(machine, dataclasses.replace(scenario, faults=(fault,))),
                    lambda: mesh_stiffness(gear, gear, (fault,), samples_per_mesh=8, rng=np.random.default_rng(0))):
        try:
            attempt()
            outcomes.append(True)
        except ValueError as e:
            assert "n_teeth: 32 outside 1..31" in str(e)
            outcomes.append(False)
    assert outcomes == [valid, valid]


@pytest.mark.parametrize("changes, problem", [
    (dict(n_teeth=5), "gear.n_teeth: must be >= 6, got 5"),
    (dict(pressure_angle=math.radians(50)), "gear.pressure_angle: must be in (0, 45) deg"),
    (dict(bore_diameter=0.0), "gear.bore_diameter: must be > 0"),
    (dict(addendum_coeff=1.25), "gear.dedendum_coeff: must exceed addendum_coeff"),
])
def test_the_mesh_and_the_machine_loader_apply_the_same_gear_limits(changes, problem):
    """mesh_stiffness took 3 teeth and pressure angles up to 90 deg where presets needed 6 and 45 deg;
    presets took a zero bore and an addendum as deep as the dedendum, which the mesh refused."""
    from datagen.machines.load import MachineError, load_machine

    with pytest.raises(ValueError, match=re.escape(problem)):
        tooth_geometry(dataclasses.replace(UNSW, **changes))
    overrides = {f"gears.pinion.{k}": v for k, v in changes.items()}
    with pytest.raises(MachineError, match=re.escape(problem.replace("gear.", "gears.pinion.", 1))):
        load_machine("unsw_spur_gearbox", overrides)


@pytest.mark.parametrize("second_tooth, overlaps", [(3, True), (4, False), (0, True)])
def test_overlapping_tooth_faults_are_refused_before_the_simulation(second_tooth, overlaps):
    """Two faults on one tooth were refused only inside mesh_stiffness, at build time; check_scenario and
    the mesh apply gear_mesh.overlap_problems now, with the same reason. A crack on teeth 1-3 and a spall
    on tooth 3 or 4; a crack on teeth z-2 to 0 (it wraps) and a spall on tooth 0."""
    from datagen.machines.load import load_machine
    from datagen.sim.simulate import check_scenario, default_scenario

    machine = load_machine("unsw_spur_gearbox")
    scenario = default_scenario(machine, "gear_crack")
    gear_name = scenario.faults[0].gear
    z = machine.gears[gear_name].n_teeth
    first = dataclasses.replace(scenario.faults[0], tooth=1 if second_tooth else z - 2, n_teeth=3)
    second = GearFault("gear_spall", gear_name, tooth=second_tooth)
    gear = machine.gears[gear_name]
    reasons = []
    for attempt in (lambda: check_scenario(machine, dataclasses.replace(scenario, faults=(first, second))),
                    lambda: mesh_stiffness(gear, gear, (first, second), samples_per_mesh=8, rng=np.random.default_rng(0))):
        try:
            attempt()
            reasons.append(None)
        except ValueError as e:
            reasons.append(str(e).split(".tooth: ", 1)[1])
    assert reasons == ([f"tooth {second_tooth} already has a fault (faults[0])",
                        f"tooth {second_tooth} already has a fault (driver_faults[0])"] if overlaps else [None, None])

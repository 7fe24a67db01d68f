"""Bearing set-up physics against independent results (published examples, closed forms, geometry)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from datagen.machines.schema import Bearing, Material
from datagen.sim import bearing as brg
from datagen.sim.scenario import BearingFault

STEEL_210 = Material(210e9, 0.3, 7850.0)


def koyo_1205(**changes) -> Bearing:
    """UNSW rig bearing (notes §1): 2 x 12 balls, d = 7.12 mm, D = 38.5 mm, self-aligning."""
    values = dict(shaft="input", position=0.0, n_balls=12, ball_diameter=7.12e-3, pitch_diameter=38.5e-3,
                  n_rows=2, self_aligning=True)
    values.update(changes)
    return Bearing(**values)


def radial_force(bearing: Bearing, K: float, displacement: np.ndarray, cage_angle: float = 0.0) -> np.ndarray:
    """Independent Hertz sum: sum_j K cos^2.5(alpha) max(delta_j, 0)^1.5 (cos phi_j, sin phi_j)."""
    z = bearing.n_balls
    phi = np.concatenate([cage_angle + 2 * np.pi * (np.arange(z) + r * bearing.row_stagger) / z
                          for r in range(bearing.n_rows)])
    approach = displacement[0] * np.cos(phi) + displacement[1] * np.sin(phi) - bearing.radial_clearance
    delta = np.maximum(approach, 0.0)
    q = K * math.cos(bearing.contact_angle) ** 2.5 * delta**1.5
    return np.array([q @ np.cos(phi), q @ np.sin(phi)])


# ---------------------------------------------------------------- Hertz constant


@pytest.mark.parametrize(
    "n_balls, ball, inner_groove, outer_groove, deflection",
    [
        # minzhun/ISO16281, Test_BallBearing.py Example 1 (commit 1b0e9ded): Z = 7, Dw = 11.5 mm,
        # Dpw = 43.5 mm, ri = 0.52 Dw, re = 0.53 Dw, E = 210 GPa, nu = 0.3, zero clearance,
        # Fr = 1000 N towards a ball: radial displacement 15.1101 um.
        # (The same file at commit 4b51c587, Z = 6 with Dw = 11.1 mm, gave 16.9905 um: a deflection that
        # implies the Z = 7 ball's contact constant to four digits although its ball and grooves differ,
        # so it is not used.)
        (7, 11.5e-3, 0.52, 0.53, 15.1101e-6),
    ],
)
def test_hertz_constant_matches_iso16281_examples(n_balls, ball, inner_groove, outer_groove, deflection):
    bearing = Bearing(shaft="s", position=0.0, n_balls=n_balls, ball_diameter=ball, pitch_diameter=43.5e-3,
                      radial_clearance=0.0, inner_groove_conformity=inner_groove,
                      outer_groove_conformity=outer_groove, material=STEEL_210)
    # K implied by the published deflection: ball j at 2 pi j / Z, delta_j = u cos(phi_j).
    cosines = np.cos(2 * np.pi * np.arange(n_balls) / n_balls)
    k_published = 1000.0 / (deflection**1.5 * np.sum(np.maximum(cosines, 0) ** 2.5))
    k = brg.hertz_constant(bearing)
    statics = brg.bearing_statics(bearing, np.array([1000.0, 0.0]))
    print(f"Z={n_balls}: K = {k:.4e}, implied by the example {k_published:.4e} ({k / k_published - 1:+.2%}); "
          f"deflection {statics.displacement[0] * 1e6:.4f} um vs {deflection * 1e6:.4f} um")
    assert k == pytest.approx(k_published, rel=1e-4)  # the example quotes 6 digits
    assert statics.displacement[0] == pytest.approx(deflection, rel=1e-4)


def test_circular_contact_matches_sphere_formula():
    # Hertz, sphere on sphere: Q = (4/3) E* sqrt(R_eff) delta^1.5, E* = E / (2 (1 - nu^2)),
    # and sum_rho = 2 / R_eff (Johnson, Contact Mechanics, eq. 4.22-4.23).
    r_eff, reduced = 4e-3, 2.08e11 / (1 - 0.3**2)
    sphere = 4 / 3 * reduced / 2 * math.sqrt(r_eff)
    assert brg._contact_constant(2 / r_eff, 0.0, reduced) == pytest.approx(sphere, rel=1e-9)


def _brewe_hamrock_constant(rx: float, ry: float, reduced_modulus: float) -> float:
    """Contact constant from the Brewe-Hamrock (1977) closed-form approximations of the ellipticity
    ``kappa = 1.0339 (Ry/Rx)^0.636`` and of the elliptic integrals ``E = 1.0003 + 0.5968 Rx/Ry``,
    ``K = 1.5277 + 0.6023 ln(Ry/Rx)`` (a few per cent), not the exact solve of the code."""
    kappa = 1.0339 * (ry / rx) ** 0.636
    e, k = 1.0003 + 0.5968 * rx / ry, 1.5277 + 0.6023 * math.log(ry / rx)
    r = 1 / (1 / rx + 1 / ry)
    return math.pi * kappa * reduced_modulus * math.sqrt(2 * e * r / (9 * k**3))


@pytest.mark.parametrize("self_aligning", [True, False])
def test_hertz_constant_koyo_1205_against_closed_form_approximations(self_aligning):
    """Koyo 1205: the inner contact from the ball's and the groove's radii (rolling direction
    ``1/Rx = 2/d + 2/(D - d)``, across ``1/Ry = 2/d - 1/(f_i d)``); the spherical outer race of a
    self-aligning bearing is a sphere in a spherical cup, ``Q = (4/3) E* sqrt(R) delta^1.5`` with
    ``E* = E / (2 (1 - nu^2))`` and ``1/R = 2/d - 2/(D + d)`` (Johnson, eq. 4.22); a grooved one
    Brewe-Hamrock again. In series, ``K^(-2/3) = K_i^(-2/3) + K_o^(-2/3)``. Within 2 % (0.6 % and
    1.1 % measured) of a 72 % difference between the two."""
    b = koyo_1205(self_aligning=self_aligning)
    d, pitch = b.ball_diameter, b.pitch_diameter
    reduced = b.material.young / (1 - b.material.poisson**2)
    k_i = _brewe_hamrock_constant(1 / (2 / d + 2 / (pitch - d)), 1 / (2 / d - 1 / (b.inner_groove_conformity * d)), reduced)
    if self_aligning:
        k_o = 4 / 3 * reduced / 2 * math.sqrt(1 / (2 / d - 2 / (pitch + d)))
    else:
        k_o = _brewe_hamrock_constant(1 / (2 / d - 2 / (pitch + d)), 1 / (2 / d - 1 / (b.outer_groove_conformity * d)),
                                      reduced)
    expected = (k_i ** (-2 / 3) + k_o ** (-2 / 3)) ** -1.5
    assert brg.hertz_constant(b) == pytest.approx(expected, rel=0.02)
    assert brg.hertz_constant(koyo_1205(hertz_constant=1.5e10)) == 1.5e10


# ---------------------------------------------------------------- statics


def test_stribeck_zero_clearance_many_balls():
    bearing = koyo_1205(n_balls=360, n_rows=1, radial_clearance=0.0)
    force = np.array([300.0, -400.0])
    statics = brg.bearing_statics(bearing, force, cage_angle=0.3)
    # Harris: Q_max = F / (Z J_r(0.5)) = 4.37 F / Z for point contact and zero clearance
    assert statics.ball_loads.max() * 360 / 500.0 == pytest.approx(4.37, rel=0.02)
    assert statics.load_zone_half_angle == pytest.approx(math.pi / 2)
    assert statics.load_angle == pytest.approx(math.atan2(-400.0, 300.0))


@pytest.mark.parametrize(
    "changes, force",
    [
        (dict(radial_clearance=0.0), [0.0, -554.0]),
        (dict(radial_clearance=5e-6), [120.0, -554.0]),
        (dict(radial_clearance=20e-6, row_stagger=0.5), [1e4, 3e3]),
        (dict(radial_clearance=5e-6), [0.0, -1e-3]),
        (dict(radial_clearance=5e-6, contact_angle=0.2, self_aligning=False), [-800.0, 50.0]),
    ],
)
def test_force_balance_and_tangent_stiffness(changes, force):
    bearing = koyo_1205(**changes)
    k = brg.hertz_constant(bearing)
    force = np.array(force)
    statics = brg.bearing_statics(bearing, force, K=k, cage_angle=0.17)
    phi = brg.ball_angles(bearing, 0.17)
    radial_loads = statics.ball_loads * math.cos(bearing.contact_angle)
    balance = np.array([radial_loads @ np.cos(phi), radial_loads @ np.sin(phi)])
    np.testing.assert_allclose(balance, force, rtol=0, atol=1e-9 * np.linalg.norm(force))
    np.testing.assert_allclose(radial_force(bearing, k, statics.displacement, 0.17), force, rtol=0,
                               atol=1e-9 * np.linalg.norm(force))
    h = 1e-4 * (statics.ball_loads.max() / k) ** (2 / 3)  # small against the largest contact approach
    fd = np.column_stack([(radial_force(bearing, k, statics.displacement + h * e, 0.17)
                           - radial_force(bearing, k, statics.displacement - h * e, 0.17)) / (2 * h)
                          for e in np.eye(2)])
    np.testing.assert_allclose(statics.stiffness, fd, rtol=1e-5, atol=1e-6 * np.abs(fd).max())


def test_load_zone_shrinks_with_clearance():
    force = np.array([0.0, -554.0])
    zones, peaks = [], []
    for clearance in (0.0, 5e-6, 20e-6):
        bearing = koyo_1205(radial_clearance=clearance)
        statics = brg.bearing_statics(bearing, force)
        zones.append(statics.load_zone_half_angle)
        peaks.append(statics.ball_loads.max())
        # every loaded ball lies inside the load zone, every ball well inside it is loaded
        offset = np.angle(np.exp(1j * (brg.ball_angles(bearing) - statics.load_angle)))
        loaded = statics.ball_loads > 0
        assert np.all(np.abs(offset[loaded]) <= statics.load_zone_half_angle + 1e-9)
        assert np.all(loaded[np.abs(offset) < statics.load_zone_half_angle - 0.05])
    assert zones[0] == pytest.approx(math.pi / 2)
    assert zones[0] > zones[1] > zones[2]
    assert peaks[0] < peaks[1] < peaks[2]


def test_zero_force_returns_unloaded_solution():
    statics = brg.bearing_statics(koyo_1205(), np.zeros(2))
    assert not statics.displacement.any() and not statics.ball_loads.any() and not statics.stiffness.any()
    assert statics.ball_loads.shape == (24,)


# ---------------------------------------------------------------- kinematics


def test_characteristic_frequencies_unsw_rig():
    bearing = koyo_1205()
    fs = 10.0  # notes §1: BPFO 48.90, BPFI 71.10, BSF 26.11 Hz, FTF 4.075 Hz
    assert 12 * brg.cage_ratio(bearing) * fs == pytest.approx(48.90, abs=0.006)
    assert 12 * (1 - brg.cage_ratio(bearing)) * fs == pytest.approx(71.10, abs=0.006)
    assert brg.spin_ratio(bearing) * fs == pytest.approx(26.11, abs=0.006)
    assert brg.cage_ratio(bearing) * fs == pytest.approx(4.075, abs=6e-4)


def test_characteristic_frequencies_mfpt_bearing():
    inch = 0.0254  # MFPT data set: 8 rollers, 0.235 in, pitch 1.245 in, alpha 0, 25 Hz shaft
    bearing = Bearing(shaft="s", position=0.0, n_balls=8, ball_diameter=0.235 * inch,
                      pitch_diameter=1.245 * inch)
    assert 8 * brg.cage_ratio(bearing) * 25 == pytest.approx(81.12, abs=0.006)
    assert 8 * (1 - brg.cage_ratio(bearing)) * 25 == pytest.approx(118.88, abs=0.006)


def test_race_radii():
    bearing = koyo_1205(contact_angle=0.3)
    assert brg.outer_race_radius(bearing) + brg.inner_race_radius(bearing) == pytest.approx(38.5e-3)
    width = brg.outer_race_radius(bearing) - brg.inner_race_radius(bearing)
    assert width == pytest.approx(7.12e-3 * math.cos(0.3))


# ---------------------------------------------------------------- defects


@pytest.mark.parametrize("race_radius, convex, sign", [(23.5e-3, False, -1), (15.5e-3, True, 1)])
def test_max_ball_drop_over_curved_races(race_radius, convex, sign):
    """Small gaps: (L^2 / 8) (1/R -+ 1/r), less on a concave outer race, more on a convex inner one;
    a gap the ball fits in lets it drop its radius."""
    R, L = 3.97e-3, 0.2e-3
    expected = L**2 / 8 * (1 / R + sign / race_radius)
    assert brg.max_ball_drop(2 * R, L, race_radius, convex) == pytest.approx(expected, rel=1e-3)
    assert (brg.max_ball_drop(2 * R, L, race_radius, convex) - brg.max_ball_drop(2 * R, L)) * sign > 0
    assert brg.max_ball_drop(2 * R, 9e-3, race_radius, convex) == R


def test_max_ball_drop_notes_values():
    assert brg.max_ball_drop(7.12e-3, 1e-3) == pytest.approx(35e-6, abs=0.5e-6)
    assert brg.max_ball_drop(7.12e-3, 2e-3) == pytest.approx(143e-6, abs=0.5e-6)
    assert brg.max_ball_drop(7.12e-3, 8e-3) == pytest.approx(3.56e-3)


@pytest.mark.parametrize(
    "kind, size, depth, radius",
    [
        ("bearing_outer_race", 1e-3, 100e-6, brg.outer_race_radius(koyo_1205())),
        ("bearing_inner_race", 2e-3, 100e-6, brg.inner_race_radius(koyo_1205())),
        ("bearing_inner_race", 2e-3, 20e-6, brg.inner_race_radius(koyo_1205())),
        ("bearing_ball", 1e-3, 100e-6, 3.56e-3),
    ],
)
def test_localized_profile_depth_and_edges(kind, size, depth, radius):
    fault = BearingFault(type=kind, bearing="b", size=size, depth=depth, entry=0.5, exit=0.05)
    profile = brg.defect_profile(fault, koyo_1205(), np.random.default_rng(0))
    race = math.inf if kind == "bearing_ball" else radius  # the ball path over the curved race
    c = min(depth, brg.max_ball_drop(7.12e-3, size, race, convex=kind == "bearing_inner_race"))
    n = profile.depth.size
    step = profile.extent / (n - 1)
    assert profile.extent == pytest.approx(size / radius)
    assert profile.depth.max() == pytest.approx(c)
    assert profile.depth[0] == 0 and profile.depth[-1] == 0
    diffs = np.diff(profile.depth)
    # entry: half-cosine over entry * size, slope at most pi C / (2 s_e)
    assert diffs.max() <= math.pi * c / (2 * 0.5 * (n - 1)) * 1.001
    # exit: from the last full-depth point to the edge within exit * size (+ one grid step)
    last_full = np.flatnonzero(profile.depth >= c * (1 - 1e-12)).max()
    assert (n - 1 - last_full) * step <= 0.05 * profile.extent + step
    assert -diffs.min() > 8 * diffs.max()


def test_rectangular_localized_profile():
    fault = BearingFault(type="bearing_outer_race", bearing="b", size=1e-3, depth=20e-6, entry=0.0, exit=0.0)
    profile = brg.defect_profile(fault, koyo_1205(), np.random.default_rng(0), n_points=64)
    assert profile.depth[0] == 0 and profile.depth[-1] == 0
    assert np.all(profile.depth[1:-1] == 20e-6)


def test_contact_share_is_the_integrated_hertz_pressure():
    """The share of a Hertz contact's load over a strip across, against the pressure
    ``sqrt(1 - x^2/a^2 - y^2/b^2)`` integrated numerically over the ellipse."""
    a, b = 0.5e-3, 0.06e-3
    x, y = np.meshgrid(np.linspace(-a, a, 801), np.linspace(-b, b, 201))
    p = np.sqrt(np.clip(1 - (x / a) ** 2 - (y / b) ** 2, 0, None))
    for offset, width in [(0.0, 0.2e-3), (0.3e-3, 0.4e-3), (-0.45e-3, 0.2e-3), (0.0, 2e-3), (0.7e-3, 0.2e-3)]:
        inside = np.abs(x - offset) <= width / 2
        assert brg.contact_share(offset, width, a) == pytest.approx(p[inside].sum() / p.sum(), abs=5e-3)


def test_contact_ellipse_against_hertz_semi_axes():
    """a^2 / delta and b^2 / delta of each contact against [Hamrock]'s semi-axes at a load Q, the
    approach shared between the two contacts by their compliances."""
    from scipy.special import ellipe, ellipk
    bearing = koyo_1205(self_aligning=False, inner_groove_conformity=0.52, outer_groove_conformity=0.52)
    e_red = bearing.material.young / (1 - bearing.material.poisson**2)
    d, gamma, q = bearing.ball_diameter, bearing.ball_diameter / bearing.pitch_diameter, 100.0
    approach, axes = 0.0, []
    for f, along in ((0.52, -2 * gamma / (1 + gamma)), (0.52, 2 * gamma / (1 - gamma))):  # outer, inner
        sum_rho = (4 - 1 / f + along) / d
        diff = abs(1 / f + along) / (4 - 1 / f + along)
        m = brg._ellipticity_parameter(diff)
        kappa = 1 / math.sqrt(1 - m)
        R = 1 / sum_rho
        a = (6 * kappa**2 * ellipe(m) * q * R / (math.pi * e_red)) ** (1 / 3)
        approach += ellipk(m) * (9 / (2 * ellipe(m) * R) * (q / (math.pi * kappa * e_red)) ** 2) ** (1 / 3)
        axes.append((a, a / kappa))
    got = brg.contact_ellipse(bearing)
    np.testing.assert_allclose(np.sqrt(got * approach), np.array(axes), rtol=1e-9)
    assert approach == pytest.approx((q / brg.hertz_constant(bearing)) ** (2 / 3), rel=1e-9)


def extended_fault(**changes) -> BearingFault:
    values = dict(type="bearing_inner_race", bearing="b", extent="extended", arc=math.pi / 4, depth=20e-6,
                  roughness=3e-6, entry=0.1, exit=0.05)
    values.update(changes)
    return BearingFault(**values)


def test_extended_profile_statistics_and_reproducibility():
    bearing = koyo_1205()
    profile = brg.defect_profile(extended_fault(), bearing, np.random.default_rng(7))
    again = brg.defect_profile(extended_fault(), bearing, np.random.default_rng(7))
    other = brg.defect_profile(extended_fault(), bearing, np.random.default_rng(8))
    np.testing.assert_array_equal(profile.depth, again.depth)
    assert not np.array_equal(profile.depth, other.depth)
    assert profile.extent == pytest.approx(math.pi / 4)
    n = profile.depth.size
    bottom = profile.depth[int(0.11 * n):int(0.94 * n)]
    print(f"extended bottom: mean {bottom.mean() * 1e6:.2f} um, rms {bottom.std() * 1e6:.2f} um")
    assert bottom.mean() == pytest.approx(20e-6, rel=0.1)
    assert bottom.std() == pytest.approx(3e-6, rel=0.2)
    assert profile.depth[0] == 0 and profile.depth[-1] == 0 and profile.depth.min() >= 0


def test_extended_profile_correlation_length():
    # long arc, no ramps, no clipping: the autocorrelation at lag l is exp(-1)
    fault = extended_fault(type="bearing_outer_race", arc=6.0, depth=50e-6, entry=0.0, exit=0.0)
    profile = brg.defect_profile(fault, koyo_1205(), np.random.default_rng(3), n_points=20001,
                                 correlation_length=0.4e-3)
    spacing = profile.extent * brg.outer_race_radius(koyo_1205()) / 20000
    x = profile.depth[100:-100] - profile.depth[100:-100].mean()
    lag = round(0.4e-3 / spacing)
    rho = (x[:-lag] @ x[lag:]) / (x @ x)
    assert rho == pytest.approx(math.exp(-1), abs=0.1)


def test_ball_envelope_of_a_rectangular_pit():
    # the ball centre sinks max_ball_drop(d, w) into a deep pit of width w, the full depth into a wide one
    spacing, radius = 1e-6, 3.56e-3
    for width, depth, expected in [(1e-3, 1e-3, brg.max_ball_drop(7.12e-3, 1e-3)), (9e-3, 20e-6, 20e-6)]:
        surface = np.zeros(20001)
        half = round(width / 2 / spacing)  # undamaged points at 10000 +- half: a gap of exactly `width`
        surface[10000 - half + 1:10000 + half] = depth
        drop = brg._ball_envelope(surface, spacing, radius)
        assert drop.max() == pytest.approx(expected, rel=1e-3)
        assert np.all(drop <= surface)


def test_extended_profile_caps_narrow_pits():
    # rough pits about as narrow as the ball's reach: the ball rides over them, rms seen < roughness
    bearing = koyo_1205()
    fault = extended_fault(roughness=10e-6, depth=40e-6, entry=0.0, exit=0.0)
    profile = brg.defect_profile(fault, bearing, np.random.default_rng(1), correlation_length=0.1e-3)
    inner = profile.depth[50:-50]
    print(f"narrow pits: rms seen by the ball {inner.std() * 1e6:.2f} um of 10 um")
    assert inner.std() < 0.9 * 10e-6


@pytest.mark.parametrize(
    "changes, field",
    [
        (dict(size=0.0), "size"),
        (dict(size=40e-3), "size"),
        (dict(depth=-1e-6), "depth"),
        (dict(row=2), "row"),
        (dict(ball=12), "ball"),
        (dict(entry=0.8, exit=0.3), "entry"),
        (dict(type="bearing_ball", size=12e-3), "size"),
        (dict(type="bearing_ball", extent="extended", arc=1.0), "extent"),
        (dict(extent="extended", arc=0.0), "arc"),
        (dict(extent="extended", arc=2 * math.pi), "arc"),
        (dict(extent="extended", arc=6.0), "arc"),  # longer than the 512-point table resolves
        (dict(type="gear_crack"), "type"),
    ],
)
def test_validation_names_the_field(changes, field):
    fault = BearingFault(**{**dict(type="bearing_outer_race", bearing="b"), **changes})
    with pytest.raises(ValueError, match=f"^{field}: "):
        brg.defect_profile(fault, koyo_1205(), np.random.default_rng(0))


# ---------------------------------------------------------------- slip


def test_race_surface_waviness_orders_and_roughness_spectrum():
    """Waviness only at orders 2..q_max with amplitudes 1/q; roughness Gaussian-correlated over the
    correlation length; both scaled to their rms, zero mean, periodic."""
    rng = np.random.default_rng(5)
    n, C = 8192, 0.1
    w = brg.race_surface(rng, n, C, 0.1e-6, 12, 0.0, 0.3e-3)
    amp = np.abs(np.fft.rfft(w))
    assert np.flatnonzero(amp > 1e-6 * amp.max()).tolist() == list(range(2, 13))
    assert amp[2] / amp[6] == pytest.approx(3.0, rel=1e-9)
    assert w.std() == pytest.approx(0.1e-6) and abs(w.mean()) < 1e-20
    r = brg.race_surface(rng, n, C, 0.0, 12, 0.05e-6, 0.3e-3)
    lag = int(round(0.3e-3 / (C / n)))  # one correlation length: autocorrelation e^-1
    rr = np.fft.irfft(np.abs(np.fft.rfft(r)) ** 2, n)
    assert rr[lag] / rr[0] == pytest.approx(np.exp(-1), abs=0.1)
    assert r.std() == pytest.approx(0.05e-6)
    with pytest.raises(ValueError, match="n:"):
        brg.race_surface(rng, 20, C, 0.1e-6, 12, 0.0, 0.3e-3)


@pytest.mark.parametrize("field, value, given", [("radial_clearance", -10e-6, "-10 um"), ("ball_diameter", 40e-3, "40 mm"),
                                                 ("n_balls", 2, 2)])
def test_the_physics_refuses_a_bearing_for_the_reason_the_loader_does(field, value, given):
    """One set of bearing rules (machines/rules.py) for the machine loader and the physics' own checks."""
    import dataclasses

    from datagen.machines.load import MachineError, load_machine

    with pytest.raises(MachineError) as refused:
        load_machine("bearing_rig", {f"bearings.de.{field}": given})
    reason = str(refused.value).rsplit(f"bearings.de.{field}: ", 1)[1]
    bearing = dataclasses.replace(load_machine("bearing_rig").bearings["de"], **{field: value})
    with pytest.raises(ValueError) as physics:
        brg.hertz_constant(bearing)
    assert str(physics.value) == f"bearing.{field}: {reason}"

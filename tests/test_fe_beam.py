"""Timoshenko shaft lines (datagen.fe.beam) against Euler-Bernoulli and Timoshenko closed forms."""
import numpy as np
import pytest
from scipy.linalg import eigh
from scipy.optimize import brentq

from datagen.fe.beam import (
    Disk,
    Segment,
    circular_section,
    node_at,
    shaft_line,
    solid_disk,
)
from datagen.fe.model import rigid_body_modes
from datagen.machines.schema import Material

STEEL = Material(2.1e11, 0.3, 7850.0)
D = 0.05


def frequencies(model, fixed=()):
    """Natural frequencies (Hz) with the DOFs ``fixed`` clamped."""
    keep = np.setdiff1d(np.arange(model.n_dofs), fixed)
    K, M = model.K.toarray()[np.ix_(keep, keep)], model.M.toarray()[np.ix_(keep, keep)]
    return np.sqrt(np.abs(eigh(K, M, eigvals_only=True))) / (2 * np.pi)


def timoshenko_frequencies(length, ends, n, d=D, material=STEEL):
    """First ``n`` bending frequencies (Hz) of a uniform Timoshenko beam from the characteristic
    determinant of its exact solution (Huang 1961): below the cut-off ``sqrt(kappa G A / rho I)``
    the deflection is a combination of ``cosh, sinh (alpha z)`` and ``cos, sin (beta z)`` with
    ``alpha^2, -beta^2`` the roots of

        E I kappa G A s^4 + w^2 (kappa G A rho I + rho A E I) s^2 + rho A w^2 (rho I w^2 - kappa G A) = 0,

    and the section rotation ``psi = (s + rho A w^2 / (kappa G A s)) w`` per exponent ``s``.
    ``ends`` are ``"clamped"`` (w = psi = 0) or ``"free"`` (E I psi' = kappa G A (w' - psi) = 0)."""
    sec = circular_section(d, 0.0, material.poisson)
    E, rho = material.young, material.density
    A, I, kGA = sec.area, sec.inertia, sec.shear_coefficient * material.shear_modulus * sec.area

    def det(w):
        a2, a1, a0 = E * I * kGA, w**2 * (kGA * rho * I + rho * A * E * I), rho * A * w**2 * (rho * I * w**2 - kGA)
        disc = np.sqrt(a1**2 - 4 * a2 * a0)
        al, be = np.sqrt((-a1 + disc) / (2 * a2)), np.sqrt((a1 + disc) / (2 * a2))
        ca, db = al + rho * A * w**2 / (kGA * al), be - rho * A * w**2 / (kGA * be)

        def state(z):  # rows w, psi, psi', w' - psi; columns cosh, sinh, cos, sin
            ch, sh, c, s = np.cosh(al * z), np.sinh(al * z), np.cos(be * z), np.sin(be * z)
            w_ = [ch, sh, c, s]
            psi = [ca * sh, ca * ch, -db * s, db * c]
            dpsi = [ca * al * ch, ca * al * sh, -db * be * c, -db * be * s]
            dw = [al * sh, al * ch, -be * s, be * c]
            return np.array([w_, psi, dpsi, np.subtract(dw, psi)])

        rows = [state(z)[:2] if end == "clamped" else state(z)[2:] for z, end in zip((0.0, length), ends)]
        mat = np.vstack(rows)
        return np.linalg.det(mat / np.abs(mat).max(axis=1, keepdims=True))

    w = np.linspace(1.0, 0.999 * np.sqrt(kGA / (rho * I)), 20000)
    d_w = np.array([det(x) for x in w])
    roots = [brentq(det, w[k], w[k + 1]) for k in np.flatnonzero(np.sign(d_w[:-1]) != np.sign(d_w[1:]))]
    return np.array(roots[:n]) / (2 * np.pi)


def euler_bernoulli(beta_l, length, d=D, material=STEEL):
    sec = circular_section(d, 0.0, material.poisson)
    return np.asarray(beta_l) ** 2 / (2 * np.pi * length**2) * np.sqrt(material.young * sec.inertia
                                                                          / (material.density * sec.area))


def test_shear_coefficient_cowper():
    nu = 0.3
    assert circular_section(D, 0.0, nu).shear_coefficient == pytest.approx(6 * (1 + nu) / (7 + 6 * nu))
    thin = circular_section(D, D * (1 - 1e-6), nu).shear_coefficient
    assert thin == pytest.approx(2 * (1 + nu) / (4 + 3 * nu), rel=1e-5)


def xz_bending_only(model):
    """DOFs to clamp to keep only bending in the x-z plane (u_x, r_y)."""
    return np.flatnonzero(np.isin(model.dofs.comp, [1, 2, 3, 5]))


@pytest.mark.parametrize("length", [2.5, 0.25])  # slender (L/d = 50) and thick (L/d = 5)
def test_cantilever_bending_matches_timoshenko(length):
    model = shaft_line([Segment(length, D, STEEL)], max_element_length=length / 40)
    f = frequencies(model, fixed=np.union1d(np.arange(6), xz_bending_only(model)))
    exact = timoshenko_frequencies(length, ("clamped", "free"), 3)
    eb = euler_bernoulli([1.8751040687, 4.6940911330, 7.8547574382], length)
    np.testing.assert_allclose(f[:3], exact, rtol=4e-4)  # docs/cms.md: within 0.04 % (4.0e-4 at the thick beam's 3rd mode)
    if length / D > 20:
        np.testing.assert_allclose(f[:3], eb, rtol=1e-2)
    else:  # shear and rotary inertia matter: Euler-Bernoulli is too stiff, the more so the higher the mode
        assert f[0] < 0.99 * eb[0] and np.all(f[1:3] < 0.9 * eb[1:3])


def test_free_free_modes():
    L = 2.5  # slender: L/d = 50
    model = shaft_line([Segment(L, D, STEEL)], max_element_length=L / 50)
    f = frequencies(model)
    assert np.all(f[:6] < 1e-2) and f[6] > 10  # six rigid-body modes
    exact = timoshenko_frequencies(L, ("free", "free"), 2)
    eb = euler_bernoulli([4.7300407449, 7.8532046241], L)
    for target in list(exact) + list(eb):
        near = f[np.argmin(np.abs(f - target))]
        assert near == pytest.approx(target, rel=1e-2 if target in eb else 1e-3)
    c_t, c_a = np.sqrt(STEEL.shear_modulus / STEEL.density), np.sqrt(STEEL.young / STEEL.density)
    for target in (c_t / (2 * L), c_t / L, c_a / (2 * L), c_a / L):  # torsion, axial
        assert np.min(np.abs(f / target - 1)) < 1e-3


def test_cantilever_torsion_axial_and_tip_disk():
    L = 0.5
    model = shaft_line([Segment(L, D, STEEL)], max_element_length=L / 40)
    f = frequencies(model, fixed=np.arange(6))
    c_t, c_a = np.sqrt(STEEL.shear_modulus / STEEL.density), np.sqrt(STEEL.young / STEEL.density)
    for target in (c_t / (4 * L), 3 * c_t / (4 * L), c_a / (4 * L)):
        assert np.min(np.abs(f / target - 1)) < 1e-3
    # a disk of polar inertia J_d at the free end: beta tan(beta) = J_shaft / J_d, f = beta c_t / (2 pi L)
    j_d = 0.01
    disk = Disk("flywheel", L, 0.0, j_d, 0.0)
    tip = shaft_line([Segment(L, D, STEEL)], disks=[disk], max_element_length=L / 40)
    j_shaft = STEEL.density * circular_section(D, 0.0, 0.3).polar * L
    beta = brentq(lambda b: b * np.tan(b) - j_shaft / j_d, 1e-6, np.pi / 2 - 1e-9)
    f_tip = frequencies(tip, fixed=np.arange(6))
    assert np.min(np.abs(f_tip / (beta * c_t / (2 * np.pi * L)) - 1)) < 1e-3


def test_simply_supported_timoshenko_exact():
    """Pinned-pinned: w = W sin(k z), psi = P cos(k z) solve the Timoshenko equations exactly,

        (kGA k^2 - rho A w^2)(E I k^2 + kGA - rho I w^2) = (kGA k)^2,   k = n pi / L."""
    L = 0.3
    model = shaft_line([Segment(L, D, STEEL)], max_element_length=L / 40)
    last = 6 * (model.n_dofs // 6 - 1)
    f = frequencies(model, fixed=[0, 1, 2, 5, last, last + 1])
    sec = circular_section(D, 0.0, 0.3)
    E, rho, A, I = STEEL.young, STEEL.density, sec.area, sec.inertia
    kGA = sec.shear_coefficient * STEEL.shear_modulus * sec.area
    for n in (1, 2, 3):
        k = n * np.pi / L
        # quadratic in w^2: rho A rho I w^4 - (rho A (E I k^2 + kGA) + rho I kGA k^2) w^2 + kGA E I k^4 = 0
        a, b, c = rho * A * rho * I, -(rho * A * (E * I * k**2 + kGA) + rho * I * kGA * k**2), kGA * E * I * k**4
        w2 = (-b - np.sqrt(b * b - 4 * a * c)) / (2 * a)
        assert np.min(np.abs(f / (np.sqrt(w2) / (2 * np.pi)) - 1)) < 1e-3


def test_rigid_body_mass_properties_with_disks_and_segments():
    hollow = Material(7.0e10, 0.33, 2700.0)
    segs = [Segment(0.1, 0.04, STEEL), Segment(0.2, 0.03, hollow, bore=0.01), Segment(0.05, 0.025, STEEL)]
    gear = solid_disk("pinion", 0.15, STEEL.density, 0.096, 0.025, 0.02)
    fly = Disk("flywheel", 0.35, 10.0, 0.2, 0.11)
    model = shaft_line(segs, disks=[gear, fly], stations={"input_de": 0.02, "input_nde": 0.3},
                       max_element_length=0.01, origin=(0.1, 0.2, 0.0))
    assert model.dofs.points[model.dofs.names["input_nde"], 2] == pytest.approx(0.3)
    assert model.dofs.names["pinion"] == node_at(model, 0.149)
    R = rigid_body_modes(model.dofs, centre=(0.1, 0.2, 0.0))
    Mr = R.T @ model.M @ R
    rho_a = [(s.material.density * np.pi * (s.diameter**2 - s.bore**2) / 4, s) for s in segs]
    z0 = np.cumsum([0.0] + [s.length for s in segs])
    mass = sum(m * s.length for m, s in rho_a) + gear.mass + fly.mass
    polar = sum(s.material.density * circular_section(s.diameter, s.bore, 0.3).polar * s.length
                for s in segs) + gear.polar_inertia + fly.polar_inertia
    # about a diameter at z = 0: shaft (rho I L + rho A int z^2 dz), disks I_d + m z^2
    diam = sum(s.material.density * circular_section(s.diameter, s.bore, 0.3).inertia * s.length
               + m * (b**3 - a**3) / 3 for (m, s), a, b in zip(rho_a, z0[:-1], z0[1:]))
    diam += gear.diametral_inertia + gear.mass * 0.15**2 + fly.diametral_inertia + fly.mass * 0.35**2
    np.testing.assert_allclose(np.diag(Mr), [mass] * 3 + [diam, diam, polar], rtol=1e-10)
    assert np.linalg.norm(model.K @ R) < 1e-6 * abs(model.K).max()  # rigid motions are strain-free


def test_station_off_the_shaft_raises():
    with pytest.raises(ValueError, match="off the shaft"):
        shaft_line([Segment(0.1, D, STEEL)], stations={"bearing": 0.2})

"""docs/cms.md's claim "modal damping, exact per mode": the damped system's own eigenvalues, from the
state-space matrix (an independent route: no modal decomposition), carry the requested ratios."""
from types import SimpleNamespace

import numpy as np
from scipy.linalg import eig, eigh

from datagen.sim.cms import casing_ratios, modal_damping


def _damped_modes(M, K, C):
    """Natural frequency |lambda| and damping ratio -Re(lambda)/|lambda| of each underdamped pair of
    ``M x'' + C x' + K x = 0``, ascending."""
    n = len(M)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(M, K), -np.linalg.solve(M, C)]])
    lam = eig(A, right=False)
    lam = lam[lam.imag > 0]
    order = np.argsort(np.abs(lam))
    return np.abs(lam[order]), -lam[order].real / np.abs(lam[order])


def test_modal_damping_gives_each_mode_exactly_its_ratio():
    rng = np.random.default_rng(3)
    a, b = rng.normal(size=(2, 7, 7))
    M = a @ a.T + 7 * np.eye(7)  # full (consistent-mass-like) and stiffness matrices, modes coupled in both
    K = 1e6 * (b @ b.T + 0.5 * np.eye(7))
    ratios = lambda r: 0.005 + 0.03 * r  # noqa: E731, a different ratio per mode
    omega, zeta = _damped_modes(M, K, modal_damping(M, K, ratios))
    assert np.allclose(omega, np.sqrt(eigh(K, M, eigvals_only=True)), rtol=1e-9)
    assert np.allclose(zeta, ratios(np.arange(7)), rtol=1e-9)
    # negative control: Rayleigh damping matched at the first and last mode misses the ones between
    w = omega[[0, -1]]
    z = ratios(np.array([0, 6]))
    alpha, beta = np.linalg.solve([[1 / (2 * w[0]), w[0] / 2], [1 / (2 * w[1]), w[1] / 2]], z)
    assert not np.allclose(_damped_modes(M, K, alpha * M + beta * K)[1], ratios(np.arange(7)), rtol=0.05)


def test_the_casing_s_rigid_body_modes_on_its_pads_take_the_pads_ratio():
    casing = SimpleNamespace(damping_ratio=0.02, pads=SimpleNamespace(damping_ratio=0.1))
    assert list(casing_ratios(casing)(np.arange(8))) == [0.1] * 6 + [0.02] * 2

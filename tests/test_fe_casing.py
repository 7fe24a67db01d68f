"""The solid gearbox housing (datagen.fe.casing): geometry, rigid links, pads, reduction, cache."""
import dataclasses
import threading

import numpy as np
import pytest
from scipy.linalg import eigh
from scipy.sparse.linalg import eigsh

from datagen.fe import cache
from datagen.fe.casing import (
    CasingGeometry,
    casing_model,
    casing_superelement,
    hub_boundary,
)
from datagen.fe.model import rigid_body_modes
from datagen.fe.reduction import craig_bampton, mac

COARSE = 0.04  # m: the grid lines of the walls, bores and bosses make ~2e4 DOF even so
FREE = CasingGeometry(pads=None)


@pytest.fixture(scope="module")
def free_model():
    return casing_model(FREE, COARSE, order=1)


@pytest.fixture(scope="module")
def padded_model():
    return casing_model(CasingGeometry(), COARSE)


def lowest(model, k, shift=-(2 * np.pi * 1.0) ** 2):
    w, V = eigsh(model.K.tocsc(), k=k, M=model.M.tocsc(), sigma=shift)
    return np.sqrt(np.abs(w)) / (2 * np.pi), V


def solid_volume(g: CasingGeometry) -> float:
    t, W, H, D = g.wall, g.width, g.height, g.depth
    plate = (W + 2 * g.flange) * (D + 2 * g.flange) * g.base
    walls = W * (H - g.base) * D - (W - 2 * t) * (D - 2 * t) * (H - g.base - t)
    bores = sum(2 * np.pi * b.radius**2 * t for b in g.bores)
    bosses = sum(2 * np.pi * (b.boss_radius**2 - b.radius**2) * g.boss_length for b in g.bores)
    return plate + walls - bores + bosses


def test_free_free_casing_has_six_rigid_body_modes(free_model):
    f, _ = lowest(free_model, 8)
    assert np.all(f[:6] < 1e-3 * f[6]) and f[6] > 300.0
    R = rigid_body_modes(free_model.dofs)  # the hub centres' rotations follow the body's
    assert np.abs(free_model.K @ R).max() < 1e-8 * np.abs(free_model.K).max()


def test_mass_and_hub_centres(free_model):
    g = FREE
    R = rigid_body_modes(free_model.dofs)
    mass = (R.T @ free_model.M @ R)[0, 0]
    assert mass == pytest.approx(g.material.density * solid_volume(g), rel=1e-2)
    boundary = hub_boundary(g)
    assert len(boundary) == 4 and sum(len(c) for c in boundary.values()) == 24
    hub = free_model.dofs.names["output_nde.pedestal"]
    np.testing.assert_allclose(free_model.dofs.points[hub], [0.198, 0.14, g.depth + (g.boss_length - g.wall) / 2])
    assert free_model.dofs.labels(free_model.dofs.find("input_de.pedestal", "xy")) == (
        "input_de.pedestal.x", "input_de.pedestal.y")


def test_ribs_add_their_volume():
    ribbed = dataclasses.replace(FREE, rib_thickness=0.01)
    models = [casing_model(g, COARSE, order=1) for g in (FREE, ribbed)]
    masses = [(rigid_body_modes(m.dofs).T @ m.M @ rigid_body_modes(m.dofs))[0, 0] for m in models]
    # one rib under each of the four bosses, from the base plate up to the boss
    rib = sum(2 * ribbed.rib_thickness * ribbed.boss_length * (b.y - b.boss_radius - ribbed.base) for b in ribbed.bores)
    assert masses[1] - masses[0] == pytest.approx(FREE.material.density * rib, rel=0.15)


def test_pads_give_low_rigid_body_frequencies(padded_model):
    """The casing is rigid on its soft pads: its six lowest modes are the rigid-body ones (the
    stiffness and mass projected on the rigid motions), inside the 17.5-52 Hz of docs/cms.md; one is
    the vertical bounce on the four pads, ``sqrt(4 k_v / m) / 2 pi`` (38.1 Hz, within 0.06 %), and the
    horizontal sway ``sqrt(4 k_s / m) / 2 pi`` (20.9 Hz) lies between the two sway-rocking modes it
    couples into; the first flexible mode is more than ten times higher."""
    f, _ = lowest(padded_model, 8)
    R = rigid_body_modes(padded_model.dofs)
    rigid = np.sqrt(eigh(R.T @ padded_model.K @ R, R.T @ padded_model.M @ R, eigvals_only=True)) / (2 * np.pi)
    np.testing.assert_allclose(f[:6], rigid, rtol=2e-2)
    assert 17.5 <= f[0] and f[5] <= 52.0 and f[6] > 10 * f[5]
    mass, pads = (R.T @ padded_model.M @ R)[0, 0], CasingGeometry().pads
    bounce = np.sqrt(4 * pads.vertical / mass) / (2 * np.pi)
    assert np.min(np.abs(f[:6] / bounce - 1)) < 5e-3
    sway = np.sqrt(4 * pads.shear / mass) / (2 * np.pi)
    assert f[0] < sway < f[5]


def test_casing_superelement_matches_the_full_model():
    """The reduction method of the default casing (docs/cms.md) on a coarse one, hubs free, on the
    pads: with the fixed-interface modes below f_cut, the reduced model's elastic frequencies below
    f_cut / 3 are upper bounds within 0.6 % of the full model's (0.46 % measured), MAC > 0.99
    (0.997). A wrong reduction fails: the same with only the modes below ~f_cut / 1.5 is 1.2 % off
    (trilinear elements, to be quick)."""
    g = CasingGeometry()
    padded_model = casing_model(g, COARSE, order=1)
    idx = np.concatenate([padded_model.dofs.find(n, c) for n, c in hub_boundary(g).items()])
    f_cut = 15e3
    red = craig_bampton(padded_model.M, padded_model.K, idx, f_cut=f_cut)
    f_full, V = lowest(padded_model, 30)
    band = slice(6, int(np.searchsorted(f_full, f_cut / 3)))  # the elastic modes below f_cut / 3
    assert band.stop - band.start >= 18 and band.stop < len(f_full)
    nb, nk = len(idx), len(red.frequencies)

    def reduced(k):
        """Frequencies and modes with the lowest k fixed-interface modes only (the leading block)."""
        w, Q = eigh(red.K_r[:nb + k, :nb + k], red.M_r[:nb + k, :nb + k])
        return np.sqrt(np.abs(w))[band] / (2 * np.pi), Q[:, band]

    f_red, Q = reduced(nk)
    assert np.all(f_red >= f_full[band] * (1 - 1e-9))  # upper bounds
    assert np.max(f_red / f_full[band] - 1) < 6e-3
    assert np.diag(mac(V[:, band], red.T @ Q)).min() > 0.99
    f_few = reduced(nk // 2)[0]  # too few modes: the band is then half the highest one
    assert red.frequencies[nk // 2 - 1] < f_cut / 1.5 and np.max(f_few / f_full[band] - 1) > 1e-2


def test_superelement_is_cached_once_for_concurrent_workers(tmp_path, casing_builds):
    builds = casing_builds
    g = CasingGeometry()
    out = [None] * 3

    def worker(k):
        out[k] = casing_superelement(g, COARSE, order=1, n_modes=10, directory=tmp_path)

    threads = [threading.Thread(target=worker, args=(k,)) for k in range(3)]
    for th in threads:
        th.start()
    for th in threads:
        th.join()
    assert len(builds) == 1 and len(list(tmp_path.glob("*.npz"))) == 1
    assert not list(tmp_path.glob("*.tmp"))
    for se in out[1:]:
        np.testing.assert_array_equal(se.M, out[0].M)
        assert se.dofs == out[0].dofs
    se = out[0]
    assert se.n_boundary == 24 and len(se.dofs) == 34 and se.dofs[-1] == "casing.mode10"
    assert se.recovery(se.full.nearest([0.15, 0.25, 0.1]), "y").shape == (1, 34)  # a sensor on the top
    other = casing_superelement(dataclasses.replace(g, wall=0.012), COARSE, order=1, n_modes=10, directory=tmp_path)
    assert len(builds) == 2 and len(list(tmp_path.glob("*.npz"))) == 2 and other.M.shape == se.M.shape


def test_cache_dir_follows_the_environment(monkeypatch, tmp_path):
    monkeypatch.setenv(cache.ENV, str(tmp_path / "fe"))
    assert cache.cache_dir() == tmp_path / "fe"
    monkeypatch.delenv(cache.ENV)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    assert cache.cache_dir() == tmp_path / "gearbox-datagen" / "fe"
    assert cache.cache_key({"a": 1.0}) != cache.cache_key({"a": 1.0 + 1e-15})

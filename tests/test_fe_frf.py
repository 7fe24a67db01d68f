"""Modal-superposition FRFs and force responses (datagen.fe.frf) against direct solutions."""
import numpy as np
import pytest
from scipy import signal
from scipy.linalg import eigh
from scipy.sparse.linalg import eigsh

from datagen.fe.beam import Segment, shaft_line
from datagen.fe.casing import (
    CasingGeometry,
    casing_modal_model,
    casing_model,
    hub_boundary,
)
from datagen.fe.frf import (
    ModalModel,
    accelerance,
    force_response,
    modal_model,
    padding,
    read_modal_model,
    write_modal_model,
)
from datagen.fe.model import with_springs
from datagen.machines.schema import Material

STEEL = Material(2.06e11, 0.3, 7850.0)
ZETA = 0.02
FS = 10_000.0


@pytest.fixture(scope="module")
def beam():
    """A 0.4 m shaft on springs at both ends (all six DOFs): 126 DOFs, positive-definite K."""
    model = shaft_line([Segment(0.4, 0.03, STEEL)], max_element_length=0.02)
    ends = np.r_[np.arange(6), np.arange(model.n_dofs - 6, model.n_dofs)]
    return with_springs(model, ends, np.tile([1e7, 1e7, 1e7, 1e4, 1e4, 1e4], 2))


def direct_accelerance(model, inputs, outputs, zeta, f):
    """``-w^2 (K - w^2 M + i w C)^{-1}`` with ``C = M Phi diag(2 zeta w_r) Phi^T M``, solved densely."""
    K, M = model.K.toarray(), model.M.toarray()
    w2, Phi = eigh(K, M)
    C = M @ Phi @ np.diag(2 * zeta * np.sqrt(w2)) @ Phi.T @ M
    unit = np.eye(model.n_dofs)[:, inputs]
    return np.array([(-(w**2) * np.linalg.solve(K - w**2 * M + 1j * w * C, unit))[outputs]
                     for w in 2 * np.pi * np.asarray(f)])


def modal_state_space(mm, zeta):
    """``q'' + 2 zeta w q' + w^2 q = Phi_in^T F``, ``a = Phi_out q''`` as ``(A, B, C, D)``."""
    w = 2 * np.pi * mm.frequencies
    n = mm.n_modes
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-np.diag(w**2), -np.diag(2 * zeta * w)]])
    B = np.vstack((np.zeros((n, mm.inputs.shape[0])), mm.inputs.T))
    C = mm.outputs @ np.hstack((-np.diag(w**2), -np.diag(2 * zeta * w)))
    return A, B, C, mm.outputs @ mm.inputs.T


def one_mode(f=200.0, phi_in=0.7, phi_out=1.3):
    return ModalModel(np.array([f]), np.array([[phi_in]]), np.array([[phi_out]]), ("in",), ("out",))


def test_all_modes_equal_the_direct_solution(beam):
    inputs = beam.dofs.find(5, "xy")
    outputs = np.r_[beam.dofs.find(12, "xyz"), beam.dofs.find(3, "x")]
    mm = modal_model(beam, inputs, outputs, np.inf)
    assert mm.n_modes == beam.n_dofs and mm.inputs.shape == (2, beam.n_dofs) and mm.outputs.shape == (4, beam.n_dofs)
    assert mm.input_names == ("n5.x", "n5.y") and mm.output_names == ("n12.x", "n12.y", "n12.z", "n3.x")
    f = np.geomspace(10.0, 2e4, 300)  # through the first ten resonances
    H, H_direct = accelerance(mm, ZETA, f), direct_accelerance(beam, inputs, outputs, ZETA, f)
    assert H.shape == (300, 4, 2)
    err = np.linalg.norm(H - H_direct, axis=(1, 2)) / np.linalg.norm(H_direct, axis=(1, 2))
    assert err.max() < 1e-8
    assert accelerance(mm, ZETA, [0.0])[0] == pytest.approx(np.zeros((4, 2)), abs=1e-300)


def test_truncated_modes_below_a_third_of_the_cut_off(beam):
    """Modes below f_max only: below f_max / 3 the driving-point and cross accelerances stay
    within 2 % of their peak in the band (the missing modes add residual flexibility
    ``-w^2 phi phi / w_r^2`` only); pointwise errors are larger at the antiresonances."""
    dofs = beam.dofs.find(5, "xy")
    full = modal_model(beam, dofs, dofs, np.inf)
    f = np.geomspace(10.0, 5e3, 400)
    for f_max in (3e3, 1.5e4):
        truncated = modal_model(beam, dofs, dofs, f_max)
        assert 5 < truncated.n_modes < beam.n_dofs / 4
        np.testing.assert_allclose(truncated.frequencies, full.frequencies[:truncated.n_modes], rtol=1e-10)
        band = f < f_max / 3
        H, H_full = accelerance(truncated, ZETA, f[band]), accelerance(full, ZETA, f[band])
        peak = np.abs(H_full).max(axis=0)
        assert np.all(np.abs(H - H_full).max(axis=0) <= 0.02 * peak + 1e-8 * peak.max())  # x-y: ~0


def test_residual_flexibility_extends_the_valid_band(beam):
    """The residual flexibility of the modes left out is exact in statics (``H / -w^2 -> K^-1`` as
    ``w -> 0``) and keeps the truncated accelerance within 2 % of its peak up to half the cut-off,
    where the truncated sum alone is several times worse."""
    import dataclasses

    dofs = beam.dofs.find(5, "xy")
    full = modal_model(beam, dofs, dofs, np.inf)
    truncated = modal_model(beam, dofs, dofs, 3e3)
    assert np.all(np.diag(truncated.residual) > 0)
    static = np.linalg.inv(beam.K.toarray())[np.ix_(dofs, dofs)]
    low = accelerance(truncated, ZETA, [1e-3])[0] / -(2 * np.pi * 1e-3) ** 2
    np.testing.assert_allclose(low.real, static, rtol=1e-6, atol=1e-9 * np.abs(static).max())
    f = np.geomspace(10.0, 1.5e3, 300)
    H_full = accelerance(full, ZETA, f)
    peak = np.abs(H_full).max(axis=0)
    point = np.diag  # driving-point accelerances (x on x, y on y; the cross terms vanish)
    err = point(np.abs(accelerance(truncated, ZETA, f) - H_full).max(axis=0)) / point(peak)
    bare = dataclasses.replace(truncated, residual=None)
    err_bare = point(np.abs(accelerance(bare, ZETA, f) - H_full).max(axis=0)) / point(peak)
    assert err.max() < 0.02 and err_bare.min() > 3 * err.max()


def test_sine_force_reaches_the_steady_state_amplitude_and_phase():
    mm, n, f, amplitude = one_mode(), 8192, 312.5, 3.0  # 256 periods in the record
    t = np.arange(n) / FS
    a = force_response(mm, 0.05, amplitude * np.sin(2 * np.pi * f * t), FS)
    assert a.shape == (n, 1)
    H = accelerance(mm, 0.05, [f])[0, 0, 0]
    expected = amplitude * np.abs(H) * np.sin(2 * np.pi * f * t + np.angle(H))
    settled = t > 20 / (0.05 * 2 * np.pi * 200.0)  # twenty decay times
    # the last samples feel the end of the record (the band-limited impulse response is not
    # strictly causal: sinc ringing of the direct term, 1e-4 here)
    inside = settled & (np.arange(n) < n - 200)
    np.testing.assert_allclose(a[inside, 0], expected[inside], atol=1e-5 * amplitude * abs(H))
    np.testing.assert_allclose(a[settled, 0], expected[settled], atol=1e-3 * amplitude * abs(H))
    assert np.abs(a[~settled, 0] - expected[~settled]).max() > 0.1 * amplitude * abs(H)  # a transient before


def random_force(rng, n, n_in, f_top):
    """A smooth random force: sums of sinusoids below ``f_top`` faded in and out (so that it is
    practically band-limited) and made zero-mean on the sample grid; a function of time."""
    T = n / FS
    freq, phase, amp = rng.uniform(20.0, f_top, (n_in, 40)), rng.uniform(0, 2 * np.pi, (n_in, 40)), rng.normal(size=(n_in, 40))

    def fade(t):
        x = np.clip(np.minimum(t, T - t) / (0.1 * T), 0.0, 1.0)
        return x * x * (3 - 2 * x)

    def sines(t):
        return np.sum(amp[:, None] * np.sin(2 * np.pi * freq[:, None] * t[None, :, None] + phase[:, None]), axis=-1).T

    grid = np.arange(n) / FS
    offset = (fade(grid)[:, None] * sines(grid)).sum(axis=0) / fade(grid).sum()
    return lambda t: fade(t)[:, None] * (sines(t) - offset)


def test_random_force_matches_time_integration_of_the_modal_equations():
    """Three modes, two forces, two outputs against scipy.signal.lsim of the modal state-space
    model on an 8x finer grid (its linear interpolation of the force is then exact to 1e-4)."""
    rng = np.random.default_rng(1)
    mm = ModalModel(np.array([150.0, 400.0, 700.0]), rng.normal(size=(2, 3)), rng.normal(size=(2, 3)),
                    ("a", "b"), ("c", "d"))
    zeta = np.array([0.02, 0.03, 0.05])
    n, up = 1 << 14, 8
    force = random_force(rng, n, 2, FS / 15)
    a = force_response(mm, zeta, force(np.arange(n) / FS), FS)
    fine = np.arange(n * up) / (FS * up)
    _, y, _ = signal.lsim(modal_state_space(mm, zeta), force(fine), fine)
    y = y[::up]
    assert np.linalg.norm(a - y) / np.linalg.norm(y) < 1e-3
    assert np.abs(a - y).max() < 1e-3 * np.abs(y).max()


def test_linear_and_blind_to_constant_forces():
    rng = np.random.default_rng(2)
    mm = ModalModel(np.array([300.0, 800.0]), rng.normal(size=(3, 2)), rng.normal(size=(2, 2)), ("a", "b", "c"),
                    ("x", "y"))
    F1, F2 = rng.normal(size=(2, 2000, 3))
    a1, a2 = force_response(mm, ZETA, F1, FS), force_response(mm, ZETA, F2, FS)
    both = force_response(mm, ZETA, 2.5 * F1 - 0.5 * F2, FS)
    np.testing.assert_allclose(both, 2.5 * a1 - 0.5 * a2, atol=1e-12 * np.abs(both).max())
    assert np.abs(force_response(mm, ZETA, np.full((2000, 3), 7.0), FS)).max() == 0.0
    # a static preload changes nothing: the mean is the static equilibrium before the record
    np.testing.assert_allclose(force_response(mm, ZETA, F1 + [100.0, -3.0, 0.5], FS), a1,
                               atol=1e-12 * np.abs(a1).max())


def test_convolution_is_linear_not_circular():
    """A force doublet at the end of a record much shorter than the decay time leaves the start
    at rest: the zero padding keeps its ringing from wrapping around."""
    mm, n, zeta = one_mode(500.0, 1.0, 1.0), 256, 0.01
    assert padding(mm, zeta, FS) > 18 * FS / (zeta * 2 * np.pi * 500.0) > 20 * n
    F = np.zeros(n)
    F[-2:] = [-1.0, 1.0]
    a = force_response(mm, zeta, F, FS)[:, 0]
    assert np.abs(a[:100]).max() < 1e-4 * np.abs(a).max()
    circular = np.fft.irfft(np.fft.rfft(F) * accelerance(mm, zeta, np.fft.rfftfreq(n, 1 / FS))[:, 0, 0], n)
    assert np.abs(circular[:100]).max() > 0.03 * np.abs(a).max()  # what the padding prevents
    with pytest.warns(RuntimeWarning, match="padding capped"):
        force_response(mm, zeta, F, FS, max_padding=100)


def test_modes_above_nyquist_respond_quasi_statically():
    """A mode at twice the Nyquist frequency is not dropped: a slow sine gets its
    stiffness-line response ``|H| F``."""
    mm, f = one_mode(2 * FS), 100.0
    t = np.arange(4000) / FS
    a = force_response(mm, ZETA, np.sin(2 * np.pi * f * t), FS)[:, 0]
    H = accelerance(mm, ZETA, [f])[0, 0, 0]
    middle = slice(1000, 3000)
    np.testing.assert_allclose(a[middle], (abs(H) * np.sin(2 * np.pi * f * t + np.angle(H)))[middle], atol=1e-3 * abs(H))


def test_modal_model_file_round_trip(tmp_path):
    mm = ModalModel(np.array([10.0, 20.0]), np.arange(6.0).reshape(3, 2), np.ones((1, 2)), ("a.x", "a.y", "b.x"),
                    ("top",))
    write_modal_model(tmp_path / "m.npz", mm)
    back = read_modal_model(tmp_path / "m.npz")
    for k in ("frequencies", "inputs", "outputs"):
        np.testing.assert_array_equal(getattr(back, k), getattr(mm, k))
    assert back.input_names == mm.input_names and back.output_names == mm.output_names
    with pytest.raises(ValueError, match="inputs"):
        ModalModel(np.array([1.0]), np.ones((2, 2)), np.ones((1, 1)), ("a", "b"), ("c",))


COARSE = 0.04
SENSORS = {"top": ((0.15, 0.25, 0.1), "y"), "side": ((0.30, 0.14, 0.02), "x")}


def test_casing_modal_model_against_eigsh_and_its_cache(tmp_path, casing_builds):
    g = CasingGeometry()
    model = casing_model(g, COARSE, order=1)
    builds = casing_builds
    builds.clear()
    mm = casing_modal_model(g, SENSORS, element_size=COARSE, order=1, f_max=6e3, directory=tmp_path)
    assert mm.input_names == tuple(f"{name}.{c}" for name in hub_boundary(g) for c in "xy")
    assert mm.input_names[:2] == ("input_de.pedestal.x", "input_de.pedestal.y") and mm.output_names == ("top", "side")
    n = mm.n_modes
    assert n > 20 and mm.inputs.shape == (8, n) and mm.outputs.shape == (2, n)

    w2, V = eigsh(model.K.tocsc(), k=n + 1, M=model.M.tocsc(), sigma=0.0)
    f_ref = np.sqrt(w2) / (2 * np.pi)
    np.testing.assert_allclose(mm.frequencies, f_ref[:n], rtol=1e-8)
    assert f_ref[n] > 6e3 > mm.frequencies[-1]
    inputs = np.concatenate([model.dofs.find(name, "xy") for name in hub_boundary(g)])
    outputs = [model.dofs.find(model.dofs.nearest(p), c)[0] for p, c in SENSORS.values()]
    assert [label[-1] for label in model.dofs.labels(outputs)] == ["y", "x"]
    # rows of mass-normalised eigenvectors: the same residues phi_o phi_i mode by mode (signs cancel)
    V = V / np.sqrt(np.einsum("ij,ij->j", V, model.M @ V))
    residues = np.einsum("or,ir->roi", mm.outputs, mm.inputs)
    residues_ref = np.einsum("or,ir->roi", V[outputs, :n], V[inputs, :n])
    np.testing.assert_allclose(residues, residues_ref, atol=1e-6 * np.abs(residues_ref).max())
    np.testing.assert_allclose(np.abs(mm.inputs), np.abs(V[inputs, :n]), atol=1e-6 * np.abs(V[inputs]).max())

    again = casing_modal_model(g, SENSORS, element_size=COARSE, order=1, f_max=6e3, directory=tmp_path)
    assert len(builds) == 1 and len(list(tmp_path.glob("*.npz"))) == 1
    for k in ("frequencies", "inputs", "outputs"):
        np.testing.assert_array_equal(getattr(again, k), getattr(mm, k))
    assert again.input_names == mm.input_names and again.output_names == mm.output_names
    with pytest.raises(ValueError, match="'x', 'y' or 'z'"):
        casing_modal_model(g, {"bad": ((0.0, 0.0, 0.0), "rx")}, element_size=COARSE, order=1, directory=tmp_path)

"""Fidelity cms (datagen.sim.cms): assembly, statics, the full-FE reference, randomization, and the
signals against the lumped model. A coarse casing (trilinear, 30 mm elements, 60 modes) keeps the
reductions to about a second; the cache goes to a temporary directory."""
import dataclasses
import re

import numpy as np
import pytest
import scipy.sparse as sp
from scipy.linalg import eigh
from scipy.signal import butter, find_peaks, sosfiltfilt, welch
from scipy.sparse.linalg import eigsh

from datagen.diagnostics.bearing import bearing_frequencies, envelope_spectrum
from datagen.fe.casing import casing_model
from datagen.machines.load import MachineError, load_machine
from datagen.sim import bearing as brg
from datagen.sim.cms import (
    casing_geometry,
    casing_ratios,
    casing_superelement,
    cms_model,
    modal_damping,
    perturb,
    shaft_beam,
    shaft_superelement,
)
from datagen.sim.gear_mesh import mesh_stiffness
from datagen.sim.lpm import GRAVITY, gear_geometry
from datagen.sim.simulate import Settings, default_scenario, simulate
from datagen.sim.statics import mass_matrix, operating_point
from idealised import ideal_overrides

COARSE = {"cms.casing.element_size": 0.03, "cms.casing.element_order": 1, "cms.casing.n_modes": 60}
IDEAL = ideal_overrides("unsw_spur_gearbox")
CMS = Settings(fidelity="cms")


@pytest.fixture(scope="module", autouse=True)
def fe_cache(tmp_path_factory):
    mp = pytest.MonkeyPatch()
    mp.setenv("GEARBOX_DATAGEN_CACHE", str(tmp_path_factory.mktemp("fe_cache")))
    yield
    mp.undo()


@pytest.fixture(scope="module")
def machine():
    """The idealised gearbox (the fidelities compared on their structure, not on the random
    transfer path and background of the preset)."""
    return load_machine("unsw_spur_gearbox", {**IDEAL, **COARSE})


def statics(machine, model, load_nm=50.0):
    hertz = {n: brg.hertz_constant(b) for n, b in machine.bearings.items()}
    tables = [mesh_stiffness(machine.gears[m.driver], machine.gears[m.driven], (), (), m.samples_per_mesh, 0.0,
                             np.random.default_rng(0)) for m in machine.meshes]
    return operating_point(machine, tables, hertz, load_nm, 0.0, model)


def test_assembled_size_and_names(machine):
    cm = cms_model(machine, np.random.default_rng(0))
    dofs = cm.model.dofs
    # 24 hub DOFs + 60 casing modes, per shaft 3 nodes x (x, y) + 2 modes, 8 torsional rotors
    assert len(dofs) == 24 + 60 + 2 * (6 + 2) + 8
    assert {f"{b}.pedestal.{c}" for b in machine.bearings for c in ("x", "y", "z", "rx", "ry", "rz")} <= set(dofs)
    assert not any("resonator" in d or d.startswith("casing.x") for d in dofs)
    assert cm.model.M.shape == (len(dofs), len(dofs)) and np.allclose(cm.model.M, cm.model.M.T)


def test_default_model_has_44_physical_and_144_modal_coordinates():
    """docs/cms.md: the default model's coordinates, counted on the assembled model with the preset's
    settings (140 casing modes, 2 per shaft) on the coarsest casing mesh (150 mm trilinear elements,
    2,328 DOF, which has the 140 fixed-interface modes: the count does not depend on the mesh)."""
    m = load_machine("unsw_spur_gearbox", {"cms.casing.element_size": 0.15, "cms.casing.element_order": 1})
    assert m.cms.casing.n_modes == 140 and m.cms.shafts.n_modes == 2
    dofs = cms_model(m, np.random.default_rng(0)).model.dofs
    assert casing_superelement(m).frequencies.size == 140
    count = lambda pattern: sum(re.fullmatch(pattern, d) is not None for d in dofs)  # noqa: E731
    modal = {"casing": count(r"casing\.mode\d+"), "shafts": count(r"(input|output)\.mode\d+")}
    physical = {"casing": count(r"\w+\.pedestal\.(x|y|z|rx|ry|rz)"),  # 6 per bearing housing
                "shafts": count(r"\w+\.(shaft|centre)\.[xy]"),  # x, y of 2 bearing seats and a gear per shaft
                "drive train": count(r"\w+\.theta")}  # the lumped rotors
    assert physical == {"casing": 24, "shafts": 2 * 6, "drive train": 8} and modal == {"casing": 140, "shafts": 2 * 2}
    assert sum(physical.values()) == 44 and sum(modal.values()) == 144 and len(dofs) == 44 + 144


def test_static_load_balance(machine):
    """Each bearing carries half the mesh force T / r_b (gears at midspan), as in the lumped model."""
    op = statics(machine, cms_model(machine, np.random.default_rng(0)).model)
    f_mesh = 50.0 / gear_geometry(machine.gears["wheel"]).base_radius
    assert op.mesh_force[0] == pytest.approx(f_mesh, rel=1e-6)
    assert np.abs(op.bearing_force[:, 1]) == pytest.approx(np.full(4, f_mesh / 2), rel=1e-6)
    assert np.abs(op.bearing_force[:, 0]).max() < 1e-6 * f_mesh


def test_gravity_loads_the_bearings_with_the_shaft_weight(machine):
    """With gravity, the bearings carry in addition the weight of shafts, gears and inner rings (the
    casing's own weight goes to the pads): the load vector of a rigid translation of each superelement."""
    heavy = dataclasses.replace(machine, operating=dataclasses.replace(machine.operating, gravity=True))
    model = cms_model(heavy, np.random.default_rng(0)).model
    op0, op1 = statics(machine, model, 0.0), statics(heavy, model, 0.0)
    weight = sum(gear_geometry(g).mass for g in machine.gears.values())
    weight += sum(b.inner_ring_mass for b in machine.bearings.values())
    weight += sum(s.material.density * np.pi * s.diameter**2 / 4 * s.length for s in machine.shafts.values())
    carried = -(op1.bearing_force[:, 1] - op0.bearing_force[:, 1]).sum()
    assert carried == pytest.approx(weight * GRAVITY, rel=1e-6)


def test_shaft_superelement_static_compliance_is_timoshenko():
    """The Guyan block reproduces the static compliance: a point load at a of a simply supported
    Timoshenko beam deflects ``P a^2 b^2 / (3 E I L) + P a b / (kappa G A L)`` under the load."""
    m = load_machine("unsw_spur_gearbox", {"gears.pinion.position": "50 mm", **COARSE})
    se = shaft_superelement(m, "input")
    s = m.shafts["input"]
    a, b, L = 0.05, 0.10, s.length
    E, G = s.material.young, s.material.shear_modulus
    A, I = np.pi * s.diameter**2 / 4, np.pi * s.diameter**4 / 64
    nu = s.material.poisson
    kappa = 6 * (1 + nu) / (7 + 6 * nu)
    exact = a**2 * b**2 / (3 * E * I * L) + a * b / (kappa * G * A * L)
    g = se.dofs.index("pinion.centre.y")
    assert 1.0 / se.K[g, g] == pytest.approx(exact, rel=1e-9)


def test_assembled_model_matches_the_full_finite_element_model(machine):
    """Notes 4.4 (4): the linearised cms model against the unreduced one (full casing and shaft
    meshes, the same bearing, mesh and drive-train springs): eigenfrequencies within 1 % up to a
    quarter of the casing's highest fixed-interface mode, and never below the full model's."""
    cm = cms_model(machine, np.random.default_rng(0))
    op = statics(machine, cm.model)
    f_cms = np.sqrt(np.abs(eigh(op.K0, mass_matrix(op.model), eigvals_only=True))) / (2 * np.pi)

    parts = [casing_model(casing_geometry(machine), 0.03, 1)] + [shaft_beam(machine, s) for s in machine.shafts]
    names = list(op.model.dofs)
    theta = [i for i, d in enumerate(names) if d.endswith(".theta")]
    offsets = np.cumsum([0] + [p.n_dofs for p in parts])
    n_full = offsets[-1] + len(theta)
    column = {}  # cms coordinate -> full DOF, for the physical ones
    for p, off in zip(parts, offsets):
        for k, label in enumerate(p.dofs.labels()):
            if label in names:
                column[names.index(label)] = off + k
    for j, i in enumerate(theta):
        column[i] = offsets[-1] + j
    Gf = np.zeros((op.model.G.shape[0], n_full))
    for i, j in column.items():
        Gf[:, j] = op.model.G[:, i]
    assert np.allclose(np.abs(op.model.G).sum(), np.abs(Gf).sum())  # G touches physical DOFs only
    K_theta = op.model.K[np.ix_(theta, theta)]
    M_theta = np.diag(np.diag(op.model.M)[theta])
    K = sp.block_diag([p.K for p in parts] + [K_theta]) + sp.csr_array(Gf.T @ op.Kt @ Gf)
    M = sp.block_diag([p.M for p in parts] + [M_theta])
    w, _ = eigsh(sp.csc_array(K), k=40, M=sp.csc_array(M), sigma=-1.0)
    f_full = np.sort(np.sqrt(np.abs(w)) / (2 * np.pi))
    band = f_full < casing_superelement(machine).frequencies[-1] / 4
    assert band.sum() >= 20
    assert np.all(f_cms[:40][band] >= f_full[band] * (1 - 1e-6))
    assert np.max(np.abs(f_cms[:40][band] / f_full[band] - 1)) < 0.01


def test_randomization_perturbs_the_reduced_casing_without_reducing_again(machine):
    se = casing_superelement(machine)
    c = machine.cms.casing
    free = lambda s: np.sqrt(np.abs(eigh(s.K, s.M, eigvals_only=True))) / (2 * np.pi)
    scaled = perturb(se, dataclasses.replace(c, frequency_scale=1.1), np.random.default_rng(0))
    assert free(scaled) == pytest.approx(1.1 * free(se), rel=1e-9)
    spread = dataclasses.replace(c, frequency_spread=0.05)
    a, b, other = (perturb(se, spread, np.random.default_rng(s)) for s in (1, 1, 2))
    assert np.array_equal(a.K, b.K) and not np.allclose(a.K, other.K)
    ratio = a.frequencies / se.frequencies
    # log-normal factors of std 0.05 on 60 modes: the sample's std within 3 standard errors (0.05 / sqrt(2 x 60))
    assert np.std(np.log(ratio)) == pytest.approx(0.05, abs=3 * 0.05 / np.sqrt(2 * len(ratio)))
    assert abs(np.mean(np.log(ratio))) < 3 * 0.05 / np.sqrt(len(ratio))
    assert np.allclose(np.diag(a.K)[se.n_boundary:], (2 * np.pi * a.frequencies) ** 2)
    stiff = perturb(se, dataclasses.replace(c, boundary_stiffness_scale=2.0), np.random.default_rng(0))
    assert np.allclose(stiff.K[:24, :24], 2 * se.K[:24, :24]) and np.array_equal(stiff.K[24:, 24:], se.K[24:, 24:])
    # through the machine: a randomized parameter reaches the simulation, the reduction is reused
    wobbly = load_machine("unsw_spur_gearbox", {**IDEAL, **COARSE, "cms.casing.frequency_scale": 1.1})
    assert casing_superelement(wobbly) is casing_superelement(machine)
    stiffer = load_machine("unsw_spur_gearbox", {**IDEAL, **COARSE, "cms.casing.boundary_stiffness_scale": 2.0})
    nominal = cms_model(machine, np.random.default_rng(0)).model
    modes = [i for i, d in enumerate(nominal.dofs) if d.startswith("casing.mode")]
    hubs = [i for i, d in enumerate(nominal.dofs) if ".pedestal." in d]
    k0 = nominal.K
    k = cms_model(wobbly, np.random.default_rng(0)).model.K
    assert np.allclose(np.diag(k)[modes], 1.21 * np.diag(k0)[modes])
    k = cms_model(stiffer, np.random.default_rng(0)).model.K
    assert np.allclose(k[np.ix_(hubs, hubs)], 2 * k0[np.ix_(hubs, hubs)]) and np.allclose(k[np.ix_(modes, modes)],
                                                                                        k0[np.ix_(modes, modes)])


@pytest.fixture(scope="module")
def outer_race(machine):
    sc = default_scenario(machine, "bearing_outer_race")
    return {fid: simulate(machine, sc, 1.0, 3, Settings(fidelity=fid)) for fid in ("lpm", "cms")}


@pytest.mark.parametrize("fault, line", [("bearing_outer_race", "bpfo"), ("bearing_inner_race", "bpfi"),
                                         ("bearing_ball", "two_bsf")])
def test_cms_and_lpm_agree_on_the_low_frequency_lines(machine, outer_race, fault, line):
    """Both fidelities show the fault at its characteristic frequency in the envelope spectrum and
    the gear mesh lines in the spectrum, at the same frequencies (the seed's Figure 10: the same
    low-frequency content)."""
    sp_ = machine.operating.speed_hz
    b = machine.bearings["output_de"]  # the output shaft turns at the input speed (32:32)
    f0 = getattr(bearing_frequencies(b.n_balls, b.ball_diameter, b.pitch_diameter, np.degrees(b.contact_angle), sp_),
                 line)
    gmf = machine.gears["pinion"].n_teeth * sp_
    # a ball defect on the rolling track at every turn (no spin-axis wander, no spin slip, no race damage): the line itself
    pit = {"axis_wander": 0.0, "latitude": 0.0, "spin_slip": 0.0, "race_damage": 0.0}
    sc = default_scenario(machine, fault, pit if fault == "bearing_ball" else None)
    recs = outer_race if fault == "bearing_outer_race" else {
        fid: simulate(machine, sc, 1.0, 3, Settings(fidelity=fid)) for fid in ("lpm", "cms")}
    for fid, rec in recs.items():
        y = rec.accel["casing_above_output_de"]
        f, env = envelope_spectrum(y, rec.fs, band=(2e3, 12e3))
        at = np.abs(f - f0) < 0.02 * f0  # a ball line has cage-rate sidebands of similar height
        assert env[at].max() > 5 * np.median(env[(f > 0.5 * f0) & (f < 1.5 * f0)]), fid
        spec = np.abs(np.fft.rfft(y))
        fr = np.fft.rfftfreq(len(y), 1 / rec.fs)
        # the harmonic stands over fault-line harmonics smeared by the cage's random walk (13 BPFO = 636 Hz)
        for mesh, over in ((gmf, 5), (2 * gmf, 3)):
            i = np.argmin(np.abs(fr - mesh))
            assert spec[i] > over * np.median(spec[(fr > mesh - 50) & (fr < mesh + 50)]), (fid, mesh)


def test_cms_shows_more_high_frequency_resonances(outer_race):
    """The two-mode lumped casing has few resonances above 2 kHz; the finite-element casing many."""
    counts = {}
    for fid, rec in outer_race.items():
        f, p = welch(rec.accel["casing_above_output_de"], rec.fs, nperseg=4096)
        band = (f > 2e3) & (f < 18e3)
        peaks, _ = find_peaks(10 * np.log10(p[band]), prominence=6.0)
        counts[fid] = len(peaks)
    assert counts["cms"] > 2 * counts["lpm"], counts


def test_cms_runs_are_deterministic_and_seeded(machine):
    sc = default_scenario(machine, "bearing_inner_race")
    a, b, c = (simulate(machine, sc, 0.1, s, CMS) for s in (5, 5, 6))
    assert np.array_equal(a.accel["casing_x"], b.accel["casing_x"])
    assert not np.array_equal(a.accel["casing_x"], c.accel["casing_x"])
    assert a.params["settings"]["fidelity"] == "cms" and a.params["derived"]["n_dof"] == 24 + 60 + 16 + 8


def test_cms_needs_a_cms_section():
    rig = load_machine("bearing_rig")
    with pytest.raises(ValueError, match="fidelity: machine 'bearing_rig' has no cms section"):
        simulate(rig, default_scenario(rig), 0.01, 0, CMS)
    with pytest.raises(ValueError, match="fidelity: unknown 'fem'"):
        simulate(rig, default_scenario(rig), 0.01, 0, Settings(fidelity="fem"))


@pytest.mark.parametrize("override, field", [
    ({"cms.casing.bores.output.x": "0.25 m"}, "cms.casing.bores"),
    ({"cms.casing.bores.output.y": "0.15 m"}, "cms.casing.bores"),
    ({"cms.casing.sensors.casing_x.x": "1 m"}, "cms.casing.sensors.casing_x"),
    ({"bearings.output_nde.position": "0.14 m"}, "cms.casing"),
    ({"cms.casing.bores.input.boss_radius": "0.02 m"}, "cms.casing.bores.input.boss_radius"),
    ({"cms.casing.sensors.casing_x.direction": "w"}, "cms.casing.sensors.casing_x.direction"),
    ({"cms.casing.sensors.casing_x.node": "n3"}, "cms.casing.sensors.casing_x.node"),
    ({"cms.casing.width": None}, "cms.casing.width"),
])
def test_inconsistent_casing_is_refused_naming_the_field(override, field):
    with pytest.raises(MachineError) as e:
        load_machine("unsw_spur_gearbox", override)
    assert any(line.strip().startswith(field) for line in str(e.value).splitlines()), str(e.value)


def test_both_fidelities_write_the_same_shard_schema(tmp_path):
    """A dataset built with fidelity cms has the columns and types of an lpm one; verify re-simulates it."""
    import json

    import pyarrow.parquet as pq

    from datagen.dataset import runner, storage

    schemas = {}
    for fid in ("lpm", "cms"):
        path = tmp_path / f"{fid}.yaml"
        path.write_text(f"""
schema_version: 1
name: tiny_{fid}
seed: 3
machine:
  preset: unsw_spur_gearbox
  overrides: {{cms.casing.element_size: 0.03, cms.casing.element_order: 1, cms.casing.n_modes: 60}}
fidelity: {fid}
signal: {{duration_s: 0.05}}
samples_per_class: 1
classes:
  - {{name: healthy, type: healthy}}
  - {{name: outer, type: bearing_outer_race, size_mm: 1.0}}
randomize:
  cms.casing.frequency_scale: {{uniform: [0.95, 1.05]}}
splits: {{fractions: {{train: 0.5, test: 0.5}}}}
""")
        out = tmp_path / fid
        runner.build(str(path), str(out), jobs=1, progress=False)
        shard = min((out / "data").glob("*.parquet"))
        schemas[fid] = pq.read_schema(shard).remove_metadata()
        assert f"(`fidelity: {fid}`)" in (out / "README.md").read_text()  # the card names the model
    assert schemas["cms"].equals(schemas["lpm"])
    assert runner.verify(str(tmp_path / "cms"), n_resimulate=2) == []
    params = json.loads(storage.open_dataset(str(tmp_path / "cms")).row("tiny_cms-0000001")["params"])
    assert params["settings"]["fidelity"] == "cms"


def test_impulse_response_sensor_agrees_with_recovery_below_the_cutoff_and_extends_it(machine, outer_race):
    """Approach B (bearing forces through the full casing's impulse responses) against Approach A
    (the Craig-Bampton recovery, the same simulation): the same band powers within 1 dB below half
    the highest fixed-interface mode (12.4 kHz here), more above it, where A has no modes."""
    full = dataclasses.replace(machine, cms=dataclasses.replace(machine.cms, casing=dataclasses.replace(
        machine.cms.casing, impulse_response_f_max=20e3)))
    sc = default_scenario(machine, "bearing_outer_race")
    b = simulate(full, sc, 1.0, 3, Settings(fidelity="cms", virtual_sensor="impulse_response"))
    a = outer_race["cms"]
    f_last = casing_superelement(machine).frequencies[-1]
    for name in machine.sensors:
        f, pa = welch(a.accel[name], a.fs, nperseg=2048)
        _, pb = welch(b.accel[name], b.fs, nperseg=2048)
        for lo, hi in ((50, 500), (500, 1500), (1500, 3000), (3000, f_last / 2)):
            band = (f >= lo) & (f < hi)
            assert abs(10 * np.log10(pb[band].sum() / pa[band].sum())) < 1.0, (name, lo)
        band = (f > f_last) & (f < 19e3)
        assert 10 * np.log10(pb[band].sum() / pa[band].sum()) > 3.0, name
        # the same waveform, in time: no sign flip, no delay
        sos = butter(4, (300, 4000), "bandpass", fs=a.fs, output="sos")
        x, y = sosfiltfilt(sos, a.accel[name]), sosfiltfilt(sos, b.accel[name])
        corr = [np.corrcoef(x[5:-5], np.roll(y, lag)[5:-5])[0, 1] for lag in (-1, 0, 1)]
        assert corr[1] > 0.95 and corr[1] > max(corr[0], corr[2]), (name, corr)
    assert np.array_equal(a.tacho, b.tacho) and a.labels == b.labels


def test_imported_casing_matrices_give_the_built_casings_signals(machine, tmp_path):
    """The casing imported as full FE matrices (reduced here) or as a Craig-Bampton superelement
    exported elsewhere (no basis: the sensor on a hub) behaves as the casing built from the geometry."""
    from datagen.fe.matrices_io import write_matrices, write_superelement

    full = casing_model(casing_geometry(machine), 0.03, 1)
    write_matrices(tmp_path / "casing.npz", full.M, full.K, dofs=full.dofs.labels())
    at = {name: full.dofs.labels([full.dofs.find(full.dofs.nearest((p.x, p.y, p.z)), p.direction)[0]])[0]
          for name, p in machine.cms.casing.sensors.items()}
    sensors = {f"cms.casing.sensors.{name}.{key}": label.rpartition(".")[0] if key == "node" else None
               for name, label in at.items() for key in ("node", "x", "y", "z")}
    imported = load_machine("unsw_spur_gearbox", {**IDEAL, **COARSE, "cms.casing.matrices": str(tmp_path / "casing.npz"),
                                                  **sensors})
    sc = default_scenario(machine, "bearing_outer_race")
    a, b = (simulate(m, sc, 0.05, 1, CMS) for m in (machine, imported))
    for name in machine.sensors:
        assert np.allclose(b.accel[name], a.accel[name], rtol=1e-6, atol=1e-9 * np.abs(a.accel[name]).max())

    hub = {"cms.casing.sensors.casing_above_output_de.x": 0.198, "cms.casing.sensors.casing_above_output_de.y": 0.14,
           "cms.casing.sensors.casing_above_output_de.z": -0.0025}  # the output_de hub centre
    built = load_machine("unsw_spur_gearbox", {**IDEAL, **COARSE, **hub})
    write_superelement(tmp_path / "cb", casing_superelement(built))  # Matrix Market: no basis
    hubs = {"casing_above_output_de": "output_de.pedestal", "casing_x": "input_de.pedestal"}
    reduced = load_machine("unsw_spur_gearbox", {**IDEAL, **COARSE, "cms.casing.matrices": str(tmp_path / "cb"), **{
        f"cms.casing.sensors.{name}.{key}": node if key == "node" else None
        for name, node in hubs.items() for key in ("node", "x", "y", "z")}})
    c, d = (simulate(m, sc, 0.05, 1, CMS) for m in (built, reduced))
    y = "casing_above_output_de"
    assert np.allclose(d.accel[y], c.accel[y], rtol=1e-6, atol=1e-9 * np.abs(c.accel[y]).max())
    # a damping matrix that comes with the matrices is used: the modal damping as C gives the same
    # signals, twice that damping different ones
    se = casing_superelement(built)
    C = modal_damping(se.M, se.K, casing_ratios(built.cms.casing))
    for scale, same in ((1.0, True), (2.0, False)):
        write_superelement(tmp_path / f"cb{scale}", dataclasses.replace(se, C=scale * C, basis=None, full=None))
        damped = load_machine("unsw_spur_gearbox", {**IDEAL, **COARSE, "cms.casing.matrices": str(tmp_path / f"cb{scale}"), **{
            f"cms.casing.sensors.{name}.{key}": node if key == "node" else None
            for name, node in hubs.items() for key in ("node", "x", "y", "z")}})
        e = simulate(damped, sc, 0.05, 1, CMS)
        assert np.allclose(e.accel[y], c.accel[y], rtol=1e-6, atol=1e-9 * np.abs(c.accel[y]).max()) == same
    with pytest.raises(ValueError, match="impulse_response needs the full casing model"):
        simulate(reduced, sc, 0.01, 1, Settings(fidelity="cms", virtual_sensor="impulse_response"))
    with pytest.raises(MachineError, match="cms.casing.matrices: no such file"):
        load_machine("unsw_spur_gearbox", {"cms.casing.matrices": str(tmp_path / "nope.npz"), **sensors})


def test_a_manifest_may_not_randomize_the_reduction(tmp_path):
    """Randomizing the casing's geometry or mesh would reduce it again for every recording: refused,
    naming the field; randomizing the reduced model is fine."""
    from datagen.dataset.manifest import ManifestError, manifest_from_dict

    base = {"schema_version": 1, "name": "r", "seed": 0, "machine": {"preset": "unsw_spur_gearbox"},
            "fidelity": "cms", "signal": {"duration_s": 0.1}, "samples_per_class": 1,
            "classes": [{"name": "healthy", "type": "healthy"}]}
    ok = manifest_from_dict({**base, "randomize": {"cms.casing.frequency_scale": {"uniform": [0.9, 1.1]},
                                                   "cms.casing.damping_ratio": {"uniform": [0.01, 0.03]}}})
    assert ok.fidelity == "cms" and ok.virtual_sensor == "recovery"
    for path, why in (("cms.casing.wall", "changes the finite-element casing"),
                      ("cms.casing.bores.*.radius", "changes the finite-element casing"),
                      ("bearings.*.pedestal.resonator_frequency", "fidelity cms replaces"),
                      ("casing.modes.0.frequency", "fidelity cms replaces")):
        with pytest.raises(ManifestError) as e:
            manifest_from_dict({**base, "randomize": {path: {"relative": 0.1}}})
        assert any(p.startswith(f"randomize.{path}: ") and why in p for p in e.value.problems), e.value.problems


def test_an_imported_casing_needs_no_geometry_and_its_path_is_relative_to_the_machine_file(machine, tmp_path):
    import yaml

    from datagen.fe.matrices_io import write_matrices
    from datagen.machines.load import PRESET_DIR

    full = casing_model(casing_geometry(machine), 0.03, 1)
    (tmp_path / "fe").mkdir()
    write_matrices(tmp_path / "fe" / "casing.npz", full.M, full.K, dofs=full.dofs.labels())
    raw = yaml.safe_load((PRESET_DIR / "unsw_spur_gearbox.yaml").read_text())
    raw["cms"]["casing"] = {"matrices": "fe/casing.npz", "n_modes": 60, "sensors": {
        "casing_above_output_de": {"node": "output_de.pedestal", "direction": "y"},
        "casing_x": {"node": "input_nde.pedestal", "direction": "x"}}}
    (tmp_path / "mine.yaml").write_text(yaml.safe_dump(raw))
    mine = load_machine(str(tmp_path / "mine.yaml"))
    assert mine.cms.casing.matrices == str(tmp_path / "fe" / "casing.npz") and not mine.cms.casing.bores
    rec = simulate(mine, default_scenario(mine, "bearing_outer_race"), 0.02, 0, CMS)
    assert rec.params["derived"]["n_dof"] == 24 + 60 + 16 + 8 and np.isfinite(rec.accel["casing_x"]).all()


def test_cms_against_a_reference_solver(machine):
    """The compiled loop on the assembled cms model (full mass matrix, 108 coordinates) against
    scipy's DOP853 on the same nonlinear equations in physical coordinates (tests/reference_model.py),
    5 ms of an outer-race spall after the 5.3 ms lead-in: relative rms error of both recovered
    sensors within 1 % (4.3e-3 and 4.2e-3 measured), of the fluctuating bearing and mesh forces
    within 1.5 % (5.5e-3), as the lumped model's."""
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).parent))
    from reference_model import Reference, steady

    machine = load_machine("unsw_spur_gearbox", {**IDEAL, **COARSE, **steady("unsw_spur_gearbox")})
    sc = default_scenario(machine, "bearing_outer_race")
    rec = simulate(machine, sc, 0.005, 1, Settings(fidelity="cms", record_forces=True, settle_s=0.0))
    ref = Reference(machine, rec)
    assert ref.static_residual < 1e-9
    err, ferr, _ = ref.errors(rec)
    assert np.all(err < 1e-2), err
    assert np.all(ferr < 1.5e-2), ferr

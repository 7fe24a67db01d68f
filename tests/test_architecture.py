"""The import direction of docs/architecture.md, read from the source (every import, also inside a
function): a package imports only its own layer and those below, and the physics reads no inputs."""
import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

# lowest first; a module may import its own layer and the layers before it
LAYERS = [
    {"datagen.units", "datagen.inputs", "datagen.progress", "datagen.memory"},
    {"datagen.machines"},
    {"datagen.fe"},
    {"datagen.sim"},
    {"datagen.diagnostics", "datagen.io"},
    {"datagen.dataset", "datagen"},  # the package itself for __version__ and its lazy public names
    {"datagen.plot", "datagen.report", "datagen.realism", "datagen.calibrate"},
    {"datagen.cli"},
    {"training"},
]
# what reads input files (YAML, manifests, presets) stays out of the physics and of the plain rules
READS_INPUTS = ("datagen.inputs", "datagen.machines.load", "datagen.dataset")
PURE = ("datagen.sim", "datagen.fe", "datagen.machines.schema", "datagen.machines.rules", "datagen.units",
        "datagen.calibrate.speed", "datagen.calibrate.spectrum", "datagen.calibrate.background",
        "datagen.calibrate.path", "datagen.calibrate.ranges")


def layer_of(module: str) -> int:
    """Index of the layer of ``module``: its longest package prefix in LAYERS."""
    parts = module.split(".")
    for n in range(len(parts), 0, -1):
        for i, layer in enumerate(LAYERS):
            if ".".join(parts[:n]) in layer:
                return i
    raise KeyError(f"{module} is in no layer of LAYERS (add it, and to docs/architecture.md)")


def module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def package_of(path: Path) -> str:
    """The package relative imports in ``path`` start from."""
    name = module_name(path)
    return name if path.name == "__init__.py" else name.rpartition(".")[0]


def is_module(name: str) -> bool:
    """Whether ``name`` is a module or package of the project ("from ..machines import load")."""
    path = ROOT.joinpath(*name.split("."))
    return path.with_suffix(".py").is_file() or (path / "__init__.py").is_file()


def imports(source: str, package: str) -> set[str]:
    """The project modules ``source`` imports, as absolute dotted names."""
    out, parts = set(), package.split(".")
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            out |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            base = parts[:len(parts) - node.level + 1] if node.level else []
            target = ".".join(base + (node.module.split(".") if node.module else []))
            out |= {f"{target}.{a.name}" if is_module(f"{target}.{a.name}") else target for a in node.names}
    return {m for m in out if m.split(".")[0] in ("datagen", "training")}


def problems(path: Path, source: str | None = None) -> list[str]:
    here = module_name(path)
    found = sorted(imports(path.read_text(encoding="utf-8") if source is None else source, package_of(path)))
    out = [f"{here} (layer {layer_of(here)}) imports {m} (layer {layer_of(m)})" for m in found
           if layer_of(m) > layer_of(here)]
    if here.startswith(PURE):
        out += [f"{here} must not read input files, but imports {m}" for m in found if m.startswith(READS_INPUTS)]
    return out


SOURCES = sorted([*(ROOT / "datagen").rglob("*.py"), *(ROOT / "training").rglob("*.py")])


@pytest.mark.parametrize("path", SOURCES, ids=lambda p: str(p.relative_to(ROOT)))
def test_imports_point_down(path):
    assert not problems(path)


def test_the_check_sees_a_wrong_import():
    sim = ROOT / "datagen" / "sim" / "bearing.py"
    assert problems(sim, "def f():\n    from ..dataset.manifest import load_manifest\n") == [
        "datagen.sim.bearing (layer 3) imports datagen.dataset.manifest (layer 5)",
        "datagen.sim.bearing must not read input files, but imports datagen.dataset.manifest"]
    assert problems(sim, "from ..machines import load\n") == [
        "datagen.sim.bearing must not read input files, but imports datagen.machines.load"]
    assert problems(sim, "from ..machines.schema import Bearing\nfrom . import scenario\n") == []

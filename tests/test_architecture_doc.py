"""docs/architecture.md names files and functions as `path` or `path:name`: each must exist, so that the
map of the code cannot drift from it unseen."""
import ast
import re
from functools import cache
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DOC = ROOT / "docs" / "architecture.md"
# paths are written from the repository, from datagen/ or, for the storage modules, from datagen/dataset/
BASES = (ROOT, ROOT / "datagen", ROOT / "datagen" / "dataset")
REFERENCE = re.compile(r"`([\w./*<>|-]+\.(?:py|md|yaml)|[\w/]+/)(?::(\w+))?`")


def resolve(path: str) -> list[Path]:
    """The files ``path`` names (a ``*`` or ``<a|b>`` pattern names several)."""
    patterns = [path]
    if m := re.search(r"<([\w|]+)>", path):
        patterns = [path.replace(m.group(0), alt) for alt in m.group(1).split("|")]
    return [f for base in BASES for p in patterns for f in base.glob(p)]


@cache
def defined(path: Path) -> set[str]:
    """Top-level functions, classes and assigned names of a module."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    out = set()
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            out.add(node.name)
        elif isinstance(node, (ast.Assign, ast.AnnAssign)):
            targets = node.targets if isinstance(node, ast.Assign) else [node.target]
            out |= {t.id for t in targets if isinstance(t, ast.Name)}
    return out


def problems(text: str) -> list[str]:
    out = []
    for path, name in REFERENCE.findall(text):
        files = resolve(path)
        if not files:
            out.append(f"`{path}` is no file or folder of the repository")
        elif name and not any(f.suffix == ".py" and name in defined(f) for f in files):
            out.append(f"`{path}:{name}`: {path} defines no {name}")
    return out


def test_the_references_exist():
    text = DOC.read_text(encoding="utf-8")
    assert len(REFERENCE.findall(text)) > 30
    assert problems(text) == []


def test_the_check_sees_a_stale_reference():
    assert problems("`sim/bearing.py:fault_problems` and `diagnostics/<gear|stats>.py`") == []
    assert problems("`sim/bearing.py:no_such_rule` and `dataset/storage.py`") == [
        "`sim/bearing.py:no_such_rule`: sim/bearing.py defines no no_such_rule",
        "`dataset/storage.py` is no file or folder of the repository"]

"""pyflakes over the project's Python: no unused names, undefined names or repeated dictionary keys
(one such key once dropped a test case without a trace)."""
import io
from pathlib import Path

from optional import require

ROOT = Path(__file__).resolve().parents[1]


def test_pyflakes_finds_nothing():
    api = require("pyflakes.api")
    from pyflakes.reporter import Reporter

    out = io.StringIO()
    paths = [p for folder in ("datagen", "training", "tests", "benchmarks", "docs/scripts")
             for p in sorted((ROOT / folder).rglob("*.py"))]
    assert len(paths) > 50
    warnings = sum(api.checkPath(str(p), Reporter(out, out)) for p in paths)
    assert warnings == 0, out.getvalue()

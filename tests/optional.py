"""Optional dependencies of the tests (the ``dev`` extras): skipped where they are missing, except in
CI (``CI`` set), where a missing one fails the test instead of silently dropping it."""
import importlib
import os

import pytest


def require(module: str):
    """``module`` imported; skip the test without it, fail in CI."""
    if os.environ.get("CI"):
        return importlib.import_module(module)
    return pytest.importorskip(module)

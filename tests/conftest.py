"""Fixtures shared by several test modules."""
import pytest


@pytest.fixture
def casing_builds(monkeypatch):
    """A list that grows by one at each call of ``datagen.fe.casing.casing_model`` (a cache miss)."""
    from datagen.fe import casing

    builds = []
    real = casing.casing_model

    def counting(*args, **kwargs):
        builds.append(1)
        return real(*args, **kwargs)

    monkeypatch.setattr(casing, "casing_model", counting)
    return builds

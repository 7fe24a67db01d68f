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


@pytest.fixture(scope="module")
def one_torch_thread():
    """Small models on a shared CI machine: one thread beats several spinning for busy cores."""
    import torch

    n = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(n)

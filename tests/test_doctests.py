"""The examples in the docstrings of datagen and training run, as scipy.signal's and scikit-fem's do; every public function
and class of datagen.diagnostics and of its modules' ``__all__``, and datagen.simulate and datagen.default_scenario, has one."""
import doctest
import importlib
import inspect
import pkgutil

import pytest

import datagen
import datagen.diagnostics
import training
from datagen.sim import simulate

MODULES = sorted(m.name for pkg in (datagen, training) for m in pkgutil.walk_packages(pkg.__path__, f"{pkg.__name__}."))


@pytest.mark.parametrize("name", MODULES)
def test_examples_run(name):
    result = doctest.testmod(importlib.import_module(name), optionflags=doctest.ELLIPSIS, report=False)
    assert result.failed == 0, f"{result.failed} of {result.attempted} examples failed (pytest --doctest-modules shows them)"


DIAGNOSTICS = [datagen.diagnostics] + [importlib.import_module(m.name) for m in
                                        pkgutil.iter_modules(datagen.diagnostics.__path__, "datagen.diagnostics.")]
PUBLIC = list({id(o): o for mod in DIAGNOSTICS for n in getattr(mod, "__all__", ())
               if inspect.isfunction(o := getattr(mod, n)) or n in ("NA4", "NB4", "RunKurtosis")}.values())


@pytest.mark.parametrize("obj", [*PUBLIC, simulate.simulate, simulate.default_scenario], ids=lambda o: o.__name__)
def test_public_functions_have_an_example(obj):
    assert ">>> " in (obj.__doc__ or ""), f"{obj.__module__}.{obj.__name__} has no example"

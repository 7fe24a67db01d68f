"""Reading what users write (machine presets, manifests): YAML that builds no Python object and
gives no key twice, and every problem of an input collected as ``"<path>: <reason>"``, with a
suggestion for a misspelt name. The physics (:mod:`datagen.sim`, :mod:`datagen.fe`) never reads
input files and does not import this module."""
from __future__ import annotations

import difflib

import yaml


class YAMLProblem(ValueError):
    """Text that is not plain YAML data; the message is one line."""


class Problems(list):
    """The ``"<path>: <reason>"`` lines of one input, in the order found (``root`` for an empty path).

    >>> p = Problems("machine")
    >>> p.add("", "expected a mapping"); p.add("sed", unknown_key("sed", ["seed", "name"]))
    >>> print(report("m.yaml", p))
    m.yaml: 2 problems:
      machine: expected a mapping
      sed: unknown key; did you mean 'seed'? (valid: seed, name)
    """

    def __init__(self, root: str = "(top level)"):
        super().__init__()
        self.root = root

    def add(self, path: str, reason: str) -> None:
        self.append(f"{path or self.root}: {reason}")


def report(source: str, problems) -> str:
    """``"<source>: <n> problem(s):"`` and one indented line per problem."""
    n = len(problems)
    return f"{source}: {n} problem{'s' * (n != 1)}:\n  " + "\n  ".join(problems)


def did_you_mean(word, valid) -> str:
    """``"did you mean 'x'? "`` for the closest of ``valid`` to ``word``, or ``""``."""
    close = difflib.get_close_matches(str(word), [str(v) for v in valid], n=1, cutoff=0.6)
    return f"did you mean {close[0]!r}? " if close else ""


def unknown_key(key, valid) -> str:
    """The reason for an unknown ``key`` (its path names it): a suggestion and the valid keys."""
    hint, keys = did_you_mean(key, valid), ", ".join(map(str, valid))
    return f"unknown key; {hint}(valid: {keys})" if hint else f"unknown key (valid: {keys})"


class _UniqueSafeLoader(yaml.SafeLoader):
    """``yaml.SafeLoader`` (no Python-object tags) that refuses a key given twice in one mapping."""


def _construct_mapping(loader, node, deep=False):
    seen = set()
    for key_node, _ in node.value:
        if key_node.tag == "tag:yaml.org,2002:merge":
            continue
        key = loader.construct_object(key_node, deep=True)
        try:
            if key in seen:
                raise yaml.constructor.ConstructorError("while constructing a mapping", node.start_mark,
                                                        f"found duplicate key {key!r}", key_node.start_mark)
            seen.add(key)
        except TypeError:  # an unhashable key: SafeLoader reports it
            pass
    loader.flatten_mapping(node)
    return yaml.SafeLoader.construct_mapping(loader, node, deep)


_UniqueSafeLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_mapping)


def read_yaml(text: str):
    """The data of YAML ``text``; :class:`YAMLProblem` for invalid YAML, Python tags or a repeated key.

    >>> read_yaml("a: 1\\nb: [2, 3]\\n")
    {'a': 1, 'b': [2, 3]}
    >>> read_yaml("a: 1\\na: 2\\n")
    Traceback (most recent call last):
    ...
    datagen.inputs.YAMLProblem: found duplicate key 'a' at line 2, column 1
    """
    try:
        return yaml.load(text, Loader=_UniqueSafeLoader)  # noqa: S506 - a SafeLoader subclass
    except yaml.constructor.ConstructorError as e:
        tags = " (only plain YAML data is allowed: an input cannot build Python objects)" if "python" in str(e) else ""
        raise YAMLProblem(_message(e) + tags) from None
    except yaml.YAMLError as e:
        raise YAMLProblem(f"not valid YAML: {_message(e)}") from None


def _message(e: yaml.YAMLError) -> str:
    problem = getattr(e, "problem", None) or str(e)
    mark = getattr(e, "problem_mark", None)
    return f"{problem} at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else problem

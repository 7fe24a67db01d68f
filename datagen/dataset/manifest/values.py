"""Reading one value of a manifest: a scalar in its field's unit (a number, or a string with a unit),
an integer, a name, a mapping with known keys, a distribution (``{uniform: [lo, hi]}``...) and the
range of what a distribution can produce. :class:`Reader` records each problem as
``"<field path>: <reason>"`` and returns :data:`INVALID` for the value, so that one reading reports
every problem; the parser reads the sections with it."""
from __future__ import annotations

import math
import re

from ...inputs import Problems, did_you_mean, unknown_key
from ...units import parse_quantity
from ..sampling import Choice, Distribution, Fixed, Grid, LogUniform, TruncatedNormal, Uniform
from .fields import FLOAT, FieldType

DISTRIBUTIONS = ("fixed", "uniform", "log_uniform", "truncated_normal", "choice", "grid")


def type_name(v) -> str:
    """What ``v`` is, as messages name it ("an integer", "a mapping", "null")."""
    if v is None:
        return "null"
    return {bool: "a boolean", int: "an integer", float: "a number", str: "a string", list: "a list",
            dict: "a mapping"}.get(type(v), type(v).__name__)


def num(v, unit: str = "") -> str:
    """A number (and its unit) as messages print it."""
    text = format(v, "g") if isinstance(v, float) else str(v)
    return f"{text} {unit}" if unit else text


class _Invalid:
    """Marks a value that failed; its problem is already recorded."""


INVALID = _Invalid()


class Reader:
    """Reads the values of one input and collects its problems (``problems``, in the order found); a
    value that fails is recorded and returned as :data:`INVALID`, so that reading goes on."""

    def __init__(self):
        self.problems = Problems()

    def problem(self, path: str, reason: str) -> None:
        self.problems.add(path, reason)

    def record(self, problems) -> None:
        """Record ``(path, reason)`` pairs, as the checks of :mod:`.checks` return them."""
        for path, reason in problems:
            self.problem(path, reason)

    def mapping(self, node, path: str, keys, required=()) -> dict | None:
        """``node`` as a dict with only ``keys`` (unknown ones reported with a suggestion)."""
        if not isinstance(node, dict):
            self.problem(path, f"expected a mapping with keys {', '.join(keys)}, got {type_name(node)}")
            return None
        for k in node:
            if not isinstance(k, str):
                self.problem(f"{path}.{k}" if path else str(k), f"keys must be strings, got {type_name(k)} {k!r}")
            elif k not in keys:
                self.problem(f"{path}.{k}" if path else k, unknown_key(k, keys))
        for k in required:
            if k not in node:
                self.problem(f"{path}.{k}" if path else k, "missing (required)")
        return node

    def integer(self, node, path, low=None, high=None):
        if isinstance(node, bool) or not isinstance(node, int):
            if isinstance(node, float) and node.is_integer():
                node = int(node)
            else:
                self.problem(path, f"expected an integer, got {type_name(node)} {node!r}")
                return INVALID
        if low is not None and node < low or high is not None and node > high:
            rng = f">= {low}" if high is None else f"in {low}..{high}"
            self.problem(path, f"must be {rng}, got {node}")
            return INVALID
        return node

    def string(self, node, path, pattern=None, what="a string"):
        if not isinstance(node, str) or not node.strip():
            self.problem(path, f"expected {what}, got {type_name(node)} {node!r}")
            return INVALID
        if pattern is not None and not re.fullmatch(pattern, node):
            self.problem(path, f"{node!r} must match {pattern}")
            return INVALID
        return node

    def value(self, node, path: str, ftype: FieldType):
        """One scalar of a distribution, in the manifest unit of ``ftype``."""
        if ftype.kind == "name":
            if not isinstance(node, str) or not node:
                self.problem(path, f"expected a name, got {type_name(node)} {node!r}")
                return INVALID
            return node
        if isinstance(node, str):
            try:
                si = parse_quantity(node, ftype.dimension)
            except ValueError as e:
                self.problem(path, str(e))
                return INVALID
            node = si if ftype.factor == 1 else float(f"{si / ftype.factor:.15g}")
        if isinstance(node, bool) or not isinstance(node, (int, float)):
            self.problem(path, f"expected a number, got {type_name(node)} {node!r}")
            return INVALID
        if not math.isfinite(node):
            self.problem(path, f"must be finite, got {node}")
            return INVALID
        if ftype.kind == "int":
            if float(node).is_integer():
                return int(node)
            self.problem(path, f"expected an integer, got {node!r}")
            return INVALID
        return float(node)

    def distribution(self, node, path: str, ftype: FieldType, allow_grid=True, nullable=False,
                     extra_kinds=()) -> Distribution | None | _Invalid:
        if node is None:
            if nullable:
                return None
            self.problem(path, "missing value (null)")
            return INVALID
        if isinstance(node, list):
            self.problem(path, "a list is not a distribution; write {choice: [...]} or {grid: [...]}")
            return INVALID
        if not isinstance(node, dict):
            v = self.value(node, path, ftype)
            return INVALID if v is INVALID else Fixed(v)
        kinds = [k for k in node if k in DISTRIBUTIONS or k in extra_kinds]
        valid = DISTRIBUTIONS + tuple(extra_kinds)
        others = [k for k in node if k not in kinds and not (k == "weights" and "choice" in kinds)]
        if not kinds:
            key = next(iter(node), "")
            self.problem(path, f"unknown distribution {key!r}; {did_you_mean(key, valid)}(valid: {', '.join(valid)})")
            return INVALID
        if len(kinds) > 1:
            self.problem(path, f"give one distribution, got {', '.join(kinds)}")
            return INVALID
        for k in others:
            self.problem(f"{path}.{k}", unknown_key(k, ("weights",) if kinds[0] == "choice" else (kinds[0],)))
        if others:
            return INVALID
        kind = kinds[0]
        here = f"{path}.{kind}"
        arg = node[kind]
        if ftype.kind in ("int", "name") and kind not in ("fixed", "choice", "grid"):
            self.problem(path, f"{kind} gives real numbers; an {'integer' if ftype.kind == 'int' else 'name'} "
                               f"field takes fixed, choice or grid")
            return INVALID
        if kind == "fixed":
            v = self.value(arg, here, ftype)
            return INVALID if v is INVALID else Fixed(v)
        if kind in ("uniform", "log_uniform"):
            if not isinstance(arg, list) or len(arg) != 2:
                self.problem(here, f"expected [low, high], got {arg!r}")
                return INVALID
            lo, hi = self.value(arg[0], f"{here}[0]", ftype), self.value(arg[1], f"{here}[1]", ftype)
            if INVALID in (lo, hi):
                return INVALID
            if lo > hi:
                self.problem(here, f"bounds reversed: low {num(lo)} > high {num(hi)}")
                return INVALID
            if kind == "log_uniform" and not lo > 0:
                self.problem(here, f"log_uniform needs low > 0, got {num(lo)}")
                return INVALID
            return Uniform(lo, hi) if kind == "uniform" else LogUniform(lo, hi)
        if kind == "truncated_normal":
            if not isinstance(arg, dict):
                self.problem(here, "expected {mean, std, low, high}")
                return INVALID
            self.mapping(arg, here, ("mean", "std", "low", "high"), required=("mean", "std"))
            if any(k not in ("mean", "std", "low", "high") for k in arg) or "mean" not in arg or "std" not in arg:
                return INVALID
            vals = {k: self.value(arg[k], f"{here}.{k}", ftype) for k in arg}
            if INVALID in vals.values():
                return INVALID
            lo, hi = vals.get("low", -math.inf), vals.get("high", math.inf)
            if not vals["std"] > 0:
                self.problem(f"{here}.std", f"must be > 0, got {num(vals['std'])}")
                return INVALID
            if not lo < hi:
                self.problem(here, f"bounds reversed: low {num(lo)} >= high {num(hi)}")
                return INVALID
            return TruncatedNormal(vals["mean"], vals["std"], lo, hi)
        # choice, grid
        values = self.values(arg, here, ftype, "values")
        if values is INVALID:
            return INVALID
        if kind == "grid":
            if not allow_grid:
                self.problem(path, "grid is not available here (the value is drawn several times per sample); "
                                   "use choice")
                return INVALID
            return Grid(tuple(values))
        weights = node.get("weights")
        if weights is None:
            return Choice(tuple(values))
        if not isinstance(weights, list) or len(weights) != len(values):
            self.problem(f"{path}.weights", f"expected a list of {len(values)} weights, one per value")
            return INVALID
        w = [self.value(x, f"{path}.weights[{j}]", FLOAT) for j, x in enumerate(weights)]
        if INVALID in w:
            return INVALID
        if any(x < 0 for x in w) or not sum(w) > 0:
            self.problem(f"{path}.weights", "weights must be >= 0 with a positive sum")
            return INVALID
        total = sum(w)
        return Choice(tuple(values), tuple(x / total for x in w))

    def check_range(self, path: str, dist, unit: str = "", gt=None, ge=None, lt=None, le=None, what=""):
        """Report when any value ``dist`` can produce violates the bounds."""
        if dist is None or dist is INVALID:
            return True
        lo, hi = dist.support()
        if isinstance(lo, str):
            return True
        text = f" ({what})" if what else ""
        shown = "" if isinstance(dist, Fixed) else f"; {dist} reaches "
        fails = []
        if gt is not None and not lo > gt:
            fails.append((f"must be > {num(gt, unit)}{text}", lo))
        if ge is not None and not lo >= ge:
            fails.append((f"must be >= {num(ge, unit)}{text}", lo))
        if lt is not None and not hi < lt:
            fails.append((f"must be < {num(lt, unit)}{text}", hi))
        if le is not None and not hi <= le:
            fails.append((f"must be <= {num(le, unit)}{text}", hi))
        for reason, v in fails:
            self.problem(path, f"{reason}{shown}{num(v, unit)}" if shown else f"{reason}, got {num(v, unit)}")
        return not fails

    def values(self, node, path: str, ftype, what: str):
        """The values of a non-empty list (each checked as ``ftype``), or INVALID with the problems recorded."""
        if not isinstance(node, list) or not node:
            self.problem(path, f"expected a non-empty list of {what}, got {type_name(node)} {node!r}")
            return INVALID
        values = [self.value(v, f"{path}[{j}]", ftype) for j, v in enumerate(node)]
        return INVALID if INVALID in values else values

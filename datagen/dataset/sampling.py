"""Distributions and the sample plan: ``plan(manifest) -> list[SampleSpec]``.

Determinism: the parameters of sample ``i`` are drawn from ``numpy.random.default_rng([seed, i, 1])``
(the simulator draws its own streams from ``SeedSequence([seed, i])``; the trailing ``1`` keeps the two
apart), in a fixed order: operating conditions, faults, noise, randomized machine parameters, then the
interference tones. So ``sample(manifest, i) == plan(manifest)[i]`` and any sample can be regenerated
alone. Split assignment uses one permutation per class from ``default_rng([seed, class, 2])``.

Layout: sample indices interleave the classes in proportion to their counts (class ``c``'s ``k``-th
sample sits at ``(k + 1/2) / n_c`` of the way through the plan), so any prefix of the plan is nearly
balanced. ``grid`` distributions take their values from the position ``k`` of a sample within its
class; several grids in one class form a Cartesian product, the first grid varying fastest.

Degradation runs (``progression``): sample ``i`` is step ``s = i % S`` (class ``s``) of run
``k = i // S``, ``S`` classes; whole runs go to the splits (one permutation of the runs from
``default_rng([seed, 0, 3])``), and the randomized machine parameters of run ``k`` are drawn from
``default_rng([seed, k, 4])`` so that every step of a run is the same machine.
"""
from __future__ import annotations

import abc
import dataclasses
import math
from dataclasses import dataclass

import numpy as np
from scipy.special import ndtr, ndtri

from ..sim.scenario import LoadProfile, Scenario, SpeedProfile
from .spec import Interference, NoiseSpec, SampleSpec, ShaftOrder

# ------------------------------------------------------------------------------------ distributions


def _fmt(v) -> str:
    return format(v, "g") if isinstance(v, float) else str(v)


class Distribution(abc.ABC):
    """A one-dimensional distribution. ``support()`` is the closed interval every draw lies in."""

    kind = ""
    is_grid = False

    @abc.abstractmethod
    def draw(self, rng: np.random.Generator):
        """See the subclasses."""

    @abc.abstractmethod
    def support(self) -> tuple[float, float]:
        """See the subclasses."""

    def outcomes(self) -> tuple | None:
        """The possible values of a discrete distribution, None for a continuous one."""
        return None

    @abc.abstractmethod
    def scaled(self, factor: float) -> "Distribution":
        """See the subclasses."""

    @abc.abstractmethod
    def to_dict(self):
        """See the subclasses."""


def _scale(v, factor):
    return v if factor == 1 or isinstance(v, (str, bool)) else float(f"{v * factor:.15g}")


@dataclass(frozen=True)
class Fixed(Distribution):
    value: object
    kind = "fixed"

    def draw(self, rng):
        return self.value

    def support(self):
        return self.value, self.value

    def outcomes(self):
        return (self.value,)

    def scaled(self, factor):
        return Fixed(_scale(self.value, factor))

    def to_dict(self):
        return {"fixed": self.value}

    def __str__(self):
        return _fmt(self.value)


@dataclass(frozen=True)
class Uniform(Distribution):
    low: float
    high: float
    kind = "uniform"

    def draw(self, rng):
        return float(rng.uniform(self.low, self.high))

    def support(self):
        return self.low, self.high

    def scaled(self, factor):
        lo, hi = sorted((_scale(self.low, factor), _scale(self.high, factor)))
        return Uniform(lo, hi)

    def to_dict(self):
        return {"uniform": [self.low, self.high]}

    def __str__(self):
        return f"uniform [{_fmt(self.low)}, {_fmt(self.high)}]"


@dataclass(frozen=True)
class LogUniform(Distribution):
    low: float
    high: float
    kind = "log_uniform"

    def draw(self, rng):
        return float(min(max(math.exp(rng.uniform(math.log(self.low), math.log(self.high))), self.low), self.high))

    def support(self):
        return self.low, self.high

    def scaled(self, factor):
        return LogUniform(_scale(self.low, factor), _scale(self.high, factor))

    def to_dict(self):
        return {"log_uniform": [self.low, self.high]}

    def __str__(self):
        return f"log_uniform [{_fmt(self.low)}, {_fmt(self.high)}]"


@dataclass(frozen=True)
class TruncatedNormal(Distribution):
    """Normal(mean, std) restricted to [low, high] (either may be infinite), drawn by inverse CDF."""

    mean: float
    std: float
    low: float = -math.inf
    high: float = math.inf
    kind = "truncated_normal"

    def draw(self, rng):
        a, b = (self.low - self.mean) / self.std, (self.high - self.mean) / self.std
        flip = a > 0  # work in the lower tail, where the normal CDF keeps its precision
        if flip:
            a, b = -b, -a
        pa, pb = ndtr(a), ndtr(b)
        x = float(np.clip(ndtri(pa + rng.uniform() * (pb - pa)), a, b))
        return float(min(max(self.mean + self.std * (-x if flip else x), self.low), self.high))

    def support(self):
        return self.low, self.high

    def scaled(self, factor):
        lo, hi = sorted((_scale(self.low, factor), _scale(self.high, factor)))
        return TruncatedNormal(_scale(self.mean, factor), _scale(self.std, abs(factor)), lo, hi)

    def to_dict(self):
        return {"truncated_normal": {"mean": self.mean, "std": self.std, "low": _json_float(self.low),
                                     "high": _json_float(self.high)}}

    def __str__(self):
        return (f"truncated_normal (mean {_fmt(self.mean)}, std {_fmt(self.std)}) "
                f"on [{_fmt(self.low)}, {_fmt(self.high)}]")


def _json_float(v):
    return None if math.isinf(v) else v


@dataclass(frozen=True)
class Choice(Distribution):
    values: tuple
    weights: tuple | None = None  # normalised; None: equal
    kind = "choice"

    def draw(self, rng):
        if self.weights is None:
            return self.values[int(rng.integers(len(self.values)))]
        return self.values[int(rng.choice(len(self.values), p=self.weights))]

    def support(self):
        return min(self.values), max(self.values)

    def outcomes(self):
        return self.values

    def scaled(self, factor):
        return Choice(tuple(_scale(v, factor) for v in self.values), self.weights)

    def to_dict(self):
        out = {"choice": list(self.values)}
        if self.weights is not None:
            out["weights"] = list(self.weights)
        return out

    def __str__(self):
        return "choice [" + ", ".join(map(_fmt, self.values)) + "]"


@dataclass(frozen=True)
class Grid(Distribution):
    """Values cycled over the samples of a class (not drawn): each appears equally often."""

    values: tuple
    kind = "grid"
    is_grid = True

    def draw(self, rng):
        raise TypeError("a grid is not drawn; use value(index)")

    def value(self, index: int):
        return self.values[index % len(self.values)]

    def support(self):
        return min(self.values), max(self.values)

    def outcomes(self):
        return self.values

    def scaled(self, factor):
        return Grid(tuple(_scale(v, factor) for v in self.values))

    def to_dict(self):
        return {"grid": list(self.values)}

    def __str__(self):
        return "grid [" + ", ".join(map(_fmt, self.values)) + "]"


@dataclass(frozen=True)
class Scaled(Distribution):
    """``nominal * factor`` with ``factor`` drawn (randomize ``relative`` and ``scale``)."""

    nominal: float
    factor: Distribution
    kind = "scaled"

    @property
    def is_grid(self):
        return self.factor.is_grid

    def draw(self, rng):
        return float(self.nominal * self.factor.draw(rng))

    def value(self, index):
        return float(self.nominal * self.factor.value(index))

    def support(self):
        lo, hi = self.factor.support()
        return tuple(sorted((self.nominal * lo, self.nominal * hi)))

    def outcomes(self):
        out = self.factor.outcomes()
        return None if out is None else tuple(self.nominal * v for v in out)

    def scaled(self, factor):
        return Scaled(_scale(self.nominal, factor), self.factor)

    def to_dict(self):
        return {"scaled": {"nominal": self.nominal, "factor": self.factor.to_dict()}}

    def __str__(self):
        return f"{_fmt(self.nominal)} x {self.factor}"


# ------------------------------------------------------------------------------------------ plan


def plan(manifest) -> list[SampleSpec]:
    """Every sample of ``manifest`` in index order (deterministic)."""
    return [sample(manifest, i) for i in range(manifest.n_samples)]


def sample(manifest, i: int) -> SampleSpec:
    """Sample ``i`` of ``manifest``, computed alone; equal to ``plan(manifest)[i]``."""
    n = manifest.n_samples
    if not 0 <= i < n:
        raise IndexError(f"sample index {i} outside 0..{n - 1}")
    lay = _layout(manifest)
    c, k = int(lay.cls[i]), int(lay.k[i])
    cls = manifest.classes[c]
    values = draw_values(manifest, c, k, np.random.default_rng([manifest.seed, i, 1]))
    split = lay.split[i]
    held = manifest.splits.held_out
    if held is not None and held.selects(values):
        split = held.split
    spec = _spec(manifest, i, cls, values, split)
    if manifest.progression is None:
        return spec
    run_rng = np.random.default_rng([manifest.seed, k, 4])
    machine = {r.path: _plain(r.dist.value(k) if r.dist.is_grid else r.dist.draw(run_rng)) for r in manifest.randomize}
    return dataclasses.replace(spec, machine_overrides=spec.machine_overrides | machine, run_id=f"run-{k:04d}", step=c)


def manifest_hash(manifest) -> str:
    """sha256 of the resolved manifest (see :func:`datagen.dataset.manifest.manifest_hash`)."""
    from .manifest import manifest_hash as _hash

    return _hash(manifest)


def split_counts(manifest) -> dict[str, dict[str, int]]:
    """``{class name: {split: count}}`` over the whole plan."""
    out = {c.name: {s: 0 for s in manifest.split_names} for c in manifest.classes}
    for s in plan(manifest):
        out[s.label_name][s.split] += 1
    return out


def slots(manifest, c: int) -> list[tuple[str, Distribution]]:
    """The distributions of class ``c`` in drawing order, keyed by the name their value is stored under."""
    cache = manifest._cache.setdefault("slots", {})
    if c not in cache:
        oc, noise = manifest.conditions, manifest.noise
        out = [("speed_hz", oc.speed_hz), ("load_nm", oc.load_nm)]
        out += [(k, d) for k, d in (("radial_load_n", oc.radial_load_n), ("end_speed_hz", oc.end_speed_hz),
                                    ("speed_amplitude", oc.speed_amplitude),
                                    ("speed_frequency_hz", oc.speed_frequency_hz),
                                    ("load_amplitude", oc.load_amplitude),
                                    ("load_frequency_hz", oc.load_frequency_hz)) if d is not None]
        for j, fault in enumerate(manifest.classes[c].faults):
            out += [(f"faults[{j}].{name}", d) for name, d in fault.fields.items()]
        out += [(k, d) for k, d in (("gain", noise.gain),
                                    ("coloured_level", noise.coloured_level),
                                    ("coloured_exponent", noise.coloured_exponent),
                                    ("interference_count", noise.interference_count),
                                    ("line_frequency_hz", noise.line_frequency_hz),
                                    ("line_amplitude", noise.line_amplitude)) if d is not None]
        out += [(f"machine.{r.path}", r.dist) for r in manifest.randomize]
        cache[c] = out
    return cache[c]


def draw_values(manifest, c: int, k: int, rng: np.random.Generator) -> dict:
    """The drawn value of every slot of class ``c`` for its ``k``-th sample (manifest units), the
    interference tones under ``"tones"``, the line frequency and its harmonics under ``"line"`` and the
    shaft orders under ``"shaft_orders"``."""
    items = slots(manifest, c)
    index, values = k, {}
    grid_values = {}
    for name, dist in items:  # grids: mixed-radix digits of k, the first grid fastest
        if dist.is_grid:
            size = len(dist.outcomes())
            grid_values[name] = dist.value(index % size)
            index //= size
    for name, dist in items:
        values[name] = grid_values[name] if name in grid_values else _plain(dist.draw(rng))
    tones = []
    noise = manifest.noise
    for _ in range(int(values.get("interference_count", 0))):
        f = _plain(noise.interference_frequency_hz.draw(rng))
        a = _plain(noise.interference_amplitude.draw(rng))
        tones.append(Interference(f, a, float(rng.uniform(0.0, 2.0 * math.pi))))
    values["tones"] = tuple(tones)
    values["line"] = line_harmonics(values.get("line_frequency_hz"), values.get("line_amplitude"),
                                    noise.line_harmonics, rng)
    values["shaft_orders"] = tuple(ShaftOrder(order, _plain(noise.shaft_order_amplitude.draw(rng)))
                                   for order in noise.shaft_orders or ())
    return values


def line_harmonics(frequency_hz, amplitude, harmonics, rng: np.random.Generator) -> tuple[Interference, ...]:
    """The line frequency and its harmonics ``k = 1..harmonics`` as tones of peak ``amplitude / k``,
    each of a random phase; none without a line frequency."""
    if frequency_hz is None:
        return ()
    return tuple(Interference(k * frequency_hz, amplitude / k, float(rng.uniform(0.0, 2.0 * math.pi)))
                 for k in range(1, harmonics + 1))


def _plain(v):
    if isinstance(v, (np.integer,)):
        return int(v)
    if isinstance(v, np.floating):
        return float(v)
    return v


@dataclass(frozen=True)
class _Layout:
    cls: np.ndarray  # class of each sample index
    k: np.ndarray  # position within its class
    split: list  # split by fractions (before held-out conditions)


def _layout(manifest) -> _Layout:
    if "layout" in manifest._cache:
        return manifest._cache["layout"]
    if manifest.progression is not None:
        manifest._cache["layout"] = _run_layout(manifest)
        return manifest._cache["layout"]
    counts = [c.count for c in manifest.classes]
    cls = np.concatenate([np.full(n, c, dtype=np.int64) for c, n in enumerate(counts)])
    k = np.concatenate([np.arange(n, dtype=np.int64) for n in counts])
    key = (2 * k + 1) / (2 * np.repeat(np.array(counts, dtype=np.int64), counts))
    order = np.lexsort((cls, key))
    split_of = {}
    fractions = manifest.splits.fractions
    names = list(fractions)
    for c, n in enumerate(counts):
        perm = np.random.default_rng([manifest.seed, c, 2]).permutation(n)
        sizes = apportion(n, [fractions[s] for s in names])
        labels = np.repeat(np.arange(len(names)), sizes)
        assigned = np.empty(n, dtype=np.int64)
        assigned[perm] = labels
        split_of[c] = assigned
    lay = _Layout(cls[order], k[order], [names[split_of[int(c)][int(j)]] for c, j in zip(cls[order], k[order])])
    manifest._cache["layout"] = lay
    return lay


def _run_layout(manifest) -> _Layout:
    """Run-major order: sample ``i`` is step ``i % S`` of run ``i // S``; splits assigned per run."""
    n_steps, n_runs = len(manifest.classes), manifest.progression.runs
    names = list(manifest.splits.fractions)
    sizes = apportion(n_runs, [manifest.splits.fractions[s] for s in names])
    of_run = np.empty(n_runs, dtype=np.int64)
    of_run[np.random.default_rng([manifest.seed, 0, 3]).permutation(n_runs)] = np.repeat(np.arange(len(names)), sizes)
    i = np.arange(n_steps * n_runs)
    return _Layout(i % n_steps, i // n_steps, [names[of_run[r]] for r in i // n_steps])


def apportion(total: int, weights) -> list[int]:
    """Integers summing to ``total`` in proportion to ``weights`` (largest remainder, ties in order)."""
    w = np.asarray(weights, dtype=float)
    quota = total * w / w.sum()
    base = np.floor(quota + 1e-9).astype(int)
    rest = total - int(base.sum())
    frac = quota - base
    for j in sorted(range(len(w)), key=lambda j: (-round(frac[j], 9), j))[:rest]:
        base[j] += 1
    return [int(b) for b in base]


def _spec(manifest, i: int, cls, values: dict, split: str) -> SampleSpec:
    speed = SpeedProfile(values["speed_hz"], manifest.conditions.speed_kind, values.get("end_speed_hz"),
                         values.get("speed_amplitude", 0.0), values.get("speed_frequency_hz", 0.0))
    load = LoadProfile(values["load_nm"], manifest.conditions.load_kind, values.get("load_amplitude", 0.0),
                       values.get("load_frequency_hz", 0.0))
    faults = [fault.build({name: values[f"faults[{j}].{name}"] for name in fault.fields})
              for j, fault in enumerate(cls.faults)]
    noise = NoiseSpec(values.get("gain", 1.0), values.get("coloured_level", 0.0),
                      values.get("coloured_exponent", 1.0), values["tones"], values["line"], values["shaft_orders"])
    overrides = dict(manifest.sample_overrides)
    if "radial_load_n" in values:
        overrides["operating.radial_load_n"] = values["radial_load_n"]
    for r in manifest.randomize:
        overrides[r.path] = values[f"machine.{r.path}"]
    return SampleSpec(
        index=i, sample_id=f"{manifest.name}-{i:07d}", split=split, label=cls.label, label_name=cls.name,
        machine=manifest.machine, machine_overrides=overrides, scenario=Scenario(speed, load, tuple(faults)),
        duration_s=manifest.duration_s, noise=noise, seed=manifest.seed, fidelity=manifest.fidelity,
        virtual_sensor=manifest.virtual_sensor)


__all__ = ["Distribution", "Fixed", "Uniform", "LogUniform", "TruncatedNormal", "Choice", "Grid", "Scaled",
           "plan", "sample", "split_counts", "apportion", "manifest_hash"]

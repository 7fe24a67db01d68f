"""What one sample of a dataset is: the contract between sampling, the runner and storage."""
from __future__ import annotations

from dataclasses import dataclass, field

from ..sim.scenario import Scenario

SPLITS = ("train", "validation", "test")  # Hugging Face's names, in the order the index, card and reader list them
SPLIT_ALIASES = {"val": "validation"}  # other names of a split, accepted in manifests and on the command line


def split_name(name: str) -> str:
    """The split ``name`` stands for: an alias (``val``) as its split, any other name as it is."""
    return SPLIT_ALIASES.get(name, name)


@dataclass(frozen=True)
class Interference:
    """A narrowband tone added to the sensor signal (electrical line, other machinery)."""

    frequency_hz: float
    amplitude: float  # m/s^2, peak
    phase: float = 0.0  # rad


@dataclass(frozen=True)
class ShaftOrder:
    """A tone following the input shaft at ``order`` times its speed (phase drawn with the noise)."""

    order: float
    amplitude: float  # m/s^2, peak


@dataclass(frozen=True)
class NoiseSpec:
    """Measurement-chain effects drawn per sample and added to the simulated acceleration, in absolute
    units: the same background whatever the class (none scales with the recording's own power)."""

    gain: float = 1.0  # sensor gain error (multiplies the signal)
    coloured_level: float = 0.0  # m/s^2 rms of the coloured background noise
    coloured_exponent: float = 1.0  # PSD ~ 1/f^exponent
    interference: tuple[Interference, ...] = ()
    line: tuple[Interference, ...] = ()  # the line frequency and its harmonics
    shaft_orders: tuple[ShaftOrder, ...] = ()


@dataclass(frozen=True)
class SampleSpec:
    """One recording of a dataset, fully determined: the runner needs nothing else.

    Random streams of the simulation come from ``numpy.random.SeedSequence([seed, index])``
    (the manifest seed and the sample index), so a sample is the same whatever the job count,
    backend, chunking or order.
    """

    index: int
    sample_id: str
    split: str
    label: int
    label_name: str
    machine: str  # preset name or path
    machine_overrides: dict = field(default_factory=dict)  # dotted path -> value, randomization included
    scenario: Scenario = None
    duration_s: float = 1.0
    noise: NoiseSpec = NoiseSpec()
    seed: int = 0  # the manifest seed
    fidelity: str = "lpm"  # datagen.sim.simulate.Settings.fidelity
    virtual_sensor: str = "recovery"  # and .virtual_sensor
    run_id: str = "none"  # degradation runs: the run a recording belongs to
    step: int = 0  # and its position in that run

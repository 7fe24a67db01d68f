"""The result of one simulation run."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass
class Recording:
    """Signals at the output rate ``fs`` (Hz).

    ``accel`` maps sensor name to acceleration (m/s^2, float64), the machine's first sensor first;
    ``tacho`` is a once-per-revolution pulse train (1 during a pulse, else 0) of the tacho shaft;
    ``labels`` holds ``fault_type, fault_component, fault_extent, fault_size_mm, fault_depth_mm,
    fault_severity, speed_hz, load_nm``; ``params`` every resolved machine and scenario parameter
    (JSON-serialisable); ``diagnostics`` internal quantities (mean mesh force, static deflections...);
    ``checks`` the simulator's self-check of what the labels claim: ``fault_visibility`` (>= 0, 0 when
    healthy: rms of the faulty element's force change caused by the defect over the rms of that
    element's dynamic force) and ``signal_rms`` (m/s^2, rms of the primary sensor before any noise);
    a missing key is unknown (NaN downstream).
    """

    fs: float
    accel: dict[str, np.ndarray]
    tacho: np.ndarray
    labels: dict
    params: dict
    seed: int | list[int]  # the seed, or the entropy of the SeedSequence given
    diagnostics: dict = field(default_factory=dict)
    checks: dict = field(default_factory=dict)  # fault_visibility, signal_rms (see datagen.sim.simulate)

    @property
    def primary(self) -> np.ndarray:
        return next(iter(self.accel.values()))

    @property
    def duration(self) -> float:
        return len(self.tacho) / self.fs

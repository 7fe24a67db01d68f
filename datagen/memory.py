"""Memory estimates, so that a recording too long for the memory is refused before it is simulated (a
one-line error with the estimate) rather than ending in a MemoryError."""
from __future__ import annotations

import os

# float64 copies of each output channel (sensors and tacho) held at once, simulator and writer together
# (about 19 bytes per sample and channel measured on the default machine), and the model beside them
BYTES_PER_OUTPUT_SAMPLE = 3 * 8
MODEL_BYTES = 512 * 2**20
GIB = 2**30


def recording_bytes(n_sensors: int, fs_out: float, duration_s: float) -> float:
    """Peak bytes of simulating and writing one recording of ``duration_s`` (an upper estimate)."""
    return MODEL_BYTES + duration_s * fs_out * (n_sensors + 1) * BYTES_PER_OUTPUT_SAMPLE


def available_bytes() -> float | None:
    """Bytes of memory available to a new allocation (Linux: MemAvailable; else the physical memory)."""
    try:
        with open("/proc/meminfo") as f:
            return next(float(line.split()[1]) * 1024 for line in f if line.startswith("MemAvailable:"))
    except (OSError, StopIteration, ValueError):
        pass
    try:
        return float(os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE"))
    except (AttributeError, ValueError, OSError):
        return None

"""Nominal kinematics of the operating conditions: input shaft angle, speed and acceleration, load torque."""
from __future__ import annotations

import numpy as np

from .scenario import LoadProfile, SpeedProfile


class SpeedProfiles:
    """Closed forms of the input shaft's nominal angle ``theta(t) = 2 pi int_0^t f``; a ramp runs over
    ``[0, duration]`` and holds its end speeds outside it (the settling time before 0 included)."""

    def __init__(self, speed: SpeedProfile, load: LoadProfile, duration: float):
        self.speed, self.load_profile, self.duration = speed, load, duration

    def frequency(self, t: np.ndarray) -> np.ndarray:
        s = self.speed
        if s.kind == "ramp":
            return s.speed_hz + (s.end_speed_hz - s.speed_hz) * np.clip(t / self.duration, 0.0, 1.0)
        if s.kind == "fluctuating":
            return s.speed_hz * (1 + s.amplitude * np.sin(2 * np.pi * s.frequency_hz * t))
        return np.full_like(np.asarray(t, float), s.speed_hz)

    def angle(self, t: np.ndarray) -> np.ndarray:
        s, t = self.speed, np.asarray(t, float)
        if s.kind == "ramp":
            T, df = self.duration, s.end_speed_hz - s.speed_hz
            tc = np.clip(t, 0.0, T)
            return 2 * np.pi * (s.speed_hz * t + df * tc**2 / (2 * T) + df * (t - tc))
        if s.kind == "fluctuating":
            w = 2 * np.pi * s.frequency_hz
            return 2 * np.pi * s.speed_hz * (t + s.amplitude * (1 - np.cos(w * t)) / w)
        return 2 * np.pi * s.speed_hz * t

    def acceleration(self, t: np.ndarray) -> np.ndarray:
        """Angular acceleration of the input shaft (rad/s^2)."""
        s, t = self.speed, np.asarray(t, float)
        if s.kind == "ramp":
            inside = (t >= 0) & (t <= self.duration)
            return np.where(inside, 2 * np.pi * (s.end_speed_hz - s.speed_hz) / self.duration, 0.0)
        if s.kind == "fluctuating":
            w = 2 * np.pi * s.frequency_hz
            return 2 * np.pi * s.speed_hz * s.amplitude * w * np.cos(w * t)
        return np.zeros_like(t)

    def load(self, t: np.ndarray) -> np.ndarray:
        p, t = self.load_profile, np.asarray(t, float)
        if p.kind == "fluctuating":
            return p.load_nm * (1 + p.amplitude * np.sin(2 * np.pi * p.frequency_hz * t))
        return np.full_like(t, p.load_nm)

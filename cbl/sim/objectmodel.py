"""The object model F of the paper: what the robot remembers of the target it has seen.

Percepts (triangulated positions and radii, robot frame) go into a small ring buffer at a
fixed period; the context features are the latest percept's position and volume, the
least-squares velocity over a short window, and the discrete features derived from those;
a feature not perceived yet is None. Nothing here reads the simulator: only percepts come in.
"""

from __future__ import annotations

import math
import numpy as np

HISTORY = 64


class ObjectModel:
    def __init__(self, sample_s: float, window_s: float, still_speed: float, large_volume: float):
        self.sample_s, self.window_s = sample_s, window_s
        self.still_speed, self.large_volume = still_speed, large_volume
        self._t = np.zeros(HISTORY)
        self._x = np.zeros((HISTORY, 3))
        self._n = 0  # percepts recorded this episode
        self.position = np.full(3, math.nan)
        self.radius = math.nan
        self.last_sample = -math.inf

    def reset(self) -> None:
        self._n = 0
        self.position = np.full(3, math.nan)
        self.radius = math.nan
        self.last_sample = -math.inf

    def due(self, t: float) -> bool:
        return t - self.last_sample >= self.sample_s - 1e-9

    def record(self, t: float, x: np.ndarray | None, radius: float) -> None:
        """A percept at time ``t``: position (robot frame) and radius, or x None if unseen."""
        self.last_sample = t
        if x is None:
            return
        k = self._n % HISTORY
        self._t[k] = t
        self._x[k] = x
        self._n += 1
        self.position = x.copy()
        self.radius = radius

    def velocity(self) -> np.ndarray:
        """Least-squares slope of the positions seen within the window before the latest;
        nan until two percepts at least half a window apart."""
        n = min(self._n, HISTORY)
        if n < 2:
            return np.full(3, math.nan)
        idx = [(self._n - 1 - i) % HISTORY for i in range(n)]
        times = self._t.tolist()  # (indexing the array per item costs ten times more)
        t_last = times[idx[0]]
        keep = [i for i in idx if t_last - times[i] <= self.window_s + 1e-9]
        if t_last - min([times[i] for i in keep]) < 0.5 * self.window_s - 1e-9:
            return np.full(3, math.nan)
        t, x = self._t[keep], self._x[keep]
        tc = t - np.add.reduce(t) / t.size  # t.mean() and x.mean(axis=0), as numpy computes
        xc = x - np.add.reduce(x, axis=0) / t.size  # them, without their Python wrappers
        return (tc @ xc) / (tc @ tc)

    def features(self) -> dict[str, np.ndarray | str | None]:
        """position, velocity, volume, locale, scale, motion; None where not yet perceived."""
        v = self.velocity()
        vol = 4.0 / 3.0 * math.pi * self.radius ** 3
        x = self.position
        seen = not math.isnan(x[1])
        moving = not math.isnan(v[1])
        return {
            "position": x.copy() if seen else None,
            "velocity": v if moving else None,
            "volume": np.array([vol]) if seen else None,
            "locale": ("left" if x[1] < 0.0 else "right") if seen else None,
            "scale": ("large" if vol > self.large_volume else "small") if seen else None,
            "motion": (("still" if abs(v[1]) < self.still_speed else "left" if v[1] < 0.0
                        else "right") if moving else None),
        }

"""Sample a generalised trajectory (times x dimensions) for the controllers."""

from bisect import bisect_right
from typing import Sequence

import numpy as np


class TrajectorySampler:
    """Linear interpolation of a GMR trajectory and its finite-difference velocity.

    Before the first time the first row is held, after the last time the last row (the
    hold phase of the grasp), with zero velocity. :meth:`sample` runs every control period,
    so the segment is found with :func:`bisect.bisect_right` on a list of floats and the
    row interpolated as ``means[i] + w * (means[i + 1] - means[i])`` from precomputed
    differences (numpy's per-call cost dominates on 13-element rows).
    """

    def __init__(self, times: Sequence[float], means: list[Sequence[float]],
                 names: Sequence[str]) -> None:
        times = np.asarray(times, dtype=float)
        means = np.asarray(means, dtype=float)
        if times.ndim != 1 or times.size < 2 or np.any(np.diff(times) <= 0):
            raise ValueError('trajectory times must be a strictly increasing 1-D array')
        if means.shape != (times.size, len(names)):
            raise ValueError(f'means must have shape ({times.size}, {len(names)}), '
                             f'not {means.shape}')
        if not np.all(np.isfinite(means)):
            raise ValueError('trajectory contains NaN or inf')
        self.times = times
        self.means = means
        self.names = list(names)
        self.velocities = np.gradient(means, times, axis=0)
        self.duration = float(times[-1] - times[0])
        self._t = times.tolist()
        self._t0, self._t1 = self._t[0], self._t[-1]
        self._steps = np.diff(means, axis=0)
        self._inv = (1.0 / np.diff(times)).tolist()
        self._zero = np.zeros(len(self.names))

    def index(self, name: str) -> int:
        """Column of dimension ``name``."""
        return self.names.index(name)

    def sample(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """Return (value, velocity) rows at time ``t`` (s from the trajectory start).

        Both are new arrays the caller may modify.
        """
        t = float(t) + self._t0
        if t <= self._t0:
            return self.means[0].copy(), self._zero.copy()
        if t >= self._t1:
            return self.means[-1].copy(), self._zero.copy()
        i = bisect_right(self._t, t) - 1
        w = (t - self._t[i]) * self._inv[i]
        return self.means[i] + w * self._steps[i], self.velocities[i].copy()

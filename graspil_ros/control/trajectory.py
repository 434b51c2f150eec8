"""Sample a generalised trajectory (times x dimensions) for the controllers."""

import numpy as np


class TrajectorySampler:
    """Linear interpolation of a GMR trajectory and its finite-difference velocity.

    Before the first time the first row is held, after the last time the last row (the
    hold phase of the grasp), with zero velocity.
    """

    def __init__(self, times, means, names):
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

    def index(self, name):
        """Column of dimension ``name``."""
        return self.names.index(name)

    def sample(self, t):
        """Return (value, velocity) rows at time ``t`` (s from the trajectory start)."""
        t = float(t) + self.times[0]
        if t <= self.times[0]:
            return self.means[0].copy(), np.zeros(len(self.names))
        if t >= self.times[-1]:
            return self.means[-1].copy(), np.zeros(len(self.names))
        i = int(np.searchsorted(self.times, t, side='right')) - 1
        w = (t - self.times[i]) / (self.times[i + 1] - self.times[i])
        value = (1.0 - w) * self.means[i] + w * self.means[i + 1]
        return value, self.velocities[i].copy()

"""PD position control, equation (4): tau_p* = K_p (phi_d - phi_a) + K_d (dphi_d - dphi_a)."""

from typing import Sequence

import numpy as np
from numpy.typing import ArrayLike


class PDController:
    """Diagonal-gain PD law over a joint vector.

    ``kp`` and ``kd`` are scalars or per-joint arrays (N m/rad, N m s/rad).
    """

    def __init__(self, kp: ArrayLike, kd: ArrayLike, n: int | None = None) -> None:
        kp = np.asarray(kp, dtype=float)
        kd = np.asarray(kd, dtype=float)
        if n is None:
            n = max(kp.size, kd.size)
        self.kp = np.broadcast_to(kp, (n,)).copy()
        self.kd = np.broadcast_to(kd, (n,)).copy()
        if np.any(self.kp < 0) or np.any(self.kd < 0):
            raise ValueError('PD gains must be >= 0')
        self._out = np.zeros(n)

    def torques(self, q_desired: Sequence[float], qd_desired: Sequence[float], q: np.ndarray,
                qd: np.ndarray) -> np.ndarray:
        """Return tau_p* of equation (4) (a new array)."""
        return self.kp * (np.asarray(q_desired) - q) + self.kd * (np.asarray(qd_desired) - qd)

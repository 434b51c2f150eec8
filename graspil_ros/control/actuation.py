"""From 20 joint torques to 9 motor torques, and equation (6) u = tau_p + tau_f.

The coupled hand moves its joints as ``q = C a`` (``C``: joints x actuators coupling
matrix, e.g. a ratio of 1 for a DIP joint coupled to its PIP). By virtual work a motor
torque is ``tau_a = C^T tau_q``: the paper's "summing up related torques" (with ratio 1
it is exactly the sum). Torques are then saturated at the motor limits.
"""

from typing import Sequence

import numpy as np


def motor_torques(coupling: np.ndarray, tau_joints: np.ndarray) -> np.ndarray:
    """Return ``C^T tau`` (n_actuators,) for joint torques ``tau`` (n_joints,)."""
    return np.asarray(coupling).T @ np.asarray(tau_joints)


def saturate(u: np.ndarray, limits: Sequence[float]) -> tuple[np.ndarray, int]:
    """Clip ``u`` to +-limits; return (clipped, number of saturated entries)."""
    limits = np.asarray(limits, dtype=float)
    clipped = np.clip(u, -limits, limits)
    return clipped, int(np.count_nonzero(clipped != u))


def command(coupling: np.ndarray, tau_p: np.ndarray, tau_f: np.ndarray,
            limits: Sequence[float]) -> tuple[np.ndarray, int]:
    """Equation (6): ``u = C^T tau_p* + C^T tau_f*``, saturated; returns (u, n_saturated)."""
    tau = np.asarray(tau_p, dtype=float)
    if tau_f is not None:
        tau = tau + tau_f
    return saturate(motor_torques(coupling, tau), limits)

"""Glove joint angles -> the 9 actuated joints of the simulated hand (deterministic mapping).

Each actuator's target is a weighted sum of glove joint angles plus an offset, clipped to the
actuator's range: ``q_a = clip(sum_s w_as * phi_s + b_a, low_a, high_a)``. The table is
:data:`DEFAULT_MAPPING` (the hand_mapper node reads it from parameters, one row per actuator).
The coupled joints of the hand (DIPs, ring and little PIP/DIP) follow their actuator in the
simulator; :func:`coupled_targets` expands the 9 targets to all 20 joints with given ratios.
"""

from dataclasses import dataclass
from typing import Sequence

import numpy as np
from numpy.typing import ArrayLike

from graspil_ros.hand.layout import ACTUATORS, JOINTS, MASTER_JOINT


@dataclass(frozen=True)
class ActuatorMap:
    """One actuator: glove sensors, weights, offset (rad) and range (rad)."""

    sensors: tuple
    weights: tuple
    offset: float = 0.0
    low: float = 0.0
    high: float = 1.6


DEFAULT_MAPPING = {
    'thumb_rotation': ActuatorMap(('thumb_rotation',), (1.0,), 0.0, 0.0, 1.5),
    'thumb_abduction': ActuatorMap(('thumb_abduction',), (1.0,), 0.0, 0.0, 1.3),
    'thumb_flexion': ActuatorMap(('thumb_mcp', 'thumb_ip'), (0.5, 0.5), 0.0, 0.0, 1.2),
    'index_mcp': ActuatorMap(('index_mcp',), (1.0,), 0.0, 0.0, 1.6),
    'index_pip': ActuatorMap(('index_pip',), (1.0,), 0.0, 0.0, 1.7),
    'middle_mcp': ActuatorMap(('middle_mcp',), (1.0,), 0.0, 0.0, 1.6),
    'middle_pip': ActuatorMap(('middle_pip',), (1.0,), 0.0, 0.0, 1.7),
    'ring_flexion': ActuatorMap(('ring_mcp', 'ring_pip'), (0.5, 0.5), 0.0, 0.0, 1.6),
    'little_flexion': ActuatorMap(('little_mcp', 'little_pip'), (0.5, 0.5), 0.0, 0.0, 1.6),
}


class HandMapping:
    """The linear map ``glove angles -> actuator targets`` as a matrix, with limits."""

    def __init__(self, sensors: Sequence[str],
                 mapping: 'dict[str, ActuatorMap] | None' = None) -> None:
        mapping = dict(DEFAULT_MAPPING if mapping is None else mapping)
        missing = [a for a in ACTUATORS if a not in mapping]
        if missing:
            raise ValueError(f'the mapping has no row for actuators {missing}')
        self.sensors = tuple(sensors)
        self.W = np.zeros((len(ACTUATORS), len(self.sensors)))
        self.b = np.zeros(len(ACTUATORS))
        self.low = np.zeros(len(ACTUATORS))
        self.high = np.zeros(len(ACTUATORS))
        for i, name in enumerate(ACTUATORS):
            row = mapping[name]
            if len(row.sensors) != len(row.weights) or not row.sensors:
                raise ValueError(f'actuator {name}: {len(row.sensors)} sensors but '
                                 f'{len(row.weights)} weights')
            if row.low > row.high:
                raise ValueError(f'actuator {name}: low {row.low} > high {row.high}')
            for s, w in zip(row.sensors, row.weights):
                if s not in self.sensors:
                    raise ValueError(f'actuator {name}: unknown glove sensor {s!r}; known: '
                                     f'{list(self.sensors)}')
                self.W[i, self.sensors.index(s)] += float(w)
            self.b[i], self.low[i], self.high[i] = row.offset, row.low, row.high

    def targets(self, angles: ArrayLike, names: Sequence[str] | None = None) -> np.ndarray:
        """Actuator targets (rad, :data:`ACTUATORS` order) from glove joint angles.

        ``names`` gives the order of ``angles`` when it is not the mapping's sensor order
        (a JointState's ``name`` field); non-finite angles map to the actuator's low limit.
        """
        q = np.asarray(angles, float)
        if names is not None:
            index = {n: k for k, n in enumerate(names)}
            used = np.any(self.W != 0.0, axis=0)
            missing = [s for s, u in zip(self.sensors, used) if u and s not in index]
            if missing:
                raise ValueError(f'glove joint states lack {missing}')
            if len(q) != len(names):
                raise ValueError(f'{len(names)} names but {len(q)} positions')
            q = np.array([q[index[s]] if s in index else 0.0 for s in self.sensors])
        q = np.where(np.isfinite(q), q, 0.0)
        return np.clip(self.W @ q + self.b, self.low, self.high)


#: Coupled joints: joint -> (actuator, ratio); master joints have ratio 1.
DEFAULT_COUPLING = {
    'thumb_ip': ('thumb_flexion', 0.8), 'index_abduction': (None, 0.0),
    'index_dip': ('index_pip', 0.67), 'middle_abduction': (None, 0.0),
    'middle_dip': ('middle_pip', 0.67), 'ring_abduction': (None, 0.0),
    'ring_pip': ('ring_flexion', 1.0), 'ring_dip': ('ring_flexion', 0.67),
    'little_abduction': (None, 0.0), 'little_pip': ('little_flexion', 1.0),
    'little_dip': ('little_flexion', 0.67),
}


def coupled_targets(targets: np.ndarray, coupling: np.ndarray | None = None) -> np.ndarray:
    """Expand 9 actuator targets to all 20 :data:`JOINTS` with coupling ratios."""
    coupling = DEFAULT_COUPLING if coupling is None else coupling
    by_actuator = dict(zip(ACTUATORS, np.asarray(targets, float)))
    master = {j: a for a, j in MASTER_JOINT.items()}
    out = np.zeros(len(JOINTS))
    for k, joint in enumerate(JOINTS):
        if joint in master:
            out[k] = by_actuator[master[joint]]
        elif joint in coupling and coupling[joint][0] is not None:
            actuator, ratio = coupling[joint]
            out[k] = ratio * by_actuator[actuator]
    return out

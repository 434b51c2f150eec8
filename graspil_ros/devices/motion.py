"""A scripted human hand and arm: reach, grasp, lift and hold of a two-finger precision grasp.

:class:`HumanMotion` gives, for any time, the 22 glove joint angles (rad, the glove's sensor
names) and the palm pose in the world frame, as a person doing the paper's demonstration
would produce them. Phases blend with minimum-jerk profiles; ``loop=True`` adds a release
phase and repeats. It drives the device emulators (tests, demo); nothing here is random
unless ``jitter`` asks for physiological tremor.
"""

from dataclasses import dataclass, field

import numpy as np

from graspil_ros.devices.cyberglove import SENSORS_22

#: Glove joint angles (rad) of the open hand and of the closed precision grasp.
OPEN_HAND = {
    'thumb_rotation': 0.30, 'thumb_abduction': 0.25, 'thumb_mcp': 0.10, 'thumb_ip': 0.10,
    'index_mcp': 0.05, 'index_pip': 0.05, 'index_dip': 0.05, 'middle_mcp': 0.20,
    'middle_pip': 0.25, 'middle_dip': 0.15, 'ring_mcp': 0.35, 'ring_pip': 0.40,
    'ring_dip': 0.25, 'little_mcp': 0.45, 'little_pip': 0.45, 'little_dip': 0.30,
}
PRECISION_GRASP = dict(OPEN_HAND, **{
    'thumb_rotation': 0.90, 'thumb_abduction': 0.70, 'thumb_mcp': 0.45, 'thumb_ip': 0.40,
    'index_mcp': 0.75, 'index_pip': 0.80, 'index_dip': 0.50,
    'middle_mcp': 0.55, 'middle_pip': 0.70, 'ring_mcp': 0.80, 'little_mcp': 0.90,
})


def min_jerk(s):
    """Minimum-jerk blend 0 -> 1 for s in [0, 1] (clipped)."""
    s = min(1.0, max(0.0, s))
    return s * s * s * (10.0 - 15.0 * s + 6.0 * s * s)


@dataclass
class HumanMotion:
    """Reach-grasp-lift-hold with phase durations in seconds and poses in metres."""

    reach_s: float = 2.0
    grasp_s: float = 1.5
    lift_s: float = 1.5
    hold_s: float = 2.0
    release_s: float = 1.5          # only when looping: open the hand and go back
    loop: bool = True
    start_position: tuple = (-0.25, 0.0, 0.30)
    grasp_position: tuple = (0.0, 0.0, 0.12)
    lift_height: float = 0.10
    #: palm orientation in the world, quaternion x, y, z, w (palm down)
    orientation: tuple = (1.0, 0.0, 0.0, 0.0)
    jitter: float = 0.0             # rad / m of tremor (0 = deterministic)
    seed: int = 0
    open_hand: dict = field(default_factory=lambda: dict(OPEN_HAND))
    closed_hand: dict = field(default_factory=lambda: dict(PRECISION_GRASP))

    def __post_init__(self):
        self._rng = np.random.default_rng(self.seed)
        self._names = SENSORS_22
        self._open = np.array([self.open_hand.get(n, 0.0) for n in self._names])
        self._closed = np.array([self.closed_hand.get(n, 0.0) for n in self._names])

    @property
    def period(self):
        """Length of one cycle, s."""
        return (self.reach_s + self.grasp_s + self.lift_s + self.hold_s
                + (self.release_s if self.loop else 0.0))

    def phase(self, t):
        """Return ``(phase name, progress 0..1)`` at time ``t``."""
        if self.loop:
            t = t % self.period
        edges = [('reach', self.reach_s), ('grasp', self.grasp_s), ('lift', self.lift_s),
                 ('hold', self.hold_s)]
        if self.loop:
            edges.append(('release', self.release_s))
        for name, length in edges:
            if t < length:
                return name, t / length if length > 0 else 1.0
            t -= length
        return 'hold', 1.0

    def glove_angles(self, t):
        """Return the 22 glove joint angles (rad) at ``t``, in :data:`SENSORS_22` order."""
        name, s = self.phase(t)
        closing = {'reach': 0.0, 'grasp': min_jerk(s), 'lift': 1.0, 'hold': 1.0,
                   'release': 1.0 - min_jerk(s)}[name]
        q = self._open + closing * (self._closed - self._open)
        if self.jitter:
            q = q + self._rng.normal(0.0, self.jitter, q.shape)
        return q

    def palm_position(self, t):
        """Return the palm position in the world (m) at ``t``."""
        name, s = self.phase(t)
        start = np.array(self.start_position, float)
        grasp = np.array(self.grasp_position, float)
        lifted = grasp + np.array([0.0, 0.0, self.lift_height])
        if name == 'reach':
            p = start + min_jerk(s) * (grasp - start)
        elif name == 'grasp':
            p = grasp
        elif name == 'lift':
            p = grasp + min_jerk(s) * (lifted - grasp)
        elif name == 'hold':
            p = lifted
        else:
            p = lifted + min_jerk(s) * (start - lifted)
        if self.jitter:
            p = p + self._rng.normal(0.0, self.jitter * 0.01, 3)
        return p

    def palm_pose(self, t):
        """Return ``(position m, quaternion x y z w)`` of the palm in the world at ``t``."""
        return self.palm_position(t), np.array(self.orientation, float)

"""Tracker pose -> palm pose, with configurable rigid transforms (plain numpy/scipy).

Frames: the Flock transmitter frame ``T`` (x forward, y right, z down as the Flock reports),
the receiver on the back of the hand ``S``, the human palm ``P``, the world ``W`` and the
robot palm ``R``. The fob driver publishes ``W_T_P = W_T_T * T_T_S * S_T_P`` (the
tracker-to-world transform ``W_T_T`` and the sensor-to-palm offset ``S_T_P`` are parameters);
hand_mapper maps the human palm to the robot palm target by scaling the motion about a
workspace centre, then offsetting and rotating (:class:`WorkspaceMap`).

Quaternions are ``(x, y, z, w)`` as in geometry_msgs; Flock angles are azimuth (about Z),
elevation (about Y), roll (about X), applied in that order (intrinsic Z-Y-X).
"""

from dataclasses import dataclass
from typing import Sequence

import numpy as np
from numpy.typing import ArrayLike
from scipy.spatial.transform import Rotation


def quaternion_from_fob_angles(azimuth: float, elevation: float, roll: float) -> np.ndarray:
    """Quaternion (x, y, z, w) of Flock azimuth/elevation/roll (rad)."""
    return Rotation.from_euler('ZYX', [azimuth, elevation, roll]).as_quat()


def fob_angles_from_quaternion(q: np.ndarray) -> np.ndarray:
    """Flock azimuth, elevation, roll (rad) of a quaternion (x, y, z, w)."""
    return Rotation.from_quat(q).as_euler('ZYX')


@dataclass
class Transform:
    """A rigid transform: translation (m) and rotation quaternion (x, y, z, w)."""

    translation: tuple = (0.0, 0.0, 0.0)
    rotation: tuple = (0.0, 0.0, 0.0, 1.0)

    def __post_init__(self):
        t = np.asarray(self.translation, float)
        q = np.asarray(self.rotation, float)
        if t.shape != (3,) or q.shape != (4,):
            raise ValueError('a transform needs 3 translation and 4 quaternion values')
        norm = np.linalg.norm(q)
        if not np.isfinite(norm) or norm < 1e-9 or not np.all(np.isfinite(t)):
            raise ValueError(f'invalid transform: translation {t}, quaternion {q}')
        self.translation, self.rotation = t, q / norm

    @property
    def R(self) -> Rotation:  # noqa: N802 - the math name
        """Rotation as scipy Rotation."""
        return Rotation.from_quat(self.rotation)

    def compose(self, other: 'Transform') -> 'Transform':
        """Return ``self * other``."""
        return Transform(self.translation + self.R.apply(other.translation),
                         (self.R * other.R).as_quat())

    def inverse(self) -> 'Transform':
        """Return the inverse transform."""
        inv = self.R.inv()
        return Transform(-inv.apply(self.translation), inv.as_quat())

    def apply_pose(self, position: ArrayLike,
                   quaternion: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """Transform a pose (position, quaternion); return the new pair."""
        pose = self.compose(Transform(position, quaternion))
        return pose.translation, pose.rotation


#: Flock transmitter frame (z down) to a z-up world: half a turn about x.
FOB_TO_WORLD = Transform((0.0, 0.0, 0.0), (1.0, 0.0, 0.0, 0.0))


def palm_pose(position_t: Sequence[float], quaternion_t: Sequence[float],
              tracker_to_world: 'Transform' = FOB_TO_WORLD,
              sensor_to_palm: 'Transform | None' = None) -> tuple[np.ndarray, np.ndarray]:
    """World palm pose from the receiver's pose in the transmitter frame."""
    sensor_pose = tracker_to_world.compose(Transform(position_t, quaternion_t))
    palm = sensor_pose.compose(sensor_to_palm or Transform())
    return palm.translation, palm.rotation


@dataclass
class WorkspaceMap:
    """Human palm (world) -> robot palm target: scale about ``centre``, rotate, offset."""

    scale: float = 1.0
    centre: tuple = (0.0, 0.0, 0.0)
    offset: tuple = (0.0, 0.0, 0.0)
    rotation: tuple = (0.0, 0.0, 0.0, 1.0)     # applied to the orientation (x, y, z, w)

    def __post_init__(self):
        if not (np.isfinite(self.scale) and self.scale > 0):
            raise ValueError(f'workspace scale must be > 0, not {self.scale}')
        self._rot = Transform((0.0, 0.0, 0.0), self.rotation).R
        self._centre = np.asarray(self.centre, float)
        self._offset = np.asarray(self.offset, float)

    def map(self, position: Sequence[float],
            quaternion: Sequence[float]) -> tuple[np.ndarray, np.ndarray]:
        """Return the robot palm target ``(position, quaternion)``."""
        p = self._centre + self.scale * (np.asarray(position, float) - self._centre)
        q = (Rotation.from_quat(quaternion) * self._rot).as_quat()
        return p + self._offset, q

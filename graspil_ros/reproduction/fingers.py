"""Fingertip points and translational Jacobians of the hand, from its kinematics.

The controller node has no simulator in its process: it computes the Jacobians of
equation (5) from the joint states and the palm pose with the same
:class:`~graspil_ros.hand.kinematics.HandKinematics` the simulator builds its URDF from,
through the same compiled finger chains (:mod:`graspil_ros.hand.chain`). A revolute joint
``k`` at point ``p_k`` with world axis ``z_k`` contributes the column
``z_k x (p_tip - p_k)``; columns of the other fingers' joints are zero.
"""

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from graspil_ros.hand.chain import chain_fk, FingerChain, fk_tuples, FK_WIDTH, palm_row

if TYPE_CHECKING:     # for the hints only
    from graspil_ros.hand.kinematics import HandKinematics


class FingerKinematics:
    """Forward kinematics and Jacobians of the fingertips for one :class:`HandKinematics`."""

    def __init__(self, kin: 'HandKinematics') -> None:
        self.kin = kin
        self.n_joints = len(kin.joints)
        self._chains = {}
        for finger in dict.fromkeys(j.finger for j in kin.joints):
            chain = FingerChain(kin, finger)
            self._chains[finger] = (chain.spec, np.array(chain.rows))
        self._out = np.empty(FK_WIDTH)
        self._still = np.zeros(4)

    def tip_and_columns(self, finger: str, q: ArrayLike, palm: tuple) -> tuple:
        """Return ``(tip, columns, rows)`` of ``finger``: the cheap form for 1 kHz loops.

        ``q``: the 20 joint positions (an array); ``palm``:
        :func:`~graspil_ros.hand.chain.palm_row` of the palm pose. ``tip`` is a 3-tuple,
        ``columns`` the 4 Jacobian columns (3-tuples) of the finger's joints, ``rows``
        their indices into the 20 joints.
        """
        spec, rows = self._chains[finger]
        out = self._out
        chain_fk(spec, palm, np.asarray(q, float)[rows], self._still, out)
        tip, _, cols, _ = fk_tuples(out)
        return tip, cols, rows

    def tip_and_jacobian(self, finger: str, q: ArrayLike, palm_position: ArrayLike,
                         palm_orientation: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """Return ``(tip (3,), J (3, 20))`` of ``finger`` in the world.

        ``q``: the 20 joint positions; ``palm_orientation``: quaternion (x, y, z, w).
        """
        tip, cols, rows = self.tip_and_columns(finger, q, palm_row(palm_position,
                                                                   palm_orientation))
        J = np.zeros((3, self.n_joints))
        J[:, rows] = np.array(cols).T
        return np.array(tip), J

"""Fingertip points and translational Jacobians of the hand, from its kinematics.

The controller node has no simulator in its process: it computes the Jacobians of
equation (5) from the joint states and the palm pose with the same
:class:`~graspil_ros.hand.kinematics.HandKinematics` the simulator builds its URDF from.
A revolute joint ``k`` at point ``p_k`` with world axis ``z_k`` contributes the column
``z_k x (p_tip - p_k)``; columns of the other fingers' joints are zero. The chain is
evaluated on Python floats (it runs every 1 ms; numpy's per-call cost on 3-vectors would
dominate, as in :mod:`graspil_ros.sim.haptics`).
"""

import math

import numpy as np

from graspil_ros.hand.kinematics import rpy_matrix


def _mm(a, b):
    return [a[0] * b[0] + a[1] * b[3] + a[2] * b[6], a[0] * b[1] + a[1] * b[4] + a[2] * b[7],
            a[0] * b[2] + a[1] * b[5] + a[2] * b[8], a[3] * b[0] + a[4] * b[3] + a[5] * b[6],
            a[3] * b[1] + a[4] * b[4] + a[5] * b[7], a[3] * b[2] + a[4] * b[5] + a[5] * b[8],
            a[6] * b[0] + a[7] * b[3] + a[8] * b[6], a[6] * b[1] + a[7] * b[4] + a[8] * b[7],
            a[6] * b[2] + a[7] * b[5] + a[8] * b[8]]


def _mv(a, v):
    return (a[0] * v[0] + a[1] * v[1] + a[2] * v[2], a[3] * v[0] + a[4] * v[1] + a[5] * v[2],
            a[6] * v[0] + a[7] * v[1] + a[8] * v[2])


def _rot(k, angle):
    x, y, z = k
    c, s = math.cos(angle), math.sin(angle)
    C = 1.0 - c
    return [c + x * x * C, x * y * C - z * s, x * z * C + y * s,
            y * x * C + z * s, c + y * y * C, y * z * C - x * s,
            z * x * C - y * s, z * y * C + x * s, c + z * z * C]


def quat_matrix(q):
    """Row-major 3 x 3 rotation (list of 9) of a quaternion (x, y, z, w); normalises it."""
    x, y, z, w = (float(v) for v in q)
    n = math.sqrt(x * x + y * y + z * z + w * w) or 1.0
    x, y, z, w = x / n, y / n, z / n, w / n
    return [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w),
            2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w),
            2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]


class FingerKinematics:
    """Forward kinematics and Jacobians of the fingertips for one :class:`HandKinematics`."""

    def __init__(self, kin):
        self.kin = kin
        self.n_joints = len(kin.joints)
        self._chains = {}
        for finger in dict.fromkeys(j.finger for j in kin.joints):
            chain = []
            for i in kin.finger_joints(finger):
                j = kin.joints[i]
                axis = np.asarray(j.axis, float)
                axis = tuple((axis / np.linalg.norm(axis)).tolist())
                chain.append((i, j.index_in_finger == 0, tuple(float(v) for v in j.xyz),
                              rpy_matrix(j.rpy).ravel().tolist(), axis, float(j.segment)))
            self._chains[finger] = chain

    def tip_and_jacobian(self, finger, q, palm_position, palm_orientation):
        """Return ``(tip (3,), J (3, 20))`` of ``finger`` in the world.

        ``q``: the 20 joint positions; ``palm_orientation``: quaternion (x, y, z, w).
        """
        R = quat_matrix(palm_orientation)
        p = tuple(float(v) for v in palm_position)
        q = q.tolist() if hasattr(q, 'tolist') else list(q)
        points = []
        seg = 0.0
        for i, first, xyz, rpy, axis, segment in self._chains[finger]:
            off = _mv(R, xyz if first else (seg, 0.0, 0.0))
            p = (p[0] + off[0], p[1] + off[1], p[2] + off[2])
            R = _mm(R, rpy)
            points.append((i, p, _mv(R, axis)))
            R = _mm(R, _rot(axis, q[i]))
            seg = segment
        off = _mv(R, (seg, 0.0, 0.0))
        tip = (p[0] + off[0], p[1] + off[1], p[2] + off[2])
        J = np.zeros((3, self.n_joints))
        for i, pk, z in points:
            rx, ry, rz = tip[0] - pk[0], tip[1] - pk[1], tip[2] - pk[2]
            J[0, i] = z[1] * rz - z[2] * ry
            J[1, i] = z[2] * rx - z[0] * rz
            J[2, i] = z[0] * ry - z[1] * rx
        return np.array(tip), J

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


def _times(c0, c1, c2, m):
    """Columns of ``R M`` from the columns of R and a row-major 3 x 3 ``m``."""
    return tuple((m[j] * c0[0] + m[3 + j] * c1[0] + m[6 + j] * c2[0],
                  m[j] * c0[1] + m[3 + j] * c1[1] + m[6 + j] * c2[1],
                  m[j] * c0[2] + m[3 + j] * c1[2] + m[6 + j] * c2[2]) for j in range(3))


def _turn(a, b, c, s):
    """Columns ``(c a + s b, c b - s a)``: a rotation by (cos, sin) = (c, s) in their plane."""
    return ((c * a[0] + s * b[0], c * a[1] + s * b[1], c * a[2] + s * b[2]),
            (c * b[0] - s * a[0], c * b[1] - s * a[1], c * b[2] - s * a[2]))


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
                axis = axis / np.linalg.norm(axis)
                rpy = rpy_matrix(j.rpy)
                # a joint axis along a coordinate axis of its frame (every joint of the
                # hand's URDF) rotates only two columns: (k, sign); else None (general)
                k = int(np.argmax(np.abs(axis)))
                kind = (k, float(np.sign(axis[k]))) if abs(abs(axis[k]) - 1) < 1e-12 else None
                chain.append((i, j.index_in_finger == 0, tuple(float(v) for v in j.xyz),
                              None if np.allclose(rpy, np.eye(3), atol=0, rtol=0)
                              else rpy.ravel().tolist(), kind, tuple(axis.tolist()),
                              float(j.segment)))
            self._chains[finger] = chain

    def chain(self, finger, q, palm_position, palm_rotation):
        """Fingertip point and joint frames of ``finger`` on Python floats.

        ``q``: the 20 joint positions (a list); ``palm_rotation``: the palm's row-major
        3 x 3 rotation (:func:`quat_matrix`). Return ``(tip, joints)``: the tip as a
        3-tuple and per joint of the finger ``(index, point, world axis)``. The rotation
        is carried as its three columns; a joint about a coordinate axis mixes only two.
        """
        R = palm_rotation
        c0, c1, c2 = (R[0], R[3], R[6]), (R[1], R[4], R[7]), (R[2], R[5], R[8])
        px, py, pz = palm_position
        joints = []
        seg = 0.0
        for i, first, xyz, rpy, kind, axis, segment in self._chains[finger]:
            if first:
                x, y, z = xyz
                px += x * c0[0] + y * c1[0] + z * c2[0]
                py += x * c0[1] + y * c1[1] + z * c2[1]
                pz += x * c0[2] + y * c1[2] + z * c2[2]
            else:
                px += seg * c0[0]
                py += seg * c0[1]
                pz += seg * c0[2]
            if rpy is not None:
                c0, c1, c2 = _times(c0, c1, c2, rpy)
            if kind is None:
                ax, ay, az = axis
                joints.append((i, (px, py, pz), (
                    ax * c0[0] + ay * c1[0] + az * c2[0], ax * c0[1] + ay * c1[1] + az * c2[1],
                    ax * c0[2] + ay * c1[2] + az * c2[2])))
                c0, c1, c2 = _times(c0, c1, c2, _rot(axis, q[i]))
            else:
                k, sign = kind
                phi = sign * q[i]
                c, s = math.cos(phi), math.sin(phi)
                if k == 1:          # about y: columns 2 and 0 turn
                    z = c1
                    c2, c0 = _turn(c2, c0, c, s)
                elif k == 2:        # about z: columns 0 and 1
                    z = c2
                    c0, c1 = _turn(c0, c1, c, s)
                else:               # about x: columns 1 and 2
                    z = c0
                    c1, c2 = _turn(c1, c2, c, s)
                joints.append((i, (px, py, pz), (sign * z[0], sign * z[1], sign * z[2])))
            seg = segment
        return (px + seg * c0[0], py + seg * c0[1], pz + seg * c0[2]), joints

    @staticmethod
    def jt_force(tip, joints, force):
        """``J^T F`` of one finger without forming J: ``[(joint index, torque), ...]``.

        Column ``k`` of J is ``z_k x (tip - p_k)``, so its torque is ``(z_k x r) . F``.
        """
        fx, fy, fz = force
        out = []
        for i, pk, z in joints:
            rx, ry, rz = tip[0] - pk[0], tip[1] - pk[1], tip[2] - pk[2]
            out.append((i, (z[1] * rz - z[2] * ry) * fx + (z[2] * rx - z[0] * rz) * fy
                        + (z[0] * ry - z[1] * rx) * fz))
        return out

    def tip_and_jacobian(self, finger, q, palm_position, palm_orientation):
        """Return ``(tip (3,), J (3, 20))`` of ``finger`` in the world.

        ``q``: the 20 joint positions; ``palm_orientation``: quaternion (x, y, z, w).
        """
        q = q.tolist() if hasattr(q, 'tolist') else list(q)
        tip, joints = self.chain(finger, q, tuple(float(v) for v in palm_position),
                                 quat_matrix(palm_orientation))
        J = np.zeros((3, self.n_joints))
        for i, pk, z in joints:
            rx, ry, rz = tip[0] - pk[0], tip[1] - pk[1], tip[2] - pk[2]
            J[0, i] = z[1] * rz - z[2] * ry
            J[1, i] = z[2] * rx - z[0] * rz
            J[2, i] = z[0] * ry - z[1] * rx
        return np.array(tip), J

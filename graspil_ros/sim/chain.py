"""Per-step finger kinematics in plain Python floats: joint frames, fingertip, J^T.

The simulator needs, every 1 ms step and for every finger near the sphere, the fingertip
point, its velocity and the Jacobian columns (for the rendered force and the controllers'
``J^T f``). Asking PyBullet for the link frames costs a request of a fixed ~9 us per finger
(it copies the body's whole state); computing them from the joint angles the simulator
reads anyway is cheaper, and numpy's per-call overhead on 3-vectors would cost more than
the arithmetic (platform notes). So this is the kinematics of
:meth:`graspil_ros.hand.kinematics.HandKinematics.fingertips` written out on tuples: the
URDF's frames (joint 0 at ``xyz``/``rpy`` in the palm frame, joint k at ``(segment_{k-1},
0, 0)`` of link k-1, the fingertip at ``(segment_3, 0, 0)`` of the distal link). Rotation
matrices are kept as three column tuples (the link frame's x, y, z axes in the world);
joints about +-x, +-y or +-z of their frame (every joint of the configured hand) take a
short path, any other unit axis the Rodrigues formula.
"""

import math

from graspil_ros.hand.kinematics import rpy_matrix


def _columns(matrix):
    """Column tuples (X, Y, Z) of a 3 x 3 array-like."""
    return tuple(tuple(float(matrix[r][c]) for r in range(3)) for c in range(3))


def palm_columns(quaternion):
    """Columns (X, Y, Z) of the rotation of a unit quaternion (x, y, z, w)."""
    x, y, z, w = quaternion
    return ((1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y + z * w), 2.0 * (x * z - y * w)),
            (2.0 * (x * y - z * w), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z + x * w)),
            (2.0 * (x * z + y * w), 2.0 * (y * z - x * w), 1.0 - 2.0 * (x * x + y * y)))


def _rotate(cols, v):
    """``R @ v`` for R given by its columns."""
    X, Y, Z = cols
    a, b, c = v
    return (X[0] * a + Y[0] * b + Z[0] * c, X[1] * a + Y[1] * b + Z[1] * c,
            X[2] * a + Y[2] * b + Z[2] * c)


class FingerChain:
    """One finger's four joints; :meth:`evaluate` gives the world kinematics per step.

    The chain is split into a *head* (the first joints, any axes) and a *tail*: the longest
    run of last joints about one and the same principal axis (flexion: MCP, PIP, DIP about
    -y), which turn the link's x axis in one plane, so their frames need two numbers each
    instead of a rotation matrix.
    """

    __slots__ = ('rows', 'xyz', 'rot0', 'joints', 'n_head', 'tail_axis', 'tail_sign',
                 'segments')

    def __init__(self, kin, finger):
        self.rows = kin.finger_joints(finger)
        first = kin.joints[self.rows[0]]
        if any(any(kin.joints[i].rpy) for i in self.rows[1:]):
            raise ValueError(f'{finger}: only the first joint of a finger may have an rpy')
        self.xyz = tuple(float(v) for v in first.xyz)
        self.rot0 = _columns(rpy_matrix(first.rpy))
        self.joints = []        # (principal axis index or -1, sign, unit axis)
        self.segments = []      # length of the link each joint moves
        for i in self.rows:
            j = kin.joints[i]
            n = math.sqrt(sum(a * a for a in j.axis))
            if n < 1e-12:
                raise ValueError(f'joint {j.name} has a zero axis')
            axis = tuple(a / n for a in j.axis)
            nz = [k for k in range(3) if axis[k] != 0.0]
            principal = nz[0] if len(nz) == 1 else -1
            sign = axis[principal] if principal >= 0 else 1.0
            self.joints.append((principal, sign, axis))
            self.segments.append(float(j.segment))
        last = self.joints[-1]
        n_head = len(self.joints) - 1
        while n_head > 0 and last[0] >= 0 and self.joints[n_head - 1][:2] == last[:2]:
            n_head -= 1
        if last[0] < 0:
            n_head = len(self.joints)
        self.n_head = n_head
        self.tail_axis, self.tail_sign = (last[0], last[1]) if n_head < 4 else (-1, 1.0)

    def base(self, palm_position, palm_cols):
        """World position and columns of the finger's base frame (joint 0, before q)."""
        o = _rotate(palm_cols, self.xyz)
        p = palm_position
        cols = tuple(_rotate(palm_cols, c) for c in self.rot0)
        return (p[0] + o[0], p[1] + o[1], p[2] + o[2]), cols

    def evaluate(self, q, qd, base):
        """Return (tip, tip velocity, Jacobian columns, joint origins) in the world.

        ``q``/``qd``: the 4 joint angles and rates (0 for a held joint); ``base``:
        :meth:`base` at the current palm pose. Column k is ``axis_k x (tip - origin_k)``;
        the velocity is the finger's own (relative to a still palm). 3-tuples.
        """
        (ox, oy, oz), (X, Y, Z) = base
        origins = []
        axes = []
        segs = self.segments
        n_head = self.n_head
        joints = self.joints
        for k in range(n_head):
            i, sign, axis = joints[k]
            origins.append((ox, oy, oz))
            angle = q[k]
            if i >= 0:
                axes.append((sign * X[0], sign * X[1], sign * X[2]) if i == 0 else
                            (sign * Y[0], sign * Y[1], sign * Y[2]) if i == 1 else
                            (sign * Z[0], sign * Z[1], sign * Z[2]))
                if angle:
                    t = sign * angle
                    c, s = math.cos(t), math.sin(t)
                    if i == 0:
                        Y, Z = ((c * Y[0] + s * Z[0], c * Y[1] + s * Z[1], c * Y[2] + s * Z[2]),
                                (c * Z[0] - s * Y[0], c * Z[1] - s * Y[1], c * Z[2] - s * Y[2]))
                    elif i == 1:
                        X, Z = ((c * X[0] - s * Z[0], c * X[1] - s * Z[1], c * X[2] - s * Z[2]),
                                (s * X[0] + c * Z[0], s * X[1] + c * Z[1], s * X[2] + c * Z[2]))
                    else:
                        X, Y = ((c * X[0] + s * Y[0], c * X[1] + s * Y[1], c * X[2] + s * Y[2]),
                                (c * Y[0] - s * X[0], c * Y[1] - s * X[1], c * Y[2] - s * X[2]))
            else:
                a = _rotate((X, Y, Z), axis)
                axes.append(a)
                if angle:
                    X, Y, Z = (_rodrigues(a, angle, col) for col in (X, Y, Z))
            seg = segs[k]
            if seg:
                ox += seg * X[0]
                oy += seg * X[1]
                oz += seg * X[2]
        i = self.tail_axis
        if n_head < 4:
            # the tail turns the link x axis in the plane of X and U about A = sign * e_i:
            # x(phi) = cos(phi) X + sin(phi) U with U = -Z (i = 1), Y (i = 2), 0 (i = 0)
            sign = self.tail_sign
            A = Y if i == 1 else Z if i == 2 else X
            ax, ay, az = sign * A[0], sign * A[1], sign * A[2]
            U = ((-Z[0], -Z[1], -Z[2]) if i == 1 else Y if i == 2 else (0.0, 0.0, 0.0))
            phi = 0.0
            for k in range(n_head, 4):
                origins.append((ox, oy, oz))
                axes.append((ax, ay, az))
                phi += sign * q[k]
                seg = segs[k]
                c, s = math.cos(phi), math.sin(phi)
                ox += seg * (c * X[0] + s * U[0])
                oy += seg * (c * X[1] + s * U[1])
                oz += seg * (c * X[2] + s * U[2])
        cols = []
        vx = vy = vz = 0.0
        for (px, py, pz), (ax, ay, az), v in zip(origins, axes, qd):
            rx, ry, rz = ox - px, oy - py, oz - pz
            wx, wy, wz = ay * rz - az * ry, az * rx - ax * rz, ax * ry - ay * rx
            cols.append((wx, wy, wz))
            if v:
                vx += v * wx
                vy += v * wy
                vz += v * wz
        return (ox, oy, oz), (vx, vy, vz), cols, origins


def _rodrigues(k, angle, v):
    """Rotate ``v`` by ``angle`` about the unit axis ``k`` (all in the world)."""
    c, s = math.cos(angle), math.sin(angle)
    kx, ky, kz = k
    vx, vy, vz = v
    d = (kx * vx + ky * vy + kz * vz) * (1.0 - c)
    return (vx * c + (ky * vz - kz * vy) * s + kx * d,
            vy * c + (kz * vx - kx * vz) * s + ky * d,
            vz * c + (kx * vy - ky * vx) * s + kz * d)

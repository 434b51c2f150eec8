"""Per-step finger kinematics, compiled: joint frames, fingertip, velocity, J^T columns.

The simulator needs, every 1 ms step and for every finger near the sphere, the fingertip
point, its velocity and the Jacobian columns (for the rendered force and the controllers'
``J^T f``), and so does the reproduction controller for thumb and index, in its own process
(:mod:`graspil_ros.reproduction.fingers`). Asking PyBullet for the link frames costs a
request of a fixed ~9 us per finger (it copies the body's whole state); computing them from
the joint angles the simulator reads anyway is cheaper. :func:`chain_fk` is the kinematics of
:meth:`graspil_ros.hand.kinematics.HandKinematics.fingertips` written out on scalars and
compiled by numba (interpreted, it cost ~10 us per finger and step; compiled, well under
1 us): the URDF's frames (joint 0 at ``xyz``/``rpy`` in the palm frame, joint k at
``(segment_{k-1}, 0, 0)`` of link k-1, the fingertip at ``(segment_3, 0, 0)`` of the distal
link). Rotations are three column 3-tuples (the link frame's x, y, z axes in the world);
joints about +-x, +-y or +-z of their frame (every joint of the configured hand) take a
short path, any other unit axis the Rodrigues formula.

A finger is described by a float array ``spec`` (:attr:`FingerChain.spec`, shape (8, 6)):
rows 0-3 one joint each ``(principal axis index or -1, sign, axis x, y, z, segment)``,
row 4 ``(xyz of joint 0, n_head, tail_axis, tail_sign)``, rows 5-7 the columns of joint 0's
``rpy`` rotation. :func:`chain_fk` writes a row of ``FK_WIDTH`` floats: the tip
(``FK_TIP``), its velocity (``FK_VEL``), the 4 Jacobian columns (``FK_COLS``) and the 4
joint origins (``FK_ORIGINS``). The palm is a row of ``PALM_WIDTH`` floats
(:func:`palm_row`).
"""

import math
from typing import Sequence, TYPE_CHECKING

from numba import njit
import numpy as np
from numpy.typing import ArrayLike

from graspil_ros.hand.kinematics import rpy_matrix

if TYPE_CHECKING:     # for the hints only
    from graspil_ros.hand.kinematics import HandKinematics

FK_WIDTH = 30
FK_TIP, FK_VEL, FK_COLS, FK_ORIGINS = 0, 3, 6, 18
#: the palm state row: position, the columns X, Y, Z of its rotation, velocity, angular
#: velocity (world frame)
PALM_POS, PALM_X, PALM_Y, PALM_Z, PALM_VEL, PALM_W = 0, 3, 6, 9, 12, 15
PALM_WIDTH = 18


def palm_columns(quaternion: Sequence[float]) -> tuple[tuple, tuple, tuple]:
    """Columns (X, Y, Z) of the rotation of a unit quaternion (x, y, z, w)."""
    x, y, z, w = quaternion
    return ((1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y + z * w), 2.0 * (x * z - y * w)),
            (2.0 * (x * y - z * w), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z + x * w)),
            (2.0 * (x * z + y * w), 2.0 * (y * z - x * w), 1.0 - 2.0 * (x * x + y * y)))


class FingerChain:
    """One finger's four joints as a ``spec`` array for :func:`chain_fk`.

    The chain is split into a *head* (the first joints, any axes) and a *tail*: the longest
    run of last joints about one and the same principal axis (flexion: MCP, PIP, DIP about
    -y), which turn the link's x axis in one plane, so their frames need two numbers each
    instead of a rotation matrix.
    """

    __slots__ = ('rows', 'joints', 'n_head', 'tail_axis', 'tail_sign', 'spec')

    def __init__(self, kin: 'HandKinematics', finger: str) -> None:
        self.rows = kin.finger_joints(finger)
        first = kin.joints[self.rows[0]]
        if any(any(kin.joints[i].rpy) for i in self.rows[1:]):
            raise ValueError(f'{finger}: only the first joint of a finger may have an rpy')
        spec = np.zeros((8, 6))
        self.joints = []        # (principal axis index or -1, sign, unit axis)
        for k, i in enumerate(self.rows):
            j = kin.joints[i]
            n = math.sqrt(sum(a * a for a in j.axis))
            if n < 1e-12:
                raise ValueError(f'joint {j.name} has a zero axis')
            axis = tuple(a / n for a in j.axis)
            nz = [m for m in range(3) if axis[m] != 0.0]
            principal = nz[0] if len(nz) == 1 else -1
            sign = axis[principal] if principal >= 0 else 1.0
            self.joints.append((principal, sign, axis))
            spec[k] = (principal, sign, *axis, float(j.segment))
        last = self.joints[-1]
        n_head = len(self.joints) - 1
        while n_head > 0 and last[0] >= 0 and self.joints[n_head - 1][:2] == last[:2]:
            n_head -= 1
        if last[0] < 0:
            n_head = len(self.joints)
        self.n_head = n_head
        self.tail_axis, self.tail_sign = (last[0], last[1]) if n_head < 4 else (-1, 1.0)
        spec[4] = (*(float(v) for v in first.xyz), n_head, self.tail_axis, self.tail_sign)
        spec[5:8, :3] = np.asarray(rpy_matrix(first.rpy), float).T    # its columns
        self.spec = spec

    def base(self, palm_position: ArrayLike, palm_cols: tuple) -> tuple:
        """World position and columns of the finger's base frame (joint 0, before q)."""
        X, Y, Z = (tuple(float(v) for v in col) for col in palm_cols)
        px, py, pz = (float(v) for v in palm_position)
        origin, X, Y, Z = base_frame(self.spec, px, py, pz, X, Y, Z)
        return origin, (X, Y, Z)

    def evaluate(self, q: ArrayLike, qd: ArrayLike,
                 base: tuple) -> tuple[tuple, tuple, list, list]:
        """Return (tip, tip velocity, Jacobian columns, joint origins) in the world.

        ``q``/``qd``: the 4 joint angles and rates (0 for a held joint); ``base``:
        :meth:`base` at the current palm pose. Column k is ``axis_k x (tip - origin_k)``;
        the velocity is the finger's own (relative to a still palm). 3-tuples.
        """
        (ox, oy, oz), (X, Y, Z) = base
        out = np.empty(FK_WIDTH)
        chain_fk_base(self.spec, ox, oy, oz, tuple(X), tuple(Y), tuple(Z),
                      np.asarray(q, float), np.asarray(qd, float), out)
        return fk_tuples(out)


def fk_tuples(row: np.ndarray) -> tuple[tuple, tuple, list, list]:
    """Return a ``FK_WIDTH`` row as ``(tip, velocity, [4 columns], [4 joint origins])``."""
    v = row.tolist()
    return (tuple(v[FK_TIP:FK_TIP + 3]), tuple(v[FK_VEL:FK_VEL + 3]),
            [tuple(v[FK_COLS + 3 * k:FK_COLS + 3 * k + 3]) for k in range(4)],
            [tuple(v[FK_ORIGINS + 3 * k:FK_ORIGINS + 3 * k + 3]) for k in range(4)])


@njit(cache=True)
def _rot(X, Y, Z, a, b, c):
    """``R @ (a, b, c)`` for R given by its columns X, Y, Z."""
    return (X[0] * a + Y[0] * b + Z[0] * c, X[1] * a + Y[1] * b + Z[1] * c,
            X[2] * a + Y[2] * b + Z[2] * c)


@njit(cache=True)
def base_frame(spec: np.ndarray, px: float, py: float, pz: float, X0: tuple[float, float, float],
               Y0: tuple[float, float, float], Z0: tuple[float, float, float]) -> tuple:
    """Return the finger's base frame (joint 0, before q) as ``((ox, oy, oz), X, Y, Z)``.

    The palm at ``(px, py, pz)`` with columns X0, Y0, Z0; the result in the world (3-tuples).
    """
    o = _rot(X0, Y0, Z0, spec[4, 0], spec[4, 1], spec[4, 2])
    return ((px + o[0], py + o[1], pz + o[2]),
            _rot(X0, Y0, Z0, spec[5, 0], spec[5, 1], spec[5, 2]),
            _rot(X0, Y0, Z0, spec[6, 0], spec[6, 1], spec[6, 2]),
            _rot(X0, Y0, Z0, spec[7, 0], spec[7, 1], spec[7, 2]))


@njit(cache=True)
def _rodrigues(k, angle, v):
    """Rotate ``v`` by ``angle`` about the unit axis ``k`` (all in the world)."""
    c, s = math.cos(angle), math.sin(angle)
    kx, ky, kz = k
    vx, vy, vz = v
    d = (kx * vx + ky * vy + kz * vz) * (1.0 - c)
    return (vx * c + (ky * vz - kz * vy) * s + kx * d,
            vy * c + (kz * vx - kx * vz) * s + ky * d,
            vz * c + (kx * vy - ky * vx) * s + kz * d)


@njit(cache=True)
def chain_fk(spec: np.ndarray, palm: np.ndarray, q: ArrayLike, qd: ArrayLike,
             out: np.ndarray) -> None:
    """Finger kinematics in the world for the palm state row ``palm`` (``PALM_*``).

    ``q``/``qd``: the finger's 4 joint angles and rates; writes the ``FK_WIDTH`` row
    ``out``, whose velocity includes the palm's (``PALM_VEL``, ``PALM_W``; zero when still).
    """
    px, py, pz = palm[PALM_POS], palm[PALM_POS + 1], palm[PALM_POS + 2]
    (ox, oy, oz), X, Y, Z = base_frame(
        spec, px, py, pz, (palm[PALM_X], palm[PALM_X + 1], palm[PALM_X + 2]),
        (palm[PALM_Y], palm[PALM_Y + 1], palm[PALM_Y + 2]),
        (palm[PALM_Z], palm[PALM_Z + 1], palm[PALM_Z + 2]))
    chain_fk_base(spec, ox, oy, oz, X, Y, Z, q, qd, out)
    # the palm's motion: v += v_palm + w_palm x (tip - palm)
    sx, sy, sz = out[0] - px, out[1] - py, out[2] - pz
    wx, wy, wz = palm[PALM_W], palm[PALM_W + 1], palm[PALM_W + 2]
    out[3] += palm[PALM_VEL] + wy * sz - wz * sy
    out[4] += palm[PALM_VEL + 1] + wz * sx - wx * sz
    out[5] += palm[PALM_VEL + 2] + wx * sy - wy * sx


def palm_row(position: ArrayLike, orientation: ArrayLike,
             velocity: Sequence[float] = (0.0, 0.0, 0.0),
             angular_velocity: Sequence[float] = (0.0, 0.0, 0.0)) -> np.ndarray:
    """Return the palm state row :func:`chain_fk` takes (``PALM_WIDTH`` floats).

    ``orientation``: a quaternion (x, y, z, w), normalised here (a zero one is refused).
    """
    row = np.empty(PALM_WIDTH)
    if not palm_row_into(row, tuple(float(v) for v in position),
                         tuple(float(v) for v in orientation),
                         tuple(float(v) for v in velocity),
                         tuple(float(v) for v in angular_velocity)):
        raise ValueError(f'the palm orientation must be a non-zero quaternion, got {orientation}')
    return row


_palm_columns = njit(cache=True)(palm_columns)


@njit(cache=True)
def palm_row_into(row: np.ndarray, position: tuple[float, float, float],
                  orientation: tuple[float, float, float, float],
                  velocity: tuple[float, float, float],
                  angular_velocity: tuple[float, float, float]) -> bool:
    """Write :func:`palm_row` into ``row`` (``PALM_WIDTH``) from float 3- and 4-tuples.

    Return False (``row`` untouched) for a zero (or non-finite) quaternion.
    """
    x, y, z, w = orientation
    n = math.sqrt(x * x + y * y + z * z + w * w)
    if not n > 0.0:
        return False
    X, Y, Z = _palm_columns((x / n, y / n, z / n, w / n))
    for k in range(3):
        row[PALM_POS + k] = position[k]
        row[PALM_X + k] = X[k]
        row[PALM_Y + k] = Y[k]
        row[PALM_Z + k] = Z[k]
        row[PALM_VEL + k] = velocity[k]
        row[PALM_W + k] = angular_velocity[k]
    return True


@njit(cache=True)
def chain_fk_base(spec: np.ndarray, ox: float, oy: float, oz: float, X: tuple[float, float, float],
                  Y: tuple[float, float, float], Z: tuple[float, float, float], q: ArrayLike,
                  qd: ArrayLike, out: np.ndarray) -> None:
    """:func:`chain_fk` from the base frame (origin, columns X, Y, Z 3-tuples)."""
    n_head = int(spec[4, 3])
    for k in range(n_head):
        i = int(spec[k, 0])
        sign = spec[k, 1]
        out[FK_ORIGINS + 3 * k] = ox
        out[FK_ORIGINS + 3 * k + 1] = oy
        out[FK_ORIGINS + 3 * k + 2] = oz
        angle = q[k]
        if i >= 0:
            if i == 0:
                a = (sign * X[0], sign * X[1], sign * X[2])
            elif i == 1:
                a = (sign * Y[0], sign * Y[1], sign * Y[2])
            else:
                a = (sign * Z[0], sign * Z[1], sign * Z[2])
            if angle != 0.0:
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
            a = _rot(X, Y, Z, spec[k, 2], spec[k, 3], spec[k, 4])
            if angle != 0.0:
                X, Y, Z = (_rodrigues(a, angle, X), _rodrigues(a, angle, Y),
                           _rodrigues(a, angle, Z))
        out[FK_COLS + 3 * k] = a[0]      # the axis for now; the column below
        out[FK_COLS + 3 * k + 1] = a[1]
        out[FK_COLS + 3 * k + 2] = a[2]
        seg = spec[k, 5]
        ox += seg * X[0]
        oy += seg * X[1]
        oz += seg * X[2]
    if n_head < 4:
        # the tail turns the link x axis in the plane of X and U about A = sign * e_i:
        # x(phi) = cos(phi) X + sin(phi) U with U = -Z (i = 1), Y (i = 2), 0 (i = 0)
        i = int(spec[4, 4])
        sign = spec[4, 5]
        if i == 1:
            A, U = Y, (-Z[0], -Z[1], -Z[2])
        elif i == 2:
            A, U = Z, Y
        else:
            A, U = X, (0.0, 0.0, 0.0)
        phi = 0.0
        for k in range(n_head, 4):
            out[FK_ORIGINS + 3 * k] = ox
            out[FK_ORIGINS + 3 * k + 1] = oy
            out[FK_ORIGINS + 3 * k + 2] = oz
            out[FK_COLS + 3 * k] = sign * A[0]
            out[FK_COLS + 3 * k + 1] = sign * A[1]
            out[FK_COLS + 3 * k + 2] = sign * A[2]
            phi += sign * q[k]
            seg = spec[k, 5]
            c, s = math.cos(phi), math.sin(phi)
            ox += seg * (c * X[0] + s * U[0])
            oy += seg * (c * X[1] + s * U[1])
            oz += seg * (c * X[2] + s * U[2])
    vx = vy = vz = 0.0
    for k in range(4):
        j = FK_COLS + 3 * k
        ax, ay, az = out[j], out[j + 1], out[j + 2]
        rx = ox - out[FK_ORIGINS + 3 * k]
        ry = oy - out[FK_ORIGINS + 3 * k + 1]
        rz = oz - out[FK_ORIGINS + 3 * k + 2]
        wx, wy, wz = ay * rz - az * ry, az * rx - ax * rz, ax * ry - ay * rx
        out[j], out[j + 1], out[j + 2] = wx, wy, wz
        v = qd[k]
        vx += v * wx
        vy += v * wy
        vz += v * wz
    out[0], out[1], out[2] = ox, oy, oz
    out[3], out[4], out[5] = vx, vy, vz

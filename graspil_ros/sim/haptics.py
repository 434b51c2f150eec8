"""Haptic rendering of fingertip-sphere and sphere-ground contacts (paper section V-D).

Finger-sphere: a god-object / proxy per fingertip (Zilles and Salisbury) that never enters
the sphere: while the fingertip is outside, the proxy sits on the fingertip; once it
penetrates, the proxy stays on the surface and a spring ``c_f`` pulls the fingertip towards
it. Static and sliding friction follow Ruspini et al.: the proxy sticks to the surface point
(it is stored in the sphere's body frame, so it moves with a rolling or lifted sphere) while
the spring's tangential part is inside the static friction cone ``mu_s``; outside it, the
proxy slides along the surface until the tangential part lies on the sliding cone
``mu_k = sliding_ratio * mu_s``. A damper ``d_f`` acts on the relative velocity of fingertip
and sphere surface (not fingertip and proxy, which would oscillate with the integration).
The fingertip is a sphere of radius ``r_tip``: the proxy lives on the sphere of radius
``R + r_tip`` around the centre (Minkowski sum), so the pad touches the surface.

Sphere-ground: a single-point spring-damper ``c_s`` / ``d_s`` at the sphere's lowest point
(ground plane z = 0), with a viscous tangential friction on the contact point's velocity
clamped at the Coulomb limit ``mu_ground * F_n`` (rolling stays free, sliding is resisted).

This runs at 1 kHz per fingertip, so the rendering is compiled by numba and works on flat
float arrays: a proxy's state is a row of ``PROXY_WIDTH`` floats (the ``P_*`` offsets), the
sphere's a row of ``BALL_WIDTH`` (:mod:`graspil_ros.sim.sphere`), the constants
:meth:`ContactParams.array`. :class:`Proxy` is the readable view of one state row.
"""

from dataclasses import astuple, dataclass
import math
from typing import Sequence

from numba import njit
import numpy as np
from numpy.typing import ArrayLike

from graspil_ros.sim.sphere import B_ORN, B_POS, B_VEL, B_W, BALL_WIDTH

# one proxy's state row
P_IN_CONTACT, P_SLIDING, P_U_LOCAL, P_PROXY, P_POINT, P_NORMAL = 0, 1, 2, 5, 8, 11
P_FORCE, P_NORMAL_FORCE, P_FRICTION, P_PENETRATION, P_CENTRE = 14, 17, 18, 21, 22
PROXY_WIDTH = 25
# ContactParams.array()
C_F, D_F, SLIDING_RATIO, GROUND_DAMPING, MU_GROUND, MAX_PENETRATION = range(6)


@dataclass
class ContactParams:
    """Rendering constants (SI). ``mu_s``, ``c_s`` and ``d_s`` come from the object."""

    c_f: float = 2000.0          # N/m, fingertip-proxy spring
    d_f: float = 3.0             # N s/m, fingertip-sphere damper
    sliding_ratio: float = 0.8   # mu_k / mu_s
    ground_damping: float = 40.0     # N s/m, tangential viscous friction at the ground point
    mu_ground: float = 0.6           # Coulomb limit of the ground friction
    max_penetration: float = 0.02    # m, deeper fingertip penetration = blow-up

    def array(self) -> np.ndarray:
        """Return the constants as the array the compiled rendering takes (``C_F``...)."""
        return np.array(astuple(self), float)


def quat_rotate(q: ArrayLike, v: Sequence[float]) -> tuple:
    """Rotate vector ``v`` by unit quaternion ``q = (x, y, z, w)``."""
    x, y, z, w = q
    vx, vy, vz = v
    # t = 2 q_vec x v ; v' = v + w t + q_vec x t
    tx = 2.0 * (y * vz - z * vy)
    ty = 2.0 * (z * vx - x * vz)
    tz = 2.0 * (x * vy - y * vx)
    return (vx + w * tx + (y * tz - z * ty),
            vy + w * ty + (z * tx - x * tz),
            vz + w * tz + (x * ty - y * tx))


_quat_rotate = njit(cache=True)(quat_rotate)


def _field(offset, size=3):
    if size == 1:
        return property(lambda self: float(self.state[offset]))
    return property(lambda self: tuple(self.state[offset:offset + size].tolist()))


class Proxy:
    """God-object of one fingertip on one sphere; :meth:`update` once per physics step.

    A view of one proxy state row (its own, or a row of the world's array). After an update,
    ``force`` is the force on the fingertip (the sphere gets its negative at ``point``),
    ``in_contact``/``sliding`` the contact state, ``proxy`` the proxy's world position,
    ``normal`` the outward unit normal, ``normal_force`` and ``friction`` the spring's normal
    magnitude and tangential force (on the fingertip), ``penetration`` the fingertip's depth
    below the proxy surface, ``centre`` the sphere centre it was rendered against.
    """

    __slots__ = ('name', 'state')

    u_local = _field(P_U_LOCAL)
    proxy = _field(P_PROXY)
    point = _field(P_POINT)
    normal = _field(P_NORMAL)
    force = _field(P_FORCE)
    normal_force = _field(P_NORMAL_FORCE, 1)
    friction = _field(P_FRICTION)
    penetration = _field(P_PENETRATION, 1)
    centre = _field(P_CENTRE)

    def __init__(self, name: str, state: np.ndarray | None = None) -> None:
        self.name = name
        self.state = np.zeros(PROXY_WIDTH) if state is None else state
        self.reset()

    @property
    def in_contact(self) -> bool:
        """True while the fingertip is inside the proxy surface (a force acts)."""
        return self.state[P_IN_CONTACT] != 0.0

    @property
    def sliding(self) -> bool:
        """True while the proxy slides (the spring is on the sliding cone)."""
        return self.state[P_SLIDING] != 0.0

    def reset(self) -> None:
        """Forget the contact: the proxy sits on the fingertip again."""
        s = self.state
        s[:] = 0.0
        s[P_U_LOCAL + 2] = s[P_NORMAL + 2] = 1.0

    def release(self, tip: Sequence[float]) -> bool:
        """End the contact (the fingertip is outside): proxy on the fingertip, no force."""
        release(self.state, tip[0], tip[1], tip[2])
        return False

    def update(self, tip: Sequence[float], tip_vel: Sequence[float], centre: Sequence[float],
               orn: Sequence[float], lin_vel: Sequence[float], ang_vel: Sequence[float],
               radius: float, r_tip: float, mu_s: float, p: 'ContactParams') -> bool:
        """Render one step; return True while in contact (then ``force`` is non-zero).

        ``tip``/``tip_vel``: fingertip point and velocity; ``centre``, ``orn`` (quaternion
        x, y, z, w), ``lin_vel``, ``ang_vel``: the sphere's state; ``radius``: sphere
        radius; ``r_tip``: fingertip pad radius; ``mu_s``: static friction coefficient;
        ``p``: :class:`ContactParams`.
        """
        ball = _ball_row(centre, orn, lin_vel, ang_vel)
        return render_proxy(self.state, float(tip[0]), float(tip[1]), float(tip[2]),
                            float(tip_vel[0]), float(tip_vel[1]), float(tip_vel[2]), ball,
                            float(radius), float(r_tip), float(mu_s), p.array())


def _ball_row(centre, orn, lin_vel, ang_vel):
    """Return a sphere state row (``BALL_WIDTH``) from its four parts (Python wrappers)."""
    ball = np.empty(BALL_WIDTH)
    ball[B_POS:B_POS + 3] = centre
    ball[B_ORN:B_ORN + 4] = orn
    ball[B_VEL:B_VEL + 3] = lin_vel
    ball[B_W:B_W + 3] = ang_vel
    return ball


@njit(cache=True)
def release(s: np.ndarray, tx: float, ty: float, tz: float) -> bool:
    """End the contact of proxy row ``s``: the proxy on the fingertip, no force."""
    s[P_IN_CONTACT] = 0.0
    s[P_SLIDING] = 0.0
    s[P_PROXY], s[P_PROXY + 1], s[P_PROXY + 2] = tx, ty, tz
    s[P_FORCE] = s[P_FORCE + 1] = s[P_FORCE + 2] = 0.0
    s[P_NORMAL_FORCE] = 0.0
    s[P_FRICTION] = s[P_FRICTION + 1] = s[P_FRICTION + 2] = 0.0
    s[P_PENETRATION] = 0.0
    return False


@njit(cache=True)
def _spring(cx, cy, cz, rho, u, tipx, tipy, tipz):
    """Spring from the fingertip to the proxy at ``centre + rho u``: (ex, ey, ez, depth)."""
    ex = cx + rho * u[0] - tipx
    ey = cy + rho * u[1] - tipy
    ez = cz + rho * u[2] - tipz
    return ex, ey, ez, ex * u[0] + ey * u[1] + ez * u[2]


@njit(cache=True)
def render_proxy(s: np.ndarray, tipx: float, tipy: float, tipz: float, tvx: float, tvy: float,
                 tvz: float, ball: np.ndarray, radius: float, r_tip: float, mu_s: float,
                 cp: np.ndarray) -> bool:
    """Render one step of proxy row ``s``; return True while in contact.

    ``tip*``/``tv*``: fingertip point and velocity; ``ball``: the sphere's state row;
    ``cp``: :meth:`ContactParams.array`.
    """
    cx, cy, cz = ball[B_POS], ball[B_POS + 1], ball[B_POS + 2]
    orn = (ball[B_ORN], ball[B_ORN + 1], ball[B_ORN + 2], ball[B_ORN + 3])
    inv = (-orn[0], -orn[1], -orn[2], orn[3])
    rho = radius + r_tip
    dx, dy, dz = tipx - cx, tipy - cy, tipz - cz
    if s[P_IN_CONTACT] == 0.0:
        d2 = dx * dx + dy * dy + dz * dz
        if d2 >= rho * rho:
            return release(s, tipx, tipy, tipz)
        dist = math.sqrt(d2)
        if dist < 1e-12:
            u = (0.0, 0.0, 1.0)
        else:
            u = (dx / dist, dy / dist, dz / dist)
        s[P_U_LOCAL], s[P_U_LOCAL + 1], s[P_U_LOCAL + 2] = _quat_rotate(inv, u)
        s[P_IN_CONTACT] = 1.0
        s[P_SLIDING] = 0.0
    else:
        u = _quat_rotate(orn, (s[P_U_LOCAL], s[P_U_LOCAL + 1], s[P_U_LOCAL + 2]))
    ex, ey, ez, dn = _spring(cx, cy, cz, rho, u, tipx, tipy, tipz)
    if dn <= 0.0:
        return release(s, tipx, tipy, tipz)
    tx, ty, tz = ex - dn * u[0], ey - dn * u[1], ez - dn * u[2]
    tn = math.sqrt(tx * tx + ty * ty + tz * tz)
    mu_k = cp[SLIDING_RATIO] * mu_s
    limit = (mu_k if s[P_SLIDING] != 0.0 else mu_s) * dn
    if tn > limit:
        # slide: move the proxy over the surface until the tangential spring part lies
        # on the sliding cone (a few fixed-point passes: the surface is curved)
        s[P_SLIDING] = 1.0
        for _ in range(6):
            k = mu_k * dn / tn
            gx = dx + dn * u[0] + k * tx
            gy = dy + dn * u[1] + k * ty
            gz = dz + dn * u[2] + k * tz
            g = math.sqrt(gx * gx + gy * gy + gz * gz)
            u = (gx / g, gy / g, gz / g)
            ex, ey, ez, dn = _spring(cx, cy, cz, rho, u, tipx, tipy, tipz)
            if dn <= 0.0:
                return release(s, tipx, tipy, tipz)
            tx, ty, tz = ex - dn * u[0], ey - dn * u[1], ez - dn * u[2]
            tn = math.sqrt(tx * tx + ty * ty + tz * tz)
            if tn <= mu_k * dn * 1.0001:
                break
        s[P_U_LOCAL], s[P_U_LOCAL + 1], s[P_U_LOCAL + 2] = _quat_rotate(inv, u)
    else:
        s[P_SLIDING] = 0.0
    c = cp[C_F]
    # damper on the velocity of the fingertip relative to the sphere's surface point
    rx, ry, rz = radius * u[0], radius * u[1], radius * u[2]
    wx, wy, wz = ball[B_W], ball[B_W + 1], ball[B_W + 2]
    vx = tvx - ball[B_VEL] - (wy * rz - wz * ry)
    vy = tvy - ball[B_VEL + 1] - (wz * rx - wx * rz)
    vz = tvz - ball[B_VEL + 2] - (wx * ry - wy * rx)
    d = cp[D_F]
    fx, fy, fz = c * ex - d * vx, c * ey - d * vy, c * ez - d * vz
    fn = fx * u[0] + fy * u[1] + fz * u[2]
    if fn < 0.0:  # a contact only pushes: drop a pulling normal component
        fx, fy, fz = fx - fn * u[0], fy - fn * u[1], fz - fn * u[2]
    s[P_FORCE], s[P_FORCE + 1], s[P_FORCE + 2] = fx, fy, fz
    s[P_NORMAL_FORCE] = c * dn
    s[P_FRICTION], s[P_FRICTION + 1], s[P_FRICTION + 2] = c * tx, c * ty, c * tz
    s[P_PENETRATION] = dn
    s[P_NORMAL], s[P_NORMAL + 1], s[P_NORMAL + 2] = u
    s[P_PROXY], s[P_PROXY + 1], s[P_PROXY + 2] = cx + rho * u[0], cy + rho * u[1], cz + rho * u[2]
    s[P_POINT], s[P_POINT + 1], s[P_POINT + 2] = cx + rx, cy + ry, cz + rz
    s[P_CENTRE], s[P_CENTRE + 1], s[P_CENTRE + 2] = cx, cy, cz
    return True


def ground_contact(centre: Sequence[float], lin_vel: Sequence[float], ang_vel: Sequence[float],
                   radius: float, c_s: float, d_s: float,
                   p: 'ContactParams') -> tuple[float, float, float] | None:
    """Sphere-ground force (fx, fy, fz) at the lowest point, or None when not touching.

    Normal: ``c_s * depth - d_s * v_z`` (never pulling). Tangential: ``-ground_damping *``
    the contact point's velocity, clamped at ``mu_ground`` times the normal force.
    """
    ball = _ball_row(centre, (0.0, 0.0, 0.0, 1.0), lin_vel, ang_vel)
    fx, fy, fz, touching = ground_force(ball, float(radius), float(c_s), float(d_s), p.array())
    return (fx, fy, fz) if touching else None


@njit(cache=True)
def ground_force(ball: np.ndarray, radius: float, c_s: float, d_s: float,
                 cp: np.ndarray) -> tuple[float, float, float, bool]:
    """:func:`ground_contact` on a sphere state row: ``(fx, fy, fz, touching)``."""
    depth = radius - ball[B_POS + 2]
    if depth <= 0.0:
        return 0.0, 0.0, 0.0, False
    fz = c_s * depth - d_s * ball[B_VEL + 2]
    if fz <= 0.0:
        return 0.0, 0.0, 0.0, True
    wx, wy = ball[B_W], ball[B_W + 1]
    # contact point r = (0, 0, -R): v_c = v + w x r
    vcx = ball[B_VEL] - wy * radius
    vcy = ball[B_VEL + 1] + wx * radius
    fx, fy = -cp[GROUND_DAMPING] * vcx, -cp[GROUND_DAMPING] * vcy
    ft = math.hypot(fx, fy)
    lim = cp[MU_GROUND] * fz
    if ft > lim:
        fx, fy = fx * lim / ft, fy * lim / ft
    return fx, fy, fz, True

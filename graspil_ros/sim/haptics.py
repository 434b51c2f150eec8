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

Everything here works on Python floats and tuples on purpose: it runs at 1 kHz per
fingertip, where numpy's per-call overhead on 3-vectors would dominate (platform notes).
"""

from dataclasses import dataclass
import math


@dataclass
class ContactParams:
    """Rendering constants (SI). ``mu_s``, ``c_s`` and ``d_s`` come from the object."""

    c_f: float = 2000.0          # N/m, fingertip-proxy spring
    d_f: float = 3.0             # N s/m, fingertip-sphere damper
    sliding_ratio: float = 0.8   # mu_k / mu_s
    ground_damping: float = 40.0     # N s/m, tangential viscous friction at the ground point
    mu_ground: float = 0.6           # Coulomb limit of the ground friction
    max_penetration: float = 0.02    # m, deeper fingertip penetration = blow-up


def quat_rotate(q, v):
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


def quat_rotate_inverse(q, v):
    """Rotate ``v`` by the inverse (conjugate) of unit quaternion ``q``."""
    return quat_rotate((-q[0], -q[1], -q[2], q[3]), v)


class Proxy:
    """God-object of one fingertip on one sphere; :meth:`update` once per physics step.

    After an update, ``force`` is the force on the fingertip (the sphere gets its negative at
    ``point``), ``in_contact``/``sliding`` the contact state, ``proxy`` the proxy's world
    position, ``normal`` the outward unit normal, ``normal_force`` and ``friction`` the
    spring's normal magnitude and tangential force (on the fingertip), ``penetration`` the
    fingertip's depth below the proxy surface, ``centre`` the sphere centre it was rendered
    against.
    """

    __slots__ = ('name', 'in_contact', 'sliding', 'u_local', 'proxy', 'point', 'normal',
                 'force', 'normal_force', 'friction', 'penetration', 'centre')

    def __init__(self, name):
        self.name = name
        self.reset()

    def reset(self):
        """Forget the contact: the proxy sits on the fingertip again."""
        self.in_contact = False
        self.sliding = False
        self.u_local = (0.0, 0.0, 1.0)
        self.proxy = (0.0, 0.0, 0.0)
        self.point = (0.0, 0.0, 0.0)
        self.normal = (0.0, 0.0, 1.0)
        self.force = (0.0, 0.0, 0.0)
        self.normal_force = 0.0
        self.friction = (0.0, 0.0, 0.0)
        self.penetration = 0.0
        self.centre = (0.0, 0.0, 0.0)

    def release(self, tip):
        """End the contact (the fingertip is outside): proxy on the fingertip, no force."""
        self.in_contact = False
        self.sliding = False
        self.proxy = tip
        self.force = (0.0, 0.0, 0.0)
        self.normal_force = 0.0
        self.friction = (0.0, 0.0, 0.0)
        self.penetration = 0.0
        return False

    def update(self, tip, tip_vel, centre, orn, lin_vel, ang_vel, radius, r_tip, mu_s, p):
        """Render one step; return True while in contact (then ``force`` is non-zero).

        ``tip``/``tip_vel``: fingertip point and velocity; ``centre``, ``orn`` (quaternion
        x, y, z, w), ``lin_vel``, ``ang_vel``: the sphere's state; ``radius``: sphere
        radius; ``r_tip``: fingertip pad radius; ``mu_s``: static friction coefficient;
        ``p``: :class:`ContactParams`.
        """
        rho = radius + r_tip
        dx, dy, dz = tip[0] - centre[0], tip[1] - centre[1], tip[2] - centre[2]
        if not self.in_contact:
            d2 = dx * dx + dy * dy + dz * dz
            if d2 >= rho * rho:
                return self.release(tip)
            dist = math.sqrt(d2)
            if dist < 1e-12:
                u = (0.0, 0.0, 1.0)
            else:
                u = (dx / dist, dy / dist, dz / dist)
            self.u_local = quat_rotate_inverse(orn, u)
            self.in_contact = True
            self.sliding = False
        else:
            # u = quat_rotate(orn, u_local), inlined (this runs every step per contact)
            x, y, z, w = orn
            vx, vy, vz = self.u_local
            tx = 2.0 * (y * vz - z * vy)
            ty = 2.0 * (z * vx - x * vz)
            tz = 2.0 * (x * vy - y * vx)
            u = (vx + w * tx + (y * tz - z * ty), vy + w * ty + (z * tx - x * tz),
                 vz + w * tz + (x * ty - y * tx))
        # spring from fingertip to proxy
        ex = centre[0] + rho * u[0] - tip[0]
        ey = centre[1] + rho * u[1] - tip[1]
        ez = centre[2] + rho * u[2] - tip[2]
        dn = ex * u[0] + ey * u[1] + ez * u[2]
        if dn <= 0.0:
            return self.release(tip)
        tx, ty, tz = ex - dn * u[0], ey - dn * u[1], ez - dn * u[2]
        tn = math.sqrt(tx * tx + ty * ty + tz * tz)
        mu_k = p.sliding_ratio * mu_s
        limit = (mu_k if self.sliding else mu_s) * dn
        if tn > limit:
            # slide: move the proxy over the surface until the tangential spring part lies
            # on the sliding cone (a few fixed-point passes: the surface is curved)
            self.sliding = True
            for _ in range(6):
                s = mu_k * dn / tn
                gx = dx + dn * u[0] + s * tx
                gy = dy + dn * u[1] + s * ty
                gz = dz + dn * u[2] + s * tz
                g = math.sqrt(gx * gx + gy * gy + gz * gz)
                u = (gx / g, gy / g, gz / g)
                ex = centre[0] + rho * u[0] - tip[0]
                ey = centre[1] + rho * u[1] - tip[1]
                ez = centre[2] + rho * u[2] - tip[2]
                dn = ex * u[0] + ey * u[1] + ez * u[2]
                if dn <= 0.0:
                    return self.release(tip)
                tx, ty, tz = ex - dn * u[0], ey - dn * u[1], ez - dn * u[2]
                tn = math.sqrt(tx * tx + ty * ty + tz * tz)
                if tn <= mu_k * dn * 1.0001:
                    break
            self.u_local = quat_rotate_inverse(orn, u)
        else:
            self.sliding = False
        c = p.c_f
        # damper on the velocity of the fingertip relative to the sphere's surface point
        rx, ry, rz = radius * u[0], radius * u[1], radius * u[2]
        wx, wy, wz = ang_vel
        vx = tip_vel[0] - lin_vel[0] - (wy * rz - wz * ry)
        vy = tip_vel[1] - lin_vel[1] - (wz * rx - wx * rz)
        vz = tip_vel[2] - lin_vel[2] - (wx * ry - wy * rx)
        d = p.d_f
        fx, fy, fz = c * ex - d * vx, c * ey - d * vy, c * ez - d * vz
        fn = fx * u[0] + fy * u[1] + fz * u[2]
        if fn < 0.0:  # a contact only pushes: drop a pulling normal component
            fx, fy, fz = fx - fn * u[0], fy - fn * u[1], fz - fn * u[2]
        self.force = (fx, fy, fz)
        self.normal_force = c * dn
        self.friction = (c * tx, c * ty, c * tz)
        self.penetration = dn
        self.normal = u
        self.proxy = (centre[0] + rho * u[0], centre[1] + rho * u[1], centre[2] + rho * u[2])
        self.point = (centre[0] + rx, centre[1] + ry, centre[2] + rz)
        self.centre = centre
        return True


def ground_contact(centre, lin_vel, ang_vel, radius, c_s, d_s, p):
    """Sphere-ground force (fx, fy, fz) at the lowest point, or None when not touching.

    Normal: ``c_s * depth - d_s * v_z`` (never pulling). Tangential: ``-ground_damping *``
    the contact point's velocity, clamped at ``mu_ground`` times the normal force.
    """
    depth = radius - centre[2]
    if depth <= 0.0:
        return None
    fz = c_s * depth - d_s * lin_vel[2]
    if fz <= 0.0:
        return (0.0, 0.0, 0.0)
    wx, wy, _ = ang_vel
    # contact point r = (0, 0, -R): v_c = v + w x r = v + (-wy * -R ... )
    vcx = lin_vel[0] - wy * radius
    vcy = lin_vel[1] + wx * radius
    fx, fy = -p.ground_damping * vcx, -p.ground_damping * vcy
    ft = math.hypot(fx, fy)
    lim = p.mu_ground * fz
    if ft > lim:
        fx, fy = fx * lim / ft, fy * lim / ft
    return (fx, fy, fz)

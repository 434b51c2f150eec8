"""The grasped sphere as a free rigid body, integrated in plain Python floats.

Every force on the sphere is the simulator's own (gravity, the rendered fingertip forces,
the single-point ground contact): PyBullet's collisions are off. Integrating such a body in
PyBullet costs two state requests per step (pose, velocity) of ~35k instructions each, more
than the integration itself, so :class:`SphereBody` integrates it the way Bullet's
``btRigidBody`` does (``btDiscreteDynamicsWorld``: velocities first, semi-implicit Euler,
then the pose with ``btTransformUtil::integrateTransform``'s exponential map), and the
PyBullet sphere is a massless visual moved only to be drawn. A sphere's inertia is
isotropic, so the gyroscopic term vanishes and ``I w' = tau`` holds exactly.
``test/test_sim_sphere.py`` checks it against PyBullet's own integration.
"""

import math

#: Bullet's cap on the rotation per step (``ANGULAR_MOTION_THRESHOLD``, a quarter turn).
ANGULAR_MOTION_THRESHOLD = 0.5 * math.pi * 0.5


class SphereBody:
    """Position, orientation (x, y, z, w), velocity and angular velocity of a sphere."""

    __slots__ = ('mass', 'inertia', 'gravity', 'position', 'orientation', 'velocity',
                 'angular_velocity')

    def __init__(self, mass, radius, gravity=9.81):
        if not mass > 0 or not radius > 0:
            raise ValueError('the sphere needs a mass > 0 and a radius > 0')
        self.mass = float(mass)
        self.inertia = 0.4 * self.mass * radius * radius
        self.gravity = float(gravity)
        self.reset((0.0, 0.0, radius))

    def reset(self, position, orientation=(0.0, 0.0, 0.0, 1.0), velocity=(0.0, 0.0, 0.0),
              angular_velocity=(0.0, 0.0, 0.0)):
        """Place the sphere; every argument is a 3- (or 4-) sequence of floats."""
        self.position = tuple(float(v) for v in position)
        x, y, z, w = (float(v) for v in orientation)
        n = math.sqrt(x * x + y * y + z * z + w * w)
        if not n > 0:
            raise ValueError('the orientation must be a non-zero quaternion')
        self.orientation = (x / n, y / n, z / n, w / n)
        self.velocity = tuple(float(v) for v in velocity)
        self.angular_velocity = tuple(float(v) for v in angular_velocity)

    def step(self, force, torque, dt):
        """Advance ``dt`` under ``force`` (at the centre) and ``torque``, plus gravity."""
        m, inertia = self.mass, self.inertia
        vx, vy, vz = self.velocity
        vx += dt * force[0] / m
        vy += dt * force[1] / m
        vz += dt * (force[2] / m - self.gravity)
        wx, wy, wz = self.angular_velocity
        wx += dt * torque[0] / inertia
        wy += dt * torque[1] / inertia
        wz += dt * torque[2] / inertia
        self.velocity = (vx, vy, vz)
        self.angular_velocity = (wx, wy, wz)
        px, py, pz = self.position
        self.position = (px + dt * vx, py + dt * vy, pz + dt * vz)
        angle = math.sqrt(wx * wx + wy * wy + wz * wz)
        if angle * dt > ANGULAR_MOTION_THRESHOLD:
            angle = ANGULAR_MOTION_THRESHOLD / dt
        if angle < 0.001:   # Taylor expansion of sin(a dt / 2) / a, as Bullet does
            s = 0.5 * dt - dt * dt * dt * 0.020833333333 * angle * angle
        else:
            s = math.sin(0.5 * angle * dt) / angle
        ax, ay, az, aw = wx * s, wy * s, wz * s, math.cos(0.5 * angle * dt)
        if ax or ay or az:
            x, y, z, w = self.orientation
            # dorn * orn
            qx = aw * x + ax * w + ay * z - az * y
            qy = aw * y + ay * w + az * x - ax * z
            qz = aw * z + az * w + ax * y - ay * x
            qw = aw * w - ax * x - ay * y - az * z
            n = math.sqrt(qx * qx + qy * qy + qz * qz + qw * qw)
            self.orientation = (qx / n, qy / n, qz / n, qw / n)

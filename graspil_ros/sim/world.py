"""The hand-and-sphere world: PyBullet multibody dynamics plus haptic contact rendering.

One :class:`World` owns one PyBullet DIRECT client with a ground plane, the hand and a sphere.
The hand is a free palm body that a fixed constraint pulls to the palm (tracker) target, and
five fixed-base finger multibodies (URDF from :func:`graspil_ros.hand.urdf.finger_urdf`)
whose bases follow the palm every step; the 11 passive joints are tied to their masters by
gear constraints (a ratio of 0 by a position motor).
PyBullet's own collisions are switched off: every fingertip-sphere force comes from the
god-object proxies and the sphere-ground force from the single-point spring-damper of
:mod:`graspil_ros.sim.haptics`, applied to both bodies every step. Finger dynamics,
equation (3) of the paper, are PyBullet's multibody (inertia, gravity, coupling constraints,
the rendered J^T f).

Usage without ROS::

    world = World(ObjectParams(radius=0.04, mass=0.40, friction=1.0))
    for _ in range(1000):
        world.step(torques_9)            # N m, layout.ACTUATORS order, saturated
    q = world.actuator_positions()       # (9,), master joint positions
    J = world.jacobian('index')          # (3, 9) w.r.t. the actuators
    sigma = world.tension().sigma[0]     # thumb-index internal tension, N

A step that diverges (deep penetration, runaway speed, NaN) raises
:class:`SimulationDivergedError`; call :meth:`World.reset` before stepping again.
"""

from dataclasses import dataclass, field, replace
import math
from operator import gt, itemgetter, lt
import os
import tempfile

import numpy as np
import pybullet as pb

from graspil_ros.grasp import decompose, virtual_linkage
from graspil_ros.hand import kinematics
from graspil_ros.hand.layout import ACTUATORS, FINGERS, JOINTS, MASTER_JOINT
from graspil_ros.hand.urdf import fingers_urdf
from graspil_ros.sim.haptics import ContactParams, ground_contact, Proxy, quat_rotate

#: Palm facing the ground, fingers along world +x (180 degrees about x).
PALM_DOWN = (1.0, 0.0, 0.0, 0.0)
_POS, _VEL = itemgetter(0), itemgetter(1)


class SimulationDivergedError(RuntimeError):
    """The simulation blew up; ``reason`` says how. Reset the world before stepping again."""

    def __init__(self, reason, time):
        super().__init__(f'simulation diverged at t = {time:.3f} s: {reason}')
        self.reason = reason
        self.time = time


#: Former name, kept for callers.
SimulationDiverged = SimulationDivergedError


@dataclass
class ObjectParams:
    """The sphere: SI units; ``stiffness``/``damping`` are the sphere-ground c_s / d_s."""

    radius: float = 0.04
    mass: float = 0.40
    stiffness: float = 20000.0
    damping: float = 40.0
    friction: float = 1.0        # static fingertip-sphere coefficient mu_s

    def check(self):
        """Return an error text telling what to change, or None if valid."""
        for name in ('radius', 'mass', 'stiffness', 'damping', 'friction'):
            v = getattr(self, name)
            if not isinstance(v, (int, float)) or not math.isfinite(v):
                return f'{name} must be a finite number, got {v!r}'
        if self.radius <= 0:
            return f'radius must be > 0 m, got {self.radius}'
        if self.mass <= 0:
            return f'mass must be > 0 kg, got {self.mass}'
        if self.stiffness <= 0:
            return f'stiffness must be > 0 N/m, got {self.stiffness}'
        if self.damping < 0 or self.friction < 0:
            return 'damping and friction must be >= 0'
        return None


@dataclass
class WorldParams:
    """Integration and safety settings."""

    dt: float = 1e-3
    gravity: float = 9.81
    solver_iterations: int = 10
    palm_max_force: float = 400.0    # N, of the palm constraint
    gear_max_force: float = 50.0     # N m, of each coupling constraint
    gear_erp: float = 0.5            # drift correction of the coupling constraints
    limit_max_torque: float = 5.0    # N m, of the motor that holds a joint at its limit
    max_object_speed: float = 5.0    # m/s, faster = diverged
    max_joint_speed: float = 80.0    # rad/s, faster = diverged
    check_every: int = 5             # steps between limit/speed checks nobody asked for
    #: fingers per fixed-base simulation body (FINGERS order). Every state read is one
    #: PyBullet request of a fixed cost (~35k instructions, a tenth of a step), so fewer
    #: bodies mean fewer reads, while gear constraints cost more on bigger bodies. Thumb
    #: and index apart, middle + ring + little together (docs/simulator.md, Benchmark):
    #: thumb + index in one body would save 7 % per grasp step but lets a gear coupling
    #: slip 4-30x more while a joint-limit motor pushes (solver rows of one body interact).
    finger_bodies: tuple = (('thumb',), ('index',), ('middle', 'ring', 'little'))
    object_start: tuple = (0.0, 0.0)     # sphere x, y on the ground at reset
    contact: ContactParams = field(default_factory=ContactParams)


@dataclass
class ContactInfo:
    """One fingertip's rendered contact (world frame, SI)."""

    finger: str
    in_contact: bool
    sliding: bool
    point: np.ndarray          # on the sphere surface
    proxy: np.ndarray
    normal: np.ndarray         # outward unit normal
    normal_force: float
    friction_force: np.ndarray  # tangential spring force on the fingertip
    force: np.ndarray          # total force on the fingertip (the object gets -force)
    penetration: float


def default_palm_position(obj, kin=None):
    """Return a palm position hovering over the sphere resting at the origin."""
    return (-0.105, 0.028, 2 * obj.radius + 0.045)


class World:
    """Hand, sphere and ground in one PyBullet client; see the module docstring."""

    def __init__(self, obj=None, params=None, kin=None, palm_position=None,
                 palm_orientation=PALM_DOWN, q_act=None):
        self.obj = obj or ObjectParams()
        err = self.obj.check()
        if err:
            raise ValueError(err)
        self.params = params or WorldParams()
        self.contact_params = self.params.contact
        self.kin = kin or kinematics.load()
        self.dt = float(self.params.dt)
        self._cid = pb.connect(pb.DIRECT)
        self._build_scene()
        self._sphere = None
        self._make_sphere()
        self.proxies = [Proxy(f) for f in FINGERS]
        self.reset(palm_position, palm_orientation, q_act)

    # -- building ---------------------------------------------------------------------
    def _build_scene(self):
        c = self._cid
        kin = self.kin
        pb.resetSimulation(physicsClientId=c)
        pb.setGravity(0, 0, -self.params.gravity, physicsClientId=c)
        pb.setTimeStep(self.dt, physicsClientId=c)
        pb.setPhysicsEngineParameter(numSolverIterations=self.params.solver_iterations,
                                     numSubSteps=0, physicsClientId=c)
        vis = pb.createVisualShape(pb.GEOM_BOX, halfExtents=[1.0, 1.0, 0.001],
                                   rgbaColor=[0.78, 0.80, 0.74, 1], physicsClientId=c)
        self._ground = pb.createMultiBody(0, -1, vis, [0, 0, -0.001], physicsClientId=c)
        # palm: a free rigid body (origin = palm frame = its centre of mass) that a fixed
        # constraint pulls to the tracker target
        sx, sy, sz = kin.palm_size
        vis = pb.createVisualShape(pb.GEOM_BOX, halfExtents=[sx / 2, sy / 2, sz / 2],
                                   visualFramePosition=[sx / 2, 0, 0],
                                   rgbaColor=[0.55, 0.57, 0.62, 1], physicsClientId=c)
        self._palm = pb.createMultiBody(kin.palm_mass, -1, vis, [0, 0, 0.3], PALM_DOWN,
                                        physicsClientId=c)
        m = kin.palm_mass
        pb.changeDynamics(self._palm, -1, localInertiaDiagonal=[
            m * (sy * sy + sz * sz) / 12, m * (sx * sx + sz * sz) / 12,
            m * (sx * sx + sy * sy) / 12], physicsClientId=c)
        self._palm_constraint = pb.createConstraint(
            self._palm, -1, -1, -1, pb.JOINT_FIXED, [0, 0, 0], [0, 0, 0], [0, 0, 0.3],
            childFrameOrientation=PALM_DOWN, physicsClientId=c)
        pb.changeConstraint(self._palm_constraint, maxForce=self.params.palm_max_force,
                            physicsClientId=c)
        groups = tuple(tuple(g) for g in self.params.finger_bodies)
        if tuple(f for g in groups for f in g) != FINGERS or not all(groups):
            raise ValueError(f'finger_bodies {groups} must split {FINGERS} into non-empty '
                             'groups in that order')
        # fingers: fixed-base multibodies (a group of fingers each), bases kept on the palm
        self._bodies = []           # body id per group
        self._finger_body = []      # body id per finger
        self._finger_links = []     # per finger: link index of each of its 4 joints
        self._master_reads = []     # per body: (body, master links), ACTUATORS order
        self._torque_plan = []      # per body: (body, master links, slice start, end)
        self._gears = []
        self._links = {}            # JOINTS index -> (body, link)
        start = 0
        for group in groups:
            fd, path = tempfile.mkstemp(suffix='.urdf', prefix='graspil_fingers_')
            with os.fdopen(fd, 'w') as fh:
                fh.write(fingers_urdf(kin, group))
            try:
                body = pb.loadURDF(path, [0, 0, 0.3], PALM_DOWN, useFixedBase=True,
                                   flags=pb.URDF_USE_INERTIA_FROM_FILE, physicsClientId=c)
            finally:
                os.unlink(path)
            self._bodies.append(body)
            n = pb.getNumJoints(body, physicsClientId=c)
            info = [pb.getJointInfo(body, k, physicsClientId=c) for k in range(n)]
            by_name = {i[1].decode(): i[0] for i in info}
            revolute = [i[0] for i in info if i[2] == pb.JOINT_REVOLUTE]
            for link in range(-1, n):
                pb.setCollisionFilterGroupMask(body, link, 0, 0, physicsClientId=c)
            pb.setJointMotorControlArray(body, revolute, pb.VELOCITY_CONTROL,
                                         forces=[0.0] * len(revolute), physicsClientId=c)
            masters = []
            for finger in group:
                rows = kin.finger_joints(finger)
                self._finger_body.append(body)
                self._finger_links.append([by_name[JOINTS[i]] for i in rows])
                for i in rows:
                    self._links[i] = (body, by_name[JOINTS[i]])
                    j = kin.joints[i]
                    if j.master == j.name:
                        masters.append(by_name[j.name])
                    elif j.ratio != 0.0:     # ratio 0: a fixed joint in the body's URDF
                        g = pb.createConstraint(body, by_name[j.name], body,
                                                by_name[j.master], pb.JOINT_GEAR, [0, 1, 0],
                                                [0, 0, 0], [0, 0, 0], physicsClientId=c)
                        # PyBullet's gear rule is q_a + gearRatio * q_b = 0
                        pb.changeConstraint(g, gearRatio=-j.ratio,
                                            maxForce=self.params.gear_max_force,
                                            erp=self.params.gear_erp, physicsClientId=c)
                        self._gears.append(g)
            self._master_reads.append((body, masters))
            self._torque_plan.append((body, masters, start, start + len(masters)))
            start += len(masters)
        if start != len(ACTUATORS):
            raise ValueError('the coupling does not leave exactly 9 actuated joints')
        order = [JOINTS[i] for g in groups for f in g for i in kin.finger_joints(f)
                 if kin.joints[i].master == JOINTS[i]]
        if order != [MASTER_JOINT[a] for a in ACTUATORS]:
            raise ValueError(f'actuated joints {order} are not in ACTUATORS order')
        self._coupling = kin.coupling
        self._max_torque = kin.max_torque.tolist()
        self._min_limit = min(self._max_torque)
        self._master_rows = [JOINTS.index(MASTER_JOINT[a]) for a in ACTUATORS]
        self._limit_pairs = [(kin.joints[r].lower, kin.joints[r].upper)
                             for r in self._master_rows]
        self._limit_on = [0] * len(ACTUATORS)
        self._limits_engaged = False
        self._lower = [lo for lo, _ in self._limit_pairs]
        self._upper = [hi for _, hi in self._limit_pairs]
        self._master_where = [self._links[r] for r in self._master_rows]
        self._distal = [links[3] for links in self._finger_links]
        self._tip_len = [kin.joints[kin.finger_joints(f)[3]].segment for f in FINGERS]
        # per finger: (joint k in the finger, actuator column, ratio) of the coupling
        self._finger_coupling = [
            [(k, col, float(kin.coupling[4 * f + k, col])) for k in range(4)
             for col in range(len(ACTUATORS)) if kin.coupling[4 * f + k, col] != 0.0]
            for f in range(len(FINGERS))]
        # per finger and joint: its axis in its link frame (the URDF joint frame)
        self._axes = [[kin.joints[i].axis for i in kin.finger_joints(f)] for f in FINGERS]
        # J^T F plan per finger: groups of consecutive joints about the same axis (they share
        # it in the world: a rotation about an axis leaves it in place), each as (first
        # joint, axis index 0-2 when it is +-x, +-y or +-z of the link frame else -1,
        # [(joint, actuator column, ratio * axis sign)])
        self._jt_groups = []
        for f, finger in enumerate(FINGERS):
            rows = kin.finger_joints(finger)
            groups = []
            for k in range(4):
                axis = self._axes[f][k]
                if not groups or axis != self._axes[f][k - 1] or any(kin.joints[rows[k]].rpy):
                    nz = [i for i in range(3) if axis[i] != 0.0]
                    unit = len(nz) == 1 and abs(axis[nz[0]]) == 1.0
                    groups.append((k, nz[0] if unit else -1, axis[nz[0]] if unit else 1.0, []))
                k0, i, sign, entries = groups[-1]
                entries += [(k, col, ratio * sign) for kk, col, ratio in self._finger_coupling[f]
                            if kk == k]
            self._jt_groups.append([g for g in groups if g[3]])
        self._finger_index = {f: i for i, f in enumerate(FINGERS)}
        # per body all its finger links (one batched read serves every finger of it)
        self._body_links = [[k for f in range(len(FINGERS)) if self._finger_body[f] == b
                             for k in self._finger_links[f]] for b in self._bodies]
        self._finger_bi = [self._bodies.index(b) for b in self._finger_body]
        self._finger_slot = [self._body_links[self._finger_bi[f]].index(links[0])
                             for f, links in enumerate(self._finger_links)]
        # per body: every link of a finger joint, JOINTS order, for reading all 20 joints
        self._joint_reads = []
        for body in self._bodies:
            rows = [i for i in range(len(JOINTS)) if self._links[i][0] == body]
            movable = [i for i in rows if kin.joints[i].master == JOINTS[i]
                       or kin.joints[i].ratio != 0.0]
            self._joint_reads.append((body, [self._links[i][1] for i in movable], movable))

    def _make_sphere(self):
        c = self._cid
        if self._sphere is not None:
            pb.removeBody(self._sphere, physicsClientId=c)
        r, m = self.obj.radius, self.obj.mass
        col = pb.createCollisionShape(pb.GEOM_SPHERE, radius=r, physicsClientId=c)
        vis = pb.createVisualShape(pb.GEOM_SPHERE, radius=r, rgbaColor=[0.2, 0.45, 0.85, 1],
                                   physicsClientId=c)
        self._sphere = pb.createMultiBody(m, col, vis, [0, 0, r], physicsClientId=c)
        pb.setCollisionFilterGroupMask(self._sphere, -1, 0, 0, physicsClientId=c)
        inertia = 0.4 * m * r * r
        pb.changeDynamics(self._sphere, -1, localInertiaDiagonal=[inertia] * 3,
                          physicsClientId=c)
        pb.changeDynamics(self._sphere, -1, linearDamping=0.0, physicsClientId=c)
        pb.changeDynamics(self._sphere, -1, angularDamping=0.0, physicsClientId=c)

    # -- episode ----------------------------------------------------------------------
    def reset(self, palm_position=None, palm_orientation=PALM_DOWN, q_act=None,
              object_xy=None):
        """Put the sphere at rest on the ground and the hand at the given pose and posture."""
        c = self._cid
        if palm_position is None:
            palm_position = default_palm_position(self.obj, self.kin)
        palm_position = tuple(float(v) for v in palm_position)
        palm_orientation = tuple(float(v) for v in palm_orientation)
        pb.resetBasePositionAndOrientation(self._palm, palm_position, palm_orientation,
                                           physicsClientId=c)
        pb.resetBaseVelocity(self._palm, [0, 0, 0], [0, 0, 0], physicsClientId=c)
        q_act = np.zeros(len(ACTUATORS)) if q_act is None else np.asarray(q_act, float)
        if q_act.shape != (len(ACTUATORS),):
            raise ValueError(f'q_act must have {len(ACTUATORS)} values')
        q = (self._coupling @ q_act).tolist()
        for body in self._bodies:
            pb.resetBasePositionAndOrientation(body, palm_position, palm_orientation,
                                               physicsClientId=c)
        for body, links, rows in self._joint_reads:
            for link, i in zip(links, rows):
                pb.resetJointState(body, link, q[i], 0.0, physicsClientId=c)
        for k, on in enumerate(self._limit_on):
            if on:
                body, link = self._master_where[k]
                pb.setJointMotorControl2(body, link, pb.VELOCITY_CONTROL, force=0.0,
                                         physicsClientId=c)
        self._limit_on = [0] * len(ACTUATORS)
        self._limits_engaged = False
        self._palm_state = (palm_position, palm_orientation)
        self._palm_vel = ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
        self._palm_moving = False
        self.set_palm_target(palm_position, palm_orientation)
        self._palm_watch = 500
        xy = tuple(object_xy if object_xy is not None else self.params.object_start)
        r = self.obj.radius
        mg = self.obj.mass * self.params.gravity
        z = r - mg / self.obj.stiffness   # resting depth of the ground spring
        pb.resetBasePositionAndOrientation(self._sphere, [xy[0], xy[1], z], [0, 0, 0, 1],
                                           physicsClientId=c)
        pb.resetBaseVelocity(self._sphere, [0, 0, 0], [0, 0, 0], physicsClientId=c)
        for proxy in self.proxies:
            proxy.reset()
        self.time = 0.0
        self.steps = 0
        self.torques = [0.0] * len(ACTUATORS)
        self.saturated = 0
        self.ground_force = (0.0, 0.0, mg)
        self._next_check = [0] * len(FINGERS)
        self._tips = [None] * len(FINGERS)
        self._tips_at = [-10] * len(FINGERS)   # step at which _tips[f] was rendered
        self.invalidate()
        self._read_joints()

    def invalidate(self):
        """Forget every state read in this step and look at every fingertip again.

        Reads are cached per step (the state only changes in :meth:`step`); call this after
        moving bodies behind the world's back (e.g. ``pybullet.resetBasePositionAndOrientation``
        on the sphere).
        """
        self._joints_step = self._masters_step = -1
        self._frames = [None] * len(self._bodies)  # (step, link states) per body
        self._distal_st = [None] * len(FINGERS)   # distal link state per finger
        self._distal_at = [-1] * len(FINGERS)     # step at which _distal_st[f] was read
        self._next_check = [0] * len(FINGERS)

    def set_object(self, obj):
        """Replace the sphere (validated; ValueError says what to change) and reset."""
        err = obj.check()
        if err:
            raise ValueError(err)
        self.obj = replace(obj)
        self._make_sphere()
        self.reset()

    def set_friction(self, mu):
        """Change the fingertip-sphere static friction coefficient without a reset."""
        if not math.isfinite(mu) or mu < 0:
            raise ValueError(f'friction must be >= 0, got {mu}')
        self.obj.friction = float(mu)

    def set_palm_target(self, position, orientation=PALM_DOWN):
        """Move the palm's constraint target (the tracker pose); the palm follows."""
        target = (tuple([float(v) for v in position]), tuple([float(v) for v in orientation]))
        if target != getattr(self, 'palm_target', None):
            pb.changeConstraint(self._palm_constraint, target[0], target[1],
                                maxForce=self.params.palm_max_force, physicsClientId=self._cid)
            self.palm_target = target
            self._palm_watch = 500    # steps to watch the palm settle after a new target

    # -- stepping ---------------------------------------------------------------------
    def step(self, torques=None):
        """Advance one ``dt``: render the contacts, apply forces and torques, integrate.

        ``torques``: 9 values (N m) in ACTUATORS order, saturated at the configured limits;
        None applies zero torque. Raises ValueError for a wrong length or a non-finite value
        (nothing is applied) and :class:`SimulationDivergedError` when the step blew up.
        """
        c = self._cid
        if torques is None:
            tau = [0.0] * 9
        else:
            tau = torques if type(torques) is list else list(torques)
            if len(tau) != 9:
                raise ValueError(f'expected 9 torques (ACTUATORS order), got {len(tau)}')
            total = sum(tau)
            if total != total or total in (math.inf, -math.inf):
                raise ValueError('torques must be finite (NaN or inf given)')
            lim = self._max_torque
            if max(tau) > self._min_limit or min(tau) < -self._min_limit:
                clipped = None
                for k in range(9):
                    v = tau[k]
                    if v > lim[k] or v < -lim[k]:
                        if clipped is None:
                            clipped = [float(x) for x in tau]
                        clipped[k] = lim[k] if v > 0 else -lim[k]
                if clipped is not None:
                    self.saturated += 1
                    tau = clipped
        self.torques = tau
        sphere = self._sphere
        centre, orn = pb.getBasePositionAndOrientation(sphere, physicsClientId=c)
        lin, ang = pb.getBaseVelocity(sphere, physicsClientId=c)
        obj = self.obj
        radius = obj.radius
        p = self.contact_params
        r_tip = self.kin.fingertip_radius
        rho = radius + r_tip
        fx = fy = fz = tx = ty = tz = 0.0
        steps = self.steps
        next_check = self._next_check
        proxies = self.proxies
        for f in range(5):
            proxy = proxies[f]
            if not proxy.in_contact and steps < next_check[f]:
                continue
            st = self._distal_state(f)
            # fingertip = (segment, 0, 0) in the distal link frame (x axis of its rotation)
            L = self._tip_len[f]
            qx, qy, qz, qw = st[5]
            lp = st[4]
            tip = (lp[0] + L * (1.0 - 2.0 * (qy * qy + qz * qz)),
                   lp[1] + L * 2.0 * (qx * qy + qz * qw),
                   lp[2] + L * 2.0 * (qx * qz - qy * qw))
            self._tips[f] = tip
            self._tips_at[f] = steps
            dx, dy, dz = tip[0] - centre[0], tip[1] - centre[1], tip[2] - centre[2]
            if not proxy.in_contact:
                gap = math.sqrt(dx * dx + dy * dy + dz * dz) - rho
                if gap > 0.0:
                    # far away: look again when it could have closed the gap at 2 m/s
                    next_check[f] = steps + min(int(gap / (2.0 * self.dt)), 50)
                    if proxy.penetration or proxy.force[0]:
                        proxy.release(tip)
                    proxy.proxy = tip
                    continue
            # fingertip velocity: the distal link's (its base is held still) plus the
            # palm's rigid motion
            v, w, com = st[6], st[7], st[0]
            rx, ry, rz = tip[0] - com[0], tip[1] - com[1], tip[2] - com[2]
            tip_vel = (v[0] + w[1] * rz - w[2] * ry, v[1] + w[2] * rx - w[0] * rz,
                       v[2] + w[0] * ry - w[1] * rx)
            if self._palm_moving:
                palm_pos = self._palm_state[0]
                pv, pw = self._palm_vel
                sx, sy, sz = tip[0] - palm_pos[0], tip[1] - palm_pos[1], tip[2] - palm_pos[2]
                tip_vel = (tip_vel[0] + pv[0] + pw[1] * sz - pw[2] * sy,
                           tip_vel[1] + pv[1] + pw[2] * sx - pw[0] * sz,
                           tip_vel[2] + pv[2] + pw[0] * sy - pw[1] * sx)
            if proxy.update(tip, tip_vel, centre, orn, lin, ang, radius, r_tip, obj.friction,
                            p):
                if proxy.penetration > p.max_penetration:
                    raise SimulationDivergedError(
                        f'{proxy.name} fingertip {proxy.penetration * 1e3:.1f} mm deep in '
                        'the sphere', self.time)
                frc = proxy.force
                pb.applyExternalForce(self._finger_body[f], self._distal[f], frc, tip,
                                      pb.WORLD_FRAME, physicsClientId=c)
                pt = proxy.point
                rx, ry, rz = pt[0] - centre[0], pt[1] - centre[1], pt[2] - centre[2]
                fx -= frc[0]
                fy -= frc[1]
                fz -= frc[2]
                tx -= ry * frc[2] - rz * frc[1]
                ty -= rz * frc[0] - rx * frc[2]
                tz -= rx * frc[1] - ry * frc[0]
            else:
                next_check[f] = steps + 1
        g = ground_contact(centre, lin, ang, radius, obj.stiffness, obj.damping, p)
        if g is not None:
            fx += g[0]
            fy += g[1]
            fz += g[2]
            # the tangential ground force acts at (0, 0, -R) from the centre
            tx += radius * g[1]
            ty -= radius * g[0]
            self.ground_force = g
        else:
            self.ground_force = (0.0, 0.0, 0.0)
        pb.applyExternalForce(sphere, -1, (fx, fy, fz), centre, pb.WORLD_FRAME,
                              physicsClientId=c)
        if tx or ty or tz:
            pb.applyExternalTorque(sphere, -1, (tx, ty, tz), pb.WORLD_FRAME,
                                   physicsClientId=c)
        for body, links, a, b in self._torque_plan:
            part = tau[a:b]
            if any(part):       # TORQUE_CONTROL lasts one step: zero needs no call
                pb.setJointMotorControlArray(body, links, pb.TORQUE_CONTROL, forces=part,
                                             physicsClientId=c)
        pb.stepSimulation(physicsClientId=c)
        self.steps = steps = steps + 1
        self.time = steps * self.dt
        # palm: while it may move, read its pose and carry the finger bases along
        if self._palm_watch > 0:
            self._palm_watch -= 1
            palm_pos, palm_orn = self._palm_state
            pos, porn = pb.getBasePositionAndOrientation(self._palm, physicsClientId=c)
            if (abs(pos[0] - palm_pos[0]) + abs(pos[1] - palm_pos[1]) + abs(pos[2] - palm_pos[2])
                    + abs(porn[0] - palm_orn[0]) + abs(porn[1] - palm_orn[1])
                    + abs(porn[2] - palm_orn[2]) > 1e-7):   # moved by more than ~0.1 um
                for body in self._bodies:
                    pb.resetBasePositionAndOrientation(body, pos, porn, physicsClientId=c)
                self._palm_vel = pb.getBaseVelocity(self._palm, physicsClientId=c)
                self._palm_moving = True
                self._palm_state = (pos, porn)
                self._palm_watch = max(self._palm_watch, 50)
            elif self._palm_moving:
                self._palm_vel = ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
                self._palm_moving = False
        if steps % self.params.check_every == 0:
            self._read_masters()   # joint limits and runaway speeds, also when nobody reads
        v2 = lin[0] * lin[0] + lin[1] * lin[1] + lin[2] * lin[2]
        if not v2 <= self.params.max_object_speed ** 2:
            raise SimulationDivergedError(f'sphere speed {math.sqrt(v2) if v2 == v2 else v2} m/s',
                                          self.time)
        if centre[2] < -radius:
            raise SimulationDivergedError('the sphere fell through the ground', self.time)

    def _distal_state(self, f):
        """PyBullet link state (with velocity) of finger ``f``'s distal link, this step."""
        if self._distal_at[f] != self.steps:
            fr = self._frames[self._finger_bi[f]]
            if fr is not None and fr[0] == self.steps:     # read this step for a Jacobian
                self._distal_st[f] = self._finger_frames(f)[3]
            else:
                self._distal_st[f] = pb.getLinkState(self._finger_body[f], self._distal[f],
                                                     1, 1, physicsClientId=self._cid)
            self._distal_at[f] = self.steps
        return self._distal_st[f]

    def _finger_frames(self, f):
        """Link states (with velocity) of finger ``f``'s 4 links, read once per step.

        One batched read per body serves all of its fingers.
        """
        bi = self._finger_bi[f]
        fr = self._frames[bi]
        if fr is None or fr[0] != self.steps:
            states = pb.getLinkStates(self._bodies[bi], self._body_links[bi], 1, 1,
                                      physicsClientId=self._cid)
            fr = self._frames[bi] = (self.steps, states)
        k = self._finger_slot[f]
        return fr[1][k:k + 4]

    def _read_masters(self):
        """Read the 9 actuated joints, enforce their limits and check for runaway speeds.

        Runs at most once per step: when a reader asks, and every ``check_every`` steps
        otherwise.
        """
        if self._masters_step == self.steps:
            return
        self._masters_step = self.steps
        c = self._cid
        qa, qda = [], []
        get = pb.getJointStates
        for body, links in self._master_reads:
            states = get(body, links, physicsClientId=c)
            qa += map(_POS, states)
            qda += map(_VEL, states)
        self._qa, self._qda = qa, qda
        top = max(max(qda), -min(qda))
        if not top <= self.params.max_joint_speed:
            raise SimulationDivergedError(f'joint speed {top:.1f} rad/s', self.time)
        if self._limits_engaged or any(map(gt, qa, self._upper)) or any(map(lt, qa, self._lower)):
            on = self._limit_on
            for k, (lo, hi) in enumerate(self._limit_pairs):
                x = qa[k]
                if x > hi:
                    self._set_limit(k, 1, x - hi)
                elif x < lo:
                    self._set_limit(k, -1, x - lo)
                elif on[k]:
                    self._set_limit(k, 0, 0.0)
            self._limits_engaged = any(on)

    def _read_joints(self):
        """Read all 20 joint states (at most once per step); held joints read 0."""
        self._read_masters()
        if self._joints_step == self.steps:
            return
        self._joints_step = self.steps
        c = self._cid
        q, qd = [0.0] * len(JOINTS), [0.0] * len(JOINTS)
        for body, links, rows in self._joint_reads:
            for i, st in zip(rows, pb.getJointStates(body, links, physicsClientId=c)):
                q[i] = st[0]
                qd[i] = st[1]
        self._q, self._qd = q, qd
        self._q_np = None

    def _set_limit(self, k, state, err):
        """Engage (state +-1, ``err`` past the limit) or release (0) a joint-limit motor."""
        body, link = self._master_where[k]
        if state:
            pb.setJointMotorControl2(body, link, pb.VELOCITY_CONTROL,
                                     targetVelocity=-err / (5 * self.dt),
                                     force=self.params.limit_max_torque,
                                     physicsClientId=self._cid)
        else:
            pb.setJointMotorControl2(body, link, pb.VELOCITY_CONTROL, force=0.0,
                                     physicsClientId=self._cid)
        self._limit_on[k] = state

    def run(self, n, controller=None):
        """Step ``n`` times; ``controller(world)`` returns each step's 9 torques (or None)."""
        for _ in range(int(n)):
            self.step(controller(self) if controller else None)

    # -- state ------------------------------------------------------------------------
    def _arrays(self):
        self._read_joints()
        if self._q_np is None:
            self._q_np = (np.array(self._q), np.array(self._qd))
        return self._q_np

    def joint_positions(self):
        """Positions (20,) of all JOINTS, rad."""
        return self._arrays()[0].copy()

    def joint_velocities(self):
        """Velocities (20,) of all JOINTS, rad/s (relative to the palm)."""
        return self._arrays()[1].copy()

    def actuator_positions(self):
        """Positions (9,) of the actuators' master joints (ACTUATORS order)."""
        self._read_masters()
        return np.array(self._qa)

    def actuator_velocities(self):
        """Velocities (9,) of the actuators' master joints."""
        self._read_masters()
        return np.array(self._qda)

    def actuator_state_lists(self):
        """Master positions and velocities as two Python lists (the cheapest read)."""
        self._read_masters()
        return list(self._qa), list(self._qda)

    def _tip_of(self, f, st):
        """Fingertip point (3-tuple) of finger ``f`` from its distal link state."""
        L = self._tip_len[f]
        qx, qy, qz, qw = st[5]
        lp = st[4]
        return (lp[0] + L * (1.0 - 2.0 * (qy * qy + qz * qz)),
                lp[1] + L * 2.0 * (qx * qy + qz * qw),
                lp[2] + L * 2.0 * (qx * qz - qy * qw))

    def _tip_now(self, f):
        return np.array(self._tip_of(f, self._distal_state(f)))

    def fingertip_positions(self):
        """Fingertip points (5, 3) in FINGERS order, current."""
        return np.array([self._tip_of(f, self._distal_state(f)) for f in range(len(FINGERS))])

    def fingertip_velocities(self):
        """Fingertip velocities (5, 3) in the world (finger motion plus palm motion)."""
        pos, _ = self._palm_state
        pv, pw = np.array(self._palm_vel[0]), np.array(self._palm_vel[1])
        out = []
        for f in range(len(FINGERS)):
            st = self._distal_state(f)
            tip = np.array(self._tip_of(f, st))
            v = np.array(st[6]) + np.cross(np.array(st[7]), tip - np.array(st[0]))
            out.append(v + pv + np.cross(pw, tip - np.array(pos)))
        return np.array(out)

    def _joint_axes(self, f):
        """World axes and origins of finger ``f``'s 4 joints and its fingertip point."""
        states = self._finger_frames(f)
        axes, origins = [], []
        for st, axis in zip(states, self._axes[f]):
            axes.append(quat_rotate(st[5], axis))
            origins.append(st[4])
        return axes, origins, self._tip_of(f, states[3])

    def jacobian(self, finger, actuated=True):
        """Return the translational Jacobian of a fingertip point in the world frame.

        (3, 9) w.r.t. the actuators (``actuated=True``, i.e. ``J_all @ coupling``) or (3, 20)
        w.r.t. all JOINTS. Column k is ``axis_k x (tip - origin_k)`` with each joint's axis
        and origin from PyBullet's link frames at the current state (one batched link read
        per finger and step, shared with the contact rendering); the held joints (coupling
        ratio 0) have their column too.
        """
        f = FINGERS.index(finger)
        axes, origins, tip = self._joint_axes(f)
        J = np.zeros((3, len(JOINTS)))
        for k, (a, o) in enumerate(zip(axes, origins)):
            J[:, 4 * f + k] = np.cross(a, np.subtract(tip, o))
        return J @ self._coupling if actuated else J

    def jacobian_transpose(self, finger, force):
        """Actuator torques (9-list) ``J_act^T force`` for a force (3) at a fingertip.

        The cheap form of ``world.jacobian(finger).T @ force`` for per-step controllers.
        """
        f = self._finger_index[finger]
        states = self._finger_frames(f)
        st = states[3]
        L = self._tip_len[f]
        x, y, z, w = st[5]
        lp = st[4]
        tx = lp[0] + L * (1.0 - 2.0 * (y * y + z * z))
        ty = lp[1] + L * 2.0 * (x * y + z * w)
        tz = lp[2] + L * 2.0 * (x * z - y * w)
        fx, fy, fz = force
        out = [0.0] * 9
        for k0, i, _, entries in self._jt_groups[f]:
            x, y, z, w = states[k0][5]
            # the joint axis in the world: a column of the link frame's rotation
            if i == 1:
                ax, ay, az = 2.0 * (x * y - z * w), 1.0 - 2.0 * (x * x + z * z), \
                    2.0 * (y * z + x * w)
            elif i == 0:
                ax, ay, az = 1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y + z * w), \
                    2.0 * (x * z - y * w)
            elif i == 2:
                ax, ay, az = 2.0 * (x * z + y * w), 2.0 * (y * z - x * w), \
                    1.0 - 2.0 * (x * x + y * y)
            else:
                ax, ay, az = quat_rotate(states[k0][5], self._axes[f][k0])
            # (axis x r) . F = r . (F x axis), r = tip - joint origin
            gx, gy, gz = fy * az - fz * ay, fz * ax - fx * az, fx * ay - fy * ax
            for k, col, ratio in entries:
                o = states[k][4]
                out[col] += ratio * (gx * (tx - o[0]) + gy * (ty - o[1]) + gz * (tz - o[2]))
        return out

    def sigma(self):
        """Thumb-index internal tension (N) by the two-contact virtual linkage, fast.

        Same value as ``tension().sigma[0]``; 0 unless both fingertips touch.
        """
        a, b = self.proxies[0], self.proxies[1]
        if not (a.in_contact and b.in_contact):
            return 0.0
        pa, pb_ = a.point, b.point
        ex, ey, ez = pb_[0] - pa[0], pb_[1] - pa[1], pb_[2] - pa[2]
        n = math.sqrt(ex * ex + ey * ey + ez * ez)
        if n < 1e-12:
            return 0.0
        fa, fb = a.force, b.force      # forces on the fingertips: the object gets -f
        s1 = -(fa[0] * ex + fa[1] * ey + fa[2] * ez) / n
        s2 = (fb[0] * ex + fb[1] * ey + fb[2] * ez) / n
        if s1 > 0 and s2 > 0:
            return min(s1, s2)
        if s1 < 0 and s2 < 0:
            return -min(-s1, -s2)
        return 0.0

    def object_pose(self):
        """Sphere position (3,) and quaternion (x, y, z, w)."""
        pos, orn = pb.getBasePositionAndOrientation(self._sphere, physicsClientId=self._cid)
        return np.array(pos), np.array(orn)

    def object_velocity(self):
        """Sphere linear (3,) and angular (3,) velocity."""
        lin, ang = pb.getBaseVelocity(self._sphere, physicsClientId=self._cid)
        return np.array(lin), np.array(ang)

    def palm_pose(self):
        """Palm position (3,) and quaternion (x, y, z, w)."""
        pos, orn = pb.getBasePositionAndOrientation(self._palm, physicsClientId=self._cid)
        return np.array(pos), np.array(orn)

    def finger_points(self):
        """Per finger the world positions (6, 3) of its base, its 4 joints and its tip."""
        c = self._cid
        out = []
        tips = self.fingertip_positions()
        for f, tip in enumerate(tips):
            body = self._finger_body[f]
            states = pb.getLinkStates(body, self._finger_links[f], 0, 1, physicsClientId=c)
            base = pb.getBasePositionAndOrientation(body, physicsClientId=c)[0]
            out.append(np.array([base] + [s[4] for s in states] + [tuple(tip)]))
        return out

    def contacts(self):
        """Return the rendered contact of every fingertip (:class:`ContactInfo` list)."""
        out = []
        # fingertips rendered in the last step are current (they ran before the step, so
        # they match the proxies); the others are read fresh
        last = self.steps - 1
        tips = [np.array(self._tips[f]) if self._tips_at[f] == last else self._tip_now(f)
                for f in range(len(FINGERS))]
        for proxy, tip in zip(self.proxies, tips):
            on = proxy.in_contact
            zero = np.zeros(3)
            out.append(ContactInfo(
                finger=proxy.name, in_contact=on, sliding=on and proxy.sliding,
                point=np.array(proxy.point) if on else tip.copy(),
                proxy=np.array(proxy.proxy) if on else tip.copy(),
                normal=np.array(proxy.normal) if on else zero.copy(),
                normal_force=proxy.normal_force if on else 0.0,
                friction_force=np.array(proxy.friction) if on else zero.copy(),
                force=np.array(proxy.force) if on else zero.copy(),
                penetration=proxy.penetration if on else 0.0))
        return out

    def object_forces(self, fingers=FINGERS):
        """Contact points (n, 3) and the forces (n, 3) the fingers apply to the object."""
        cs = [c for c in self.contacts() if c.finger in fingers]
        return (np.array([c.point for c in cs]), -np.array([c.force for c in cs]))

    def tension(self, fingers=('thumb', 'index')):
        """Virtual-linkage decomposition of the given fingers' contact forces.

        Two fingers: section IV's min-rule (sigma = 0 unless both touch); more: E^+.
        Link order is that of the ``fingers`` pairs (thumb-index first by default).
        """
        points, forces = self.object_forces(fingers)
        if len(fingers) == 2:
            if np.linalg.norm(points[1] - points[0]) < 1e-9:
                points = points + np.array([[0, 0, 0], [1e-6, 0, 0]])
            return virtual_linkage(points[0], points[1], forces[0], forces[1])
        return decompose(points, forces)

    def in_contact(self, finger):
        """Return True if ``finger``'s proxy is on the sphere."""
        return self.proxies[FINGERS.index(finger)].in_contact

    def close(self):
        """Disconnect the PyBullet client."""
        if getattr(self, '_cid', None) is not None and pb.isConnected(self._cid):
            pb.disconnect(self._cid)
        self._cid = None

    @property
    def client(self):
        """The PyBullet client id (for rendering)."""
        return self._cid

    @property
    def finger_ids(self):
        """PyBullet body id of each finger's multibody (FINGERS order; grouped fingers share one).

        See ``WorldParams.finger_bodies``; :attr:`finger_links` gives the link indices.
        """
        return list(self._finger_body)

    @property
    def finger_links(self):
        """Per finger the PyBullet link indices of its 4 joints (proximal to distal)."""
        return [list(links) for links in self._finger_links]

    @property
    def palm_id(self):
        """PyBullet body id of the palm."""
        return self._palm

    @property
    def sphere_id(self):
        """PyBullet body id of the sphere."""
        return self._sphere

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def __del__(self):
        try:
            self.close()
        except Exception:  # noqa: BLE001 - interpreter shutdown
            pass

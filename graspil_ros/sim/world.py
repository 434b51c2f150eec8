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

from collections import deque
from dataclasses import dataclass, field, replace
import math
from operator import itemgetter
import os
import tempfile

import numpy as np
import pybullet as pb

from graspil_ros.grasp import decompose, virtual_linkage
from graspil_ros.hand import kinematics
from graspil_ros.hand.chain import FingerChain, fk_tuples, FK_WIDTH, palm_row, PALM_VEL
from graspil_ros.hand.layout import ACTUATORS, FINGERS, JOINTS, MASTER_JOINT
from graspil_ros.hand.urdf import fingers_urdf
from graspil_ros.sim.bounds import check_object_field, OBJECT_RANGES
from graspil_ros.sim.haptics import (
    ContactParams,
    Proxy,
    PROXY_WIDTH,
)
from graspil_ros.sim.kernels import (
    FELL_THROUGH,
    finger_jacobian_transpose,
    finger_kinematics,
    O_MU,
    OBJ_WIDTH,
    pair_link,
    read_masters,
    render_contacts,
    TOO_FAST,
)
from graspil_ros.sim.sphere import B_VEL, SphereBody

#: Palm facing the ground, fingers along world +x (180 degrees about x).
PALM_DOWN = (1.0, 0.0, 0.0, 0.0)
_POS, _VEL = itemgetter(0), itemgetter(1)
#: PyBullet activation states the world puts a finger body to sleep and wakes it with.
SLEEP_STATE = pb.ACTIVATION_STATE_ENABLE_SLEEPING | pb.ACTIVATION_STATE_SLEEP
WAKE_STATE = pb.ACTIVATION_STATE_DISABLE_SLEEPING | pb.ACTIVATION_STATE_WAKE_UP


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
        """Return an error text telling what to change, or None if valid.

        Every field must lie in its physical range,
        :data:`graspil_ros.sim.bounds.OBJECT_RANGES` (the table the hand_sim node's
        ``object.*`` parameter descriptors are built from too).
        """
        for name in OBJECT_RANGES:
            error = check_object_field(name, getattr(self, name))
            if error:
                return error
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
    #: fingers per fixed-base simulation body (FINGERS order). One body per finger: the
    #: gear constraints of a body's solver rows interact, so small bodies cost least per
    #: step and keep the couplings tight (docs/simulator.md, Benchmark).
    finger_bodies: tuple = (('thumb',), ('index',), ('middle',), ('ring',), ('little',))
    #: fingers whose bodies may sleep (Bullet's deactivation): a body whose masters all move
    #: slower than ``sleep_speed`` under an unchanged torque command for ``sleep_after``
    #: seconds is put to sleep (frozen in joint space, not integrated); a changed command
    #: (by more than ``wake_torque`` on any of its actuators) or a fingertip contact wakes
    #: it, and it moves again from the next step. Default: the fingers outside the
    #: thumb-index precision grasp. ``()`` keeps every finger awake.
    sleep_fingers: tuple = ('middle', 'ring', 'little')
    sleep_speed: float = 1e-3        # rad/s
    sleep_after: float = 0.05        # s
    wake_torque: float = 1e-6        # N m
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
        self._px = np.zeros((len(FINGERS), PROXY_WIDTH))    # proxy state rows
        self.proxies = [Proxy(f, self._px[i]) for i, f in enumerate(FINGERS)]
        self._make_sphere()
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
        sleep = tuple(self.params.sleep_fingers)
        if set(sleep) - set(FINGERS):
            raise ValueError(f'sleep_fingers {sleep} names unknown fingers; use {FINGERS}')
        # fingers: fixed-base multibodies (a group of fingers each); the world computes
        # their kinematics itself (hand/chain.py) from the joint states it reads
        self._bodies = []           # body id per group
        self._finger_body = []      # body id per finger
        self._finger_links = []     # per finger: link index of each of its 4 joints
        self._links = {}            # JOINTS index -> (body, link)
        self._body_links = []       # per body: links of its movable joints (one read)
        self._body_rows = []        # per body: the JOINTS rows of those links
        self._torque_plan = []      # per body: (bi, body, master links, a, b, sleepable, pos)
        start = 0
        for bi, group in enumerate(groups):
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
            masters, links, rows = [], [], []
            for finger in group:
                self._finger_body.append(body)
                self._finger_links.append([by_name[JOINTS[i]] for i in kin.finger_joints(finger)])
                for i in kin.finger_joints(finger):
                    self._links[i] = (body, by_name[JOINTS[i]])
                    j = kin.joints[i]
                    if j.master == j.name:
                        masters.append(by_name[j.name])
                    elif j.ratio == 0.0:     # a fixed joint in the body's URDF
                        continue
                    else:
                        g = pb.createConstraint(body, by_name[j.name], body,
                                                by_name[j.master], pb.JOINT_GEAR, [0, 1, 0],
                                                [0, 0, 0], [0, 0, 0], physicsClientId=c)
                        # PyBullet's gear rule is q_a + gearRatio * q_b = 0
                        pb.changeConstraint(g, gearRatio=-j.ratio,
                                            maxForce=self.params.gear_max_force,
                                            erp=self.params.gear_erp, physicsClientId=c)
                    links.append(by_name[j.name])
                    rows.append(i)
            self._body_links.append(links)
            self._body_rows.append(rows)
            sleepable = all(f in sleep for f in group)
            if sleepable:   # Bullet's own motion test never wakes it; the world decides
                pb.changeDynamics(body, -1, sleepThreshold=1e9, physicsClientId=c)
            self._torque_plan.append((bi, body, masters, start, start + len(masters),
                                      sleepable, [links.index(k) for k in masters]))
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
        self._lower = np.array([lo for lo, _ in self._limit_pairs], float)
        self._upper = np.array([hi for _, hi in self._limit_pairs], float)
        # (finger, joint) of each master in the per-finger rows Q / QD (JOINTS: 4 per finger)
        self._master_fj = np.array([divmod(r, 4) for r in self._master_rows], np.int64)
        self._qa_arr, self._qda_arr = np.zeros(len(ACTUATORS)), np.zeros(len(ACTUATORS))
        self._master_where = [self._links[r] for r in self._master_rows]
        # per finger: its chain, its body and where its 4 joints sit in the body's reads
        self._finger_bi = [self._bodies.index(b) for b in self._finger_body]
        self._finger_cols = []      # per finger, per joint: index into the body read or -1
        for f, finger in enumerate(FINGERS):
            rows = self._body_rows[self._finger_bi[f]]
            self._finger_cols.append([rows.index(i) if i in rows else -1
                                      for i in kin.finger_joints(finger)])
        # per finger: its 4 rows of the joint coupling (20 x 9)
        self._finger_coupling = np.ascontiguousarray(
            np.asarray(kin.coupling, float).reshape(len(FINGERS), 4, len(ACTUATORS)))
        self._finger_index = {f: i for i, f in enumerate(FINGERS)}
        nb = len(self._bodies)
        self._sleep_steps = max(int(round(self.params.sleep_after / self.dt)), 1)
        self._asleep = [False] * nb
        # joint-state lists carry a trailing 0.0: index -1 reads a held joint as 0
        self._finger_pick = [itemgetter(*where) for where in self._finger_cols]
        self._falling_asleep = []           # bodies sent to sleep in this step
        self._sleep_candidates = [(bi, a, b) for bi, _, _, a, b, can, _ in self._torque_plan
                                  if can]
        #: recent (step, body index, asleep) changes, oldest first (bench and tests)
        self.sleep_events = deque(maxlen=1000)
        # the state arrays of the compiled contact step (sim/kernels.py); Q / QD hold the
        # joints per finger, so flattened they are in JOINTS order
        nf = len(FINGERS)
        if [kin.finger_joints(f) for f in FINGERS] != [list(range(4 * i, 4 * i + 4))
                                                       for i in range(nf)]:
            raise ValueError('JOINTS must list each finger as 4 joints in a row, FINGERS order')
        self._specs = np.stack([FingerChain(kin, f).spec for f in FINGERS])
        self._Q, self._QD = np.zeros((nf, 4)), np.zeros((nf, 4))   # joint states per finger
        self._fk_rows = np.zeros((nf, FK_WIDTH))          # kinematics per finger, and its step
        self._fk_at = np.full(nf, -1, np.int64)
        self._tip_rows = np.zeros((nf, 3))           # fingertips as last rendered, and when
        self._tips_at = np.full(nf, -10, np.int64)
        self._next_check = np.zeros(nf, np.int64)    # step to look at a far fingertip again
        self._finger_bi_arr = np.array(self._finger_bi, np.int64)
        self._finger_cols_arr = np.array(self._finger_cols, np.int64)
        self._ext = np.zeros((nb, max(len(links) for links in self._body_links)))
        self._touched = np.zeros(nb, np.bool_)
        self._ground = np.zeros(3)
        self._cp = self.contact_params.array()
        # per body: the fingers it carries (rows of Q) and their pickers from its reads
        self._body_fingers = [[f for f in range(nf) if self._finger_bi[f] == bi]
                              for bi in range(nb)]

    def _make_sphere(self):
        """Make the sphere: a :class:`SphereBody` the world integrates, a PyBullet visual."""
        c = self._cid
        if self._sphere is not None:
            pb.removeBody(self._sphere, physicsClientId=c)
        r, m = self.obj.radius, self.obj.mass
        vis = pb.createVisualShape(pb.GEOM_SPHERE, radius=r, rgbaColor=[0.2, 0.45, 0.85, 1],
                                   physicsClientId=c)
        # mass 0: a static visual; PyBullet neither integrates nor collides it
        self._sphere = pb.createMultiBody(0, -1, vis, [0, 0, r], physicsClientId=c)
        self._ball = SphereBody(m, r, self.params.gravity)
        self._ball_drawn = None
        obj = np.zeros(OBJ_WIDTH)
        obj[:] = (r, self.kin.fingertip_radius, self.obj.friction, self.obj.stiffness,
                  self.obj.damping, m, self._ball.inertia, self.params.gravity,
                  self.params.max_object_speed)
        self._obj = obj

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
        self._wake_all()
        for body in self._bodies:
            pb.resetBasePositionAndOrientation(body, palm_position, palm_orientation,
                                               physicsClientId=c)
        self._body_pose = (palm_position, palm_orientation)
        for body, links, rows in zip(self._bodies, self._body_links, self._body_rows):
            for link, i in zip(links, rows):
                pb.resetJointState(body, link, q[i], 0.0, physicsClientId=c)
        for k, on in enumerate(self._limit_on):
            if on:
                body, link = self._master_where[k]
                pb.setJointMotorControl2(body, link, pb.VELOCITY_CONTROL, force=0.0,
                                         physicsClientId=c)
        self._limit_on = [0] * len(ACTUATORS)
        self._limits_engaged = False
        self._set_palm_state(palm_position, palm_orientation, ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0)))
        self._palm_moving = False
        self._sleep_orn = palm_orientation
        self.set_palm_target(palm_position, palm_orientation)
        self._palm_watch = 500
        xy = tuple(object_xy if object_xy is not None else self.params.object_start)
        r = self.obj.radius
        mg = self.obj.mass * self.params.gravity
        z = r - mg / self.obj.stiffness   # resting depth of the ground spring
        self._ball.reset((xy[0], xy[1], z))
        self._draw_sphere()
        for proxy in self.proxies:
            proxy.reset()
        self.time = 0.0
        self.steps = 0
        self.torques = [0.0] * len(ACTUATORS)
        self.saturated = 0
        self._ground[:] = (0.0, 0.0, mg)
        self._tips_at[:] = -10
        self.invalidate()
        self.sleep_events.clear()
        self._read_joints()

    def invalidate(self):
        """Forget every state read in this step and look at every fingertip again.

        Reads are cached per step (the state only changes in :meth:`step`); call this after
        moving finger bodies behind the world's back (``pybullet.resetJointState``); the
        sphere is moved with :meth:`set_object_state`. Sleeping finger bodies are woken.
        """
        self._wake_all()
        nb = len(self._bodies)
        self._calm_since = [getattr(self, 'steps', 0)] * nb
        self._calm_tau = [(math.inf,) * (b - a) for _, _, _, a, b, _, _ in self._torque_plan]
        self._joints_step = self._masters_step = -1
        self._state_at = [-1] * nb          # step of each body's joint-state read
        self._fk_at[:] = -1
        self._next_check[:] = 0

    def _set_palm_state(self, position, orientation, velocity):
        """Note the palm's pose and velocity (the finger bases move with it)."""
        self._palm_state = (position, orientation)
        self._palm_row = palm_row(position, orientation, *velocity)

    def sync_bodies(self):
        """Put every finger body's PyBullet base on the palm (for rendering and reads).

        The dynamics of a fixed-base finger depend on its base's orientation only (gravity);
        the world moves the bases when the palm turns and leaves pure translations to this.
        """
        pose = self._palm_state
        if pose != self._body_pose:
            for body in self._bodies:
                pb.resetBasePositionAndOrientation(body, pose[0], pose[1],
                                                   physicsClientId=self._cid)
            self._body_pose = pose
        self._draw_sphere()

    def _draw_sphere(self):
        """Move the sphere's PyBullet visual to the integrated pose."""
        pose = (self._ball.position, self._ball.orientation)
        if pose != self._ball_drawn:
            pb.resetBasePositionAndOrientation(self._sphere, pose[0], pose[1],
                                               physicsClientId=self._cid)
            self._ball_drawn = pose

    def set_object_state(self, position=None, orientation=None, velocity=None,
                         angular_velocity=None):
        """Move the sphere or set its velocity (what is not given is kept); see invalidate.

        The contacts are looked at afresh (a proxy inside the moved sphere renders from its
        new surface, a fingertip deep inside it is a blow-up at the next step).
        """
        b = self._ball
        b.reset(b.position if position is None else position,
                b.orientation if orientation is None else orientation,
                b.velocity if velocity is None else velocity,
                b.angular_velocity if angular_velocity is None else angular_velocity)
        self.invalidate()

    # -- sleeping bodies ----------------------------------------------------------------
    def _wake_all(self):
        for bi, asleep in enumerate(self._asleep):
            if asleep or bi in self._falling_asleep:
                self._wake(bi)

    def _wake(self, bi):
        """Wake body ``bi``: Bullet integrates it again from the step after the next."""
        pb.changeDynamics(self._bodies[bi], -1, activationState=WAKE_STATE,
                          physicsClientId=self._cid)
        self._asleep[bi] = False
        self._calm_since[bi] = self.steps
        self._state_at[bi] = -1
        self.sleep_events.append((self.steps, bi, False))
        if bi in self._falling_asleep:
            self._falling_asleep.remove(bi)

    def _sleep(self, bi):
        """Put body ``bi`` to sleep.

        Bullet still integrates it in the next step (its command keeps being applied then);
        after that step its joint states are frozen (:meth:`_frozen_state`, velocities 0).
        """
        pb.changeDynamics(self._bodies[bi], -1, activationState=SLEEP_STATE,
                          physicsClientId=self._cid)
        self._falling_asleep.append(bi)
        self.sleep_events.append((self.steps, bi, True))

    def _frozen_state(self):
        """Record the joint positions of the bodies that fell asleep in this step."""
        for bi in self._falling_asleep:
            states = pb.getJointStates(self._bodies[bi], self._body_links[bi],
                                       physicsClientId=self._cid)
            q = [*map(_POS, states), 0.0]
            for f in self._body_fingers[bi]:
                self._Q[f] = self._finger_pick[f](q)
                self._QD[f] = 0.0
            self._asleep[bi] = True
            self._sleep_orn = self._palm_state[1]
        self._falling_asleep = []

    @property
    def sleeping(self):
        """Fingers whose bodies sleep now (see ``WorldParams.sleep_fingers``)."""
        return [f for f in FINGERS if self._asleep[self._finger_bi[FINGERS.index(f)]]]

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
        self._obj[O_MU] = self.obj.friction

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
            if (total != total or total in (math.inf, -math.inf)) and not all(
                    math.isfinite(v) for v in tau):      # (finite values may overflow a sum)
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
        steps = self.steps
        self._read_awake()
        asleep = self._asleep
        ext, touched = self._ext, self._touched
        code = render_contacts(self._specs, self._Q, self._QD, self._palm_row, self._fk_rows,
                               self._fk_at, self._tip_rows, self._tips_at, self._next_check,
                               self._px, self._ball.state, self._obj, self._cp, steps,
                               self.dt, self._finger_bi_arr, self._finger_cols_arr, ext,
                               touched, self._ground)
        if code >= 0:
            proxy = self.proxies[code]
            raise SimulationDivergedError(
                f'{proxy.name} fingertip {proxy.penetration * 1e3:.1f} mm deep in the sphere',
                self.time)
        wt = self.params.wake_torque
        for bi, body, links, a, b, can, pos in self._torque_plan:
            hit = touched[bi]
            if hit and asleep[bi]:
                self._wake(bi)
            part = tau[a:b]
            if can:     # a changed command wakes a sleeping body; an unchanged one is moot
                for x, y in zip(part, self._calm_tau[bi]):
                    if x - y > wt or y - x > wt:
                        self._calm_tau[bi] = part
                        self._calm_since[bi] = steps
                        if asleep[bi]:
                            self._wake(bi)
                        break
                else:
                    if asleep[bi]:
                        continue
            if hit:     # plus the rendered force's J^T f
                forces = ext[bi, :len(self._body_links[bi])].tolist()
                for k, v in zip(pos, part):
                    forces[k] += v
                pb.setJointMotorControlArray(body, self._body_links[bi], pb.TORQUE_CONTROL,
                                             forces=forces, physicsClientId=c)
            elif any(part):     # TORQUE_CONTROL lasts one step: zero needs no call
                pb.setJointMotorControlArray(body, links, pb.TORQUE_CONTROL, forces=part,
                                             physicsClientId=c)
        pb.stepSimulation(physicsClientId=c)
        self.steps = steps = steps + 1
        self.time = steps * self.dt
        if self._falling_asleep:
            self._frozen_state()
        # palm: while it may move, read its pose; the finger bases move with it
        if self._palm_watch > 0:
            self._palm_watch -= 1
            palm_pos, palm_orn = self._palm_state
            pos, porn = pb.getBasePositionAndOrientation(self._palm, physicsClientId=c)
            turn = (abs(porn[0] - palm_orn[0]) + abs(porn[1] - palm_orn[1])
                    + abs(porn[2] - palm_orn[2]) + abs(porn[3] - palm_orn[3]))
            if (abs(pos[0] - palm_pos[0]) + abs(pos[1] - palm_pos[1])
                    + abs(pos[2] - palm_pos[2]) + turn > 1e-7):   # moved by more than ~0.1 um
                self._set_palm_state(pos, porn, pb.getBaseVelocity(self._palm,
                                                                   physicsClientId=c))
                self._palm_moving = True
                self._palm_watch = max(self._palm_watch, 50)
                if turn > 1e-9:
                    self._turn_bodies(porn)
            elif self._palm_moving:
                self._palm_row[PALM_VEL:] = 0.0
                self._palm_moving = False
        if steps % self.params.check_every == 0:
            self._read_masters()   # joint limits and runaway speeds, also when nobody reads
        if code == TOO_FAST:
            v = self._ball.state[B_VEL:B_VEL + 3]
            raise SimulationDivergedError(f'sphere speed {math.sqrt(v @ v)} m/s', self.time)
        if code == FELL_THROUGH:
            raise SimulationDivergedError('the sphere fell through the ground', self.time)

    def _turn_bodies(self, orientation):
        """Turn the finger bases with the palm (gravity) and wake the fingers it disturbs."""
        pose = self._palm_state
        c = self._cid
        for bi, body in enumerate(self._bodies):
            pb.resetBasePositionAndOrientation(body, pose[0], pose[1], physicsClientId=c)
            if self._asleep[bi]:
                so = self._sleep_orn
                if (abs(so[0] - orientation[0]) + abs(so[1] - orientation[1])
                        + abs(so[2] - orientation[2]) + abs(so[3] - orientation[3])) > 1e-3:
                    self._wake(bi)
        self._body_pose = pose

    def _read_body(self, bi):
        """Bring body ``bi``'s fingers' rows of ``_Q``/``_QD`` to now (one read per step).

        The rows are each finger's 4 joints (JOINTS order; a held joint reads 0); a sleeping
        body's hold its frozen positions and zero velocities.
        """
        if self._state_at[bi] == self.steps or self._asleep[bi]:
            return
        states = pb.getJointStates(self._bodies[bi], self._body_links[bi],
                                   physicsClientId=self._cid)
        q = [*map(_POS, states), 0.0]     # index -1 picks a held joint's 0
        qd = [*map(_VEL, states), 0.0]
        self._state_at[bi] = self.steps
        for f in self._body_fingers[bi]:
            pick = self._finger_pick[f]
            self._Q[f] = pick(q)
            self._QD[f] = pick(qd)

    def _read_awake(self):
        """Bring every awake body's rows of ``_Q``/``_QD`` to now."""
        asleep, state_at, steps = self._asleep, self._state_at, self.steps
        for bi in range(len(asleep)):
            if not asleep[bi] and state_at[bi] != steps:
                self._read_body(bi)

    def _fk(self, f):
        """Finger ``f`` now: (tip, tip velocity, Jacobian columns, joint origins).

        World frame, 3-tuples; the velocity includes the palm's motion; the 4 columns are
        ``axis_k x (tip - origin_k)`` (the held joints' too).
        """
        if self._fk_at[f] != self.steps:
            self._read_body(self._finger_bi[f])
            finger_kinematics(self._specs, f, self._Q, self._QD, self._palm_row, self._fk_rows,
                              self._fk_at, self.steps)
        return fk_tuples(self._fk_rows[f])

    def _read_masters(self):
        """Read the 9 actuated joints, enforce their limits and check for runaway speeds.

        Runs at most once per step: when a reader asks, and every ``check_every`` steps
        otherwise.
        """
        if self._masters_step == self.steps:
            return
        self._masters_step = steps = self.steps
        self._read_awake()
        asleep = self._asleep
        top, bad, beyond = read_masters(self._Q, self._QD, self._master_fj, self._lower,
                                        self._upper, self.params.max_joint_speed,
                                        self._qa_arr, self._qda_arr)
        if bad:
            raise SimulationDivergedError(
                f'joint speed {top if top > self.params.max_joint_speed else math.nan:.1f} '
                'rad/s', self.time)
        if self._limits_engaged or beyond:
            qa = self._qa_arr.tolist()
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
        if self._sleep_candidates and steps % self.params.check_every == 0:
            s = self.params.sleep_speed
            qda = self._qda_arr.tolist()
            for bi, a, b in self._sleep_candidates:
                if asleep[bi]:
                    continue
                v = qda[a:b]
                if max(v) < s and -min(v) < s:
                    if (self.steps - self._calm_since[bi] >= self._sleep_steps
                            and bi not in self._falling_asleep):
                        self._sleep(bi)
                else:
                    self._calm_since[bi] = self.steps

    def _read_joints(self):
        """Take all 20 joint states (at most once per step) from the per-finger rows."""
        self._read_masters()
        if self._joints_step == self.steps:
            return
        self._joints_step = self.steps
        self._q_np = (self._Q.flatten(), self._QD.flatten())   # copies, in JOINTS order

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
        return self._qa_arr.copy()

    def actuator_velocities(self):
        """Velocities (9,) of the actuators' master joints."""
        self._read_masters()
        return self._qda_arr.copy()

    def actuator_state_lists(self):
        """Master positions and velocities as two Python lists (the cheapest read)."""
        self._read_masters()
        return self._qa_arr.tolist(), self._qda_arr.tolist()

    def fingertip_position(self, finger):
        """Fingertip point of finger index ``finger`` (FINGERS order), current: a 3-tuple, m."""
        return self._fk(finger)[0]

    def fingertip_positions(self):
        """Fingertip points (5, 3) in FINGERS order, current."""
        return np.array([self._fk(f)[0] for f in range(len(FINGERS))])

    def fingertip_velocities(self):
        """Fingertip velocities (5, 3) in the world (finger motion plus palm motion)."""
        return np.array([self._fk(f)[1] for f in range(len(FINGERS))])

    def jacobian(self, finger, actuated=True):
        """Return the translational Jacobian of a fingertip point in the world frame.

        (3, 9) w.r.t. the actuators (``actuated=True``, i.e. ``J_all @ coupling``) or (3, 20)
        w.r.t. all JOINTS. Column k is ``axis_k x (tip - origin_k)`` with each joint's axis
        and origin at the current state (:mod:`graspil_ros.hand.chain`, computed once per
        finger and step and shared with the contact rendering); the held joints (coupling
        ratio 0) have their column too.
        """
        f = FINGERS.index(finger)
        J = np.zeros((3, len(JOINTS)))
        J[:, 4 * f:4 * f + 4] = np.array(self._fk(f)[2]).T
        return J @ self._coupling if actuated else J

    def jacobian_transpose(self, finger, force):
        """Actuator torques (9-list) ``J_act^T force`` for a force (3) at a fingertip.

        The cheap form of ``world.jacobian(finger).T @ force`` for per-step controllers.
        """
        f = self._finger_index[finger]
        self._read_body(self._finger_bi[f])
        fx, fy, fz = force
        return finger_jacobian_transpose(self._specs, f, self._Q, self._QD, self._palm_row,
                                         self._fk_rows, self._fk_at, self.steps,
                                         self._finger_coupling, float(fx), float(fy),
                                         float(fz)).tolist()

    def sigma(self):
        """Thumb-index internal tension (N) by the two-contact virtual linkage, fast.

        Same value as ``tension().sigma[0]``; 0 unless both fingertips touch.
        """
        return pair_link(self._px, 0, 1)[0]

    def virtual_link(self):
        """Thumb-index ``(sigma, e12)``: the tension (N) and the unit vector thumb -> index.

        The virtual linkage of the two contacts (``sigma`` as :meth:`sigma`); ``(0.0, (0.0,
        0.0, 0.0))`` unless both fingertips touch.
        """
        sigma, ex, ey, ez = pair_link(self._px, 0, 1)
        return sigma, (ex, ey, ez)

    @property
    def ground_force(self):
        """The ground's force (3-tuple, N) on the sphere in the last step."""
        return tuple(self._ground.tolist())

    def object_pose(self):
        """Sphere position (3,) and quaternion (x, y, z, w)."""
        return np.array(self._ball.position), np.array(self._ball.orientation)

    def object_velocity(self):
        """Sphere linear (3,) and angular (3,) velocity."""
        return np.array(self._ball.velocity), np.array(self._ball.angular_velocity)

    def palm_pose(self):
        """Palm position (3,) and quaternion (x, y, z, w)."""
        pos, orn = pb.getBasePositionAndOrientation(self._palm, physicsClientId=self._cid)
        return np.array(pos), np.array(orn)

    def finger_points(self):
        """Per finger the world positions (6, 3) of its base, its 4 joints and its tip."""
        base = self._palm_state[0]
        out = []
        for f in range(len(FINGERS)):
            tip, _, _, origins = self._fk(f)
            out.append(np.array([base] + list(origins) + [tip]))
        return out

    def contacts(self):
        """Return the rendered contact of every fingertip (:class:`ContactInfo` list)."""
        out = []
        # fingertips rendered in the last step are current (they ran before the step, so
        # they match the proxies); the others are read fresh
        last = self.steps - 1
        tips = [self._tip_rows[f].copy() if self._tips_at[f] == last
                else np.array(self._fk(f)[0]) for f in range(len(FINGERS))]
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
    def body_ids(self):
        """PyBullet body id of each finger body (``WorldParams.finger_bodies`` order)."""
        return list(self._bodies)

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
        """PyBullet body id of the sphere's visual (drawn only; see :meth:`set_object_state`)."""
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

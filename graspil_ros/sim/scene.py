"""Building the World's scene: ground, palm, finger bodies with their couplings, sphere.

:class:`SceneBuilding` is the part of :class:`~graspil_ros.sim.world.World` that creates
the PyBullet bodies and the arrays the step loop works on (:meth:`_build_scene`, once per
World) and the sphere (:meth:`_make_sphere`, again on ``set_object``), and moves the
PyBullet visuals to the integrated state (:meth:`sync_bodies`). The settings it builds from
are here too: :class:`WorldParams` (integration, safety, finger bodies, sleeping) and,
re-exported, :class:`~graspil_ros.sim.bounds.ObjectParams` (the sphere, defined beside its
ranges without PyBullet, so that what only describes a sphere loads no physics engine).
"""

from collections import deque
from dataclasses import dataclass, field
from operator import itemgetter
import os
import tempfile
from typing import TYPE_CHECKING

import numpy as np
import pybullet as pb

from graspil_ros.hand.chain import FingerChain, FK_WIDTH, PALM_WIDTH
from graspil_ros.hand.layout import ACTUATORS, FINGERS, JOINTS, MASTER_JOINT
from graspil_ros.hand.urdf import fingers_urdf
from graspil_ros.sim.bounds import GRAVITY, ObjectParams  # noqa: F401 - ObjectParams: the sphere
from graspil_ros.sim.haptics import ContactParams, PROXY_WIDTH
from graspil_ros.sim.kernels import OBJ_WIDTH, SEGMENTS, StepBuffers
from graspil_ros.sim.sphere import BALL_WIDTH, SphereBody

if TYPE_CHECKING:     # for the hints only
    from graspil_ros.hand.kinematics import HandKinematics

#: Palm facing the ground, fingers along world +x (180 degrees about x).
PALM_DOWN = (1.0, 0.0, 0.0, 0.0)


@dataclass
class WorldParams:
    """Integration and safety settings."""

    dt: float = 1e-3
    gravity: float = GRAVITY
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


def default_palm_position(obj: 'ObjectParams', kin: 'HandKinematics | None' = None) -> tuple:
    """Return a palm position hovering over the sphere resting at the origin."""
    return (-0.105, 0.028, 2 * obj.radius + 0.045)


#: margin on the fingertip speeds the drives' speed limits allow: a joint pushed by the
#: reaction of its neighbours runs past its own limit for a few ms (measured: up to 1.5x,
#: a middle_pip flung on when its middle_mcp stops at the joint limit)
TIP_SPEED_MARGIN = 1.5


def tip_bounds(kin: 'HandKinematics') -> np.ndarray:
    """Per finger (FINGERS order): its fingertip's top speed relative to the palm, its reach.

    Return (5, 2): ``TIP_SPEED_MARGIN`` times the sum over its joints of the joint's top
    speed (``|ratio|`` times its actuator's ``max_speed``, rad/s) times the length of the
    segments after it (the farthest the fingertip is from that joint's axis), m/s; and the
    distance of its base from the palm origin plus its segments, m (what a palm rotation
    moves the fingertip by, per rad). :func:`~.kernels.render_contacts` looks at a far
    fingertip again when it could have closed its gap to the sphere at that speed.
    """
    C = np.abs(np.asarray(kin.coupling, float))
    speed = np.asarray(kin.max_speed, float)
    out = np.zeros((len(FINGERS), 2))
    for f, finger in enumerate(FINGERS):
        rows = kin.finger_joints(finger)
        segments = [kin.joints[i].segment for i in rows]
        for k, i in enumerate(rows):
            coupled = C[i] != 0.0         # a held joint (ratio 0) never moves
            if coupled.any():
                out[f, 0] += float(C[i][coupled] @ speed[coupled]) * sum(segments[k:])
        out[f, 0] *= TIP_SPEED_MARGIN
        out[f, 1] = float(np.linalg.norm(kin.joints[rows[0]].xyz)) + sum(segments)
    return out


class SceneBuilding:
    """The World's scene (a part of :class:`~graspil_ros.sim.world.World`)."""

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
        self._limit_on = np.zeros(len(ACTUATORS), np.int64)   # +-1: a limit motor holds it
        self._limit_err = [0.0] * len(ACTUATORS)              # and how far past, rad
        self._limits_engaged = False
        # the drives' speed limit (kernels.speed_limited): a step whose command would pass
        # it hands that actuator to a velocity motor (target +-max_speed, force |torque|)
        self._max_speed = np.asarray(kin.max_speed, float)
        self._tau_arr = np.zeros(len(ACTUATORS))
        self._qda_prev = np.zeros(len(ACTUATORS))             # master speeds, last step
        self._drive = np.zeros(len(ACTUATORS), np.int64)      # this step's marks, +-1 / 0
        self._speed_on = np.zeros(len(ACTUATORS), np.int64)   # a velocity motor drives it
        self._speeding = False                                # self._speed_on.any()
        self._max_speed_list = self._max_speed.tolist()
        self._lower = np.array([lo for lo, _ in self._limit_pairs], float)
        self._upper = np.array([hi for _, hi in self._limit_pairs], float)
        # (finger, joint) of each master in the per-finger rows Q / QD (JOINTS: 4 per finger)
        self._master_fj = np.array([divmod(r, 4) for r in self._master_rows], np.int64)
        self._qa_arr, self._qda_arr = np.zeros(len(ACTUATORS)), np.zeros(len(ACTUATORS))
        self._master_where = [self._links[r] for r in self._master_rows]
        # (body index, column in the body's joint torques) of each master, ACTUATORS order
        self._master_ext = [(bi, links.index(m)) for bi, _, masters, _, _, _, _ in
                            self._torque_plan for m in masters
                            for links in [self._body_links[bi]]]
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
        self._finger_sets = {}      # World._finger_set: fingers -> their indices
        self._pair_work = np.zeros(18)   # World.pair_tension_torques' scratch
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
        self._tip_bounds = tip_bounds(kin)
        self._finger_bi_arr = np.array(self._finger_bi, np.int64)
        self._finger_cols_arr = np.array(self._finger_cols, np.int64)
        self._ext = np.zeros((nb, max(len(links) for links in self._body_links)))
        self._touched = np.zeros(nb, np.int64)
        self._ground = np.zeros(3)
        self._cp = self.contact_params.array()
        # per body: the fingers it carries (rows of Q) and their pickers from its reads
        self._body_fingers = [[f for f in range(nf) if self._finger_bi[f] == bi]
                              for bi in range(nb)]
        self._palm_row = np.zeros(PALM_WIDTH)
        self._px = np.zeros((nf, PROXY_WIDTH))    # proxy state rows
        self._ball_row = np.zeros(BALL_WIDTH)
        self._obj = np.zeros(OBJ_WIDTH)
        # kernels.prestep_packed: per actuator the command a sleepable body last changed
        # to (inf: none yet), and per body when, whether it sleeps, its plan, the
        # torques to hand to the engine and what to do (ACT_*)
        na = len(ACTUATORS)
        self._calm_tau = np.full(na, np.inf)
        self._torque_out = np.zeros_like(self._ext)
        self._calm_since = np.zeros(nb, np.int64)
        self._asleep_arr = np.zeros(nb, np.int64)
        self._body_plan = np.array([(a, b, int(can), len(self._body_links[bi]), len(masters))
                                    for bi, _, masters, a, b, can, _ in self._torque_plan],
                                   np.int64)
        self._master_pos = np.array([pos[k - a] for _, _, _, a, b, _, pos in self._torque_plan
                                     for k in range(a, b)], np.int64)
        self._body_act = np.zeros(nb, np.int64)
        self._pack_step_state()

    def _pack_step_state(self):
        """Move the step's arrays into one float and one int buffer (kernels.StepBuffers).

        Each array keeps its name, values and shape, as a view of its buffer: the compiled
        ``*_packed`` calls then take two arguments instead of up to 21.
        """
        arrays = [getattr(self, name) for name in SEGMENTS]
        buffers = StepBuffers([a.shape for a in arrays])
        for k, (name, a) in enumerate(zip(SEGMENTS, arrays)):
            view = buffers.view(k)
            view[...] = a
            setattr(self, name, view)
        self._buffers = buffers
        self._F, self._I = buffers.F, buffers.I
        # the joint positions and velocities, Q then QD, as one flat view (JOINTS order twice)
        o, n = int(self._I[4 * SEGMENTS.index('_Q')]), self._Q.size + self._QD.size
        if int(self._I[4 * SEGMENTS.index('_QD')]) != o + self._Q.size:
            raise ValueError('the step state must keep QD right after Q')
        self._QQD = self._F[o:o + n]
        # per body, what the step hands to the engine: its id, every link and its masters'
        # links, with the rows of _torque_out they take (views: no slicing per step)
        out, every = self._torque_out, self._body_links
        self._body_calls = [(body, every[bi], links, out[bi, :len(every[bi])], out[bi, :b - a])
                            for bi, body, links, a, b, _, _ in self._torque_plan]
        # per body, where its joint-state read goes: per finger the rows of Q / QD, picker
        self._body_stores = [[(self._Q[f], self._QD[f], self._finger_pick[f])
                              for f in self._body_fingers[bi]] for bi in range(len(self._bodies))]
        # a body of one finger whose read fills its last joints in order (a held first joint
        # stays 0): a (2, n) view of Q and QD, filled by one assignment
        both = self._QQD.reshape(2, self._Q.shape[0], self._Q.shape[1])
        self._body_fast = []
        for bi, fingers in enumerate(self._body_fingers):
            n = len(self._body_links[bi])
            cols = self._finger_cols[fingers[0]] if len(fingers) == 1 else None
            held = 4 - n
            fast = cols == [-1] * held + list(range(n))
            self._body_fast.append(both[:, fingers[0], held:] if fast else None)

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
        self._ball = SphereBody(m, r, self.params.gravity, state=self._ball_row)
        self._ball_drawn = None
        self._obj[:] = (r, self.kin.fingertip_radius, self.obj.friction, self.obj.stiffness,
                        self.obj.damping, m, self._ball.inertia, self.params.gravity,
                        self.params.max_object_speed)

    def sync_bodies(self) -> None:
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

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

:class:`World` is the facade its callers use (``sim/session.py``, the experiments, the
reproduction); it is put together from one class per job, each in its own module:

* :mod:`.scene` - building the scene (ground, palm, finger bodies and their gear
  constraints, the sphere) and its settings, :class:`ObjectParams` and :class:`WorldParams`;
* :mod:`.sleeping` - sleeping and waking the still fingers outside the grasp;
* :mod:`.stepping` - the step loop: contacts, torques, integration, the per-step state
  reads, joint limits, :class:`SimulationDivergedError`;
* :mod:`.analysis` - grasp analysis of the rendered contacts: :class:`ContactInfo`, the
  forces on the sphere, the virtual linkage.

This module holds the episode (:meth:`World.reset`), the palm target and the sphere, and
the state a controller reads (joints, fingertips, Jacobians, poses).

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

from dataclasses import replace
import math
from typing import Sequence, TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike
import pybullet as pb

from graspil_ros.hand import kinematics
from graspil_ros.hand.chain import FK_TIP, palm_row_into
from graspil_ros.hand.layout import ACTUATORS, FINGERS, JOINTS
from graspil_ros.sim.analysis import ContactInfo, GraspAnalysis
from graspil_ros.sim.bounds import check_object_dynamics
from graspil_ros.sim.haptics import Proxy
from graspil_ros.sim.kernels import (
    jacobian_transpose_packed,
    jacobians_transpose_packed,
    O_MU,
    pair_period_packed,
    pair_report_packed,
    pair_tension_packed,
)
from graspil_ros.sim.scene import (
    default_palm_position,
    ObjectParams,
    PALM_DOWN,
    SceneBuilding,
    WorldParams,
)
from graspil_ros.sim.sleeping import FingerSleep, SLEEP_STATE, WAKE_STATE
from graspil_ros.sim.stepping import SimulationDivergedError, StepLoop

if TYPE_CHECKING:     # for the hints only
    from graspil_ros.hand.kinematics import HandKinematics

__all__ = ['ContactInfo', 'default_palm_position', 'ObjectParams', 'PALM_DOWN', 'SLEEP_STATE',
           'SimulationDivergedError', 'WAKE_STATE', 'World', 'WorldParams']


class World(SceneBuilding, FingerSleep, StepLoop, GraspAnalysis):
    """Hand, sphere and ground in one PyBullet client; see the module docstring."""

    def __init__(self, obj: ObjectParams | None = None, params: WorldParams | None = None,
                 kin: 'HandKinematics | None' = None, palm_position: ArrayLike | None = None,
                 palm_orientation: ArrayLike = PALM_DOWN, q_act: ArrayLike | None = None) -> None:
        self.params = params or WorldParams()
        self.contact_params = self.params.contact
        self.kin = kin or kinematics.load()
        self.dt = float(self.params.dt)
        self.obj = obj or ObjectParams()
        self.check_object(self.obj)
        self._cid = pb.connect(pb.DIRECT)
        self._build_scene()
        self._sphere = None
        self.proxies = [Proxy(f, self._px[i]) for i, f in enumerate(FINGERS)]
        self._make_sphere()
        self.reset(palm_position, palm_orientation, q_act)

    # -- episode ----------------------------------------------------------------------
    def reset(self, palm_position: ArrayLike | None = None,
              palm_orientation: ArrayLike = PALM_DOWN, q_act: ArrayLike | None = None,
              object_xy: Sequence[float] | None = None) -> None:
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
        for k in range(len(ACTUATORS)):
            if self._limit_on[k] or self._speed_on[k]:    # a limit or speed motor: off
                body, link = self._master_where[k]
                pb.setJointMotorControl2(body, link, pb.VELOCITY_CONTROL, force=0.0,
                                         physicsClientId=c)
        self._limit_on[:] = 0
        self._limit_err = [0.0] * len(ACTUATORS)
        self._speed_on[:] = 0
        self._qda_prev[:] = 0.0           # at rest (the joint states are reset to 0 rad/s)
        self._speeding = self._limits_engaged = False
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

    def invalidate(self) -> None:
        """Forget every state read in this step and look at every fingertip again.

        Reads are cached per step (the state only changes in :meth:`step`); call this after
        moving finger bodies or the palm behind the world's back
        (``pybullet.resetJointState``); the sphere is moved with :meth:`set_object_state`.
        Sleeping finger bodies are woken.
        """
        self._wake_all()
        self._palm_read = (-1, None, None)    # (step, position, orientation) of the palm
        nb = len(self._bodies)
        self._calm_since[:] = getattr(self, 'steps', 0)
        self._calm_tau[:] = math.inf
        self._joints_step = self._masters_step = -1
        self._state_at = [-1] * nb          # step of each body's joint-state read
        self._fk_at[:] = -1
        self._next_check[:] = 0

    def _set_palm_state(self, position, orientation, velocity):
        """Note the palm's pose and velocity (the finger bases move with it)."""
        self._palm_state = (position, orientation)
        if not palm_row_into(self._palm_row, position, orientation, velocity[0], velocity[1]):
            raise ValueError(f'the palm orientation must be a non-zero quaternion, got '
                             f'{orientation}')

    def set_object_state(self, position: ArrayLike | None = None,
                         orientation: ArrayLike | None = None, velocity: ArrayLike | None = None,
                         angular_velocity: ArrayLike | None = None) -> None:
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

    # -- the sphere and the palm target ------------------------------------------------
    def check_object(self, obj: ObjectParams, contacts: int = 2) -> None:
        """Raise ValueError, saying what to change, unless this world can simulate ``obj``.

        Every field in its range (:meth:`ObjectParams.check`) and the sphere as a whole
        stable at this world's step with its fingertip springs
        (:func:`~graspil_ros.sim.bounds.check_object_dynamics`; ``contacts`` fingertips
        pressing at once: the pinch's two).
        """
        obj.check()
        c = self.contact_params
        check_object_dynamics(obj.radius, obj.mass, obj.stiffness, obj.damping, self.dt,
                              c.c_f, c.d_f, contacts, self.params.gravity)

    def set_object(self, obj: ObjectParams) -> None:
        """Replace the sphere (validated; ValueError says what to change) and reset."""
        self.check_object(obj)
        self.obj = replace(obj)
        self._make_sphere()
        self.reset()

    def set_friction(self, mu: float) -> None:
        """Change the fingertip-sphere static friction coefficient without a reset."""
        if not math.isfinite(mu) or mu < 0:
            raise ValueError(f'friction must be >= 0, got {mu}')
        self.obj.friction = float(mu)
        self._obj[O_MU] = self.obj.friction

    def set_palm_target(self, position: ArrayLike, orientation: ArrayLike = PALM_DOWN) -> None:
        """Move the palm's constraint target (the tracker pose); the palm follows."""
        target = (tuple([float(v) for v in position]), tuple([float(v) for v in orientation]))
        if target != getattr(self, 'palm_target', None):
            pb.changeConstraint(self._palm_constraint, target[0], target[1],
                                maxForce=self.params.palm_max_force, physicsClientId=self._cid)
            self.palm_target = target
            self._palm_watch = 500    # steps to watch the palm settle after a new target

    # -- state ------------------------------------------------------------------------
    def _arrays(self):
        self._read_joints()
        return self._q_np

    def joint_positions(self) -> np.ndarray:
        """Positions (20,) of all JOINTS, rad."""
        return self._arrays()[0].copy()

    def joint_velocities(self) -> np.ndarray:
        """Velocities (20,) of all JOINTS, rad/s (relative to the palm)."""
        return self._arrays()[1].copy()

    def joint_states(self) -> tuple[np.ndarray, np.ndarray]:
        """Positions (20,) and velocities (20,) of all JOINTS, read-only, without a copy.

        The same values as :meth:`joint_positions` and :meth:`joint_velocities`, for
        per-step controllers; the arrays are this step's (a later step makes new ones).
        """
        return self._arrays()

    def actuator_positions(self) -> np.ndarray:
        """Positions (9,) of the actuators' master joints (ACTUATORS order)."""
        self._read_masters()
        return self._qa_arr.copy()

    def actuator_velocities(self) -> np.ndarray:
        """Velocities (9,) of the actuators' master joints."""
        self._read_masters()
        return self._qda_arr.copy()

    def actuator_state_lists(self) -> tuple[list, list]:
        """Master positions and velocities as two Python lists (the cheapest read)."""
        self._read_masters()
        return self._qa_arr.tolist(), self._qda_arr.tolist()

    def fingertip_position(self, finger: int) -> tuple[float, float, float]:
        """Fingertip point of finger index ``finger`` (FINGERS order), current: a 3-tuple, m."""
        return self._fk(finger)[0]

    def fingertip_positions(self, fingers: Sequence[int] | None = None) -> np.ndarray:
        """Fingertip points (5, 3) in FINGERS order, current; ``fingers``: only these (n, 3).

        ``fingers``: FINGERS indices (a per-period logger's few, without the others'
        kinematics).
        """
        if fingers is None:
            return np.array([self._fk(f)[0] for f in range(len(FINGERS))])
        for f in fingers:
            self._kinematics_now(f)
        return self._fk_rows[list(fingers), FK_TIP:FK_TIP + 3]

    def fingertip_velocities(self) -> np.ndarray:
        """Fingertip velocities (5, 3) in the world (finger motion plus palm motion)."""
        return np.array([self._fk(f)[1] for f in range(len(FINGERS))])

    def jacobian(self, finger: str, actuated: bool = True) -> np.ndarray:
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

    def jacobian_transpose(self, finger: str, force: Sequence[float]) -> list:
        """Actuator torques (9-list) ``J_act^T force`` for a force (3) at a fingertip.

        The cheap form of ``world.jacobian(finger).T @ force`` for per-step controllers.
        """
        f = self._finger_index[finger]
        if self._fk_at[f] != self.steps:     # its kinematics of this step need its joints
            self._read_body(self._finger_bi[f])
        fx, fy, fz = force
        return jacobian_transpose_packed(self._F, self._I, f, self.steps, float(fx),
                                         float(fy), float(fz)).tolist()

    def jacobians_transpose(self, fingers: Sequence[str], forces: ArrayLike) -> np.ndarray:
        """Actuator torques (9,) ``sum_i J_act(finger_i)^T F_i`` of forces (n, 3), N.

        One compiled call for every finger: each ``J^T F`` is :meth:`jacobian_transpose`'s,
        added in the order given.
        """
        idx = self._finger_set(fingers)
        F = np.asarray(forces, float).reshape(len(idx), 3)
        return jacobians_transpose_packed(self._F, self._I, idx, F, self.steps)

    def _finger_set(self, fingers):
        """FINGERS indices (n,) of ``fingers`` (kept per set), their joints read this step.

        Their kinematics of this step need their joints (the compiled callers compute it).
        """
        key = tuple(fingers)
        idx = self._finger_sets.get(key)
        if idx is None:
            idx = self._finger_sets[key] = np.array([self._finger_index[f] for f in key],
                                                    np.int64)
        steps, fk_at = self.steps, self._fk_at
        for f in idx.tolist():
            if fk_at[f] != steps:
                self._read_body(self._finger_bi[f])
        return idx

    def pair_period(self, a: int, b: int, t: float, dt: float, lead: float, buffers: tuple,
                    ) -> tuple[int, bool, bool, float]:
        """Run a reproduction controller's period on fingers ``a`` and ``b`` in one call.

        This step's joints, palm pose and the two contacts with their link (what
        :meth:`joint_states`, :meth:`palm_pose` and ``sim.grasp_state.thumb_index`` give; the
        joint limits checked first, as by the getters) and the controller's compiled period
        (:func:`~graspil_ros.sim.kernels.pair_period_packed`) on its packed ``buffers``
        (``GraspController.packed``) at trajectory time ``t``, period ``dt``, prediction
        ``lead`` (s). Return ``(code, a touches, b touches, sigma)``; the controller's
        ``command(code)`` reads the output.
        """
        self._read_masters()
        _, position, orientation = self._palm_now()
        return pair_period_packed(self._F, self._I, a, b, position, orientation, float(t),
                                  float(dt), float(lead), buffers[0], buffers[1])

    def pair_tension_torques(self, fingers: Sequence[str], sigma_d: float, kp: float,
                             ki: float, limit: float, pi_state: np.ndarray) -> np.ndarray:
        """Actuator torques (9,) of equation (5) on the two fingers' virtual link, ``J^T F``.

        One compiled call (:func:`~graspil_ros.sim.kernels.pair_tension_packed`) of what
        :meth:`virtual_link`, ``TensionPI.finger_forces6`` (``kp``, ``ki`` 1/s, ``limit`` N s,
        ``inf`` for none; ``pi_state`` its integral, advanced by ``dt`` here) and
        :meth:`jacobians_transpose` give: ``sigma_d`` N the desired tension.
        """
        if len(fingers) != 2:
            raise ValueError(f'a virtual link joins two fingers, got {list(fingers)}')
        idx = self._finger_set(fingers)
        return pair_tension_packed(self._F, self._I, idx, self.steps, float(sigma_d),
                                   self.dt, kp, ki, limit, pi_state, self._pair_work)

    def pair_report(self, fingers: Sequence[str], out: np.ndarray) -> None:
        """Write the GraspTension fields of a grasp of two contacts into ``out`` (13,).

        One compiled call (:func:`~graspil_ros.sim.kernels.pair_report_packed`, layout
        ``R_*``: sigma, e12, the internal forces (2, 3), the external force (3,), N) of
        what ``sim.grasp_state.tension_report`` gives for the two ``fingers``.
        """
        if len(fingers) != 2:
            raise ValueError(f'a virtual link joins two fingers, got {list(fingers)}')
        idx = self._finger_set(fingers)
        pair_report_packed(self._F, self._I, idx[0], idx[1], self.steps, out)

    def object_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """Sphere position (3,) and quaternion (x, y, z, w)."""
        return np.array(self._ball.position), np.array(self._ball.orientation)

    def object_velocity(self) -> tuple[np.ndarray, np.ndarray]:
        """Sphere linear (3,) and angular (3,) velocity."""
        return np.array(self._ball.velocity), np.array(self._ball.angular_velocity)

    def palm_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """Palm position (3,) and quaternion (x, y, z, w)."""
        read = self._palm_now()
        return np.array(read[1]), np.array(read[2])

    def _palm_now(self):
        """``(step, position, orientation)`` of the palm in this step (3- and 4-tuples)."""
        read = self._palm_read
        if read[0] != self.steps:     # not read in this step yet (the step reads it while
            read = (self.steps, *pb.getBasePositionAndOrientation(    # the palm may move)
                self._palm, physicsClientId=self._cid))
            self._palm_read = read
        return read

    def finger_points(self) -> list:
        """Per finger the world positions (6, 3) of its base, its 4 joints and its tip."""
        base = self._palm_state[0]
        out = []
        for f in range(len(FINGERS)):
            tip, _, _, origins = self._fk(f)
            out.append(np.array([base] + list(origins) + [tip]))
        return out

    # -- the PyBullet client ----------------------------------------------------------
    def close(self) -> None:
        """Disconnect the PyBullet client."""
        if getattr(self, '_cid', None) is not None and pb.isConnected(self._cid):
            pb.disconnect(self._cid)
        self._cid = None

    @property
    def client(self) -> int:
        """The PyBullet client id (for rendering)."""
        return self._cid

    @property
    def body_ids(self) -> list:
        """PyBullet body id of each finger body (``WorldParams.finger_bodies`` order)."""
        return list(self._bodies)

    @property
    def finger_ids(self) -> list:
        """PyBullet body id of each finger's multibody (FINGERS order; grouped fingers share one).

        See ``WorldParams.finger_bodies``; :attr:`finger_links` gives the link indices.
        """
        return list(self._finger_body)

    @property
    def finger_links(self) -> list:
        """Per finger the PyBullet link indices of its 4 joints (proximal to distal)."""
        return [list(links) for links in self._finger_links]

    @property
    def palm_id(self) -> int:
        """PyBullet body id of the palm."""
        return self._palm

    @property
    def sphere_id(self) -> int:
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

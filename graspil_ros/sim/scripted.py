"""A scripted thumb-index precision grasp: close, squeeze to sigma_d, lift, hold.

Used by the tests, the benchmark and as a reference controller for the simulator. It has
no control law of its own: it commands the hand's one servo and the one equation (5).

* :func:`~graspil_ros.operator.model.plan_grasp` (the one operator model's pinch posture)
  gives a palm pose above the sphere and a thumb-index posture with the fingertips on
  opposite sides of it; the closing and the lift blend with its min-jerk profile.
* :class:`ScriptedGrasp` is a per-step controller ``controller(world) -> 9 torques``:
  the position part is the hand's servo, :class:`~graspil_ros.control.servo.HandServo`
  (equation (4) over the 20 joints, summed onto the 9 motors with ``C^T``, gains
  :data:`~graspil_ros.control.servo.SERVO_GAINS`), towards the closing posture; once both
  fingertips touch, the servo holds the actuators where they touched and the tension part,
  :class:`~graspil_ros.control.tension.TensionPI` (equation (5) on the internal forces of
  the virtual linkage, gains :data:`~graspil_ros.control.tension.TENSION_GAINS`, those
  of the reproduction controller), adds ``J_thumb^T F_thumb + J_index^T F_index`` to
  squeeze to ``sigma_d`` (the link, its PI and ``J^T F`` in one compiled call,
  :meth:`World.pair_tension_torques`);
  then the palm target rises by ``lift_height`` and the grasp is held. The other fingers
  are held open by the servo.
* :func:`run_scripted_grasp` runs it on a :class:`~graspil_ros.sim.world.World` and returns
  a :class:`GraspResult` with the traces the tests look at.
"""

from dataclasses import dataclass, field
import math
from typing import Any, TYPE_CHECKING

import numpy as np

from graspil_ros.control.servo import HandServo, SERVO_GAINS, ServoGains
from graspil_ros.control.tension import TENSION_GAINS, TensionGains, TensionPI
from graspil_ros.hand.layout import GRASP_FINGERS, JOINTS

# plan_grasp and GraspPlan are the one operator model's pinch posture, re-exported here
# for the callers of the scripted grasp.
from graspil_ros.operator.model import GraspPlan, min_jerk, plan_grasp  # noqa: F401
from graspil_ros.sim.world import PALM_DOWN

if TYPE_CHECKING:     # for the hints only
    from graspil_ros.sim.world import World

_AT_REST = np.zeros(len(JOINTS))     # dq_d: the set-point is at rest


@dataclass
class ScriptedGrasp:
    """Per-step controller of the scripted grasp; call it with the world each step.

    ``servo``: the gains of equation (4) (the hand's servo, :data:`SERVO_GAINS`);
    ``tension``: those of equation (5) (:data:`TENSION_GAINS`).
    """

    plan: GraspPlan
    sigma_d: float = 3.2          # N, desired internal tension
    close_time: float = 0.6       # s, open -> inside posture
    squeeze_time: float = 0.5     # s, at least, before lifting
    lift_height: float = 0.10     # m
    lift_time: float = 1.0        # s
    hold_time: float = 2.0        # s
    servo: ServoGains = SERVO_GAINS
    tension: TensionGains = TENSION_GAINS
    phase: str = 'close'
    log: dict = field(default_factory=dict)

    def __post_init__(self):
        self._t_phase = 0.0
        self._hand = None           # the HandServo of the world's hand, at the first call
        self.pi = TensionPI.of(self.tension)
        self._q_open = np.asarray(self.plan.q_open, float)
        self._q_close = np.asarray(self.plan.q_inside, float) - self._q_open
        self._q_d = None
        self._palm0 = tuple(float(v) for v in self.plan.palm_position)
        self.done = False
        self.phase_times = {'close': 0.0}

    def _enter(self, phase, t):
        self.phase = phase
        self._t_phase = t
        self.phase_times[phase] = t

    def __call__(self, world: 'World') -> list:
        """Return the 9 torques for this step (and move the palm target while lifting)."""
        t = world.time
        if self._hand is None or self._hand[0] is not world.kin:
            self._hand = (world.kin, HandServo.for_hand(world.kin, self.servo))
        servo = self._hand[1]
        if self.phase == 'close':
            s = min_jerk((t - self._t_phase) / self.close_time)
            a_d = self._q_open + s * self._q_close
            if world.in_contact('thumb') and world.in_contact('index'):
                a_d = world.actuator_positions()     # hold where they touched
                self._enter('squeeze', t)
            self._q_d = servo.joint_targets(a_d)     # q_d = C a_d, constant after closing
        # equation (4): the hand's servo over the 20 joints (set-point at rest), C^T
        q, qd = world.joint_states()
        tau = servo.motor_torques(self._q_d, _AT_REST, q, qd)
        if self.phase != 'close':
            tau = tau + self._tension(world)
            if self.phase == 'squeeze' and t - self._t_phase >= self.squeeze_time:
                self._enter('lift', t)
            elif self.phase == 'lift':
                s = min_jerk((t - self._t_phase) / self.lift_time)
                x0, y0, z0 = self._palm0
                world.set_palm_target((x0, y0, z0 + self.lift_height * s), PALM_DOWN)
                if s >= 1.0:
                    self._enter('hold', t)
            elif self.phase == 'hold' and t - self._t_phase >= self.hold_time:
                self.done = True
        return tau.tolist()

    def _tension(self, world: 'World') -> np.ndarray:
        """Equation (5) for thumb and index, ``C^T J^T F`` (9,): sigma_d +-e12 vs f_int."""
        # the virtual linkage of the two contacts (the compiled virtual_linkage_floats; zero
        # unless both touch): f_int = (+sigma e12, -sigma e12), f_d = (+sigma_d e12, ...),
        # the PI's forces and J_thumb^T F_thumb + J_index^T F_index, in one compiled call
        pi = self.pi
        limit = math.inf if pi.integral_limit is None else pi.integral_limit
        return world.pair_tension_torques(GRASP_FINGERS, self.sigma_d, pi.kp, pi.ki, limit,
                                          pi.state)


@dataclass
class GraspResult:
    """Traces of a scripted grasp (sampled every ``every`` steps)."""

    held: bool
    lift: float                 # m, final sphere height gain
    t: np.ndarray
    phase: list
    sigma: np.ndarray
    object_z: np.ndarray
    contact_force_z: np.ndarray   # N, vertical sum of the fingertip forces on the sphere
    ground_force: np.ndarray
    proxy_radius_error: np.ndarray  # max | |proxy - centre| - (R + r_tip) | over contacts
    both_in_contact: np.ndarray
    phase_times: dict
    steps: int


def run_scripted_grasp(world: 'World', sigma_d: float = 3.2, lift_height: float = 0.10,
                       hold_time: float = 2.0, every: int = 10, max_time: float = 8.0,
                       **kwargs: Any) -> 'GraspResult':
    """Reset the world to the planned pre-grasp and run the scripted grasp to its end.

    ``sigma_d`` N, ``lift_height`` m, ``hold_time`` and ``max_time`` s; traces every
    ``every`` steps; ``kwargs`` go to :class:`ScriptedGrasp`.
    """
    plan = plan_grasp(world.kin, world.obj.radius)
    world.reset(palm_position=plan.palm_position, q_act=plan.q_open)
    ctl = ScriptedGrasp(plan, sigma_d=sigma_d, lift_height=lift_height, hold_time=hold_time,
                        **kwargs)
    z0 = world.object_pose()[0][2]
    rows = []
    rho = world.obj.radius + world.kin.fingertip_radius
    n_max = int(max_time / world.dt)
    for n in range(n_max):
        world.step(ctl(world))
        if n % every == 0 or ctl.done:
            centre = world.object_pose()[0]
            err = 0.0
            fz = 0.0
            for pr in world.proxies:
                if pr.in_contact:
                    d = np.subtract(pr.proxy, pr.centre)
                    err = max(err, abs(float(np.linalg.norm(d)) - rho))
                    fz -= pr.force[2]
            rows.append((world.time, ctl.phase, world.sigma(), centre[2], fz,
                         world.ground_force[2], err,
                         world.proxies[0].in_contact and world.proxies[1].in_contact))
        if ctl.done:
            break
    t, phase, sigma, z, fz, g, err, both = zip(*rows)
    lift = float(z[-1] - z0)
    held = bool(ctl.done and both[-1] and lift > 0.8 * lift_height)
    return GraspResult(held=held, lift=lift, t=np.array(t), phase=list(phase),
                       sigma=np.array(sigma), object_z=np.array(z), contact_force_z=np.array(fz),
                       ground_force=np.array(g), proxy_radius_error=np.array(err),
                       both_in_contact=np.array(both), phase_times=dict(ctl.phase_times),
                       steps=world.steps)

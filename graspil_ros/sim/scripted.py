"""A scripted thumb-index precision grasp: close, squeeze to sigma_d, lift, hold.

Used by the tests, the benchmark and as a reference controller for the simulator:

* :func:`~graspil_ros.operator.model.plan_grasp` (the one operator model's pinch posture)
  gives a palm pose above the sphere and a thumb-index posture with the fingertips on
  opposite sides of it; the closing and the lift blend with its min-jerk profile.
* :class:`ScriptedGrasp` is a per-step controller ``controller(world) -> 9 torques``:
  PD position control (paper equation (4)) towards the closing posture; once both
  fingertips touch, a PI tension term ``J_thumb^T (sigma_c e12) - J_index^T (sigma_c e12)``
  (in the spirit of equation (5)) squeezes to ``sigma_d``; then the palm target rises by
  ``lift_height`` and the grasp is held. The other fingers are held open by PD.
* :func:`run_scripted_grasp` runs it on a :class:`~graspil_ros.sim.world.World` and returns
  a :class:`GraspResult` with the traces the tests look at.
"""

from dataclasses import dataclass, field
from typing import Any, TYPE_CHECKING

import numpy as np

# plan_grasp and GraspPlan are the one operator model's pinch posture, re-exported here
# for the callers of the scripted grasp.
from graspil_ros.operator.model import GraspPlan, min_jerk, plan_grasp  # noqa: F401
from graspil_ros.sim.world import PALM_DOWN

if TYPE_CHECKING:     # for the hints only
    from graspil_ros.sim.world import World

#: Default PD gains per actuator (N m/rad, N m s/rad), ACTUATORS order.
KP = (1.5, 2.0, 1.5, 1.5, 0.6, 1.5, 0.6, 1.5, 1.0)
KD = (0.015, 0.03, 0.02, 0.025, 0.01, 0.025, 0.01, 0.03, 0.02)


@dataclass
class ScriptedGrasp:
    """Per-step controller of the scripted grasp; call it with the world each step."""

    plan: GraspPlan
    sigma_d: float = 3.2          # N, desired internal tension
    close_time: float = 0.6       # s, open -> inside posture
    squeeze_time: float = 0.5     # s, at least, before lifting
    lift_height: float = 0.10     # m
    lift_time: float = 1.0        # s
    hold_time: float = 2.0        # s
    ki: float = 8.0               # 1/s, integral gain of the tension loop
    kp: tuple = KP
    kd: tuple = KD
    phase: str = 'close'
    log: dict = field(default_factory=dict)

    def __post_init__(self):
        self._t_phase = 0.0
        self._integral = 0.0
        self._q_d = list(self.plan.q_open)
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
        q, qd = world.actuator_state_lists()
        p = self.plan
        if self.phase == 'close':
            s = min_jerk((t - self._t_phase) / self.close_time)
            qo, qi = p.q_open, p.q_inside
            self._q_d = [qo[k] + s * (qi[k] - qo[k]) for k in range(9)]
            if world.in_contact('thumb') and world.in_contact('index'):
                self._q_d = list(q)
                self._enter('squeeze', t)
        qd_ = self._q_d
        kp, kd = self.kp, self.kd
        tau = [kp[k] * (qd_[k] - q[k]) - kd[k] * qd[k] for k in range(9)]
        if self.phase != 'close':
            sigma, (ex, ey, ez) = world.virtual_link()
            if ex or ey or ez:      # both fingertips touch
                self._integral += self.ki * (self.sigma_d - sigma) * world.dt
                sc = self.sigma_d + self._integral
                ta = world.jacobian_transpose('thumb', (sc * ex, sc * ey, sc * ez))
                tb = world.jacobian_transpose('index', (-sc * ex, -sc * ey, -sc * ez))
                tau = [tau[k] + ta[k] + tb[k] for k in range(9)]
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
        return tau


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

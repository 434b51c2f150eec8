"""A scripted thumb-index precision grasp: close, squeeze to sigma_d, lift, hold.

Used by the tests, the benchmark and as a reference controller for the simulator:

* :func:`plan_grasp` solves the hand's inverse kinematics (numpy forward kinematics,
  scipy least squares) for a palm pose above the sphere and a thumb-index posture with the
  fingertips on opposite sides of it, along the palm's x axis (tilted if it must be).
* :class:`ScriptedGrasp` is a per-step controller ``controller(world) -> 9 torques``:
  PD position control (paper equation (4)) towards the closing posture; once both
  fingertips touch, a PI tension term ``J_thumb^T (sigma_c e12) - J_index^T (sigma_c e12)``
  (in the spirit of equation (5)) squeezes to ``sigma_d``; then the palm target rises by
  ``lift_height`` and the grasp is held. The other fingers are held open by PD.
* :func:`run_scripted_grasp` runs it on a :class:`~graspil_ros.sim.world.World` and returns
  a :class:`GraspResult` with the traces the tests look at.
"""

from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import least_squares

from graspil_ros.hand.layout import ACTUATORS
from graspil_ros.sim.world import PALM_DOWN

_GRASP = [ACTUATORS.index(a) for a in ('thumb_rotation', 'thumb_abduction', 'thumb_flexion',
                                       'index_mcp', 'index_pip')]
_PALM_R = np.diag([1.0, -1.0, -1.0])      # PALM_DOWN as a rotation matrix

#: Default PD gains per actuator (N m/rad, N m s/rad), ACTUATORS order.
KP = (1.5, 2.0, 1.5, 1.5, 0.6, 1.5, 0.6, 1.5, 1.0)
KD = (0.015, 0.03, 0.02, 0.025, 0.01, 0.025, 0.01, 0.03, 0.02)


@dataclass
class GraspPlan:
    """Palm position and the open / touching / inside postures for one sphere."""

    palm_position: np.ndarray
    q_open: np.ndarray       # (9,) fingertips `clearance` outside the surface
    q_touch: np.ndarray      # (9,) fingertips on the surface
    q_inside: np.ndarray     # (9,) fingertips `depth` inside (the closing target)
    centre_palm: np.ndarray  # sphere centre in the palm frame


def _solve(kin, rho, x0):
    """Actuator posture with the thumb and index tips at -+rho e_x around a free centre."""
    lo = [kin.joints[kin.finger_joints('thumb')[k]].lower for k in range(3)] + \
        [kin.joints[kin.finger_joints('index')[k]].lower for k in (1, 2)]
    hi = [kin.joints[kin.finger_joints('thumb')[k]].upper for k in range(3)] + \
        [kin.joints[kin.finger_joints('index')[k]].upper for k in (1, 2)]
    y = kin.joints[kin.finger_joints('index')[0]].xyz[1]
    palm_face = kin.palm_size[2] / 2

    def residual(x):
        qa = np.zeros(len(ACTUATORS))
        qa[_GRASP] = x[:5]
        tips = kin.fingertips(kin.coupled(qa))
        c = np.array([x[5], y, x[6]])
        e = np.array([np.cos(x[7]), 0.0, np.sin(x[7])])
        return np.concatenate([tips[0] - (c - rho * e), tips[1] - (c + rho * e),
                               [0.02 * x[7]],
                               0.003 * (x[:5] - np.array([0.5, 0.5, 1.2, 0.5, 0.5]))])

    bounds = (lo + [-0.1, palm_face + rho, -0.6], hi + [0.3, 0.3, 0.6])
    x0 = np.clip(x0, np.array(bounds[0]) + 1e-6, np.array(bounds[1]) - 1e-6)
    sol = least_squares(residual, x0, bounds=bounds)
    return sol


def plan_grasp(kin, radius, object_position=(0.0, 0.0, None), clearance=0.025, depth=0.006):
    """Plan a thumb-index grasp of a sphere of ``radius`` resting at ``object_position``.

    Raises ValueError when the fingertips cannot reach opposite sides of the sphere.
    """
    r_tip = kin.fingertip_radius
    rho = radius + r_tip
    best = None
    for x0 in ([0.5, 0.4, 1.3, 0.4, 0.4, 0.12, rho + 0.02, 0.0],
               [0.0, 1.0, 1.4, 0.6, 0.2, 0.11, rho + 0.03, 0.0],
               [-0.5, 1.6, 1.3, 0.7, 0.2, 0.09, rho + 0.04, -0.05]):
        sol = _solve(kin, rho, np.array(x0))
        if best is None or sol.cost < best.cost:
            best = sol
    err = np.abs(best.fun[:6]).max()
    if err > 2e-3:
        raise ValueError(f'cannot plan a thumb-index grasp of a {radius * 100:.1f} cm sphere '
                         f'(fingertip error {err * 1e3:.1f} mm)')
    x = best.x
    centre_palm = np.array([x[5], kin.joints[kin.finger_joints('index')[0]].xyz[1], x[6]])

    q_touch = np.zeros(len(ACTUATORS))
    q_touch[_GRASP] = x[:5]
    e12 = np.array([np.cos(x[7]), 0.0, np.sin(x[7])])
    q_open = _posture_at(kin, rho + clearance, centre_palm, e12, q_touch)
    q_inside = _posture_at(kin, rho - depth, centre_palm, e12, q_touch)
    z = radius if object_position[2] is None else object_position[2]
    centre_world = np.array([object_position[0], object_position[1], z])
    palm = centre_world - _PALM_R @ centre_palm
    return GraspPlan(palm_position=palm, q_open=q_open, q_touch=q_touch, q_inside=q_inside,
                     centre_palm=centre_palm)


def _posture_at(kin, rho, centre, e, q0):
    """Posture with the two tips at -+rho e around a fixed centre (palm frame)."""
    def residual(x):
        qa = q0.copy()
        qa[_GRASP] = x
        tips = kin.fingertips(kin.coupled(qa))
        return np.concatenate([tips[0] - (centre - rho * e), tips[1] - (centre + rho * e),
                               0.003 * (x - q0[_GRASP])])

    lo = np.array([kin.joints[kin.finger_joints('thumb')[k]].lower for k in range(3)]
                  + [kin.joints[kin.finger_joints('index')[k]].lower for k in (1, 2)])
    hi = np.array([kin.joints[kin.finger_joints('thumb')[k]].upper for k in range(3)]
                  + [kin.joints[kin.finger_joints('index')[k]].upper for k in (1, 2)])
    sol = least_squares(residual, np.clip(q0[_GRASP], lo + 1e-6, hi - 1e-6), bounds=(lo, hi))
    qa = q0.copy()
    qa[_GRASP] = sol.x
    return qa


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

    def __call__(self, world):
        """Return the 9 torques for this step (and move the palm target while lifting)."""
        t = world.time
        q, qd = world.actuator_state_lists()
        p = self.plan
        if self.phase == 'close':
            s = min(1.0, (t - self._t_phase) / self.close_time)
            s = s * s * (3 - 2 * s)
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
                s = min(1.0, (t - self._t_phase) / self.lift_time)
                s = s * s * (3 - 2 * s)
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


def run_scripted_grasp(world, sigma_d=3.2, lift_height=0.10, hold_time=2.0, every=10,
                       max_time=8.0, **kwargs):
    """Reset the world to the planned pre-grasp and run the scripted grasp to its end."""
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

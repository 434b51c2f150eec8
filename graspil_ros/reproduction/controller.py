"""The reproduction controller: PD (eq. 4) + PI internal tension (eq. 5) -> u (eq. 6).

:class:`GraspController` turns a :class:`~graspil_ros.reproduction.skill.SkillTrajectory`
and the measured hand state into the 9 motor torques, once per control period:

* desired actuator angles ``a_d``: the learned angles of the 5 GRASP_ACTUATORS, the other
  4 actuators at a rest posture; desired joint angles ``q_d = C a_d`` (the coupling);
* ``tau_p* = K_p (q_d - q) + K_d (dq_d - dq)`` over the 20 joints (equation 4);
* ``tau_f* = sum_i J_i^T F_i`` with ``F = sigma_d e12 - f_int + k_i * integral`` per finger
  (equation 5; integral switched on at the first contact of thumb or index);
* ``u = C^T (tau_p* + tau_f*)`` saturated at the motor limits (equation 6).

Control modes: ``position`` (force control off: PD only), ``tension`` (the learned sigma
through the virtual linkage) and ``fingertip_forces`` (each finger tracks its own learned
force along the line between the fingers, the paper's Fig. 7 comparison). The palm
target is the learned palm pose. Everything is numpy; the same object runs in-process
(:mod:`.runner`) and in the controller node.
"""

from dataclasses import dataclass, field

import numpy as np

from graspil_ros.control.actuation import command
from graspil_ros.control.pd import PDController
from graspil_ros.control.tension import TensionPI
from graspil_ros.hand.layout import ACTUATORS, GRASP_ACTUATORS, GRASP_FINGERS, JOINTS
from graspil_ros.reproduction.fingers import FingerKinematics

CONTROL_MODES = ('position', 'tension', 'fingertip_forces')

#: Rest posture (rad) of the 4 actuators that take no part in the precision grasp.
REST_POSTURE = {'middle_mcp': 0.1, 'middle_pip': 0.1, 'ring_flexion': 0.1,
                'little_flexion': 0.1}


@dataclass
class ControllerParams:
    """Gains and limits of the reproduction controller (SI units)."""

    kp: float = 1.5                  # N m/rad, joints of thumb and index
    kd: float = 0.006                # N m s/rad (low: stable with 2-5 ms of DDS delay)
    kp_rest: float = 0.75            # N m/rad, joints of the other fingers
    kd_rest: float = 0.006
    force_gain: float = 0.2          # proportional gain on the internal-force error
    ki: float = 10.0                 # 1/s, the integral gain of equation (5)
    integral_limit: float = 0.5      # N s, anti-windup clamp of each integral component
    torque_limits: tuple = None      # N m per actuator; None = the hand's motor limits
    rest_posture: dict = field(default_factory=lambda: dict(REST_POSTURE))
    max_dt: float = 0.02             # s, a longer measured period is clamped
    predict: float = 0.0             # s, joint positions are extrapolated by qd * predict

    def check(self):
        """Return an error text saying what to change, or None."""
        for name in ('kp', 'kd', 'kp_rest', 'kd_rest', 'force_gain', 'ki'):
            if not getattr(self, name) >= 0:
                return f'{name} must be >= 0, got {getattr(self, name)}'
        if not self.integral_limit > 0 or not self.max_dt > 0:
            return 'integral_limit and max_dt must be > 0'
        unknown = set(self.rest_posture) - set(ACTUATORS)
        if unknown:
            return f'rest_posture names unknown actuators {sorted(unknown)}'
        if self.torque_limits is not None:
            lim = np.asarray(self.torque_limits, float)
            if lim.shape != (len(ACTUATORS),) or not np.all(lim > 0):
                return f'torque_limits must be {len(ACTUATORS)} values > 0'
        return None


@dataclass
class HandState:
    """What the controller measures each period (world frame, SI)."""

    q: np.ndarray                       # (20,) JOINTS positions
    qd: np.ndarray                      # (20,) JOINTS velocities
    palm_position: np.ndarray           # (3,)
    palm_orientation: np.ndarray        # (4,) x, y, z, w
    touching: tuple = (False, False)    # thumb, index in contact
    contact_forces: np.ndarray = None   # (2, 3) force each finger applies to the object
    internal_forces: np.ndarray = None  # (2, 3) virtual-linkage f_int of thumb, index
    sigma: float = 0.0                  # measured thumb-index tension, N
    e12: np.ndarray = None              # (3,) unit vector thumb -> index contact points


@dataclass
class Command:
    """One period's output."""

    u: np.ndarray               # (9,) saturated motor torques, ACTUATORS order
    u_raw: np.ndarray           # (9,) before saturation
    saturated: int              # number of saturated actuators this period
    tau_p: np.ndarray           # (9,) C^T tau_p*
    tau_f: np.ndarray           # (9,) C^T tau_f* (zeros in position mode)
    palm_position: np.ndarray
    palm_orientation: np.ndarray
    a_desired: np.ndarray       # (9,) desired actuator angles
    force_desired: np.ndarray   # (2,) desired force magnitude of thumb, index (N)
    e12: np.ndarray             # (3,) unit vector thumb -> index used
    force_actual: np.ndarray = None   # (2,) N, each finger's tracked force, pushing direction
    integral_force: np.ndarray = None  # (2,) N, k_i * integral along each pushing direction


class GraspController:
    """Reproduce a learned trajectory: see the module docstring."""

    def __init__(self, trajectory, kin, mode='tension', params=None):
        if mode not in CONTROL_MODES:
            raise ValueError(f'unknown control mode {mode!r}; use one of {list(CONTROL_MODES)}')
        if mode == 'tension' and trajectory.sigma_column is None:
            raise ValueError(f'tension control needs a trajectory with sigma; this one is '
                             f'{trajectory.mode!r}')
        if mode == 'fingertip_forces' and trajectory.force_columns is None:
            raise ValueError(f'per-finger force control needs force_thumb/force_index; this '
                             f'trajectory is {trajectory.mode!r}')
        self.params = params or ControllerParams()
        err = self.params.check()
        if err:
            raise ValueError(err)
        self.trajectory = trajectory
        self.kin = kin
        self.mode = mode
        self.fingers = FingerKinematics(kin)
        self.C = np.asarray(kin.coupling, float)
        p = self.params
        grasp = np.array([ACTUATORS.index(a) for a in GRASP_ACTUATORS])
        is_grasp_joint = np.abs(self.C[:, grasp]).sum(axis=1) > 0
        is_grasp_joint |= np.array([j.startswith(GRASP_FINGERS) for j in JOINTS])
        kp = np.where(is_grasp_joint, p.kp, p.kp_rest)
        kd = np.where(is_grasp_joint, p.kd, p.kd_rest)
        self.pd = PDController(kp, kd)
        self.pi = TensionPI(ki=p.ki, kp=p.force_gain, integral_limit=p.integral_limit)
        self.limits = (np.asarray(p.torque_limits, float) if p.torque_limits is not None
                       else np.asarray(kin.max_torque, float))
        self.grasp_idx = grasp
        self.a_rest = np.zeros(len(ACTUATORS))
        for name, v in p.rest_posture.items():
            self.a_rest[ACTUATORS.index(name)] = v
        self.saturated_steps = 0
        self.saturated_counts = np.zeros(len(ACTUATORS), dtype=int)
        self.last_tips = (None, None, None)

    def reset(self):
        """Start a new reproduction: integral off, counters zero."""
        self.pi.reset()
        self.saturated_steps = 0
        self.saturated_counts[:] = 0

    def start_posture(self):
        """Actuator angles (9,) and palm pose at the trajectory's start (for a reset)."""
        a5, pos, quat = self.trajectory.start()
        a = self.a_rest.copy()
        a[self.grasp_idx] = a5
        return a, pos, quat

    def tips_and_jacobians(self, state):
        """Fingertip points (2, 3) and Jacobians (2, 3, 20) of thumb and index."""
        out = [self.fingers.tip_and_jacobian(f, state.q, state.palm_position,
                                             state.palm_orientation) for f in GRASP_FINGERS]
        self.last_tips = (state, np.array([o[0] for o in out]), np.array([o[1] for o in out]))
        return self.last_tips[1], self.last_tips[2]

    def step(self, t, dt, state, predict=None):
        """Return the :class:`Command` at trajectory time ``t`` after a period ``dt`` (s).

        ``predict`` (s, default ``params.predict``): the state's age when the command will
        act; the PD law uses ``q + qd * predict`` (latency compensation for a controller in
        another process than the simulator).
        """
        traj = self.trajectory
        lead = self.params.predict if predict is None else float(predict)
        value, rate = traj.sampler.sample(t)
        a_d = self.a_rest.copy()
        a_d[self.grasp_idx] = value[traj.joint_columns]
        ad_dot = np.zeros(len(ACTUATORS))
        ad_dot[self.grasp_idx] = rate[traj.joint_columns]
        q = state.q if lead <= 0 else state.q + state.qd * lead
        tau_p_joint = self.pd.torques(self.C @ a_d, self.C @ ad_dot, q, state.qd)
        force_d = np.zeros(2)
        force_a = np.zeros(2)
        integral = np.zeros(2)
        tau_f_joint = None
        e12 = np.zeros(3)
        dt = min(max(float(dt), 0.0), self.params.max_dt)
        if self.mode != 'position':
            tips, jac = self.tips_and_jacobians(state)
            # the actual unit vector between the contact points (the virtual link) while
            # both touch, else between the fingertips
            e12 = (np.asarray(state.e12, float) if state.e12 is not None
                   else tips[1] - tips[0])
            n = float(np.linalg.norm(e12))
            e12 = e12 / n if n > 1e-9 else np.array([0.0, 1.0, 0.0])
            touching = bool(state.touching[0] or state.touching[1])
            if self.mode == 'tension':
                sigma_d = max(float(value[traj.sigma_column]), 0.0)
                force_d[:] = sigma_d
                f_des = self.pi.desired_forces(sigma_d, e12)
                f_act = (np.zeros((2, 3)) if state.internal_forces is None
                         else np.asarray(state.internal_forces, float))
            else:
                force_d[:] = np.maximum(value[traj.force_columns], 0.0)
                f_des = np.stack([force_d[0] * e12, -force_d[1] * e12])
                cf = (np.zeros((2, 3)) if state.contact_forces is None
                      else np.asarray(state.contact_forces, float))
                # each finger's own force along the line between the fingers
                f_act = np.stack([(cf[0] @ e12) * e12, (cf[1] @ e12) * e12])
            forces = self.pi.finger_forces(f_des, f_act, touching, dt)
            tau_f_joint = self.pi.torques(jac, forces)
            push = np.stack([e12, -e12])          # thumb pushes along +e12, index along -e12
            force_a = np.einsum('ij,ij->i', f_act, push)
            integral = self.pi.ki * np.einsum('ij,ij->i', self.pi.integral, push)
        u, k = command(self.C, tau_p_joint, tau_f_joint, self.limits)
        tau_p = self.C.T @ tau_p_joint
        tau_f = self.C.T @ tau_f_joint if tau_f_joint is not None else np.zeros(len(ACTUATORS))
        u_raw = tau_p + tau_f
        if k:
            self.saturated_steps += 1
            self.saturated_counts += (np.abs(u_raw) > self.limits).astype(int)
        pos, quat = traj.palm_pose(value)
        return Command(u=u, u_raw=u_raw, saturated=k, tau_p=tau_p, tau_f=tau_f,
                       palm_position=pos, palm_orientation=quat, a_desired=a_d,
                       force_desired=force_d, e12=e12, force_actual=force_a,
                       integral_force=integral)

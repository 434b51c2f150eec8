"""The reproduction controller: PD (eq. 4) + PI internal tension (eq. 5) -> u (eq. 6).

:class:`GraspController` turns a :class:`~graspil_ros.reproduction.skill.SkillTrajectory`
and the measured hand state into the 9 motor torques, once per control period, for the
grasp type the trajectory was learned on (``trajectory.grasp``, a
:class:`~graspil_ros.hand.layout.GraspType`: n contacts, the fingers' fingertips, and L
virtual links, every pair of them):

* desired actuator angles ``a_d``: the learned angles of the grasp's actuators (the 5 of
  thumb and index for the pinch), the other actuators at a rest posture; desired joint
  angles ``q_d = C a_d`` (the coupling);
* ``tau_p* = K_p (q_d - q) + K_d (dq_d - dq)`` over the 20 joints (equation 4; ``kp`` /
  ``kd`` on the grasp's fingers);
* ``tau_f* = sum_i J_i^T F_i`` over the n contacts with ``F_i = f_d,i - f_int,a,i + k_i *
  integral`` (equation 5; the integral switched on at the first contact of any of the
  grasp's fingers);
* ``u = C^T (tau_p* + tau_f*)`` saturated at the motor limits (equation 6).

The desired forces: in mode ``tension`` the learned link tensions through the grasp
description matrix, ``f_d = E sigma_d`` (section IV; for two contacts ``+-sigma_d e12``),
with each link's unit vector ``e_ab`` measured between the contact points while both touch
(the state's ``e12``), else between the fingertips; in mode ``fingertip_forces`` (the
paper's Fig. 7 comparison) each finger's own learned force along its pushing direction
``u_i`` (two contacts: ``+e12`` for the thumb, ``-e12`` for the index; more: the unit sum
of the finger's link vectors toward the others). In both force modes equation (5)
compares them with ``f_int,a``, the virtual linkage's internal forces of the state (two
contacts: the two-contact rule; more: ``E E^+ f``) (``ControllerParams.f_int``;
``per-finger`` instead compares each finger with its own measured force along ``u_i``, a
labelled departure). ``position``: force control off, PD only. The palm target is the
learned palm pose. The same object runs in-process (:mod:`.runner`) and in the controller
node. One implementation for every grasp: the loops run over the contacts and links.

One implementation, compiled: :meth:`GraspController.step` is one call of
:func:`graspil_ros.control.kernels.control_period` (numba, equations (4)-(6) for every grasp
and mode) on arrays the controller allocates once; the in-process runner
(:mod:`.runner`) and the controller node (through :mod:`.session`) both call it. The
interpreted law it replaced cost 110-120 us per period on this machine (docs/control.md,
the profile); the test of the law (``test/test_control_kernel.py``) holds the recorded
states and that law's outputs on them.
"""

from dataclasses import dataclass, field
import math
from typing import TYPE_CHECKING

import numpy as np

from graspil_ros.control import kernels
from graspil_ros.control.servo import joint_gains, joint_limits, SERVO_GAINS, ServoGains
from graspil_ros.control.tension import TENSION_GAINS, TensionGains, TensionPI
from graspil_ros.demos.vector import force_names
from graspil_ros.hand.chain import FingerChain
from graspil_ros.hand.layout import ACTUATORS
from graspil_ros.reproduction.fingers import FingerKinematics

if TYPE_CHECKING:     # for the hints only
    from graspil_ros.hand.kinematics import HandKinematics
    from graspil_ros.reproduction.skill import SkillTrajectory

CONTROL_MODES = ('position', 'tension', 'fingertip_forces')

#: What equation (5) compares a finger's desired force with. ``virtual linkage``: the
#: paper's ``f_int,a``, "the actual static internal force" of section IV (``+-sigma e12``
#: with ``sigma = min(|f_1 e12|, |f_2 e12|)``), in every control mode. ``per-finger``: each
#: finger's own measured contact force along e12 (a departure, for a labelled second run of
#: the Fig. 7 comparison; the tension mode has one sigma for both fingers either way).
F_INT_CHOICES = ('virtual linkage', 'per-finger')

#: Rest posture (rad) of the 4 actuators that take no part in the precision grasp (an
#: actuator a grasp learns follows its learned angle instead).
REST_POSTURE = {'middle_mcp': 0.1, 'middle_pip': 0.1, 'ring_flexion': 0.1,
                'little_flexion': 0.1}


@dataclass
class ControllerParams:
    """Gains and limits of the reproduction controller (SI units)."""

    kp: float = SERVO_GAINS.kp            # N m/rad, joints of the grasp's fingers (the servo)
    kd: float = SERVO_GAINS.kd            # N m s/rad
    kp_rest: float = SERVO_GAINS.kp_rest  # N m/rad, joints of the other fingers
    kd_rest: float = SERVO_GAINS.kd_rest
    force_gain: float = TENSION_GAINS.kp  # gain on the internal-force error (eq. 5: 1)
    ki: float = TENSION_GAINS.ki          # 1/s, the integral gain of equation (5)
    integral_limit: float | None = TENSION_GAINS.integral_limit  # N s anti-windup; None: (5)
    torque_limits: tuple = None      # N m per actuator; None = the hand's motor limits
    rest_posture: dict = field(default_factory=lambda: dict(REST_POSTURE))
    max_dt: float = 0.02             # s, a longer measured period is clamped
    predict: float = 0.0             # s, joint positions are extrapolated by qd * predict
    f_int: str = 'virtual linkage'   # what eq. (5) compares with: F_INT_CHOICES

    def check(self) -> None:
        """Raise ValueError saying what to change in bad parameters."""
        for name in ('kp', 'kd', 'kp_rest', 'kd_rest', 'force_gain', 'ki'):
            if not getattr(self, name) >= 0:
                raise ValueError(f'{name} must be >= 0, got {getattr(self, name)}')
        if self.integral_limit is not None and not self.integral_limit > 0:
            raise ValueError('integral_limit must be > 0, or None for no clamp (equation (5))')
        if not self.max_dt > 0:
            raise ValueError('max_dt must be > 0')
        if self.f_int not in F_INT_CHOICES:
            raise ValueError(f'f_int must be one of {list(F_INT_CHOICES)}, got {self.f_int!r}')
        unknown = set(self.rest_posture) - set(ACTUATORS)
        if unknown:
            raise ValueError(f'rest_posture names unknown actuators {sorted(unknown)}')
        if self.torque_limits is not None:
            lim = np.asarray(self.torque_limits, float)
            if lim.shape != (len(ACTUATORS),) or not np.all(lim > 0):
                raise ValueError(f'torque_limits must be {len(ACTUATORS)} values > 0')

    @property
    def servo(self) -> ServoGains:
        """The :class:`~graspil_ros.control.servo.ServoGains` of these parameters."""
        return ServoGains(self.kp, self.kd, self.kp_rest, self.kd_rest)

    @property
    def tension(self) -> TensionGains:
        """The :class:`~graspil_ros.control.tension.TensionGains` of these parameters."""
        return TensionGains(self.force_gain, self.ki, self.integral_limit)


@dataclass
class HandState:
    """What the controller measures each period (world frame, SI).

    Contacts in the grasp's ``GraspType.fingers`` order (thumb, index for the pinch), links
    in ``GraspType.links`` order. ``sigma``: the pinch's one link tension as a float, an
    (L,) array for more links; ``e12``: the pinch's (3,) thumb -> index unit vector, or
    (L, 3) per link, between the contact points, a NaN row (or None) where a link is not
    measured (not both its contacts touch).
    """

    q: np.ndarray                       # (20,) JOINTS positions
    qd: np.ndarray                      # (20,) JOINTS velocities
    palm_position: np.ndarray           # (3,)
    palm_orientation: np.ndarray        # (4,) x, y, z, w
    touching: tuple = (False, False)    # each contact's finger on the object
    contact_forces: np.ndarray = None   # (n, 3) force each finger applies to the object
    internal_forces: np.ndarray = None  # (n, 3) the virtual linkage's f_int per contact
    sigma: float = 0.0                  # N, measured link tension(s)
    e12: np.ndarray = None              # unit vector(s) a -> b of the links


class Command:
    """One period's output: views of the row ``control_period`` wrote, made when asked for.

    The row is a copy of what :func:`graspil_ros.control.kernels.control_period` wrote, the
    command's own.

    ``u`` (9,) saturated motor torques, ACTUATORS order; ``u_raw`` (9,) before saturation;
    ``saturated``: the number of saturated actuators this period; ``tau_p`` / ``tau_f`` (9,)
    ``C^T tau_p*`` / ``C^T tau_f*`` (zeros in position mode); ``palm_position`` (3,),
    ``palm_orientation`` (4,) the palm target; ``a_desired`` (9,) desired actuator angles;
    ``force_desired``, ``force_actual``, ``integral_force`` (n,) N: each contact's desired
    and tracked force and ``k_i`` times its integral along its pushing direction; ``e12``
    (3,) the thumb -> index unit vector used, (L, 3) per link.
    """

    __slots__ = ('row', 'saturated', '_layout', '_e_shape')

    def __init__(self, row: np.ndarray, layout: dict, e_shape: tuple) -> None:
        self.row = row
        self._layout = layout
        self._e_shape = e_shape
        self.saturated = int(row[kernels.N_SATURATED])

    def _field(self, name):
        return self.row[self._layout[name]]

    u = property(lambda self: self._field('u'))
    u_raw = property(lambda self: self._field('u_raw'))
    tau_p = property(lambda self: self._field('tau_p'))
    tau_f = property(lambda self: self._field('tau_f'))
    palm_position = property(lambda self: self._field('palm')[:3])
    palm_orientation = property(lambda self: self._field('palm')[3:])
    a_desired = property(lambda self: self._field('a_desired'))
    force_desired = property(lambda self: self._field('force_desired'))
    force_actual = property(lambda self: self._field('force_actual'))
    integral_force = property(lambda self: self._field('integral_force'))
    e12 = property(lambda self: self._field('e12').reshape(self._e_shape))


class GraspController:
    """Reproduce a learned trajectory: see the module docstring."""

    def __init__(self, trajectory: 'SkillTrajectory', kin: 'HandKinematics', mode: str = 'tension',
                 params: 'ControllerParams | None' = None) -> None:
        if mode not in CONTROL_MODES:
            raise ValueError(f'unknown control mode {mode!r}; use one of {list(CONTROL_MODES)}')
        if mode == 'tension' and trajectory.sigma_columns is None:
            raise ValueError(f'tension control needs a trajectory with sigma; this one is '
                             f'{trajectory.mode!r}')
        if mode == 'fingertip_forces' and trajectory.force_columns is None:
            raise ValueError(f'per-finger force control needs a force per finger '
                             f'({", ".join(force_names(trajectory.grasp))}); this '
                             f'trajectory is {trajectory.mode!r}')
        params = params or ControllerParams()
        params.check()
        self.trajectory = trajectory
        self.grasp = trajectory.grasp
        self.contacts = tuple(self.grasp.fingers)     # the fingers whose tips are contacts
        self.links = tuple(self.grasp.links)
        self.kin = kin
        self.mode = mode
        self.fingers = FingerKinematics(kin)
        self.C = np.ascontiguousarray(kin.coupling, float)
        self.grasp_idx = np.array([ACTUATORS.index(a) for a in self.grasp.actuators])
        self.saturated_steps = 0
        self.saturated_counts = np.zeros(len(ACTUATORS), dtype=int)
        self.last_tips = (None, None, None)
        n, n_links = len(self.contacts), len(self.links)
        self.pi = TensionPI.of(params.tension, n)     # equation (5): its integral, its gains
        # what control_period reads, allocated once: the trajectory, the indices, the
        # constants (set_params refills them), the state and the output rows
        sampler = trajectory.sampler
        self._trajectory = sampler.kernel_arrays
        self._learned = np.array([self.grasp_idx, trajectory.joint_columns], np.int64).T.copy()
        forces = (trajectory.sigma_columns if mode == 'tension' else
                  trajectory.force_columns if mode == 'fingertip_forces' else [])
        self._forces_from = np.array(list(forces) or [0], np.int64)
        self._palm_from = np.array(list(trajectory.palm_position_columns)
                                   + list(trajectory.palm_orientation_columns), np.int64)
        S = np.zeros((len(ACTUATORS), len(trajectory.names)))
        S[self.grasp_idx, trajectory.joint_columns] = 1.0
        self._CS = np.ascontiguousarray(self.C @ S)
        chains = [FingerChain(kin, f) for f in self.contacts]
        self._specs = np.ascontiguousarray([c.spec for c in chains], float)
        self._rows = np.array([c.rows for c in chains], np.int64)
        self._links = np.array(self.links, np.int64).reshape(n_links, 2)
        self._mode = {'position': kernels.POSITION, 'tension': kernels.TENSION,
                      'fingertip_forces': kernels.FINGERTIP_FORCES}[mode]
        self._joints = np.zeros((5, self.C.shape[0]))
        self._a_base = np.zeros(len(ACTUATORS))
        self.limits = np.zeros(len(ACTUATORS))
        self._q = np.zeros(self.C.shape[0])
        self._qd = np.zeros(self.C.shape[0])
        self._palm = np.zeros(7)
        self._cf = np.zeros((n, 3))
        self._fi = np.zeros((n, 3))
        self._e = np.full((n_links, 3), np.nan)
        self._work = np.zeros(kernels.work_size(n, n_links, len(trajectory.names)))
        layout = kernels.output_layout(n, n_links)
        self._out = np.zeros(layout.pop('size'))
        self._layout = layout
        self._tips, self._flags = layout['tips'], layout['saturated_flags']
        self._e_shape = (3,) if n_links == 1 else (n_links, 3)
        # all of them in two buffers (kernels.Packed, PERIOD_SEGMENTS order): the compiled
        # period takes 2 arrays instead of 29 (~3 us of argument checks per call less)
        arrays = [*self._trajectory, self._CS, self.C, self._joints, self._a_base, self.limits,
                  self._specs, self._q, self._qd, self._palm, self._cf, self._fi, self._e,
                  self.pi.state, self._work, self._out, np.zeros(4), self._learned,
                  self._forces_from, self._palm_from, self._rows, self._links,
                  np.zeros(2, np.int64)]
        packed = kernels.Packed([a.shape for a in arrays], kernels.PERIOD_FLOATS)
        views = packed.pack(arrays)
        (self._CS, _, self._joints, self._a_base, self.limits, self._specs, self._q, self._qd,
         self._palm, self._cf, self._fi, self._e, self.pi.state, self._work, self._out,
         self._scalars, self._learned, self._forces_from, self._palm_from, self._rows,
         self._links, self._period_flags) = views[len(self._trajectory):]
        self._fb, self._ib = packed.F, packed.I
        self.set_params(params)
        # load the compiled period now, not in the first period: its cache takes ~0.7 s to
        # load in a fresh process, and a free-running simulator steps on meanwhile (the
        # session's clock would jump over the approach). Nothing touches: no state changes.
        kernels.control_period_packed(0.0, 0.0, 0.0, False, self._fb, self._ib)

    def set_params(self, params: 'ControllerParams') -> None:
        """Take new gains and limits while running (live parameters; the integral is kept).

        Raises ValueError (``params.check()``'s text) and changes nothing when they are bad.
        """
        params.check()
        self.pi.set_gains(params.tension)
        self.params = p = params
        self.limits[:] = (np.asarray(p.torque_limits, float) if p.torque_limits is not None
                          else np.asarray(self.kin.max_torque, float))
        self.a_rest = np.zeros(len(ACTUATORS))
        for name, v in p.rest_posture.items():
            self.a_rest[ACTUATORS.index(name)] = v
        # a_d = a_base + S x and q_d = C a_d = q_base + (C S) x (S: the learned columns)
        self._a_base[:] = self.a_rest
        self._a_base[self.grasp_idx] = 0.0
        # equation (4), the hand's one servo: its grasp gains on the grasp's fingers
        kp, kd = joint_gains(self.C, p.servo, self.grasp)
        lower, upper = joint_limits(self.kin)
        j = self._joints
        j[kernels.Q_BASE] = self.C @ self._a_base
        j[kernels.Q_LOWER], j[kernels.Q_UPPER] = lower, upper
        j[kernels.KP], j[kernels.KD] = kp, kd
        limit = self.pi.integral_limit
        self._lead = float(p.predict)
        # control_period's scalars: (max_dt, kf, ki, limit) and (mode, per_finger)
        self._scalars[:] = (float(p.max_dt), self.pi.kp, self.pi.ki,
                            math.inf if limit is None else float(limit))
        self._period_flags[:] = (self._mode, int(p.f_int == 'per-finger'))

    @property
    def joint_gains(self) -> tuple[np.ndarray, np.ndarray]:
        """``(kp (20,), kd (20,))``: equation (4)'s gains per joint, as the period uses them."""
        return self._joints[kernels.KP].copy(), self._joints[kernels.KD].copy()

    def reset(self) -> None:
        """Start a new reproduction: integral off, counters zero."""
        self.pi.reset()
        self.saturated_steps = 0
        self.saturated_counts[:] = 0

    def start_posture(self) -> tuple:
        """Actuator angles (9,) and palm pose at the trajectory's start (for a reset)."""
        learned, pos, quat = self.trajectory.start()
        a = self.a_rest.copy()
        a[self.grasp_idx] = learned
        return a, pos, quat

    def tips_and_jacobians(self, state: 'HandState') -> tuple:
        """Fingertip points (n, 3) and Jacobians (n, 3, 20) of the grasp's contacts."""
        out = [self.fingers.tip_and_jacobian(f, state.q, state.palm_position,
                                             state.palm_orientation) for f in self.contacts]
        self.last_tips = (state, np.array([o[0] for o in out]), np.array([o[1] for o in out]))
        return self.last_tips[1], self.last_tips[2]

    def tips(self, state: 'HandState') -> np.ndarray:
        """Fingertip points (n, 3) of the grasp's contacts (from the last step if same state)."""
        cached, tips, _ = self.last_tips
        if cached is state and tips is not None:
            return tips.row[self._tips].reshape(-1, 3) if isinstance(tips, Command) else tips
        return self.tips_and_jacobians(state)[0]

    def step(self, t: float, dt: float, state: 'HandState',
             predict: float | None = None) -> 'Command':
        """Return the :class:`Command` at trajectory time ``t`` after a period ``dt`` (s).

        ``predict`` (s, default ``params.predict``): the state's age when the command will
        act; the PD law uses ``q + qd * predict`` (latency compensation for a controller in
        another process than the simulator). The state is copied into :attr:`state_arrays`
        and :meth:`period` runs.
        """
        self._q[:] = state.q
        self._qd[:] = state.qd
        self._palm[:3] = state.palm_position
        self._palm[3:] = state.palm_orientation
        f = state.contact_forces
        self._cf[:] = 0.0 if f is None else f
        f = state.internal_forces
        self._fi[:] = 0.0 if f is None else f
        e = state.e12
        self._e[:] = math.nan if e is None else e
        return self.period(t, dt, any(state.touching), predict, state)

    @property
    def state_arrays(self) -> tuple:
        """The arrays :meth:`period` reads the measured state from (filled in place).

        ``(q (20,), qd (20,), palm (7,) position and quaternion x, y, z, w, contact_forces
        (n, 3), internal_forces (n, 3), e12 (L, 3))`` as :class:`HandState` has them
        (``internal_forces`` 0 and ``e12`` NaN where not measured).
        """
        return self._q, self._qd, self._palm, self._cf, self._fi, self._e

    def period(self, t: float, dt: float, touching: bool, predict: float | None = None,
               state: 'HandState | None' = None) -> 'Command':
        """:meth:`step` on the state already in :attr:`state_arrays`; ``touching``: any contact.

        One call of the compiled :func:`graspil_ros.control.kernels.control_period` on the
        controller's arrays (``control_period_packed``; ``state``: the HandState they came
        from, if any, for :meth:`tips`).
        """
        lead = self._lead if predict is None else float(predict)
        return self.command(kernels.control_period_packed(float(t), float(dt), lead, touching,
                                                          self._fb, self._ib), state)

    @property
    def packed(self) -> tuple[np.ndarray, np.ndarray]:
        """The float and int buffers of the compiled period (``kernels.PERIOD_SEGMENTS``).

        For a compiled caller that fills the state segments and runs
        ``kernels.control_period_packed`` itself (``World.pair_period``), then
        :meth:`command`.
        """
        return self._fb, self._ib

    @property
    def lead(self) -> float:
        """The period's default prediction ``params.predict``, s."""
        return self._lead

    def command(self, code: int = 0, state: 'HandState | None' = None) -> 'Command':
        """Return the :class:`Command` of the period just run (``code``: what it returned)."""
        if code:
            raise ValueError(f'the palm orientation must be a non-zero quaternion, got '
                             f'{self._palm[3:].tolist()}')
        cmd = Command(self._out.copy(), self._layout, self._e_shape)
        self.last_tips = (state, cmd, None)      # tips(state): the command's row holds them
        if cmd.saturated:
            self.saturated_steps += 1
            self.saturated_counts += cmd.row[self._flags] != 0.0
        return cmd

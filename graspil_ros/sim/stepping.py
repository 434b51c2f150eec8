"""The World's step loop: contacts, torques, integration, state reads, limits, divergence.

:class:`StepLoop` is the part of :class:`~graspil_ros.sim.world.World` that advances one
``dt`` (:meth:`step`: the compiled contact rendering of :mod:`.kernels`, the torques and
the rendered J^T f applied, ``stepSimulation``, the palm followed), reads the joint states
at most once per step, enforces the joint limits and raises
:class:`SimulationDivergedError` when a step blew up.
"""

import math
from operator import itemgetter
from typing import Any, Callable, Sequence

import pybullet as pb

from graspil_ros.hand.chain import fk_tuples, PALM_VEL
from graspil_ros.sim.kernels import (
    ACT_HIT,
    ACT_TORQUE,
    ACT_WAKE,
    FELL_THROUGH,
    kinematics_packed,
    masters_packed,
    prestep_packed,
    TOO_FAST,
)
from graspil_ros.sim.sphere import B_VEL

_POS, _VEL = itemgetter(0), itemgetter(1)
_TORQUE = pb.TORQUE_CONTROL
#: rad: a joint-limit motor holds a joint back at its limit (within this) while the torque
#: still pushes it into the limit
LIMIT_HOLD = 2e-3


class SimulationDivergedError(RuntimeError):
    """The simulation blew up; ``reason`` says how. Reset the world before stepping again."""

    def __init__(self, reason: str, time: float) -> None:
        super().__init__(f'simulation diverged at t = {time:.3f} s: {reason}')
        self.reason = reason
        self.time = time


class StepLoop:
    """Stepping and the per-step reads (a part of :class:`~graspil_ros.sim.world.World`)."""

    def step(self, torques: Sequence[float] | None = None) -> None:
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
        self._tau_arr[:] = tau
        code, limited = prestep_packed(self._F, self._I, steps, self.dt,
                                       self.params.wake_torque)
        if code >= 0:
            proxy = self.proxies[code]
            raise SimulationDivergedError(
                f'{proxy.name} fingertip {proxy.penetration * 1e3:.1f} mm deep in the sphere',
                self.time)
        speed = limited or self._speeding    # a velocity motor to set or release
        calls = self._body_calls
        for bi, flags in enumerate(self._body_act.tolist()):
            if not flags:                    # asleep, and its command has not changed
                continue
            if flags & ACT_WAKE:
                self._wake(bi)
            body, every, links, out_every, out_masters = calls[bi]
            if speed:
                _, _, _, a, b, _, _ = self._torque_plan[bi]
                self._speed_motors(body, links, a, b)
            if flags & ACT_HIT:              # the rendered J^T f plus the motors' torques
                pb.setJointMotorControlArray(body, every, _TORQUE, forces=out_every.tolist(),
                                             physicsClientId=c)
            elif flags & ACT_TORQUE:
                pb.setJointMotorControlArray(body, links, _TORQUE, forces=out_masters.tolist(),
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
            self._palm_read = (steps, pos, porn)     # World.palm_pose in this step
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
        if steps % self.params.check_every == 0 or self._speeding or self._limits_engaged:
            self._read_masters()   # joint limits and runaway speeds, also when nobody reads
        if code == TOO_FAST:
            v = self._ball.state[B_VEL:B_VEL + 3]
            raise SimulationDivergedError(f'sphere speed {math.sqrt(v @ v)} m/s', self.time)
        if code == FELL_THROUGH:
            raise SimulationDivergedError('the sphere fell through the ground', self.time)

    def _speed_motors(self, body, links, a, b):
        """Drive the marked actuators ``a:b`` by velocity motors, release the others'.

        ``body``'s masters ``links`` carry actuators ``a:b``; the marks are those of
        :func:`~.kernels.speed_limited`. A motor drives its joint towards +-``max_speed``
        with at most the commanded torque: exactly the torque while the joint is slower
        than that, never faster (Bullet's velocity motor is a constraint of the step, so
        the limit holds within the step, where one step at full torque adds up to 13 rad/s
        on thumb_rotation); the step's TORQUE_CONTROL leaves these actuators out.
        """
        drive, on, tau = self._drive, self._speed_on, self.torques
        move, targets, forces, release = [], [], [], []
        for k in range(a, b):
            s = int(drive[k])
            if s:
                move.append(links[k - a])
                targets.append(s * self._max_speed_list[k])
                forces.append(abs(float(tau[k])))
                on[k] = 1
            elif on[k]:
                on[k] = 0
                if not self._limit_on[k]:
                    release.append(links[k - a])
        c = self._cid
        if move:
            pb.setJointMotorControlArray(body, move, pb.VELOCITY_CONTROL,
                                         targetVelocities=targets, forces=forces,
                                         physicsClientId=c)
        if release:
            pb.setJointMotorControlArray(body, release, pb.VELOCITY_CONTROL,
                                         forces=[0.0] * len(release), physicsClientId=c)
        self._speeding = bool(on.any())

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
        self._state_at[bi] = self.steps
        fast = self._body_fast[bi]
        if fast is not None:              # one finger, its joints in order: one assignment
            pos, vel, _, _ = zip(*states)
            fast[:] = (pos, vel)
            return
        q = [*map(_POS, states), 0.0]     # index -1 picks a held joint's 0
        qd = [*map(_VEL, states), 0.0]
        for q_row, qd_row, pick in self._body_stores[bi]:
            q_row[:] = pick(q)
            qd_row[:] = pick(qd)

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
        self._kinematics_now(f)
        return fk_tuples(self._fk_rows[f])

    def _kinematics_now(self, f):
        """Bring finger ``f``'s row of ``_fk_rows`` to this step (its joints read first)."""
        if self._fk_at[f] != self.steps:
            self._read_body(self._finger_bi[f])
            kinematics_packed(self._F, self._I, f, self.steps)

    def _read_masters(self):
        """Read the 9 actuated joints, enforce their limits and check for runaway speeds.

        Runs at most once per step: when a reader asks, and every ``check_every`` steps
        otherwise.
        """
        if self._masters_step == self.steps:
            return
        self._masters_step = steps = self.steps
        self._read_awake()
        top, bad, beyond = masters_packed(self._F, self._I, self.params.max_joint_speed)
        if bad:
            raise SimulationDivergedError(
                f'joint speed {top if top > self.params.max_joint_speed else math.nan:.1f} '
                'rad/s', self.time)
        if self._limits_engaged or beyond:
            qa = self._qa_arr.tolist()
            on = self._limit_on
            tau, ext = self.torques, self._ext
            for k, (lo, hi) in enumerate(self._limit_pairs):
                x = qa[k]
                if x > hi:
                    self._set_limit(k, 1, x - hi)
                elif x < lo:
                    self._set_limit(k, -1, x - lo)
                elif on[k]:
                    # back at the limit: the stop holds the joint while the last step's
                    # torque (command plus rendered J^T f) still pushes into it, a stop
                    # never pulls; released, a full-torque command would slam it past the
                    # limit again before the next check
                    s = int(on[k])
                    bi, col = self._master_ext[k]
                    push = (tau[k] + ext[bi, col]) * s
                    if push > 0.0 and (hi - x if s > 0 else x - lo) < LIMIT_HOLD:
                        self._set_limit(k, s, 0.0)
                    else:
                        self._set_limit(k, 0, 0.0)
            self._limits_engaged = bool(on.any())
        if self._sleep_candidates and steps % self.params.check_every == 0:
            self._settle_sleepers()

    def _read_joints(self):
        """Take all 20 joint states (at most once per step) from the per-finger rows."""
        self._read_masters()
        if self._joints_step == self.steps:
            return
        self._joints_step = self.steps
        both = self._QQD.copy()         # Q and QD side by side in the float buffer: JOINTS
        both.flags.writeable = False    # order, one copy; World.joint_states hands them out
        n = both.shape[0] // 2
        self._q_np = (both[:n], both[n:])

    def _set_limit(self, k, state, err):
        """Engage (state +-1, ``err`` past the limit) or release (0) a joint-limit motor."""
        if self._limit_on[k] == state and self._limit_err[k] == err:
            return                  # as it is
        self._limit_err[k] = err
        body, link = self._master_where[k]
        if self._speed_on[k]:       # a limit motor takes the joint's one motor over
            self._speed_on[k] = 0
            self._speeding = bool(self._speed_on.any())
        if state:
            pb.setJointMotorControl2(body, link, pb.VELOCITY_CONTROL,
                                     targetVelocity=-err / (5 * self.dt),
                                     force=self.params.limit_max_torque,
                                     physicsClientId=self._cid)
        else:
            pb.setJointMotorControl2(body, link, pb.VELOCITY_CONTROL, force=0.0,
                                     physicsClientId=self._cid)
        self._limit_on[k] = state

    def run(self, n: int,
            controller: Callable[[Any], Sequence[float] | None] | None = None) -> None:
        """Step ``n`` times; ``controller(world)`` returns each step's 9 torques (or None)."""
        for _ in range(int(n)):
            self.step(controller(self) if controller else None)

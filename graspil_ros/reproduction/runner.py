"""Run one reproduction in an in-process simulator World at 1 kHz (no ROS).

>>> from graspil_ros.sim.world import ObjectParams                      # doctest: +SKIP
>>> result = reproduce(trajectory, ObjectParams(radius=0.04, mass=0.4), mode='tension')
>>> result.metrics.success, result.metrics.max_sigma                    # doctest: +SKIP

Each control period reads the World's state (joint positions and velocities, palm pose,
the contacts of the skill's grasp and their virtual-linkage tensions), asks the
:class:`~.controller.GraspController` for the torques and the palm target, and steps the
World once. The period the controller uses is the one the simulation actually advanced
(``world.time`` difference, 1 ms); the wall time per period is measured too, so the result
tells how fast the run was. The learned trajectory is followed for its duration and then
held for ``hold`` seconds (the hold phase the steady-state metrics look at).

What is logged when (:class:`RunLog`): the tension (the pinch's one float, or one per link),
the contact flags of the grasp's fingers and the saturation count every control period
(so max sigma, the first contacts and Delta T, the contact test of the hold window and
mean sigma are at the full 1 kHz); the sphere and palm positions, the fingertips, the
normal forces, the motor torques with the servo's and the force law's parts before
saturation and the controller's force terms
every ``record_every``-th period and at the last one (200 Hz by default: the sphere's
final height and the "between the fingertips" test of the hold window use these samples,
and so do the figures).
"""

from dataclasses import dataclass, field
import time
from typing import Callable, TYPE_CHECKING

import numpy as np

from graspil_ros.control import kernels
from graspil_ros.hand.layout import FINGERS, GraspType, PINCH
from graspil_ros.reproduction.controller import GraspController, HandState
from graspil_ros.reproduction.metrics import evaluate, MetricParams
from graspil_ros.sim.bounds import ObjectParams
from graspil_ros.sim.grasp_state import contact_forces, grasp_state, thumb_index

if TYPE_CHECKING:     # for the hints only (World loads PyBullet: imported where it runs)
    from graspil_ros.reproduction.controller import ControllerParams
    from graspil_ros.reproduction.skill import SkillTrajectory
    from graspil_ros.sim.world import World


_PINCH = [FINGERS.index(f) for f in PINCH.fingers]     # the pinch's contacts


@dataclass
class RunLog:
    """Time series of a run: see the module docstring for which series are per period.

    ``t``, ``sigma``, ``touching``, ``saturated``: one row per control period. ``ts`` and
    the series after it: one row per recorded period; when ``ts`` is empty they are taken
    to be one row per control period too (aligned with ``t``).
    """

    t: list = field(default_factory=list)
    sigma: list = field(default_factory=list)            # N: float, or (L,) per link
    touching: list = field(default_factory=list)         # (n,) bool
    saturated: list = field(default_factory=list)        # actuators clipped
    ts: list = field(default_factory=list)               # times of the recorded rows
    sigma_desired: list = field(default_factory=list)
    force_actual: list = field(default_factory=list)     # (n,) N, tracked force per finger
    integral_force: list = field(default_factory=list)   # (n,) N, k_i * integral per finger
    object_position: list = field(default_factory=list)
    palm_position: list = field(default_factory=list)
    tips: list = field(default_factory=list)             # (n, 3) the grasp's fingertips
    normal_force: list = field(default_factory=list)     # (n,) N
    u: list = field(default_factory=list)                # (9,) N m, saturated motor torques
    tau_p: list = field(default_factory=list)            # (9,) N m, the servo's (eq. 4, C^T)
    tau_f: list = field(default_factory=list)            # (9,) N m, the force law's (eq. 5)
    object_rest: np.ndarray = None

    def arrays(self) -> dict:
        """Return every series as a numpy array (dict); ``ts`` defaults to ``t``."""
        out = {k: np.asarray(v) for k, v in self.__dict__.items() if isinstance(v, list)}
        if not self.ts:
            out['ts'] = out['t']
        return out


@dataclass
class Reproduction:
    """Result of :func:`reproduce`."""

    mode: str
    obj: ObjectParams
    log: RunLog
    metrics: object
    steps: int
    period: float                # s, the control period actually used (sim time per step)
    wall_time: float             # s
    saturated_counts: list       # per actuator, periods clipped

    @property
    def real_time_factor(self) -> float:
        """Simulated seconds per wall second."""
        return self.steps * self.period / self.wall_time if self.wall_time > 0 else 0.0

    def summary(self) -> dict:
        """JSON-ready summary: metrics plus run facts."""
        d = self.metrics.as_dict()
        d.update(mode=self.mode, radius_m=self.obj.radius, mass_kg=self.obj.mass,
                 steps=self.steps, period_s=self.period, wall_time_s=self.wall_time,
                 saturated_counts=[int(v) for v in self.saturated_counts])
        return d


def hand_state(world: 'World', grasp: GraspType = PINCH) -> HandState:
    """Build the controller's :class:`HandState` of ``grasp``'s contacts from a World.

    The pinch's thumb and index contacts and their linkage are :func:`graspil_ros.sim.
    grasp_state.thumb_index` (what :meth:`World.contacts` reports for them, without building
    all five fingers' records) while both touch; else only which touches and its force
    (``contact_forces``: no fingertip kinematics for a link the controller does not
    use). More contacts: :func:`graspil_ros.sim.grasp_state.
    grasp_state`, the World's analysis of the grasp (E^+ over the touching contacts, every
    link's e12), as hand_sim publishes it.
    """
    palm_p, palm_q = world.palm_pose()
    q, qd = world.joint_states()           # this step's (the controller copies them)
    if grasp != PINCH:
        g = grasp_state(world, grasp)
        return HandState(q=q, qd=qd,
                         palm_position=palm_p, palm_orientation=palm_q, touching=g.touching,
                         contact_forces=np.array(g.forces), internal_forces=g.internal_forces,
                         sigma=g.sigma, e12=g.e12)
    touching, forces = contact_forces(world, _PINCH)
    if not (touching[0] and touching[1]):  # no link: its sigma, e12 and f_int are not used
        return HandState(q=q, qd=qd, palm_position=palm_p, palm_orientation=palm_q,
                         touching=touching, contact_forces=np.array(forces))
    ti = thumb_index(world)
    return HandState(q=q, qd=qd, palm_position=palm_p, palm_orientation=palm_q,
                     touching=ti.touching, contact_forces=np.array(ti.forces),
                     internal_forces=ti.internal_forces, sigma=ti.sigma, e12=np.array(ti.e12))


def reproduce(trajectory: 'SkillTrajectory', obj: ObjectParams, mode: str = 'tension',
              params: 'ControllerParams | None' = None, hold: float = 1.5,
              world: 'World | None' = None, metric_params: MetricParams | None = None,
              record_every: int = 5, progress: Callable[[float], None] | None = None,
              delay: int = 0) -> 'Reproduction':
    """Reproduce ``trajectory`` on sphere ``obj``; return a :class:`Reproduction`.

    ``mode``: ``position`` (force control off), ``tension`` or ``fingertip_forces``.
    ``world``: a World to reuse (its object is replaced by ``obj``); else a new one is
    made and closed. ``record_every``: control periods between two recorded rows of the
    sampled series (see the module docstring; 1 = every period). ``progress(fraction)``
    is called about 10 times. ``delay``: control periods between the state a command is
    computed from and the step it is applied to (0 = none; a distributed controller sees
    1-3).
    """
    from graspil_ros.sim.world import SimulationDivergedError, World

    obj.check()
    if int(record_every) < 1:
        raise ValueError(f'record_every must be >= 1, got {record_every}')
    record_every = int(record_every)
    own = world is None
    if own:
        world = World(obj)
    else:
        world.set_object(obj)
    try:
        ctl = GraspController(trajectory, world.kin, mode, params)
        a0, palm_p, palm_q = ctl.start_posture()
        world.reset(palm_position=tuple(palm_p), palm_orientation=tuple(palm_q), q_act=a0)
        log = RunLog()
        log.object_rest = world.object_pose()[0]
        n = int(round((trajectory.duration + hold) / world.dt))
        diverged = ''
        t_prev = world.time
        pending = []
        every_progress = max(n // 10, 1)
        proxies = world.proxies
        fi = [FINGERS.index(f) for f in ctl.contacts]
        t_log, sigma_log, touch_log, sat_log = log.t, log.sigma, log.touching, log.saturated
        # the pinch's state goes straight into the controller's arrays and its period runs
        # in the same compiled call (World.pair_period: the values of hand_state, without
        # its records); other grasps through hand_state and GraspController.step
        pinch = ctl.grasp == PINCH
        palm_now = ctl.state_arrays[2]
        period, packed, lead = world.pair_period, ctl.packed, ctl.lead
        set_palm, step, tips = world.set_palm_target, world.step, world.fingertip_positions
        u_at, palm_at = kernels.U, kernels.PALM_TARGET     # in the command's row
        head = max(u_at + 9, palm_at + 7)
        start = time.perf_counter()
        k = -1
        for k in range(n):
            t = world.time
            dt = t - t_prev if k else world.dt
            try:
                if pinch:     # the state read and the controller's period: one call
                    code, ta, tb, sigma = period(*_PINCH, t, dt, lead, packed)
                    touching = (ta, tb)
                else:
                    state = hand_state(world, ctl.grasp)
                    sigma, touching = state.sigma, state.touching
            except SimulationDivergedError as error:
                diverged = error.reason
                break
            cmd = ctl.command(code) if pinch else ctl.step(t, dt, state)
            t_prev = t
            t_log.append(t)
            sigma_log.append(sigma)
            touch_log.append(touching)
            sat_log.append(cmd.saturated)
            if k % record_every == 0 or k == n - 1:
                log.ts.append(t)
                log.sigma_desired.append(cmd.force_desired.copy())
                log.force_actual.append(cmd.force_actual)
                log.integral_force.append(cmd.integral_force)
                log.object_position.append(world.object_pose()[0])
                log.palm_position.append(palm_now[:3].copy() if pinch else state.palm_position)
                log.tips.append(tips(fi))    # only the grasp's fingers'
                log.normal_force.append(tuple(proxies[i].normal_force if proxies[i].in_contact
                                              else 0.0 for i in fi))
                log.u.append(cmd.u)
                log.tau_p.append(cmd.tau_p)
                log.tau_f.append(cmd.tau_f)
            if delay:
                pending.append(cmd)
                if len(pending) > delay:
                    cmd = pending.pop(0)
            row = cmd.row[:head].tolist()
            set_palm(row[palm_at:palm_at + 3], row[palm_at + 3:palm_at + 7])
            try:
                step(row[u_at:u_at + 9])
            except SimulationDivergedError as error:
                diverged = error.reason
                break
            if progress and k % every_progress == 0:
                progress(k / n)
        wall = time.perf_counter() - start
        steps = k + 1 if n else 0
        metrics = evaluate(log, obj.radius, metric_params or MetricParams(), diverged,
                           ctl.contacts)
        return Reproduction(mode=mode, obj=obj, log=log, metrics=metrics, steps=steps,
                            period=world.dt, wall_time=wall,
                            saturated_counts=ctl.saturated_counts.tolist())
    finally:
        if own:
            world.close()

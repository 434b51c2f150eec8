"""Run one reproduction in an in-process simulator World at 1 kHz (no ROS).

>>> from graspil_ros.sim.world import ObjectParams                      # doctest: +SKIP
>>> result = reproduce(trajectory, ObjectParams(radius=0.04, mass=0.4), mode='tension')
>>> result.metrics.success, result.metrics.max_sigma                    # doctest: +SKIP

Each control period reads the World's state (joint positions and velocities, palm pose,
contacts, virtual-linkage tension), asks the :class:`~.controller.GraspController` for the
torques and the palm target, and steps the World once. The period the controller uses is
the one the simulation actually advanced (``world.time`` difference, 1 ms); the wall time
per period is measured too, so the result tells how fast the run was. The learned
trajectory is followed for its duration and then held for ``hold`` seconds (the hold
phase the steady-state metrics look at).
"""

from dataclasses import dataclass, field
import time

import numpy as np

from graspil_ros.hand.layout import FINGERS, GRASP_FINGERS
from graspil_ros.reproduction.controller import GraspController, HandState
from graspil_ros.reproduction.metrics import evaluate, MetricParams
from graspil_ros.sim.world import ObjectParams, SimulationDiverged, World

_FI = [FINGERS.index(f) for f in GRASP_FINGERS]


@dataclass
class RunLog:
    """Time series of a run, one row per recorded control period."""

    t: list = field(default_factory=list)
    sigma: list = field(default_factory=list)
    sigma_desired: list = field(default_factory=list)
    force_actual: list = field(default_factory=list)     # (2,) N, tracked force per finger
    integral_force: list = field(default_factory=list)   # (2,) N, k_i * integral per finger
    object_position: list = field(default_factory=list)
    palm_position: list = field(default_factory=list)
    tips: list = field(default_factory=list)             # (2, 3) thumb, index
    touching: list = field(default_factory=list)         # (2,) bool
    normal_force: list = field(default_factory=list)     # (2,) N
    u: list = field(default_factory=list)                # (9,) N m
    saturated: list = field(default_factory=list)        # actuators clipped
    object_rest: np.ndarray = None

    def arrays(self):
        """Return every series as a numpy array (dict)."""
        return {k: np.asarray(v) for k, v in self.__dict__.items() if isinstance(v, list)}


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
    def real_time_factor(self):
        """Simulated seconds per wall second."""
        return self.steps * self.period / self.wall_time if self.wall_time > 0 else 0.0

    def summary(self):
        """JSON-ready summary: metrics plus run facts."""
        d = self.metrics.as_dict()
        d.update(mode=self.mode, radius_m=self.obj.radius, mass_kg=self.obj.mass,
                 steps=self.steps, period_s=self.period, wall_time_s=self.wall_time,
                 saturated_counts=[int(v) for v in self.saturated_counts])
        return d


def hand_state(world, controller=None):
    """Build the controller's :class:`HandState` from a World."""
    palm_p, palm_q = world.palm_pose()
    contacts = world.contacts()
    touching = (contacts[_FI[0]].in_contact, contacts[_FI[1]].in_contact)
    cf = -np.array([contacts[i].force for i in _FI])
    f_int, sigma, e12 = None, 0.0, None
    if touching[0] and touching[1]:
        dec = world.tension()
        f_int, sigma, e12 = dec.internal_forces, float(dec.sigma[0]), dec.e12[0]
    return HandState(q=world.joint_positions(), qd=world.joint_velocities(),
                     palm_position=palm_p, palm_orientation=palm_q, touching=touching,
                     contact_forces=cf, internal_forces=f_int, sigma=sigma, e12=e12)


def reproduce(trajectory, obj, mode='tension', params=None, hold=1.5, world=None,
              metric_params=None, record_every=1, progress=None, delay=0):
    """Reproduce ``trajectory`` on sphere ``obj``; return a :class:`Reproduction`.

    ``mode``: ``position`` (force control off), ``tension`` or ``fingertip_forces``.
    ``world``: a World to reuse (its object is replaced by ``obj``); else a new one is
    made and closed. ``progress(fraction)`` is called about 10 times. ``delay``: control
    periods between the state a command is computed from and the step it is applied to
    (0 = none; a distributed controller sees 1-3).
    """
    err = obj.check()
    if err:
        raise ValueError(err)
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
        start = time.perf_counter()
        k = -1
        for k in range(n):
            try:
                state = hand_state(world)
            except SimulationDiverged as error:
                diverged = error.reason
                break
            t = world.time
            cmd = ctl.step(t, t - t_prev if k else world.dt, state)
            t_prev = t
            if k % record_every == 0:
                log.t.append(t)
                log.sigma.append(state.sigma)
                log.sigma_desired.append(cmd.force_desired.copy())
                log.force_actual.append(cmd.force_actual)
                log.integral_force.append(cmd.integral_force)
                log.object_position.append(world.object_pose()[0])
                log.palm_position.append(state.palm_position)
                log.tips.append(world.fingertip_positions()[_FI])
                log.touching.append(state.touching)
                cs = world.contacts()
                log.normal_force.append((cs[_FI[0]].normal_force, cs[_FI[1]].normal_force))
                log.u.append(cmd.u)
                log.saturated.append(cmd.saturated)
            pending.append(cmd)
            if len(pending) > delay:
                cmd = pending.pop(0)
            world.set_palm_target(tuple(cmd.palm_position), tuple(cmd.palm_orientation))
            try:
                world.step(cmd.u.tolist())
            except SimulationDiverged as error:
                diverged = error.reason
                break
            if progress and k % max(n // 10, 1) == 0:
                progress(k / n)
        wall = time.perf_counter() - start
        steps = k + 1 if n else 0
        metrics = evaluate(log, obj.radius, metric_params or MetricParams(), diverged)
        return Reproduction(mode=mode, obj=obj, log=log, metrics=metrics, steps=steps,
                            period=world.dt, wall_time=wall,
                            saturated_counts=ctl.saturated_counts.tolist())
    finally:
        if own:
            world.close()

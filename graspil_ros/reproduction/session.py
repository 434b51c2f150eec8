"""One reproduction driven tick by tick from outside (the controller node), no ROS in here.

:class:`ReproductionSession` holds what a reproduction over DDS needs between timer ticks:
the :class:`~.controller.GraspController` of the learned skill, an *approach* phase (PD
only) that moves the hand from the simulator's reset posture to the skill's start posture
in ``approach_time``, the trajectory clock (advanced by the measured simulation time
between ticks), the time series the metrics are computed from, the bag being written and
the final result. :func:`resolve_model` finds and loads a model by name or path,
:func:`check_request` (the :data:`REPRODUCE` table) and :func:`control_mode` say what is
wrong with a request,
:class:`Watchdog` decides what a period does when the state is stale, and :class:`Pacer`
decides when the lock-step controller answers (one command per new simulator state).
"""

from datetime import datetime, timezone
import math
from pathlib import Path
import re
import threading
import time
from types import SimpleNamespace
from typing import Any, Callable, Sequence, TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from graspil_ros.demos.vector import dimensions, layout_of, tension_links
from graspil_ros.hand.layout import ACTUATORS
from graspil_ros.learning.gmr import SMOOTHING_RANGE
from graspil_ros.learning.model import ModelFormatError, SkillModel
from graspil_ros.ranges import check_request as check_fields
from graspil_ros.ranges import Field
from graspil_ros.reproduction.messages import nanoseconds
from graspil_ros.reproduction.metrics import evaluate
from graspil_ros.reproduction.runner import RunLog
from graspil_ros.reproduction.skill import SkillTrajectory
from graspil_ros.sim.bounds import OBJECT_RANGES

if TYPE_CHECKING:     # for the hints only
    from graspil_ros.hand.kinematics import HandKinematics
    from graspil_ros.reproduction.controller import Command, ControllerParams, HandState
    from graspil_ros.reproduction.metrics import MetricParams


def resolve_model(name: str, directory: Path | str) -> tuple:
    """Load the model ``name`` (a path, or ``<directory>/<name>[.npz]``); return (model, path).

    Raises FileNotFoundError / ValueError with a message saying what to change.
    """
    if not name or not str(name).strip():
        raise ValueError('no model given; pass a model name from the learner or a .npz path')
    name = str(name).strip()
    candidates = [Path(name), Path(directory) / name, Path(directory) / f'{name}.npz']
    for path in candidates:
        if path.is_file():
            try:
                return SkillModel.load(path), path
            except ModelFormatError as error:
                raise ValueError(f'model {name!r} cannot be used: {error}') from None
    known = sorted(p.stem for p in Path(directory).glob('*.npz') if p.is_file()) \
        if Path(directory).is_dir() \
        else []
    hint = f'known models in {directory}: {", ".join(known)}' if known else \
        f"no models in {directory}; call the learner's ~/learn first"
    raise FileNotFoundError(f'unknown model {name!r}; {hint}')


def _object_field(name, key):
    low, high, unit, text = OBJECT_RANGES[key]
    return Field(name, 0.0, unit=unit, text=f'{text}, set in the simulator before the run',
                 low=low, high=high)


#: ``~/reproduce`` (graspil_interfaces/Reproduce): the controller's service fields. The
#: sphere's fields take the simulator's ranges (``sim/bounds.OBJECT_RANGES``).
REPRODUCE = [
    Field('model', '', text='a model name of the model directory or a .npz path',
          pattern=(r'\s*[^\s\x00][^\x00\n\r]{0,4095}', 'a model name or path, not empty')),
    _object_field('object_radius', 'radius'),
    _object_field('object_mass', 'mass'),
    Field('force_control', False, text='true: PD position + PI tension; false: PD only'),
    Field('smoothing', 0.0, text="GMR smoothing factor epsilon; 0 = the model's",
          low=SMOOTHING_RANGE[0], high=SMOOTHING_RANGE[1], special=(0.0,)),
]


def check_request(radius: float, mass: float, smoothing: float | None,
                  model: str = 'model') -> None:
    """Raise ValueError saying what to change in a bad reproduction request (:data:`REPRODUCE`)."""
    error = check_fields(REPRODUCE, SimpleNamespace(
        model=model, object_radius=radius, object_mass=mass, force_control=False,
        smoothing=smoothing))
    if error:
        raise ValueError(error)


def control_mode(model: SkillModel, force_control: bool,
                 model_name: str = '') -> str:
    """Return the control mode a model allows; raise ValueError when it allows none.

    Force control uses the learned tensions (``sigma`` of the pinch, ``sigma_<link>`` of
    another grasp) or, for a per-finger model, the learned fingertip forces; a motion-only
    model takes position control only. A model whose dimensions are no grasp's learned
    vector raises ValueError.
    """
    try:
        mode, _ = layout_of(list(model.dimension_names_))
    except ValueError as error:
        raise ValueError(f'model {model_name!r} cannot be reproduced: {error}') from None
    if not force_control:
        return 'position'
    if mode == 'kinematic':
        raise ValueError(f'model {model_name!r} learned motion only (kinematic); call with '
                         'force_control=false')
    return mode


def plan(request: Any, directory: Path | str) -> tuple:
    """Check a Reproduce request and load its model: return ``(model, path, mode, grasp)``.

    ``grasp``: the :class:`~graspil_ros.hand.layout.GraspType` the model learned (its
    dimension names). Raises ValueError / FileNotFoundError with a message saying what to
    change.
    """
    check_request(request.object_radius, request.object_mass, request.smoothing,
                  request.model)
    model, path = resolve_model(request.model, directory)
    mode = control_mode(model, request.force_control, request.model)
    return model, path, mode, layout_of(list(model.dimension_names_))[1]


class Watchdog:
    """What one control period does, given the age of the newest joint state.

    ``timeout`` (s): an older state trips the watchdog; ``action``: ``hold`` (repeat the
    last command) or ``zero`` (command 0 N m); ``abort_after`` (s of stale state): the
    reproduction fails (each period counts at most ``timeout`` towards it). In lock-step
    nothing is sent while stale (a command would make a
    physics step; the simulator holds by itself).
    """

    ACTIONS = ('hold', 'zero')

    def __init__(self, timeout: float, action: str, abort_after: float,
                 lockstep: bool = False) -> None:
        if action not in self.ACTIONS:
            raise ValueError(f'watchdog_action is {action!r}; use one of {list(self.ACTIONS)}')
        self.timeout, self.action, self.abort_after = timeout, action, abort_after
        self.lockstep = lockstep
        self.trips = 0

    def decide(self, session: 'ReproductionSession', age: float, period: float) -> tuple[str, str]:
        """Return ``(what, message)`` for this period and update ``session``'s stale time.

        ``what``: ``'control'`` (state fresh), ``'hold'`` / ``'zero'`` (publish the last
        command / zeros), ``'wait'`` (stale in lock-step: send nothing) or ``'abort'``
        (the session is aborted with ``message``). ``message`` is non-empty when the
        watchdog trips (log it).
        """
        if age <= self.timeout:
            session.watchdog = False
            session.stale_time = 0.0
            return 'control', ''
        message = ''
        if not session.watchdog:
            self.trips += 1
            message = f'watchdog: joint state {age * 1e3:.0f} ms old; {self.action} the hand'
        session.watchdog = True
        # a period counts at most ``timeout``: after this process itself was starved (a
        # loaded machine), the timer runs before the states waiting in its queue
        session.stale_time += min(period or 0.0, self.timeout)
        if session.stale_time > self.abort_after:
            session.abort(f'the simulator state was older than {self.timeout * 1e3:.0f} ms '
                          f'for {session.stale_time:.2f} s (is hand_sim running?)')
            return 'abort', message
        return ('wait' if self.lockstep else self.action), message


class Pacer:
    """Lock-step: answer each new simulator state once; resend a command that got lost.

    A state is complete when the joint state and the tension of the same step (equal
    stamps) have come and, with ``full_every`` set (ns: the simulator's full state, its
    poses and contacts, every that many ns of its clock), the state holds the full state of
    the newest step before it: the stamp all the full-state topics have reached is at most
    ``full_every`` behind the joints'. A full-state message of a step not yet answered is
    for the periods after it (:meth:`usable`: the node holds it until then), so a period's
    poses and contacts are 1 to ``full_every`` old whatever order the messages came in (DDS
    keeps no order across topics: a step's poses and contacts may come after the next
    step's joints and tension, or before their own step's answer; until Dec 24 a period
    took them as they came, and reproductions of the same skill differed). A state still
    incomplete after ``tension_wait`` s is taken as it is (counted in ``incomplete``). A
    command the simulator did not answer within ``resend_after`` s is sent again (a late
    answer would make a second step, so not sooner).
    """

    #: s between the lock-step controller's timer checks (watchdog, resend, a tension that
    #: did not come); each state is answered in its own callback, not by the timer, so a
    #: 1 kHz timer would only take CPU from the loop (``tension_wait`` and the watchdog's
    #: timeout are 10x longer)
    TICK = 0.005

    def __init__(self, resend_after: float, tension_wait: float = 0.05) -> None:
        self.resend_after = resend_after
        self.tension_wait = tension_wait
        self.full_every = 0
        self.answered = None
        self.sent_at = None
        self.periods = []
        self.incomplete = 0

    def reset(self, full_every: int = 0) -> None:
        """Start a reproduction.

        ``full_every``: ns between the simulator's full states (0: do not wait for them).
        """
        self.full_every = int(full_every)
        self.answered = None
        self.sent_at = None
        self.periods = []
        self.incomplete = 0

    def due(self, joint_stamp: tuple[int, int], tension_stamp: tuple[int, int] | None,
            joint_age: float, full_stamp: tuple[int, int] | None = None) -> bool:
        """Return True if the state of ``joint_stamp`` is complete and not yet answered.

        ``full_stamp``: the newest stamp every full-state topic has reached (None: not one
        yet); ``joint_age``: s since the joint state came.
        """
        if joint_stamp is None or joint_stamp == self.answered:
            return False
        complete = tension_stamp == joint_stamp and (
            not self.full_every or (full_stamp is not None and (
                self.answered is None
                or nanoseconds(joint_stamp) - nanoseconds(full_stamp) <= self.full_every)))
        if complete:
            return True
        if joint_age > self.tension_wait:
            self.incomplete += 1
            return True
        return False

    def usable(self, stamp: tuple[int, int]) -> bool:
        """Return True if a full-state message of ``stamp`` may enter the state now.

        It may once its step is answered (or before the first answer: the state a
        reproduction starts from); before, it is for the periods after that answer.
        """
        return self.answered is None or nanoseconds(stamp) <= nanoseconds(self.answered)

    def answer(self, joint_stamp: tuple[int, int], now: float) -> None:
        """Note that the state of ``joint_stamp`` is answered at ``now`` (monotonic s)."""
        if self.answered is not None and self.sent_at is not None:
            self.periods.append(now - self.sent_at)
        self.answered = joint_stamp
        self.sent_at = now

    def resend_due(self, now: float) -> bool:
        """Return True if the last command is ``resend_after`` unanswered (then: sent)."""
        if self.sent_at is None or now - self.sent_at <= self.resend_after:
            return False
        self.sent_at = now
        return True


def controller_status(session: 'ReproductionSession | None', watchdog: 'Watchdog', state: Any,
                      ticks: int, cycles: int) -> tuple:
    """Return ``(warn, message, values)`` of the controller's diagnostics status.

    ``session``: the running :class:`ReproductionSession` or None; ``state``: the
    :class:`~.messages.StateFromMessages` (its rejection counts); ``ticks``, ``cycles``:
    the node's timer ticks and control periods so far.
    """
    stale = session is not None and session.watchdog
    values = {'ticks': ticks, 'cycles': cycles, 'watchdog_trips': watchdog.trips,
              'rejected_states': state.rejected, 'last_rejection': state.rejected_reason}
    if session is not None:
        values.update(t=f'{session.t:.3f}', end=f'{session.end_time:.3f}',
                      phase=session.phase, saturated_periods=session.saturated_periods)
    message = ('watchdog: state stale' if stale else
               'reproducing' if session is not None else 'idle')
    return stale, message, values


def approach_trajectory(a_from: ArrayLike, palm_from: tuple, trajectory: SkillTrajectory,
                        duration: float, rate: float = 100.0) -> SkillTrajectory:
    """Kinematic-mode trajectory (of ``trajectory``'s grasp) from a measured posture to its start.

    ``a_from``: the grasp's actuator angles now (rad); ``palm_from``: (position, quaternion).
    """
    a5, p_to, q_to = trajectory.start()
    p_from, q_from = palm_from
    q_from = np.asarray(q_from, float)
    if float(np.dot(q_from, q_to)) < 0:
        q_from = -q_from
    n = max(int(duration * rate), 1) + 1
    t = np.linspace(0.0, max(duration, 1e-3), n)
    s = np.clip(t / max(duration, 1e-3), 0.0, 1.0)
    s = s ** 3 * (10 - 15 * s + 6 * s * s)
    a = a_from[None, :] + s[:, None] * (a5 - a_from)[None, :]
    pos = np.asarray(p_from)[None, :] + s[:, None] * (p_to - np.asarray(p_from))[None, :]
    quat = q_from[None, :] + s[:, None] * (q_to - q_from)[None, :]
    quat /= np.linalg.norm(quat, axis=1, keepdims=True)
    return SkillTrajectory(t, np.column_stack([a, pos, quat]),
                           dimensions('kinematic', trajectory.grasp)[0])


class ReproductionSession:
    """State of one reproduction between ticks; see the module docstring."""

    def __init__(self, model: SkillModel, model_path: Path | str, request: Any, mode: str,
                 controller_cls: type, kin: 'HandKinematics', gains: 'ControllerParams',
                 metric_params: 'MetricParams', approach_time: float, hold_time: float,
                 start_state: 'HandState', object_friction: float = -1.0,
                 sphere: dict | None = None) -> None:
        smoothing = request.smoothing if request.smoothing > 0 else None
        self.model_path = Path(model_path)
        self.trajectory = SkillTrajectory.from_model(model, smoothing=smoothing,
                                                     model_id=self.model_path.stem)
        self.mode = mode
        self.grasp = self.trajectory.grasp
        self.radius = float(request.object_radius)
        self.mass = float(request.object_mass)
        self.object_friction = object_friction
        self.sphere = dict(sphere or {})       # the simulator's account of its sphere
        self.ctl = controller_cls(self.trajectory, kin, mode, gains)
        self.metric_params = metric_params
        self.grasp_idx = self.ctl.grasp_idx
        a_now = np.zeros(len(ACTUATORS))
        if start_state is not None:
            a_now = _actuators(kin, start_state.q)
            palm = (start_state.palm_position, start_state.palm_orientation)
        else:
            _, p0, q0 = self.trajectory.start()
            palm = (p0, q0)
        self.approach_time = float(approach_time)
        self.approach = None
        if self.approach_time > 0:
            traj = approach_trajectory(a_now[self.grasp_idx], palm, self.trajectory,
                                       self.approach_time)
            self.approach = controller_cls(traj, kin, 'position', gains)
        self.hold_time = float(hold_time)
        self.end_time = self.trajectory.duration + self.hold_time
        # The session's time starts at the first state it controls (the stamp, s, of the
        # first tick), not at start_state's: a free-running simulator steps on
        # while the session is built (the first reproduction of a fresh controller started
        # 1.0 s after the reset, by hand_sim's and the controller's logs), and counting
        # that time skipped as much of the approach (0.5 s: all of it), sending the hand
        # from its start posture straight to the trajectory's present (saturated torques, a
        # divergence within milliseconds). Lock-step: the same stamp.
        self.start_stamp = None
        self.prev_t = 0.0
        self.t = -self.approach_time
        self.phase = 'approach' if self.approach else 'skill'
        self.log = RunLog()
        self.object_rest = None
        self.last_u = np.zeros(len(ACTUATORS))
        self.saturated_periods = 0
        self.watchdog = False
        self.stale_time = 0.0
        self.done = False
        self.aborted = ''
        self.bag = None
        self.bag_error = ''
        self.event = None
        self.result = None
        self._last_logged = None
        self._pending = None
        self._object = None
        self._no_forces = (0.0,) * len(self.grasp.fingers)
        self._closing = threading.Lock()     # close() against the loop's writes
        self.closed = False
        self.started_wall = time.monotonic()
        self._target = None                  # (bag topic, encode) of the learned tension
        self._target_next = 0.0              # skill time (s) of the next target sample
        self.links = learned_links(self.trajectory.names)
        times = self.trajectory.times              # the target is written at their rate
        self._target_period = float(np.median(np.diff(times))) if len(times) > 1 else 0.01

    # -- bag ----------------------------------------------------------------------------
    def open_bag(self, directory: Path | str, namespace: str, topics: dict,
                 target: tuple | None = None) -> None:
        """Open the bag of this reproduction; raise BagError saying why it cannot be.

        ``target``: ``(topic, msgtype, encode)`` of the learned tension the bag records
        beside the measured one, at the trajectory's sample rate from the skill's start:
        ``encode(stamp s, [(finger a, finger b)], [sigma N])`` returns the serialized
        message (the node's; no ROS here). Its phases (approach, skill, hold: simulated
        times, the clock of the messages' stamps) go into the metadata at the end.
        """
        from graspil_ros.bags.writer import BagError, BagWriter, REPRODUCTION

        stamp = datetime.now(timezone.utc).strftime('%Y%m%dT%H%M%S_%f')
        model = re.sub(r'[^A-Za-z0-9_.-]', '_', self.model_path.stem) or 'model'
        path = Path(directory) / f'reproduction_{model}_{stamp}'
        meta = {'kind': 'reproduction', 'role': REPRODUCTION,
                'model': str(self.model_path.absolute()),
                'mode': self.mode, 'grasp': self.grasp.name}
        if self.sphere:     # the simulator's own account of the sphere that ran
            meta.update({f'object_{k}': v for k, v in self.sphere.items()},
                        object_source='simulator')
        else:               # it did not tell: what was asked, the friction unknown if kept
            meta.update(object_radius=self.radius, object_mass=self.mass,
                        object_source='request')
            if self.object_friction >= 0:
                meta['object_friction'] = self.object_friction
        try:
            bag = BagWriter(path, metadata=meta).open()
            self._topics = {}
            for key, msgtype in topics.items():
                topic = f'{namespace}/{key}'
                bag.add_topic(topic, msgtype)
                self._topics[key] = topic
            if target is not None and self.links:
                bag.add_topic(target[0], target[1])
                self._target = (target[0], target[2])
        except BagError as error:
            self.bag_error = str(error)
            raise
        self.bag = bag

    def write_bag(self, key: str, data: bytes, stamp: int | None = None) -> None:
        """Append one serialized message of topic ``key`` (received now).

        Nothing once :meth:`close` began (it may run in another thread than the loop).
        """
        with self._closing:
            if self.bag is None or self.closed:
                return
            try:
                self.bag.write(self._topics[key], time.time_ns(), data)
            except Exception as error:  # noqa: BLE001 - keep controlling, report at the end
                self.bag_error = str(error)
                self.bag = None

    # -- control --------------------------------------------------------------------------
    def set_gains(self, gains: 'ControllerParams') -> None:
        """Take new :class:`~.controller.ControllerParams` while running (live parameters).

        Raises ValueError and changes nothing when they are bad.
        """
        gains.check()
        for ctl in (self.ctl, self.approach):
            if ctl is not None:
                ctl.set_params(gains)

    def _sim_time(self, stamp):
        """Seconds of simulation since the session's first state (the first stamp seen).

        Rounded to the nanosecond, the stamps' resolution: the difference of two stamps in
        float seconds is not exact (8.937 - 8.936 is 0.0009999999999994 s), and unrounded
        the periods, and so every command, depended on where the simulator's clock stood
        when the session began (its clock runs on across resets).
        """
        if self.start_stamp is None:
            self.start_stamp = stamp
        return round(float(stamp - self.start_stamp) * 1e9) / 1e9

    def _phase_controller(self, t_sim):
        """Return (controller, its time) of the period at simulation time ``t_sim`` (s)."""
        if t_sim - self.approach_time < 0 and self.approach is not None:
            return self.approach, t_sim
        return self.ctl, t_sim - self.approach_time

    def tick(self, state: 'HandState', stamp: float | None,
             object_position: ArrayLike | None = None,
             defer_log: bool = False) -> 'Command | None':
        """One control period: return the Command to publish (or None).

        ``stamp``: the state's simulation time, s; the first stamp the session sees is its
        time origin, the start of the approach.

        ``defer_log``: keep this period's log row for :meth:`flush_log` (the node publishes
        the command first: the row is not on the loop's critical path).
        """
        if object_position is not None:
            self._object = np.asarray(object_position, float)
        t_sim = self._sim_time(stamp) if stamp is not None else self.prev_t
        dt = max(t_sim - self.prev_t, 0.0)
        self.prev_t = t_sim
        self.t = t_sim - self.approach_time
        ctl, t = self._phase_controller(t_sim)
        cmd = ctl.step(t, dt, state)
        if ctl is not self.ctl:
            self.phase = 'approach'
        else:
            self.phase = 'skill'
            if cmd.saturated:
                self.saturated_periods += 1
            if stamp != self._last_logged:
                self._last_logged = stamp
                if defer_log:
                    self._pending = (state, cmd)
                else:
                    self._log(state, cmd)
            if self.t >= self.end_time:
                self.done = True
        self.last_u = cmd.u
        return cmd

    def flush_log(self) -> None:
        """Log the period :meth:`tick` deferred (if any)."""
        pending, self._pending = self._pending, None
        if pending is not None:
            self._log(*pending)

    def _log(self, state, cmd):
        with self._closing:
            if not self.closed:          # close() evaluates the log: never half a row
                self._log_row(state, cmd)

    def _log_row(self, state, cmd):
        log = self.log
        obj = self._object if self._object is not None else np.full(3, np.nan)
        if self.object_rest is None:
            self.object_rest = obj.copy()
            log.object_rest = self.object_rest
        elif log.object_position and np.all(np.isfinite(obj)) and (
                np.linalg.norm(obj - log.object_position[-1]) > 0.02):
            self.abort('the sphere jumped by more than 2 cm between two states: flung out of '
                       'the grasp, or the simulator was reset')
        tips = self.ctl.tips(state)
        log.t.append(self.t)
        log.sigma.append(state.sigma)
        log.sigma_desired.append(cmd.force_desired.copy())
        log.object_position.append(obj.copy())
        log.palm_position.append(np.asarray(state.palm_position, float))
        log.tips.append(tips)
        log.touching.append(tuple(state.touching))
        log.normal_force.append(self._no_forces)
        log.u.append(cmd.u)
        log.saturated.append(cmd.saturated)
        if self._target is not None and self.bag is not None and self.t >= self._target_next:
            self._write_target()

    def _write_target(self):
        """Write the learned tension of every link at the skill's present (under _closing)."""
        self._target_next = self.t + self._target_period
        row, _ = self.trajectory.sampler.sample(max(self.t, 0.0))
        stamp = self.start_stamp + self.prev_t
        topic, encode = self._target
        try:
            self.bag.write(topic, time.time_ns(), encode(
                stamp, [(a, b) for a, b, _ in self.links], [float(row[c])
                                                            for _, _, c in self.links]))
        except Exception as error:  # noqa: BLE001 - keep controlling, report at the end
            self.bag_error = str(error)
            self.bag = None

    def wait(self, progress: Callable[[], Any], finish: Callable[[], None], stall: float = 10.0,
             poll: float = 0.5, diverged: Callable[[], bool] | None = None) -> dict:
        """Block until the reproduction is done (``self.event``); return ``self.result``.

        The simulator may run slower than the wall clock (lock-step, a loaded machine): the
        reproduction is given up (aborted, then ``finish()``) only when ``progress()`` (the
        newest simulator stamp) has not changed for ``stall`` s, never after a fixed time.
        It is stopped as soon as ``diverged()`` says the simulator diverged since the start:
        the simulator reset itself, so what follows is not this reproduction (the hand,
        back at the start posture, driven towards the trajectory's present, diverges again
        within milliseconds, hundreds of times over the rest of the run).
        """
        last, changed = None, time.monotonic()
        while not self.event.wait(poll):
            now = progress()
            if diverged is not None and diverged():
                self.abort('stopped when the simulator reported a divergence (it was reset: '
                           'what would follow is not this reproduction)')
                finish()
            elif now != last:
                last, changed = now, time.monotonic()
            elif time.monotonic() - changed > stall:
                self.abort(f'the simulator time stopped for {stall:.0f} s')
                finish()
        return self.result

    def abort(self, reason: str) -> None:
        """End the reproduction as failed with ``reason``."""
        self.aborted = reason
        self.done = True

    def close(self, periods: Sequence[float] = ()) -> dict:
        """Close the bag and compute the result dict (``self.result``).

        Safe from another thread than the loop's (a stall or a divergence found by the
        service thread): from here on the loop's bag writes and log rows are dropped.
        """
        with self._closing:
            self.closed = True
            return self._close(periods)

    def phases(self) -> dict:
        """Return ``{phase: [start, end]}`` in simulated time (the stamps' clock), s."""
        if self.start_stamp is None:
            return {}
        t0 = float(self.start_stamp)
        skill = t0 + self.approach_time
        hold = skill + self.trajectory.duration
        end = t0 + max(self.prev_t, 0.0)
        return {name: [round(a, 6), round(min(b, end), 6)] for name, a, b in (
            ('approach', t0, skill), ('skill', skill, hold),
            ('hold', hold, hold + self.hold_time)) if a < end}

    def _close(self, periods):
        bag_path = ''
        if self.bag is not None:
            try:
                self.bag.metadata['phases'] = self.phases()
                self.bag.close()
                bag_path = str(self.bag.path.resolve())
            except Exception as error:  # noqa: BLE001
                self.bag_error = str(error)
        periods = np.asarray(list(periods), float)
        timing = ''
        if periods.size > 10:
            timing = (f'; control rate {1.0 / periods.mean():.0f} Hz, period p50 '
                      f'{np.percentile(periods, 50) * 1e3:.2f} ms, p99 '
                      f'{np.percentile(periods, 99) * 1e3:.2f} ms')
        m = (evaluate(self.log, self.radius, self.metric_params, fingers=self.grasp.fingers)
             if self.log.t else None)
        names = list(self.grasp.link_names)
        if m is None or self.aborted:
            text = self.aborted or 'no state was received during the reproduction'
            self.result = {'success': False, 'message': f'failed: {text}{timing}',
                           'max_sigma': math.nan, 'mean_sigma': math.nan,
                           'contact_dt': math.nan, 'bag_path': bag_path, 'metrics': m,
                           'grasp': self.grasp.name, 'links': names,
                           'max_sigma_links': [math.nan] * len(names),
                           'mean_sigma_links': [math.nan] * len(names)}
            return self.result
        sat = ''
        if self.saturated_periods:
            counts = self.ctl.saturated_counts
            which = ', '.join(f'{a} {c}' for a, c in zip(ACTUATORS, counts) if c)
            sat = (f'; torque limits: {self.saturated_periods} control periods saturated '
                   f'({which})')
        head = 'success: the sphere was lifted and held' if m.success else f'failed: {m.reason}'
        max_links = list(m.max_sigma_links) if m.max_sigma_links is not None else [m.max_sigma]
        mean_links = (list(m.mean_sigma_links) if m.mean_sigma_links is not None
                      else [m.mean_sigma])
        per_link = ''
        if len(names) > 1:
            per_link = ' (per link: ' + ', '.join(
                f'{n} {a:.2f} / {b:.2f} N' for n, a, b in zip(names, max_links, mean_links)
            ) + ', max / mean)'
        grasp = '' if self.grasp.name == 'pinch' else f'grasp {self.grasp.name}, '
        text = (f'{head}; {grasp}mode {self.mode}, lifted {m.lifted * 100:.1f} cm, max sigma '
                f'{m.max_sigma:.2f} N, mean sigma {m.mean_sigma:.2f} N{per_link}, Delta T '
                f'{m.contact_dt * 1e3:.0f} ms{sat}{timing}')
        if self.bag_error:
            text += f'; bag: {self.bag_error}'
        self.result = {'success': bool(m.success), 'message': text,
                       'max_sigma': m.max_sigma, 'mean_sigma': m.mean_sigma,
                       'contact_dt': m.contact_dt, 'bag_path': bag_path, 'metrics': m,
                       'grasp': self.grasp.name, 'links': names,
                       'max_sigma_links': max_links, 'mean_sigma_links': mean_links}
        return self.result


    def report_divergences(self, count: int, last: str = '') -> dict:
        """Fail ``self.result`` if the simulator diverged ``count`` times during the run.

        Each divergence reset the simulator, so what followed was not this reproduction;
        the answer says how many there were and the last one's reason. Return the result.
        """
        if count > 0 and self.result is not None:
            what = f'; last: {last}' if last else ''
            self.result['success'] = False
            self.result['message'] = (
                f'failed: the simulator diverged {count} time(s) during the reproduction '
                f'and was reset each time{what}; {self.result["message"]}')
        return self.result


def learned_links(names: Sequence[str]) -> list:
    """Return ``[(finger a, finger b, column)]`` of the tension dimensions in ``names``.

    ``sigma`` is the pinch's one link, thumb-index (the paper's); ``sigma_<a>-<b>`` the
    link between fingers a and b of a grasp of more contacts
    (:func:`graspil_ros.demos.vector.tension_links`). A model without tension (kinematic,
    per-finger forces) has none.
    """
    return tension_links(list(names))


def _actuators(kin, q):
    """Actuator positions (9,) from 20 joint positions: the master joints."""
    from graspil_ros.hand.layout import JOINTS, MASTER_JOINT
    return np.array([q[JOINTS.index(MASTER_JOINT[a])] for a in ACTUATORS])

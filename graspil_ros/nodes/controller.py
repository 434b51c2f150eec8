"""``controller``: reproduce a learned grasping skill on the simulator, over DDS.

The control law is :class:`graspil_ros.reproduction.controller.GraspController` (PD of
equation (4) + PI internal tension of equation (5), summed into the 9 motor torques,
equation (6)); this file wires it to topics, services and a 1 kHz timer.

Subscribes: ``/hand_sim/joint_states`` (JointState, 20 JOINTS), ``/hand_sim/palm_pose``,
``/hand_sim/object_pose`` (PoseStamped), ``/hand_sim/contacts`` (ContactState),
``/hand_sim/tension`` (GraspTension). Publishes: ``/hand_sim/commands`` (Float64MultiArray,
9 efforts in ACTUATORS order, COMMANDS QoS) at ``rate``, ``/hand_sim/palm_target``
(PoseStamped), ``/diagnostics``.
Service ``~/reproduce`` (graspil_interfaces/Reproduce): load the model, set the sphere and
reset the simulator through its services, approach the skill's start posture, follow the
generalised trajectory and hold, then return success, max sigma, steady-state mean sigma,
Delta T and the path of a bag of the reproduction.

Timing: rcl timers skip missed periods instead of catching up, so every tick measures its
period. The trajectory clock and the integral of equation (5) advance by the simulation
time that passed between ticks (the joint_states stamps; with a wall-locked simulator this
equals the measured wall period), never by the nominal 1 ms. Watchdog: when the newest
joint state is older than ``watchdog_timeout`` (50 ms) the trajectory clock stops and the
hand is held (the last command is repeated) or zeroed (``watchdog_action``); after
``abort_after`` the reproduction fails with a message.

Lock-step (``lockstep: true``, with hand_sim's ``lockstep``): the simulator makes one
physics step per command, so the controller answers every new simulator state (a new
joint_states stamp, with the tension of the same step) with exactly one command, at once:
the 1 kHz tick runs a control slice that waits on the state subscriptions (an rcl wait set,
no executor round per state) and handles state after state for up to ``slice_time``
before it returns to the executor (services, diagnostics). The loop delay is then exactly
one period, and the wall-clock rate is what the round trip allows (it can be above
1 kHz: simulated time runs faster than the wall clock then). A command the simulator
did not answer within ``resend_after`` is sent again.
"""

import math
from pathlib import Path
import struct
import threading
import time

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import PoseStamped
import numpy as np
import rclpy
from rclpy.callback_groups import ReentrantCallbackGroup
from rclpy.executors import MultiThreadedExecutor
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.node import Node
from rclpy.serialization import deserialize_message, serialize_message
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray
from std_srvs.srv import Trigger

from graspil_interfaces.msg import ContactState, GraspTension
from graspil_interfaces.srv import Reproduce, SetObject
from graspil_ros.control.servo import SERVO_GAINS
from graspil_ros.hand import kinematics
from graspil_ros.hand.layout import ACTUATORS, JOINTS
from graspil_ros.reproduction.controller import ControllerParams, GraspController, HandState
from graspil_ros.reproduction.metrics import MetricParams
from graspil_ros.reproduction.session import ReproductionSession, resolve_model
from graspil_ros.ros import cdr, qos
from graspil_ros.ros.params import declare, Param
from graspil_ros.ros.run import run_node

_G = SERVO_GAINS
_C = ControllerParams()

PARAMS = [
    Param('rate', 1000.0, 'control rate, Hz (effort commands on /hand_sim/commands)',
          low=10.0, high=5000.0, read_only=True),
    Param('sim_namespace', '/hand_sim', 'prefix of the simulator topics and services'),
    Param('model_directory', 'models', 'where model names are looked up (<dir>/<name>.npz)'),
    Param('bag_directory', 'reproductions', 'where the bag of every reproduction is written'),
    Param('record', True, 'write a bag of every reproduction'),
    Param('kp', _G.kp, 'servo K_p of the thumb and index joints (equation (4)), N m/rad',
          low=0.0, high=100.0),
    Param('kd', _G.kd, 'servo K_d of the thumb and index joints, N m s/rad', low=0.0,
          high=10.0),
    Param('kp_rest', _G.kp_rest, 'servo K_p of the other fingers (rest posture), N m/rad',
          low=0.0, high=100.0),
    Param('kd_rest', _G.kd_rest, 'servo K_d of the other fingers, N m s/rad', low=0.0,
          high=10.0),
    Param('force_gain', _C.force_gain, 'proportional gain on the internal-force error '
          '(equation (5): 1)', low=0.0, high=100.0),
    Param('ki', _C.ki, 'integral gain of equation (5), 1/s', low=0.0, high=10000.0),
    Param('integral_limit', 0.0, 'optional anti-windup clamp of the force integral, N s; '
          '0 = none, as equation (5)', low=0.0, high=100.0),
    Param('torque_limits', [0.0], 'motor torque limits (9, ACTUATORS order), N m; [0.0] = '
          "the hand model's limits"),
    Param('watchdog_timeout', 0.05, 'a joint state older than this (s) trips the watchdog',
          low=0.001, high=10.0),
    Param('watchdog_action', 'hold', 'hold: repeat the last command; zero: command 0 N m',
          choices=('hold', 'zero')),
    Param('abort_after', 1.0, 's of stale state after which the reproduction fails',
          low=0.01, high=60.0),
    Param('approach_time', 0.5, 's to move from the reset posture to the skill start',
          low=0.0, high=10.0),
    Param('hold_time', 1.5, 's of hold after the learned trajectory ended', low=0.0,
          high=60.0),
    Param('object_friction', 1.5, 'fingertip-sphere friction set with the object (< 0 = '
          "keep the simulator's)", low=-1.0, high=10.0),
    Param('lift_height', 0.02, 'success: the sphere ends at least this high above its rest, m',
          low=0.0, high=1.0),
    Param('hold_window', 0.5, 'success: s at the end in which both fingers must hold it',
          low=0.0, high=60.0),
    Param('steady_window', 1.0, 'mean sigma: s at the end averaged over', low=0.01,
          high=60.0),
    Param('service_timeout', 5.0, 's to wait for a simulator service', low=0.1, high=120.0),
    Param('diagnostics_period', 1.0, 's between /diagnostics reports', low=0.05, high=60.0),
    Param('lockstep', False, 'true (with hand_sim lockstep): one command per new simulator '
          'state, sent as soon as the state arrives; false: one command per timer tick',
          read_only=True),
    Param('slice_time', 0.02, 'lockstep: s a tick keeps answering states before it returns '
          'to the executor', low=0.001, high=1.0),
    Param('resend_after', 0.1, 'lockstep: s without an answer after which the last command '
          'is sent again (a lost command; a late answer would make a second step)',
          low=0.001, high=1.0),
]

_TYPES = {'joint_states': JointState, 'palm_pose': PoseStamped, 'object_pose': PoseStamped,
          'contacts': ContactState, 'tension': GraspTension, 'commands': Float64MultiArray}

#: Ticks between two parses of a topic (1 = every new message).
_EVERY = {'contacts': 4, 'palm_pose': 4, 'object_pose': 4}

#: lock-step: the topics hand_sim publishes only with the full state (every state_rate step)
_EACH_FULL_STATE = ('palm_pose', 'object_pose', 'contacts')

#: s without simulator progress before a reproduction is given up
_NO_PROGRESS_S = 10.0

_BAG_TOPICS = {
    'joint_states': 'sensor_msgs/msg/JointState',
    'palm_pose': 'geometry_msgs/msg/PoseStamped',
    'object_pose': 'geometry_msgs/msg/PoseStamped',
    'contacts': 'graspil_interfaces/msg/ContactState',
    'tension': 'graspil_interfaces/msg/GraspTension',
    'commands': 'std_msgs/msg/Float64MultiArray',
}


def _stamp(msg):
    s = msg.header.stamp
    return s.sec + s.nanosec * 1e-9


_STAMP = struct.Struct('<iI')


def _raw_stamp(data):
    """header.stamp (sec, nanosec) of a serialized stamped message (little-endian CDR).

    The 4-byte encapsulation header is followed by std_msgs/Header, whose first field is
    the stamp. None for big-endian or short data (then the message is parsed instead).
    """
    if len(data) < 12 or data[1] != 1:
        return None
    return _STAMP.unpack_from(data, 4)


class Controller(Node):
    """The reproduction controller node; see the module docstring."""

    def __init__(self):
        super().__init__('controller')
        self.p = p = declare(self, PARAMS)
        limits = None if list(p.torque_limits) == [0.0] else tuple(p.torque_limits)
        self.gains = ControllerParams(kp=p.kp, kd=p.kd, kp_rest=p.kp_rest, kd_rest=p.kd_rest,
                                      force_gain=p.force_gain, ki=p.ki,
                                      integral_limit=p.integral_limit or None,
                                      torque_limits=limits)
        err = self.gains.check()
        if err:
            raise ValueError(err)
        self.metric_params = MetricParams(p.lift_height, p.hold_window, p.steady_window)
        self.kin = kinematics.load()
        ns = p.sim_namespace.rstrip('/')
        self.ns = ns
        self.pub_cmd = self.create_publisher(Float64MultiArray, f'{ns}/commands', qos.COMMANDS)
        self.pub_palm = self.create_publisher(PoseStamped, f'{ns}/palm_target', qos.SENSOR)
        self.pub_diag = self.create_publisher(DiagnosticArray, '/diagnostics', qos.RELIABLE)
        self._raw = dict.fromkeys(_TYPES)
        self._parsed = {}
        self._parsed_tick = {}
        self._parse_lock = threading.Lock()
        # the state subscriptions live on a node no executor spins: the tick takes their
        # messages itself (see _poll)
        self._state_node = rclpy.create_node(f'{self.get_name()}_state', context=self.context)
        self._subs = {}
        for key, msgtype in _TYPES.items():
            if key == 'commands':
                continue
            profile = qos.RELIABLE if key in ('contacts', 'tension') else qos.SENSOR
            self._subs[key] = self._state_node.create_subscription(
                msgtype, f'{ns}/{key}', lambda data: None, profile, raw=True)
        self._busy_lock = threading.Lock()
        self.service_thread = ServiceThread(self, ns)
        self._waitset = None
        self._answered = None        # raw stamp of the last state answered (lockstep)
        self._sent_at = 0.0
        self._last_msg = None
        if p.lockstep:
            self._waitset = _rclpy.WaitSet(2, 0, 0, 0, 0, 0, self.context.handle)
        self.create_timer(1.0 / p.rate, self._tick)
        self.create_timer(p.diagnostics_period, self._publish_diagnostics)
        self._index = None
        self._names = None
        self.q = self.qd = None
        self.joint_wall = None
        self.joint_stamp = None
        self.joint_count = 0
        self.palm = None
        self.object_position = None
        self.contacts = None
        self.tension = None
        self.session = None
        self.busy = False
        self._last_tick = None
        self.periods = []           # measured wall periods of the current reproduction
        self.ticks = 0
        self.cycles = 0
        self._palm_tick = -10
        self.watchdog_trips = 0
        self.get_logger().info(f'ready: {p.rate:g} Hz on {ns}/commands; call ~/reproduce')

    # -- inputs -----------------------------------------------------------------------
    # The state topics are polled raw (serialized) by the tick itself: rclpy's executor
    # costs a few hundred microseconds per callback, and five state topics at the
    # simulator's rate as callbacks pulled the 1 kHz timer down to ~530 Hz (measured,
    # idle). The newest message of each topic is deserialized once, when a tick needs it;
    # the bag gets every received message's bytes as they are.
    def _poll(self, keys=None):
        """Take every message waiting on the state subscriptions (or on ``keys``')."""
        now = time.monotonic()
        bag = self.session.bag if self.session is not None else None
        subs = self._subs
        for key in keys or subs:
            sub = subs[key]
            while True:
                try:
                    with sub.handle:
                        info = sub.handle.take_message(sub.msg_type, True)
                except Exception:  # noqa: BLE001 - handle destroyed at shutdown
                    return
                if info is None:
                    break
                data = bytes(info[0])
                self._raw[key] = data
                if key == 'joint_states':
                    self.joint_wall = now
                    self.joint_count += 1
                if bag is not None:
                    self.session.write_bag(key, data)

    def _refresh(self, force=False):
        """Deserialize the newest message of every topic that changed since the last call.

        Slowly changing or costly topics (contacts: ~170 us per message here) are parsed at
        most every ``_EVERY[key]`` ticks unless ``force``.
        """
        with self._parse_lock:
            for key, data in list(self._raw.items()):
                if data is None or data is self._parsed.get(key):
                    continue
                # lock-step: poses and contacts come every state_rate step anyway, and the
                # freshest one (of the state answered, on those steps) is taken
                every = 1 if self._waitset is not None else _EVERY.get(key, 1)
                if not force and every > 1:
                    if self.ticks - self._parsed_tick.get(key, -every) < every:
                        continue
                    self._parsed_tick[key] = self.ticks
                self._parsed[key] = data
                # the few fields needed, straight from the bytes; else the usual way
                try:
                    getattr(self, f'_fast_{key}')(data)
                except cdr.CdrError:
                    getattr(self, f'_parse_{key}')(deserialize_message(data, _TYPES[key]))

    def _fast_joint_states(self, data):
        stamp, names, pos, vel = cdr.joint_state(data)
        self._set_joints(names, pos, vel, stamp)

    def _fast_palm_pose(self, data):
        p, o = cdr.pose_stamped(data)
        self.palm = (np.array(p), np.array(o))

    def _fast_object_pose(self, data):
        self.object_position = np.array(cdr.pose_stamped(data)[0])

    def _fast_contacts(self, data):
        self.contacts = cdr.contact_state(data)

    def _fast_tension(self, data):
        self.tension = cdr.grasp_tension(data)

    def _parse_joint_states(self, msg):
        self._set_joints(list(msg.name), list(msg.position), list(msg.velocity),
                         _stamp(msg))

    def _set_joints(self, names, pos, vel, stamp):
        if self._index is None or names is not self._names:
            self._names = names
            try:
                self._index = [names.index(j) for j in JOINTS]
            except ValueError:
                self.get_logger().warning('joint_states without all 20 JOINTS; ignored',
                                          throttle_duration_sec=2.0)
                self._index = None
                return
        if len(pos) != len(names):
            return
        pos = np.array(pos)[self._index]
        vel = np.array(vel)[self._index] if len(vel) == len(names) else np.zeros(len(pos))
        if not np.all(np.isfinite(pos)):
            return
        self.q, self.qd = pos, vel
        self.joint_stamp = stamp

    def _parse_palm_pose(self, msg):
        p, o = msg.pose.position, msg.pose.orientation
        self.palm = (np.array([p.x, p.y, p.z]), np.array([o.x, o.y, o.z, o.w]))

    def _parse_object_pose(self, msg):
        p = msg.pose.position
        self.object_position = np.array([p.x, p.y, p.z])

    def _parse_contacts(self, msg):
        self.contacts = {c.finger: c for c in msg.contacts}

    def _parse_tension(self, msg):
        self.tension = msg

    def _state(self):
        """Build the controller's HandState from the newest messages (None if incomplete)."""
        if self.q is None or self.palm is None:
            return None
        touching = [False, False]
        forces = np.zeros((2, 3))
        for k, finger in enumerate(('thumb', 'index')):
            c = (self.contacts or {}).get(finger)
            if c is not None and c.in_contact:
                touching[k] = True
                # the message has the force on the fingertip; the object gets its negative
                forces[k] = [-c.force.x, -c.force.y, -c.force.z]
        f_int, sigma, e12 = None, 0.0, None
        t = self.tension
        if t is not None and len(t.sigma) and touching[0] and touching[1]:
            sigma = float(t.sigma[0])
            if len(t.e12):
                e12 = np.array([t.e12[0].x, t.e12[0].y, t.e12[0].z])
            names = list(t.finger_names)
            if 'thumb' in names and 'index' in names and len(t.internal_forces) == len(names):
                f = [t.internal_forces[names.index(n)] for n in ('thumb', 'index')]
                f_int = np.array([[v.x, v.y, v.z] for v in f])
        return HandState(q=self.q, qd=self.qd, palm_position=self.palm[0],
                         palm_orientation=self.palm[1], touching=tuple(touching),
                         contact_forces=forces, internal_forces=f_int, sigma=sigma, e12=e12)

    # -- the 1 kHz loop ---------------------------------------------------------------
    def _tick(self):
        now = time.monotonic()
        period = None if self._last_tick is None else now - self._last_tick
        self._last_tick = now
        self.ticks += 1
        if self._waitset is None:
            self.cycles += 1        # one control period per tick (lock-step: per state)
        self._poll()
        s = self.session
        if s is None:
            return
        if period is not None and self._waitset is None:
            self.periods.append(period)
        age = math.inf if self.joint_wall is None else now - self.joint_wall
        stale = age > self.p.watchdog_timeout
        if stale:
            if not s.watchdog:
                self.watchdog_trips += 1
                self.get_logger().warning(f'watchdog: joint state {age * 1e3:.0f} ms old; '
                                          f'{self.p.watchdog_action} the hand')
            s.watchdog = True
            s.stale_time += period or 0.0
            if self._waitset is None:
                # (in lock-step a command would make a physics step: the simulator holds
                # by itself while none comes)
                u = s.last_u if self.p.watchdog_action == 'hold' else np.zeros(len(ACTUATORS))
                self._publish(u, None)
            if s.stale_time > self.p.abort_after:
                s.abort(f'the simulator state was older than {self.p.watchdog_timeout * 1e3:.0f}'
                        f' ms for {s.stale_time:.2f} s (is hand_sim running?)')
                self._finish()
            return
        s.watchdog = False
        s.stale_time = 0.0
        if self._waitset is not None:
            self._lockstep_slice(s, now)
            return
        self._control(s)

    def _control(self, s):
        """One control period from the newest state: compute, publish; True if sent."""
        self._refresh()
        state = self._state()
        if state is None:
            return False
        cmd = s.tick(state, self.joint_stamp, self.object_position)
        if cmd is not None:
            self._publish(cmd.u, cmd)
        if s.done:
            self._finish()
        return cmd is not None

    def _lockstep_slice(self, s, start):
        """Answer each new simulator state with one command for up to ``slice_time``."""
        p = self.p
        end = start + p.slice_time
        subs = (self._subs['joint_states'], self._subs['tension'])
        ws = self._waitset
        first = True
        while self.session is s and not s.done:
            if not first:
                self._poll()
            first = False
            now = time.monotonic()
            js, tn = self._raw['joint_states'], self._raw['tension']
            stamp = _raw_stamp(js) if js is not None else None
            if js is not None and stamp != self._answered and (
                    stamp is None or (tn is not None and _raw_stamp(tn) == stamp)
                    or now - self.joint_wall > 0.05):
                if self._answered is not None:
                    self.periods.append(now - self._sent_at)
                self._answered = stamp
                self.cycles += 1
                # a pose or contacts message of this step may have come in after its
                # subscription was read in this round: read them once more
                self._poll(_EACH_FULL_STATE)
                if self._control(s):
                    self._sent_at = now
            elif self._last_msg is not None and now - self._sent_at > p.resend_after:
                self.pub_cmd.publish(self._last_msg)       # lost on the way: once more
                self._sent_at = now
            now = time.monotonic()
            if now >= end:
                return
            try:
                with subs[0].handle, subs[1].handle:
                    ws.clear_entities()
                    ws.add_subscription(subs[0].handle)
                    ws.add_subscription(subs[1].handle)
                    ws.wait(int(min(end - now, p.resend_after) * 1e9))
            except Exception:  # noqa: BLE001 - handles destroyed at shutdown
                return

    def _publish(self, u, cmd):
        # the palm target (100 Hz) goes out before the command: a lock-step simulator
        # applies it to the step that the command triggers
        if cmd is not None and self.cycles - self._palm_tick >= 10:
            self._palm_tick = self.cycles
            pose = PoseStamped()
            pose.header.stamp = self.get_clock().now().to_msg()
            pose.header.frame_id = 'world'
            pos, quat = cmd.palm_position, cmd.palm_orientation
            pose.pose.position.x, pose.pose.position.y, pose.pose.position.z = (
                float(v) for v in pos)
            o = pose.pose.orientation
            o.x, o.y, o.z, o.w = (float(v) for v in quat)
            self.pub_palm.publish(pose)
        msg = Float64MultiArray()
        msg.data = u.tolist() if hasattr(u, 'tolist') else [float(v) for v in u]
        s = self.session
        if s is not None and s.bag is not None:
            data = serialize_message(msg)          # serialized once: DDS and the bag
            self.pub_cmd.publish(data)
            s.write_bag('commands', data)
        else:
            self.pub_cmd.publish(msg)
        self._last_msg = msg

    def _finish(self):
        s = self.session
        if s is None:       # already finished or aborted by the service thread
            return
        self.session = None
        s.close(self.periods)
        self.periods = []
        if s.event is not None:
            s.event.set()

    # -- the service ------------------------------------------------------------------
    def _srv_reproduce(self, request, response):
        """Run one reproduction (this runs on the service thread, see ServiceThread)."""
        response.success = False
        response.max_sigma = response.mean_sigma = response.contact_dt = math.nan
        response.bag_path = ''
        with self._busy_lock:
            if self.busy:
                response.message = ('another reproduction is running; wait for it to finish '
                                    'and call again')
                return response
            self.busy = True
        try:
            self._reproduce(request, response)
        except Exception as error:  # noqa: BLE001 - answer the caller, keep the node up
            self.get_logger().error(f'reproduction failed: {error!r}')
            response.success = False
            response.message = f'internal error: {error!r}'
            self.session = None
        finally:
            self.busy = False
        return response

    def _reproduce(self, request, response):
        for name in ('object_radius', 'object_mass'):
            v = getattr(request, name)
            if not (math.isfinite(v) and v > 0):
                response.message = f'{name} must be a finite number > 0, got {v}'
                return
        if not (math.isfinite(request.smoothing) and request.smoothing >= 0):
            response.message = ('smoothing must be >= 0 (0 = the model default), got '
                                f'{request.smoothing}')
            return
        try:
            model, path = resolve_model(request.model, self.p.model_directory)
        except (FileNotFoundError, ValueError) as error:
            response.message = str(error)
            return
        mode = 'position'
        if request.force_control:
            names = list(model.dimension_names_)
            mode = ('tension' if 'sigma' in names else
                    'fingertip_forces' if 'force_thumb' in names else None)
            if mode is None:
                response.message = (f'model {request.model!r} learned motion only '
                                    '(kinematic); call with force_control=false')
                return
        ok, text = self.service_thread.prepare_sim(request, self.p.object_friction,
                                             self.p.service_timeout)
        if not ok:
            response.message = text
            return
        # states published before the reset may still be in flight: wait for 10 new ones
        count = self.joint_count
        if not _wait(lambda: self.joint_count >= count + 10
                     and self._raw['palm_pose'] is not None, self.p.service_timeout):
            response.message = f'no joint state from {self.ns} after the reset'
            return
        self._refresh(force=True)
        session = ReproductionSession(
            model, path, request, mode, GraspController, self.kin, self.gains,
            self.metric_params, approach_time=self.p.approach_time,
            hold_time=self.p.hold_time, start_state=self._state(),
            start_stamp=self.joint_stamp, object_friction=self.p.object_friction)
        if self.p.record:
            error = session.open_bag(Path(self.p.bag_directory), self.ns, _BAG_TOPICS)
            if error:
                self.get_logger().warning(f'no bag of this reproduction: {error}')
        session.event = threading.Event()
        self.periods = []
        self._last_tick = None
        self._answered = None
        self._last_msg = None
        self.get_logger().info(f'reproducing {path.name} ({mode}) on r = '
                               f'{request.object_radius} m, m = {request.object_mass} kg')
        self.session = session
        divergences = self.service_thread.divergences
        # the simulator may run slower than the wall clock (lock-step, a loaded machine):
        # give up only when its time stops advancing, not after a fixed wall time
        last_stamp, last_change = None, time.monotonic()
        while not session.event.wait(0.5):
            if self.joint_stamp != last_stamp:
                last_stamp, last_change = self.joint_stamp, time.monotonic()
            elif time.monotonic() - last_change > _NO_PROGRESS_S and self.session is session:
                session.abort(f'the simulator time stopped for {_NO_PROGRESS_S:.0f} s')
                self.session = None
                session.close(self.periods)
                break
        result = session.report_divergences(
            self.service_thread.divergences - divergences, self.service_thread.last_divergence)
        response.success = bool(result['success'])
        response.message = result['message']
        response.max_sigma = float(result['max_sigma'])
        response.mean_sigma = float(result['mean_sigma'])
        response.contact_dt = float(result['contact_dt'])
        response.bag_path = result['bag_path']
        self.get_logger().info(f'reproduction done: {response.message}')

    # -- diagnostics ------------------------------------------------------------------
    def _publish_diagnostics(self):
        st = DiagnosticStatus(name='controller', hardware_id='graspil_ros')
        s = self.session
        running = s is not None
        st.level = DiagnosticStatus.WARN if (running and s.watchdog) else DiagnosticStatus.OK
        st.message = ('watchdog: state stale' if running and s.watchdog else
                      'reproducing' if running else 'idle')
        values = {'ticks': self.ticks, 'watchdog_trips': self.watchdog_trips}
        if running:
            values.update(t=f'{s.t:.3f}', end=f'{s.end_time:.3f}', phase=s.phase,
                          saturated_periods=s.saturated_periods)
        st.values = [KeyValue(key=k, value=str(v)) for k, v in values.items()]
        msg = DiagnosticArray()
        msg.header.stamp = self.get_clock().now().to_msg()
        msg.status = [st]
        self.pub_diag.publish(msg)

    def close(self):
        """Stop commanding (zero torques once) and the service thread at shutdown."""
        if self.session is not None:
            self._publish(np.zeros(len(ACTUATORS)), None)
        self.service_thread.stop()
        self._state_node.destroy_node()


def _wait(condition, timeout, poll=0.002):
    """Block (this thread only) until ``condition()``; return False on timeout."""
    deadline = time.monotonic() + timeout
    while not condition():
        if time.monotonic() > deadline:
            return False
        time.sleep(poll)
    return True


class ServiceThread:
    """``~/reproduce`` and the simulator clients on their own node, executor and thread.

    A reproduction takes seconds. rclpy's SingleThreadedExecutor re-runs a pending
    coroutine callback before anything else, so an ``async`` service would starve the 1 kHz
    timer; and the MultiThreadedExecutor collapses next to 1 kHz subscriptions (platform
    notes). So the 1 kHz loop keeps the main node and its single-threaded executor, and the
    service lives on a second node (no high-rate subscriptions) spun by a small
    MultiThreadedExecutor in a daemon thread: its callback blocks until the loop has run
    the reproduction, and a second request meanwhile is answered "busy" at once.
    """

    def __init__(self, owner, ns):
        name = owner.get_fully_qualified_name().rstrip('/')
        self.node = rclpy.create_node(f'{owner.get_name()}_services',
                                      context=owner.context)
        group = ReentrantCallbackGroup()
        self.cli_reset = self.node.create_client(Trigger, f'{ns}/reset', callback_group=group)
        self.cli_object = self.node.create_client(SetObject, f'{ns}/set_object',
                                                  callback_group=group)
        # the simulator's divergence count (hand_sim reports it on /diagnostics, at once
        # after each divergence): a reproduction says how many it went through
        self.divergences, self.last_divergence = 0, ''
        self.node.create_subscription(DiagnosticArray, '/diagnostics', self._on_diagnostics,
                                      qos.RELIABLE, callback_group=group)
        self.node.create_service(Reproduce, f'{name}/reproduce', owner._srv_reproduce,
                                 callback_group=group)
        self.executor = MultiThreadedExecutor(num_threads=3, context=owner.context)
        self.executor.add_node(self.node)
        self.thread = threading.Thread(target=self._spin, daemon=True,
                                       name='controller-services')
        self.thread.start()

    def _on_diagnostics(self, msg):
        for status in msg.status:
            if status.name == 'hand_sim: physics':
                values = {kv.key: kv.value for kv in status.values}
                if values.get('blowups', '').isdigit():
                    self.divergences = int(values['blowups'])
                    self.last_divergence = values.get('last_blowup', '')

    def _spin(self):
        try:
            self.executor.spin()
        except Exception:  # noqa: BLE001 - context shut down under us
            pass

    def call(self, client, request, timeout):
        """Call a simulator service from the service thread; None on timeout."""
        if not _wait(client.service_is_ready, timeout, 0.01):
            return None
        future = client.call_async(request)
        if not _wait(future.done, timeout):
            client.remove_pending_request(future)
            return None
        return future.result()

    def prepare_sim(self, request, friction, timeout):
        """Set the object and reset the simulator; return (ok, message)."""
        req = SetObject.Request()
        req.radius = float(request.object_radius)
        req.mass = float(request.object_mass)
        req.stiffness = req.damping = math.nan              # NaN keeps (SetObject.srv)
        req.friction = float(friction) if friction >= 0 else math.nan
        res = self.call(self.cli_object, req, timeout)
        if res is None:
            return False, (f'simulator service {self.cli_object.srv_name} is not available '
                           'or did not answer; start hand_sim')
        if not res.success:
            return False, f'the simulator refused the object: {res.message}'
        res = self.call(self.cli_reset, Trigger.Request(), timeout)
        if res is None or not res.success:
            return False, f'simulator service {self.cli_reset.srv_name} failed'
        return True, ''

    def stop(self):
        """Stop the executor thread and destroy the service node."""
        self.executor.shutdown(timeout_sec=1.0)
        self.node.destroy_node()


def main(args=None):
    """Run the controller node."""
    return run_node(Controller, args)


if __name__ == '__main__':
    main()

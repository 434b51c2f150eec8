"""``controller``: reproduce a learned grasping skill on the simulator, over DDS.

The control law (equations (4)-(6)) is :mod:`graspil_ros.reproduction.controller`, run
period by period by :class:`~graspil_ros.reproduction.session.ReproductionSession`; the
state comes from the messages through :mod:`graspil_ros.reproduction.messages`; the
watchdog and the lock-step pacing are ``Watchdog`` and ``Pacer`` in that session module;
the ``~/reproduce`` service is :class:`~graspil_ros.reproduction.service.Reproducer`. This
file wires them to topics, services and timers (ARCHITECTURE.md has the graph).

Free-running: one command per ``rate`` timer tick from the newest state. Lock-step (with
hand_sim's ``lockstep``): each simulator state (joint state and tension of one step) is
answered in its callback with one command; the timer runs the watchdog and resends a lost
command. Every field of ``ControllerParams`` is live (``ros2 param set /controller ki 5``).
"""

from dataclasses import asdict
import math
import threading
import time

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped
import numpy as np
from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
from rcl_interfaces.srv import GetParameters, SetParameters
from rclpy.node import Node
from rclpy.serialization import serialize_message
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray
from std_srvs.srv import Trigger

from graspil_interfaces.msg import ContactState, GraspTension
from graspil_interfaces.srv import Reproduce, SetObject
from graspil_ros.bags import cdr
from graspil_ros.hand import kinematics
from graspil_ros.hand.layout import ACTUATORS
from graspil_ros.reproduction.messages import (
    divergences_of,
    Inbox,
    seconds,
    stamp_of,
    StateFromMessages,
)
from graspil_ros.reproduction.service import FRESH_STATES, Reproducer, SimLink
from graspil_ros.reproduction.session import controller_status, Pacer, Watchdog
from graspil_ros.ros import codec, qos
from graspil_ros.ros.blocking import BlockingServices, wait
from graspil_ros.ros.diagnostics import publish_status
from graspil_ros.ros.markers import pose
from graspil_ros.ros.params import CONTROLLER as PARAMS
from graspil_ros.ros.params import controller_check, declare, GAINS, retime
from graspil_ros.ros.params import controller_gains as gains
from graspil_ros.ros.run import run_node
from graspil_ros.sim.bounds import OBJECT_RANGES
from graspil_ros.sim.schedule import steps_between

#: the simulator's state topics: their type and the reader of the fields the state is built
#: from, straight from the bytes (bags/cdr.py; what it declines: rclpy)
_TYPES = {'joint_states': (JointState, cdr.joint_state),
          'palm_pose': (PoseStamped, cdr.pose_stamped),
          'object_pose': (PoseStamped, cdr.pose_stamped),
          'contacts': (ContactState, cdr.contact_state),
          'tension': (GraspTension, cdr.grasp_tension)}
_BAG_TOPICS = {k: codec.type_name(t) for k, (t, _) in _TYPES.items()}
_BAG_TOPICS['commands'] = 'std_msgs/msg/Float64MultiArray'
_EVERY = {'contacts': 4, 'palm_pose': 4, 'object_pose': 4}   # free-running: ticks per parse


class Controller(Node):
    """The reproduction controller node; see the module docstring."""

    def __init__(self):
        super().__init__('controller')
        self.p = p = declare(self, PARAMS, validate=controller_check, apply=self._apply)
        self.gains = gains(p)
        self.kin = kinematics.load()
        self.ns = ns = p.sim_namespace.rstrip('/')
        self.pub_cmd = self.create_publisher(Float64MultiArray, f'{ns}/commands', qos.COMMANDS)
        self.pub_palm = self.create_publisher(PoseStamped, f'{ns}/palm_target', qos.SENSOR)
        self.pub_diag = self.create_publisher(DiagnosticArray, '/diagnostics', qos.RELIABLE)
        self.state = StateFromMessages()
        self.inbox = Inbox({k: codec.decoder(t, reader=read) for k, (t, read) in _TYPES.items()},
                           _EVERY)
        # the 9 efforts written into a message rclpy serialized once (its bytes, in place)
        self._command = cdr.float64_array_template(serialize_message(
            Float64MultiArray(data=[0.0] * len(ACTUATORS))))
        self._tension_stamp = None
        self._full_at = dict.fromkeys(_EVERY)   # the full-state topics' newest stamps
        self._held = {}          # lock-step: poses, contacts of a step not yet answered
        self._full_every = 0                    # ns between hand_sim's full states (0: ?)
        for key, (msgtype, _) in _TYPES.items():
            profile = qos.RELIABLE if key in ('contacts', 'tension') else qos.SENSOR
            self.create_subscription(msgtype, f'{ns}/{key}',
                                     lambda data, k=key: self._on_state(k, data), profile,
                                     raw=True)
        self.blocking = BlockingServices(self)
        self.cli_reset = self.blocking.client(Trigger, f'{ns}/reset')
        self.cli_object = self.blocking.client(SetObject, f'{ns}/set_object')
        self.cli_params = self.blocking.client(GetParameters, f'{ns}/get_parameters')
        self.cli_set_params = self.blocking.client(SetParameters, f'{ns}/set_parameters')
        self.reproducer = Reproducer(p, lambda: self.gains, self.kin, SimLink(
            prepare=self._prepare_sim, wait_fresh=self._wait_fresh,
            state=self.state.hand_state,
            stamp=lambda: self.state.joint_stamp, divergences=lambda: self.divergences,
            start=self._start, finish=self._finish, sphere=self._sim_sphere), ns, _BAG_TOPICS,
            self.get_logger().info, self.get_logger().error,
            target=(f'{self.get_fully_qualified_name()}/sigma_target',
                    codec.type_name(GraspTension), _target_message))
        self._reset_count = 0
        self.blocking.service(Reproduce, '~/reproduce', self._srv_reproduce)
        self.blocking.start()
        # the simulator's divergence count (hand_sim reports it on /diagnostics, at once
        # after each divergence): a reproduction says how many it went through
        self.divergences = (0, '')
        self.create_subscription(DiagnosticArray, '/diagnostics', self._on_diagnostics,
                                 qos.RELIABLE)
        self.watchdog = Watchdog(p.watchdog_timeout, p.watchdog_action, p.abort_after,
                                 p.lockstep)
        self.pacer = Pacer(p.resend_after)
        self._lock = threading.Lock()
        self.timer = self.create_timer(Pacer.TICK if p.lockstep else 1.0 / p.rate, self._tick)
        self.diag_timer = self.create_timer(p.diagnostics_period, self._publish_diagnostics)
        self.session = None
        self.joint_wall = None
        self.joint_count = 0
        self._last_tick = None
        self.periods = []
        self.ticks = self.cycles = 0
        self._palm_cycle = -10
        self._phase_shown = None          # the phase last published on /diagnostics
        self._last_msg = None
        self.get_logger().info(f'ready: {"lock-step" if p.lockstep else f"{p.rate:g} Hz"} on '
                               f'{ns}/commands; call ~/reproduce')

    def _apply(self, names):
        p = self.p
        if names & GAINS:
            self.gains = gains(p)
            s = self.session
            if s is not None:
                s.set_gains(self.gains)
        self.watchdog.timeout, self.watchdog.action = p.watchdog_timeout, p.watchdog_action
        self.watchdog.abort_after = p.abort_after
        self.pacer.resend_after = p.resend_after
        if 'diagnostics_period' in names:
            retime(self.diag_timer, p.diagnostics_period)
        self.get_logger().info(f'parameters set: {", ".join(sorted(names))}')

    # -- inputs -------------------------------------------------------------------------
    def _on_diagnostics(self, msg):
        for status in msg.status:
            self.divergences = divergences_of(status) or self.divergences

    def _on_state(self, key, data):
        now = time.monotonic()
        self.inbox.put(key, data)
        s = self.session
        if s is not None and s.bag is not None:
            s.write_bag(key, data)
        if key == 'joint_states':
            if self.state.joint_states(self.inbox.decode[key](data)):
                return
            self.joint_wall = now
            self.joint_count += 1
        elif key == 'tension':
            self._tension_stamp = self.state.grasp_tension(self.inbox.decode[key](data))
        else:
            if self.p.lockstep:         # decoded now, while the rest of the step comes
                self._refresh((key,))
                if s is not None and not s.watchdog and not s.done:
                    self._answer(s, now)     # the full state a state waited for
            return
        if self.p.lockstep and s is not None and not s.watchdog and not s.done:
            self._answer(s, now)

    def _answer(self, s, now):
        """Lock-step: one command for a complete new state."""
        full = self._full_at.values()
        if self.pacer.due(self.state.joint_stamp, self._tension_stamp, now - self.joint_wall,
                          None if None in full else min(full)):
            self.pacer.answer(self.state.joint_stamp, now)
            self.cycles += 1
            self._control(s)
            for key, msg in list(self._held.items()):    # now for the coming periods
                if self.pacer.usable(stamp_of(msg)):
                    del self._held[key]
                    self._take(key, msg)

    def _refresh(self, keys=tuple(_EVERY), force=False):
        """Take the newest changed poses and contacts (free-running: every ``_EVERY`` ticks)."""
        for key in keys:
            msg = self.inbox.fresh(key, self.ticks, force or self.p.lockstep)
            if msg is None:
                continue
            if self.p.lockstep and not self.pacer.usable(stamp_of(msg)):
                self._held[key] = msg       # of the step being answered: for the next ones
            else:
                self._take(key, msg)

    def _take(self, key, msg):
        """Put a decoded pose or contacts message into the state."""
        getattr(self.state, key)(msg)
        self._full_at[key] = stamp_of(msg)

    # -- the loop -----------------------------------------------------------------------
    def _tick(self):
        now = time.monotonic()
        period = None if self._last_tick is None else now - self._last_tick
        self._last_tick = now
        self.ticks += 1
        s = self.session
        if s is None:
            return
        age = math.inf if self.joint_wall is None else now - self.joint_wall
        what, message = self.watchdog.decide(s, age, period)
        if message:
            self.get_logger().warning(message)
        if what == 'abort':
            self._finish()
        elif what in ('hold', 'zero'):
            self._publish(s.last_u if what == 'hold' else np.zeros(len(ACTUATORS)), None)
        elif what == 'control' and self.p.lockstep:
            self._answer(s, now)            # a joint state whose tension did not come
            if self.pacer.resend_due(now) and self._last_msg is not None:
                self.pub_cmd.publish(self._last_msg)     # lost on the way: once more
        elif what == 'control':
            if period is not None:
                self.periods.append(period)
            self.cycles += 1
            self._control(s)

    def _control(self, s):
        """One control period from the newest state: compute and publish."""
        self._refresh()
        state = self.state.hand_state()
        if state is None:
            return
        cmd = s.tick(state, seconds(self.state.joint_stamp), self.state.object_position,
                     defer_log=True)
        if cmd is not None:
            self._publish(cmd.u, cmd)
        s.flush_log()                     # after the command: off the loop's critical path
        if s.phase != self._phase_shown:  # a phase shorter than diagnostics_period is shown
            self._phase_shown = s.phase
            self._publish_diagnostics()
        if s.done:
            self._finish()

    def _publish(self, u, cmd):
        # the palm target (100 Hz) goes out before the command: a lock-step simulator
        # applies it to the step that the command triggers
        if cmd is not None and self.cycles - self._palm_cycle >= 10:
            self._palm_cycle = self.cycles
            self.pub_palm.publish(pose(self.get_clock().now().to_msg(), 'world',
                                       cmd.palm_position, cmd.palm_orientation))
        data = self._command.write(data=u)        # serialized once: DDS and the bag
        self.pub_cmd.publish(data)
        s = self.session
        if s is not None and s.bag is not None:
            s.write_bag('commands', data)
        self._last_msg = data

    def _finish(self):
        with self._lock:
            s, self.session = self.session, None
        if s is None:        # already finished or aborted by the service thread
            return
        if self.p.lockstep and self.pacer.incomplete:
            self.get_logger().warning(
                f'{self.pacer.incomplete} states answered without their tension or full '
                f'state after {self.pacer.tension_wait * 1e3:.0f} ms: this reproduction '
                'depended on when messages came')
        s.close(self.pacer.periods if self.p.lockstep else self.periods)
        if s.event is not None:
            s.event.set()

    # -- the service (on the service thread): reproduction/service.py ---------------------
    def _srv_reproduce(self, request, response):
        for key, value in asdict(self.reproducer(request)).items():
            setattr(response, key, value)
        return response

    def _prepare_sim(self, radius, mass, friction, grasp):
        """Set the grasp and the object, reset the simulator; return an error text or ''."""
        value = ParameterValue(type=ParameterType.PARAMETER_STRING, string_value=grasp)
        res = self.blocking.call(self.cli_set_params, SetParameters.Request(
            parameters=[Parameter(name='grasp', value=value)]), self.p.service_timeout)
        if res is None:
            return (f'simulator service {self.cli_set_params.srv_name} is not available or '
                    'did not answer; start hand_sim')
        if not res.results or not res.results[0].successful:
            reason = res.results[0].reason if res.results else 'no result'
            return f'the simulator refused the grasp {grasp!r}: {reason}'
        req = SetObject.Request(radius=radius, mass=mass, stiffness=math.nan,
                                damping=math.nan, friction=friction)    # NaN keeps
        res = self.blocking.call(self.cli_object, req, self.p.service_timeout)
        if res is None:
            return (f'simulator service {self.cli_object.srv_name} is not available or did '
                    'not answer; start hand_sim')
        if not res.success:
            return f'the simulator refused the object: {res.message}'
        res = self.blocking.call(self.cli_reset, Trigger.Request(), self.p.service_timeout)
        if res is None or not res.success:
            return f'simulator service {self.cli_reset.srv_name} failed'
        self._reset_count = self.joint_count
        self._full_every = self._sim_full_every()
        return ''

    def _sim_full_every(self):
        """Return the ns between hand_sim's full states (0 if it does not tell).

        From its ``physics_rate`` and ``state_rate`` (its ``StateSchedule``): a lock-step
        period waits for the poses and contacts of the newest step before it that sent them.
        """
        names = ['physics_rate', 'state_rate']
        res = self.blocking.call(self.cli_params, GetParameters.Request(names=names),
                                 self.p.service_timeout)
        if res is None or len(res.values) != 2:
            return 0
        physics, state = (float(v.double_value) for v in res.values)
        if physics <= 0.0:
            return 0
        return steps_between(physics, state) * round(1e9 / physics)

    def _sim_sphere(self):
        """Return the sphere hand_sim runs, its object.* parameters ({} if it does not tell)."""
        names = [f'object.{k}' for k in OBJECT_RANGES]
        res = self.blocking.call(self.cli_params, GetParameters.Request(names=names),
                                 self.p.service_timeout)
        if res is None or len(res.values) != len(names):
            return {}
        return {k: float(v.double_value) for k, v in zip(OBJECT_RANGES, res.values)}

    def _wait_fresh(self, timeout):
        if not wait(lambda: self.joint_count >= self._reset_count + FRESH_STATES
                    and self.inbox.raw['palm_pose'] is not None, timeout):
            return False
        self._refresh(force=True)
        return True

    def _start(self, session):
        self.periods, self._last_tick, self._last_msg = [], None, None
        # the palm target with the session's first command and every 10th after it: at the
        # same periods in every reproduction (a count left over from the one before moved
        # them, and the palm with them)
        self._palm_cycle = self.cycles - 10
        self._phase_shown = None
        self.pacer.reset(self._full_every)
        self._held.clear()
        if session is not None:
            self.state.set_grasp(session.grasp)    # the contacts and links of its grasp
        self.session = session

    # -- diagnostics --------------------------------------------------------------------
    def _publish_diagnostics(self):
        publish_status(self, self.pub_diag, 'controller', 'graspil_ros', *controller_status(
            self.session, self.watchdog, self.state, self.ticks, self.cycles))

    def close(self):
        """Stop commanding (zero torques once) and the service thread at shutdown."""
        if self.session is not None:
            self._publish(np.zeros(len(ACTUATORS)), None)
        self.blocking.stop()


def _target_message(stamp, links, sigma):
    """Serialize the learned tension of ``links`` at ``stamp`` (s) as a GraspTension."""
    msg = GraspTension(link_a=[a for a, _ in links], link_b=[b for _, b in links],
                       sigma=[float(v) for v in sigma])
    msg.header.stamp.sec = int(stamp // 1)
    msg.header.stamp.nanosec = int(round((stamp % 1) * 1e9)) % 1_000_000_000
    msg.header.frame_id = 'learned'
    return serialize_message(msg)


def main(args=None):
    """Run the controller node."""
    return run_node(Controller, args)


if __name__ == '__main__':
    main()

"""``hand_sim``: the hand-and-sphere simulator with haptic rendering as a ROS 2 node.

Physics at ``physics_rate`` (1 kHz) in :class:`~graspil_ros.sim.world.World`, driven by
:class:`~graspil_ros.sim.session.SimSession`; the tension message is
:func:`~graspil_ros.sim.grasp_state.tension_report`. This file only wires parameters,
topics, services and timers to them (ARCHITECTURE.md lists the topics).

Stepping: on a wall-clock timer (``realtime``), as fast as possible, or in lock-step
(``lockstep``): one physics step per accepted effort command, in the command's callback,
joints and tension published after each step (the rest at ``state_rate``). With
``lockstep_delay: 1`` the loop is pipelined: a command first releases the state stepped to
before it came, then drives the next step, whose state it holds back for the next command;
the step runs while the controller computes, and each command acts one period later (the
in-process runner's ``delay=1``). Every
parameter that is not read-only is live (``ros2 param set /hand_sim state_rate 100.0``);
``object.*`` set live replace the sphere and reset the world.
"""

import time

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped
from rclpy.node import Node
from rclpy.parameter import Parameter
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray
from std_srvs.srv import SetBool, Trigger
from visualization_msgs.msg import MarkerArray

from graspil_interfaces.msg import ContactState, FingertipForceCommand, GraspTension
from graspil_interfaces.srv import SetObject
from graspil_ros.bags import cdr
from graspil_ros.ros import codec, qos
from graspil_ros.ros.diagnostics import publish_status
from graspil_ros.ros.messages import SimState
from graspil_ros.ros.params import (
    declare,
    hand_sim_check,
    hand_sim_object,
    hand_sim_reset,
    hand_sim_session,
    hand_sim_world,
    retime,
)
from graspil_ros.ros.params import HAND_SIM as PARAMS
from graspil_ros.ros.params import HAND_SIM_LOCKSTEP as LOCKSTEP_PARAMS  # noqa: F401
from graspil_ros.ros.run import run_node
from graspil_ros.sim.bounds import OBJECT_RANGES
from graspil_ros.sim.schedule import Held, StateSchedule
from graspil_ros.sim.session import DIVERGENCES, SimSession
from graspil_ros.sim.status import SimStatus
from graspil_ros.sim.viewer import LiveView

#: Lock-step: the command gap (wall s) after which the frozen state is republished.
LOCKSTEP_IDLE = 0.02

#: The SessionParams fields a parameter set updates live (hand_sim_session makes them).
_SESSION = ('realtime', 'max_catch_up', 'fast_batch', 'command_timeout', 'servo', 'grasp')


class HandSim(Node):
    """The simulator node; see the module docstring."""

    def __init__(self):
        super().__init__('hand_sim')
        self.p = p = declare(self, PARAMS, validate=hand_sim_check, apply=self._apply)
        self.world = hand_sim_world(p)
        self.session = SimSession(self.world, hand_sim_session(p),
                                  reset_kwargs=hand_sim_reset(p))
        self.session.paused = p.start_paused
        self.grasp = self.session.p.grasp
        self.due, self.pipe, self.messages = StateSchedule(), Held(), SimState()
        self._rates()
        self.status = SimStatus(self.session, time.monotonic())
        self._last_command = self._last_idle = 0.0
        pub = self.create_publisher
        self.pubs = {key: pub(kind, topic, profile) for key, (kind, topic, profile) in {
            'joint_states': (JointState, '~/joint_states', qos.SENSOR),
            'palm_pose': (PoseStamped, '~/palm_pose', qos.SENSOR),
            'object_pose': (PoseStamped, '~/object_pose', qos.SENSOR),
            'fingertip_forces': (FingertipForceCommand, '~/fingertip_forces', qos.SENSOR),
            'contacts': (ContactState, '~/contacts', qos.RELIABLE),
            'tension': (GraspTension, '~/tension', qos.RELIABLE),
            'markers': (MarkerArray, '~/markers', 10),
            'clock': (Clock, '/clock', 10)}.items()}
        self.pub_diag = pub(DiagnosticArray, '/diagnostics', qos.RELIABLE)
        self._command = codec.decoder(Float64MultiArray, reader=cdr.float64_array)
        self.create_subscription(Float64MultiArray, '~/commands', self._on_commands,
                                 qos.COMMANDS, raw=True)
        self.create_subscription(JointState, '~/joint_targets', self._on_targets, qos.SENSOR)
        self.create_subscription(PoseStamped, '~/palm_target', self._on_palm, qos.SENSOR)
        self.create_service(Trigger, '~/reset', self._srv_reset)
        self.create_service(SetObject, '~/set_object', self._srv_set_object)
        self.create_service(SetBool, '~/pause', self._srv_pause)
        self.create_service(Trigger, '~/step', self._srv_step)
        self.view = LiveView(self.world, rate=p.gui_rate) if p.gui else None
        self.timer = self.create_timer(self._tick_period(), self._tick)
        self.diag_timer = self.create_timer(p.diagnostics_period, self._publish_diagnostics)
        self._publish_state(markers=True)
        obj = self.world.obj
        pacing = (f'lock-step (one step per command, delay {p.lockstep_delay})' if p.lockstep else
                  'wall-clock locked' if p.realtime else 'as fast as possible')
        self.get_logger().info(
            f'hand_sim: {p.physics_rate:g} Hz physics, '
            f'{pacing}, '
            f'sphere r = {obj.radius} m, m = {obj.mass} kg, mu = {obj.friction}, '
            f'grasp {self.grasp.name} ({len(self.grasp.links)} links)')

    def _tick_period(self):
        p = self.p
        if p.lockstep:          # the timer only shows life between commands: no need for more
            return max(p.tick_period, LOCKSTEP_IDLE / 4)
        return p.tick_period if p.realtime else 0.0

    def _rates(self):
        self.due.set_rates(self.p.physics_rate, self.p.state_rate, self.p.joint_rate,
                           self.p.marker_rate)

    def _apply(self, names):
        p, s = self.p, self.session
        fresh = hand_sim_session(p)
        for name in _SESSION:
            setattr(s.p, name, getattr(fresh, name))
        if 'grasp' in names or any(n.startswith('servo_') for n in names):
            s.rebuild_servo()        # the grasp's fingers get kp/kd (teleoperation's servo)
        self.grasp = s.p.grasp
        s.reset_kwargs = hand_sim_reset(p)      # all of them: a default set back is default
        self._rates()
        if names & {'realtime', 'tick_period'}:
            retime(self.timer, self._tick_period())
            s.rebase()
        if 'diagnostics_period' in names:
            retime(self.diag_timer, p.diagnostics_period)
        if any(n.startswith('object_') for n in names) \
                and hand_sim_object(p) != self.world.obj:    # ~/set_object set it already
            ok, text = s.set_object(hand_sim_object(p))     # validated before: ok
            self._publish_state(markers=True)
            self.get_logger().info(text)
        self.get_logger().info(f'parameters set: {", ".join(sorted(names))}')

    # -- inputs -----------------------------------------------------------------------
    def _on_commands(self, data):
        now = time.monotonic()
        ok, reason = self.session.command_efforts(self._command(data).data, now)
        if not ok:
            self.get_logger().warning(f'rejected command: {reason}',
                                      throttle_duration_sec=1.0)
        elif self.p.lockstep and not self.session.paused:
            self._last_command = now
            if self.p.lockstep_delay:
                self._pipelined(now)
            else:
                self._steps(1, now)

    def _pipelined(self, now):
        """Lock-step, delay 1: release the held state, then step ahead and hold that one."""
        held = self.pipe.take()
        if held is None:        # nothing stepped ahead (start, reset): this step's state now
            held = []
            if not self._steps(1, now, out=held):
                return
        self._send(held)
        ahead = []
        if self._steps(1, now, out=ahead):
            self.pipe.hold(ahead)

    def _on_targets(self, msg):
        ok, reason = self.session.command_targets(msg.name, msg.position, msg.velocity)
        if not ok:
            self.get_logger().warning(f'rejected joint targets: {reason}',
                                      throttle_duration_sec=1.0)

    def _on_palm(self, msg):
        pos, o = msg.pose.position, msg.pose.orientation
        ok, reason = self.session.command_palm((pos.x, pos.y, pos.z), (o.x, o.y, o.z, o.w))
        if not ok:
            self.get_logger().warning(f'rejected palm target: {reason}',
                                      throttle_duration_sec=1.0)

    # -- services ---------------------------------------------------------------------
    def _srv_reset(self, request, response):
        self.session.reset()
        self._publish_state(markers=True)
        response.success, response.message = True, 'world reset: sphere on the ground, hand open'
        return response

    def _srv_set_object(self, request, response):
        # every field explicit: NaN keeps the current value (SetObject.srv)
        response.success, response.message = self.session.update_object(
            **{k: getattr(request, k) for k in OBJECT_RANGES})
        if response.success:
            self._object_parameters()
            self._publish_state(markers=True)
            self.get_logger().info(response.message)
        return response

    def _object_parameters(self):
        """Make the ``object.*`` parameters say the sphere simulated now.

        The parameters are the one record of the sphere (``ros2 param get``, and the
        recorder follows them on /parameter_events into every bag's metadata), so a sphere
        set through ~/set_object is set there too.
        """
        obj = self.world.obj
        self.set_parameters_atomically([    # one change, one event: the sphere as a whole
            Parameter(f'object.{k}', Parameter.Type.DOUBLE, float(getattr(obj, k)))
            for k in OBJECT_RANGES])

    def _srv_pause(self, request, response):
        self.session.set_paused(request.data)
        response.success, response.message = True, 'paused' if request.data else 'running'
        return response

    def _srv_step(self, request, response):
        if not self.session.paused:
            response.success = False
            response.message = 'not paused: call ~/pause with data=true first'
            return response
        self._steps(self.p.step_count, time.monotonic(), publish_each=False)
        self._publish_state(markers=True)
        response.success = True
        response.message = f'stepped {self.p.step_count}; sim time {self.session.clock:.4f} s'
        return response

    # -- stepping ---------------------------------------------------------------------
    def _steps(self, n, wall, publish_each=True, out=None):
        """Make ``n`` physics steps; publish the state when due (after each if lock-step).

        ``out``: a list that takes the (publisher, message) pairs instead of publishing.
        Returns False if the world diverged (and was reset, its state published).
        """
        s, w, due = self.session, self.world, self.due
        ok = True
        try:
            for _ in range(n):
                blown = s.step(wall)
                if blown:
                    self.get_logger().error(f'{blown}; the world was reset')
                    self._publish_state(markers=True)
                    self._publish_diagnostics()          # the count, at once
                    ok = False
                    continue
                due.step(w.steps)
                # every state that fell due is published with its own stamp, also in a
                # wall-clock tick that had to catch up several steps (a loaded machine):
                # publishing only the last left holes of the stall's length in every state
                # topic of a recording (issue 25 item 5)
                if publish_each and (self.p.lockstep or due.state or due.joints):
                    self._publish_state(due.markers, full=due.state, out=out)
            if publish_each and due.any:
                self._publish_state(due.markers, full=due.state or due.markers, out=out)
        except DIVERGENCES as error:
            # found while reading the state after a step: same handling as in step()
            self.get_logger().error(f'{self.session.recover(error)}; the world was reset')
            self._publish_state(markers=True)
            self._publish_diagnostics()
            ok = False
        return ok

    def _tick(self):
        wall = time.monotonic()
        if self.view is not None:
            self.view.update(self.world, wall)       # never blocks: drawn by another process
        if not self.p.lockstep:
            n = self.session.steps_due(wall)
            if n:
                self._steps(n, wall)
        elif (wall - self._last_command > max(self.p.command_timeout, LOCKSTEP_IDLE)
              and wall - self._last_idle > 1.0 / self.p.state_rate):
            self._last_idle = wall            # no commands: the frozen state, to show life
            again = self.pipe.again()          # the newest message of every topic, again
            if again is None:
                self._publish_state()
            else:
                self._send(again)

    # -- outputs ----------------------------------------------------------------------
    def _publish_state(self, markers=False, full=True, out=None):
        """Publish the state topics (``full=False``: only /clock, joints and tension).

        ``out``: a list that takes the (publisher, message) pairs, in publishing order,
        instead; without it the world's state is out and nothing is held back any more.
        """
        self.due.clear()
        markers = markers and self.pubs['markers'].get_subscription_count() > 0
        items = ((self.pubs[k], m) for k, m in self.messages.build(
            self.world, self.session.clock, self.p.frame_id, full, markers,
            self.p.feedback_gain, self.grasp))
        if out is not None:
            out += items
            return
        self.pipe.clear()
        self._send(items)               # each as soon as it is built

    def _send(self, items):
        """Publish ``(publisher, message)`` items in order (each the newest of its topic)."""
        sent = self.pipe.sent
        for pub, msg in items:
            pub.publish(msg)
            sent(pub, msg)

    def _publish_diagnostics(self):
        publish_status(self, self.pub_diag, 'hand_sim: physics', 'pybullet',
                       *self.status.report(time.monotonic(), self.p.realtime))

    def close(self):
        """Close the viewer and disconnect PyBullet."""
        if self.view is not None:
            self.view.close()
        self.world.close()


def main(args=None):
    """Run the hand_sim node."""
    return run_node(HandSim, args)

"""``hand_sim``: the hand-and-sphere simulator with haptic rendering as a ROS 2 node.

Physics at ``physics_rate`` (1 kHz) in :class:`~graspil_ros.sim.world.World`, driven by
:class:`~graspil_ros.sim.session.SimSession`; this file only wires parameters, topics,
services and timers to them.

Subscribes: ``~/commands`` (std_msgs/Float64MultiArray, 9 efforts in ACTUATORS order, N m),
``~/joint_targets`` (sensor_msgs/JointState, actuator names, rad; PD position control of
equation (4) in the sim), ``~/palm_target`` (geometry_msgs/PoseStamped).
Publishes (stamped in sim time): ``~/joint_states`` (20 JOINTS), ``~/palm_pose``,
``~/object_pose``, ``~/contacts`` (ContactState), ``~/tension`` (GraspTension, thumb-index
first), ``~/fingertip_forces`` (FingertipForceCommand for the CyberGrasp), ``~/markers``
(MarkerArray), ``/clock``, ``/diagnostics``.
Services: ``~/reset`` (Trigger), ``~/set_object`` (SetObject), ``~/pause`` (SetBool),
``~/step`` (Trigger: ``step_count`` steps while paused).
"""

import math
import struct
import time

from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import Point, PoseStamped, Vector3
import numpy as np
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.node import Node
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import ColorRGBA, Float64MultiArray
from std_srvs.srv import SetBool, Trigger
from visualization_msgs.msg import Marker, MarkerArray

from graspil_interfaces.msg import Contact, ContactState, FingertipForceCommand, GraspTension
from graspil_interfaces.srv import SetObject
from graspil_ros.control.servo import SERVO_GAINS, ServoGains
from graspil_ros.grasp import decompose, virtual_linkage_floats
from graspil_ros.hand.chain import palm_columns
from graspil_ros.hand.layout import ACTUATORS, FINGERS, JOINTS, MASTER_JOINT
from graspil_ros.ros import cdr, qos
from graspil_ros.ros.params import declare, Param
from graspil_ros.ros.run import run_node
from graspil_ros.sim.bounds import OBJECT_RANGES
from graspil_ros.sim.haptics import ContactParams
from graspil_ros.sim.session import DIVERGENCES, SessionParams, SimSession
from graspil_ros.sim.viewer import LiveView
from graspil_ros.sim.world import ObjectParams, World, WorldParams

_G = SERVO_GAINS

PARAMS = [
    Param('physics_rate', 1000.0, 'physics steps per second of sim time (1 kHz in the paper)',
          low=100.0, high=10000.0, read_only=True),
    Param('realtime', True, 'lock the simulation to the wall clock (teleoperation); false: '
          'run as fast as possible (reproduction experiments)'),
    Param('tick_period', 0.002, 'wall-clock period of the stepping timer, s', low=0.0005,
          high=0.1),
    Param('max_catch_up', 50, 'most physics steps per tick before the sim falls behind',
          low=1, high=10000),
    Param('fast_batch', 20, 'physics steps per tick when realtime is false', low=1,
          high=10000),
    Param('state_rate', 250.0, 'Hz of sim time for joint_states, poses, contacts, tension, '
          'fingertip_forces and /clock', low=1.0, high=1000.0),
    Param('marker_rate', 20.0, 'Hz of sim time for ~/markers (0 = off)', low=0.0, high=200.0),
    Param('diagnostics_period', 1.0, 'wall seconds between /diagnostics reports', low=0.05,
          high=60.0),
    Param('lockstep', False, 'true: one physics step per accepted effort command on '
          '~/commands, the state published after each (the controller sets the pace, so '
          'scheduling jitter cannot destabilise the loop; sim time stops without commands)'),
    Param('command_timeout', 0.5, 'wall seconds an effort command stays valid; then the hand '
          'holds its posture', low=0.001, high=60.0),
    Param('step_count', 1, 'physics steps per ~/step call (while paused)', low=1,
          high=100000),
    Param('start_paused', False, 'start paused (use ~/pause and ~/step)'),
    Param('frame_id', 'world', 'frame of every pose, point and marker'),
    Param('gui', False, "open PyBullet's OpenGL viewer onto the simulation (needs a display; "
          'sim/viewer.py)', read_only=True),
    Param('gui_rate', 30.0, 'Hz of wall time the viewer draws at', low=1.0, high=120.0,
          read_only=True),
    Param('feedback_gain', 1.0, 'scale from rendered fingertip force to the CyberGrasp '
          'command', low=0.0, high=10.0),
    # the sphere: ranges from the one table ~/set_object and ObjectParams.check use too
    *(Param(f'object.{k}', float(getattr(ObjectParams(), k)), f'{text}, {unit or "-"}',
            low=low, high=high) for k, (low, high, unit, text) in OBJECT_RANGES.items()),
    Param('haptics.c_f', 2000.0, 'fingertip-proxy spring c_f, N/m', low=1.0, high=1e6),
    Param('haptics.d_f', 3.0, 'fingertip-sphere damper d_f, N s/m', low=0.0, high=1e3),
    Param('haptics.sliding_ratio', 0.8, 'sliding / static friction mu_k / mu_s', low=0.0,
          high=1.0),
    Param('haptics.ground_damping', 40.0, 'sphere-ground tangential damping, N s/m',
          low=0.0, high=1e5),
    Param('haptics.mu_ground', 0.6, 'sphere-ground Coulomb limit', low=0.0, high=10.0),
    Param('haptics.max_penetration', 0.02, 'fingertip depth taken as a blow-up, m',
          low=1e-4, high=1.0),
    Param('servo.kp', _G.kp, 'servo K_p of the thumb and index joints for ~/joint_targets '
          '(equation (4); the reproduction controller uses the same), N m/rad', low=0.0,
          high=100.0),
    Param('servo.kd', _G.kd, 'servo K_d of the thumb and index joints, N m s/rad', low=0.0,
          high=10.0),
    Param('servo.kp_rest', _G.kp_rest, 'servo K_p of the other fingers, N m/rad', low=0.0,
          high=100.0),
    Param('servo.kd_rest', _G.kd_rest, 'servo K_d of the other fingers, N m s/rad', low=0.0,
          high=10.0),
    Param('palm_start', [0.0], 'palm start position [x, y, z] in m; [0.0] = hover over the '
          'sphere with the fingers open'),
    Param('posture_start', [0.0] * 9, 'actuator positions at start and reset, rad, '
          'ACTUATORS order'),
]


#: Parameters for torque control from another process (controller, tests, demo):
#: lock-step stepping, and an effort command older than 5 ms is not reapplied.
LOCKSTEP_PARAMS = {'lockstep': True, 'command_timeout': 0.005, 'marker_rate': 0.0}

#: Lock-step: wall seconds one timer tick keeps taking commands itself (then the executor
#: serves the services), and the command gap after which the frozen state is republished.
LOCKSTEP_SLICE = 0.02
LOCKSTEP_IDLE = 0.02


def _stamp(t):
    sec = int(math.floor(t))
    return Time(sec=sec, nanosec=int((t - sec) * 1e9))


def _time(sec, nanosec):
    return Time(sec=sec, nanosec=nanosec)


def _point(v):
    return Point(x=float(v[0]), y=float(v[1]), z=float(v[2]))


def _vec(v):
    return Vector3(x=float(v[0]), y=float(v[1]), z=float(v[2]))


def _pose(stamp, frame, pos, orn):
    msg = PoseStamped()
    msg.header.stamp, msg.header.frame_id = stamp, frame
    msg.pose.position = _point(pos)
    o = msg.pose.orientation
    o.x, o.y, o.z, o.w = (float(v) for v in orn)
    return msg


class HandSim(Node):
    """The simulator node; see the module docstring."""

    def __init__(self):
        super().__init__('hand_sim')
        self.p = p = declare(self, PARAMS)
        obj = ObjectParams(radius=p.object_radius, mass=p.object_mass,
                           stiffness=p.object_stiffness, damping=p.object_damping,
                           friction=p.object_friction)
        err = obj.check()
        if err:
            raise ValueError(f'object: {err}')
        contact = ContactParams(c_f=p.haptics_c_f, d_f=p.haptics_d_f,
                                sliding_ratio=p.haptics_sliding_ratio,
                                ground_damping=p.haptics_ground_damping,
                                mu_ground=p.haptics_mu_ground,
                                max_penetration=p.haptics_max_penetration)
        self.world = World(obj, WorldParams(dt=1.0 / p.physics_rate, contact=contact))
        reset = {}
        if len(p.palm_start) == 3:
            reset['palm_position'] = tuple(p.palm_start)
        elif list(p.palm_start) != [0.0]:
            raise ValueError('palm_start must be [x, y, z] or [0.0]')
        if len(p.posture_start) != 9 or not all(math.isfinite(v) for v in p.posture_start):
            raise ValueError('posture_start needs 9 finite values (ACTUATORS order)')
        reset['q_act'] = tuple(p.posture_start)
        self.session = SimSession(self.world, SessionParams(
            realtime=p.realtime, max_catch_up=p.max_catch_up, fast_batch=p.fast_batch,
            command_timeout=p.command_timeout,
            servo=ServoGains(p.servo_kp, p.servo_kd, p.servo_kp_rest, p.servo_kd_rest)),
            reset_kwargs=reset)
        self.session.paused = p.start_paused
        self._state_every = max(1, round(p.physics_rate / p.state_rate))
        self._marker_every = (max(1, round(p.physics_rate / p.marker_rate))
                              if p.marker_rate > 0 else 0)
        self._effort = [0.0] * 20
        self._js = JointState()                  # reused: the names are set once
        self._js.name = list(JOINTS)
        self._js_names = None                    # lock-step: the serialized names
        self._master_rows = [JOINTS.index(MASTER_JOINT[a]) for a in ACTUATORS]
        self._rtf = (time.monotonic(), self.session.clock, 0.0)
        self._due_state = self._due_markers = False
        self._last_command = self._last_idle_publish = 0.0
        # interfaces
        self.pub_joints = self.create_publisher(JointState, '~/joint_states', qos.SENSOR)
        self.pub_palm = self.create_publisher(PoseStamped, '~/palm_pose', qos.SENSOR)
        self.pub_object = self.create_publisher(PoseStamped, '~/object_pose', qos.SENSOR)
        self.pub_forces = self.create_publisher(FingertipForceCommand, '~/fingertip_forces',
                                                qos.SENSOR)
        self.pub_contacts = self.create_publisher(ContactState, '~/contacts', qos.RELIABLE)
        self.pub_tension = self.create_publisher(GraspTension, '~/tension', qos.RELIABLE)
        self.pub_markers = self.create_publisher(MarkerArray, '~/markers', 10)
        self.pub_clock = self.create_publisher(Clock, '/clock', 10)
        self.pub_diag = self.create_publisher(DiagnosticArray, '/diagnostics', qos.RELIABLE)
        self._sub_commands = self.create_subscription(
            Float64MultiArray, '~/commands', self._on_commands, qos.COMMANDS)
        self._waitset = _rclpy.WaitSet(1, 0, 0, 0, 0, 0, self.context.handle) \
            if p.lockstep else None
        self.create_subscription(JointState, '~/joint_targets', self._on_targets, qos.SENSOR)
        self._sub_palm = self.create_subscription(PoseStamped, '~/palm_target', self._on_palm,
                                                  qos.SENSOR)
        self.create_service(Trigger, '~/reset', self._srv_reset)
        self.create_service(SetObject, '~/set_object', self._srv_set_object)
        self.create_service(SetBool, '~/pause', self._srv_pause)
        self.create_service(Trigger, '~/step', self._srv_step)
        self.view = LiveView(self.world, rate=p.gui_rate) if p.gui else None
        self.create_timer(p.tick_period if p.realtime else 0.0, self._tick)
        self.create_timer(p.diagnostics_period, self._publish_diagnostics)
        self._publish_state(markers=True)
        pacing = ('lock-step (one step per command)' if p.lockstep else
                  'wall-clock locked' if p.realtime else 'as fast as possible')
        self.get_logger().info(
            f'hand_sim: {p.physics_rate:g} Hz physics, '
            f'{pacing}, sphere r = '
            f'{obj.radius} m, m = {obj.mass} kg, mu = {obj.friction}')

    # -- inputs -----------------------------------------------------------------------
    def _on_commands(self, msg):
        now = time.monotonic()
        ok, reason = self.session.command_efforts(msg.data, now)
        if not ok:
            self.get_logger().warning(f'rejected command: {reason}',
                                      throttle_duration_sec=1.0)
        elif self.p.lockstep and not self.session.paused:
            self._last_command = now
            try:
                self._one_step(now)
                self._publish_state(markers=self._due_markers, full=self._due_state)
            except DIVERGENCES as error:
                self.get_logger().error(f'{self.session.recover(error)}; the world was reset')
                self._publish_state(markers=True)
                self._publish_diagnostics()
            self._due_state = self._due_markers = False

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
            self._publish_state(markers=True)
            self.get_logger().info(response.message)
        return response

    def _srv_pause(self, request, response):
        self.session.set_paused(request.data)
        response.success = True
        response.message = 'paused' if request.data else 'running'
        return response

    def _srv_step(self, request, response):
        if not self.session.paused:
            response.success = False
            response.message = 'not paused: call ~/pause with data=true first'
            return response
        now = time.monotonic()
        for _ in range(self.p.step_count):
            self._one_step(now)
        self._publish_state(markers=True)
        response.success = True
        response.message = f'stepped {self.p.step_count}; sim time {self.session.clock:.4f} s'
        return response

    # -- stepping ---------------------------------------------------------------------
    def _one_step(self, wall):
        s = self.session
        blown = s.step(wall)
        if blown:
            self.get_logger().error(f'{blown}; the world was reset')
            self._publish_state(markers=True)
            self._publish_diagnostics()          # the count, at once
            return
        steps = self.world.steps
        if steps % self._state_every == 0:
            self._due_state = True
        if self._marker_every and steps % self._marker_every == 0:
            self._due_markers = True

    def _tick(self):
        wall = time.monotonic()
        if self.view is not None:
            self.view.update(self.world, wall)       # never blocks: drawn by another process
        if self.p.lockstep:
            self._lockstep_slice(wall)
            return
        n = self.session.steps_due(wall)
        if not n:
            return
        self._due_state = self._due_markers = False
        try:
            for _ in range(n):
                self._one_step(wall)
                if not self.p.realtime and self._due_state:
                    self._publish_state(markers=self._due_markers)
                    self._due_state = self._due_markers = False
            if self._due_state or self._due_markers:
                self._publish_state(markers=self._due_markers)
        except DIVERGENCES as error:
            # found while reading the state after a step: same handling as in step()
            self.get_logger().error(f'{self.session.recover(error)}; the world was reset')
            self._publish_state(markers=True)
            self._publish_diagnostics()

    def _lockstep_slice(self, start):
        """Lock-step: take and answer commands for up to LOCKSTEP_SLICE, then return.

        Each command is handled as :meth:`_on_commands` (one step, the state published)
        as soon as it arrives, after any palm target that came before it: the tick waits
        on the commands subscription in an rcl wait set, with no executor round per
        command. While no command comes for
        LOCKSTEP_IDLE, the (frozen) state is republished at ``state_rate``, so that a
        controller sees the simulator alive.
        """
        end = start + LOCKSTEP_SLICE
        sub, ws = self._sub_commands, self._waitset
        palm = self._sub_palm
        idle = max(self.p.command_timeout, LOCKSTEP_IDLE)
        while True:
            while True:
                try:
                    # the palm target first: a controller sends it before the command
                    while True:
                        with palm.handle:
                            target = palm.handle.take_message(palm.msg_type, False)
                        if target is None:
                            break
                        self._on_palm(target[0])
                    with sub.handle:
                        info = sub.handle.take_message(sub.msg_type, False)
                except Exception:  # noqa: BLE001 - handles destroyed at shutdown
                    return
                if info is None:
                    break
                self._on_commands(info[0])
            wall = time.monotonic()
            if (wall - self._last_command > idle
                    and wall - self._last_idle_publish > 1.0 / self.p.state_rate):
                self._last_idle_publish = wall
                self._publish_state()
            if wall >= end or self.session.paused:
                return
            try:
                with sub.handle:
                    ws.clear_entities()
                    ws.add_subscription(sub.handle)
                    ws.wait(int(min(end - wall, 1.0 / self.p.state_rate) * 1e9))
            except Exception:  # noqa: BLE001
                return

    # -- outputs ----------------------------------------------------------------------
    def _publish_state(self, markers=False, full=True):
        """Publish the state topics (``full=False``: only /clock, joints and tension).

        In lock-step the torque loop needs joints and tension after every step; the rest
        goes out at ``state_rate`` like in the other stepping modes.
        """
        if self.p.lockstep:
            self._publish_state_raw(markers, full)
            return
        w, frame = self.world, self.p.frame_id
        stamp = _stamp(self.session.clock)
        self.pub_clock.publish(Clock(clock=stamp))
        js = self._js
        js.header.stamp = stamp
        js.position = w.joint_positions().tolist()
        js.velocity = w.joint_velocities().tolist()
        effort = self._effort
        for r, t in zip(self._master_rows, w.torques):
            effort[r] = float(t)
        js.effort = effort
        self.pub_joints.publish(js)
        if not full:
            self.pub_tension.publish(self._tension_fast(stamp, frame))
            return
        contacts = w.contacts()
        self.pub_palm.publish(_pose(stamp, frame, *w.palm_pose()))
        self.pub_object.publish(_pose(stamp, frame, *w.object_pose()))
        cs = ContactState()
        cs.header.stamp, cs.header.frame_id = stamp, frame
        for c in contacts:
            m = Contact(finger=c.finger, in_contact=bool(c.in_contact), sliding=bool(c.sliding),
                        point=_point(c.point), proxy_position=_point(c.proxy),
                        normal=_vec(c.normal), normal_force=float(c.normal_force),
                        friction_force=_vec(c.friction_force), force=_vec(c.force))
            cs.contacts.append(m)
        cs.ground_force = float(w.ground_force[2])
        cs.object_on_ground = cs.ground_force > 0.0
        self.pub_contacts.publish(cs)
        self.pub_tension.publish(self._tension_msg(stamp, frame, contacts))
        ff = FingertipForceCommand()
        ff.header.stamp, ff.header.frame_id = stamp, frame
        ff.finger_names = list(FINGERS)
        ff.forces = [float(self.p.feedback_gain * np.linalg.norm(c.force)) for c in contacts]
        self.pub_forces.publish(ff)
        if markers and self.pub_markers.get_subscription_count():
            self.pub_markers.publish(self._markers(stamp, frame, contacts))

    def _publish_state_raw(self, markers, full):
        """Lock-step: :meth:`_publish_state`'s messages, serialized with :mod:`..ros.cdr`.

        The same topics, fields and values; the bytes are built directly (rclpy would
        first build and convert a Python object per Point and Vector3, ~0.4 ms for the
        full state), and published as serialized messages.
        """
        w, frame = self.world, self.p.frame_id
        t = self.session.clock
        sec = int(math.floor(t))
        nsec = int((t - sec) * 1e9)
        clock = cdr.Writer()
        clock.u32(sec)           # builtin_interfaces/Time: int32 sec (>= 0 here), nanosec
        clock.u32(nsec)
        self.pub_clock.publish(clock.data())
        effort = self._effort
        for r, tau in zip(self._master_rows, w.torques):
            effort[r] = float(tau)
        if self._js_names is None:
            names = cdr.Writer(b'')
            names.strings(list(JOINTS))
            self._js_names = names.data()
        js = cdr.Writer()
        js.stamp(sec, nsec, '')
        js._align(4)                        # the names block was built from a 4-aligned start
        js.buf += self._js_names
        js.doubles(w.joint_positions().tolist())
        js.doubles(w.joint_velocities().tolist())
        js.doubles(effort)
        self.pub_joints.publish(js.data())
        if not full:
            self.pub_tension.publish(self._tension_raw(sec, nsec, frame))
            return
        contacts = w.contacts()
        for pub, (pos, orn) in ((self.pub_palm, w.palm_pose()),
                                (self.pub_object, w.object_pose())):
            msg = cdr.Writer()
            msg.stamp(sec, nsec, frame)
            msg.vec3(pos.tolist())
            msg.buf += struct.pack('<4d', *orn.tolist())
            pub.publish(msg.data())
        cs = cdr.Writer()
        cs.stamp(sec, nsec, frame)
        cs.u32(len(contacts))
        for c in contacts:
            cs.string(c.finger)
            cs.boolean(c.in_contact)
            cs.boolean(c.sliding)
            cs.vec3(c.point.tolist())
            cs.vec3(c.proxy.tolist())
            cs.vec3(c.normal.tolist())
            cs.double(float(c.normal_force))
            cs.vec3(c.friction_force.tolist())
            cs.vec3(c.force.tolist())
        ground = float(w.ground_force[2])
        cs.boolean(ground > 0.0)
        cs.double(ground)
        self.pub_contacts.publish(cs.data())
        self.pub_tension.publish(self._tension_raw(sec, nsec, frame))
        ff = cdr.Writer()
        ff.stamp(sec, nsec, frame)
        ff.strings(list(FINGERS))
        ff.doubles([float(self.p.feedback_gain * np.linalg.norm(c.force)) for c in contacts])
        self.pub_forces.publish(ff.data())
        if markers and self.pub_markers.get_subscription_count():
            self.pub_markers.publish(self._markers(_stamp(t), frame, contacts))

    def _tension_raw(self, sec, nsec, frame):
        """Return :meth:`_tension_fast`'s GraspTension serialized (E^+ path: rclpy's)."""
        if any(pr.in_contact for pr in self.world.proxies[2:]):
            from rclpy.serialization import serialize_message
            return serialize_message(self._tension_msg(_time(sec, nsec), frame,
                                                       self.world.contacts()))
        sig, e, f_ext = self._two_contact()
        ex, ey, ez = e
        m = cdr.Writer()
        m.stamp(sec, nsec, frame)
        m.strings(('thumb',))
        m.strings(('index',))
        m.doubles((sig,))
        m.vec3s((e,))
        m.vec3(f_ext)
        m.strings(('thumb', 'index'))
        m.vec3s(((sig * ex, sig * ey, sig * ez), (-sig * ex, -sig * ey, -sig * ez)))
        return m.data()

    def _two_contact(self):
        """Thumb-index sigma, unit e12 and the external force from the proxies (floats)."""
        w = self.world
        a, b = w.proxies[0], w.proxies[1]
        if a.in_contact and b.in_contact:
            pa, pb = a.point, b.point
        else:
            tips = w.fingertip_positions()
            pa = a.point if a.in_contact else tips[0].tolist()
            pb = b.point if b.in_contact else tips[1].tolist()
        fa = a.force if a.in_contact else (0.0, 0.0, 0.0)
        fb = b.force if b.in_contact else (0.0, 0.0, 0.0)
        # the proxies hold the forces on the fingertips; the object gets their negatives
        f1, f2 = (-fa[0], -fa[1], -fa[2]), (-fb[0], -fb[1], -fb[2])
        sigma, e12 = virtual_linkage_floats(pa, pb, f1, f2)
        return sigma, e12, (float(f1[0] + f2[0]), float(f1[1] + f2[1]), float(f1[2] + f2[2]))

    def _tension_fast(self, stamp, frame):
        """Return the GraspTension of :meth:`_tension_msg`, from the proxies on floats.

        The lock-step path runs this after every step. While no finger but thumb and
        index touches (the precision grasp) it is section IV's two-contact linkage on
        floats; with any other finger on the sphere it is :meth:`_tension_msg` (E^+).
        A fingertip that does not touch is taken where it is now (``World.contacts()``
        reports it as rendered before the last step); sigma is 0 then either way.
        """
        w = self.world
        if any(pr.in_contact for pr in w.proxies[2:]):
            return self._tension_msg(stamp, frame, w.contacts())
        sig, (ex, ey, ez), f_ext = self._two_contact()
        msg = GraspTension()
        msg.header.stamp, msg.header.frame_id = stamp, frame
        msg.link_a, msg.link_b = ['thumb'], ['index']
        msg.sigma = [sig]
        msg.e12 = [Vector3(x=ex, y=ey, z=ez)]
        msg.finger_names = ['thumb', 'index']
        msg.internal_forces = [Vector3(x=sig * ex, y=sig * ey, z=sig * ez),
                               Vector3(x=-sig * ex, y=-sig * ey, z=-sig * ez)]
        msg.external_force = _vec(f_ext)
        return msg

    def _tension_msg(self, stamp, frame, contacts):
        w = self.world
        d = w.tension(('thumb', 'index'))
        msg = GraspTension()
        msg.header.stamp, msg.header.frame_id = stamp, frame
        msg.link_a, msg.link_b = ['thumb'], ['index']
        msg.sigma = [float(d.sigma[0])]
        msg.e12 = [_vec(d.e12[0])]
        msg.finger_names = ['thumb', 'index']
        msg.internal_forces = [_vec(f) for f in d.internal_forces]
        touching = [c for c in contacts if c.in_contact]
        f_ext = -sum((c.force for c in touching), np.zeros(3))
        msg.external_force = _vec(f_ext)
        if len(touching) >= 3:        # more virtual links: grasp description matrix E^+
            names = [c.finger for c in touching]
            n = decompose([c.point for c in touching], [-c.force for c in touching])
            for (a, b), e, s in zip(n.links, n.e12, n.sigma):
                if {names[a], names[b]} != {'thumb', 'index'}:
                    msg.link_a.append(names[a])
                    msg.link_b.append(names[b])
                    msg.sigma.append(float(s))
                    msg.e12.append(_vec(e))
            msg.finger_names = names
            msg.internal_forces = [_vec(f) for f in n.internal_forces]
        return msg

    def _markers(self, stamp, frame, contacts):
        w = self.world
        out = MarkerArray()

        def marker(ns, mid, kind, rgba, scale):
            m = Marker()
            m.header.stamp, m.header.frame_id = stamp, frame
            m.ns, m.id, m.type, m.action = ns, mid, kind, Marker.ADD
            m.pose.orientation.w = 1.0
            m.scale = _vec(scale)
            m.color = ColorRGBA(r=rgba[0], g=rgba[1], b=rgba[2], a=rgba[3])
            out.markers.append(m)
            return m

        pos, orn = w.object_pose()
        d = 2 * w.obj.radius
        m = marker('object', 0, Marker.SPHERE, (0.2, 0.45, 0.85, 0.8), (d, d, d))
        m.pose = _pose(stamp, frame, pos, orn).pose
        ppos, porn = w.palm_pose()
        sx, sy, sz = w.kin.palm_size
        m = marker('palm', 0, Marker.CUBE, (0.55, 0.57, 0.62, 1.0), (sx, sy, sz))
        R = np.array(palm_columns(porn)).T      # columns -> matrix
        m.pose = _pose(stamp, frame, ppos + R @ np.array([sx / 2, 0, 0]), porn).pose
        bones = marker('fingers', 0, Marker.LINE_LIST, (0.8, 0.8, 0.84, 1.0), (0.012, 0, 0))
        joints = marker('joints', 0, Marker.SPHERE_LIST, (0.3, 0.3, 0.35, 1.0),
                        (0.014, 0.014, 0.014))
        for pts in w.finger_points():
            for a, b in zip(pts[:-1], pts[1:]):
                bones.points += [_point(a), _point(b)]
            joints.points += [_point(q) for q in pts[1:-1]]
        r = 2 * w.kin.fingertip_radius
        tips = marker('fingertips', 0, Marker.SPHERE_LIST, (0.85, 0.35, 0.25, 1.0), (r, r, r))
        tips.points = [_point(t) for t in w.fingertip_positions()]
        prox = marker('proxies', 0, Marker.SPHERE_LIST, (0.9, 0.1, 0.1, 1.0),
                      (0.008, 0.008, 0.008))
        prox.points = [_point(c.proxy) for c in contacts if c.in_contact]
        for k, c in enumerate(contacts):
            a = marker('forces', k, Marker.ARROW, (0.95, 0.8, 0.1, 1.0), (0.003, 0.006, 0.01))
            if not c.in_contact:
                a.action = Marker.DELETE
                continue
            a.points = [_point(c.point), _point(c.point - 0.02 * c.force)]  # on the object
        return out

    def _publish_diagnostics(self):
        s, w = self.session, self.world
        now = time.monotonic()
        t0, c0, _ = self._rtf
        rtf = (s.clock - c0) / max(now - t0, 1e-9)
        self._rtf = (now, s.clock, rtf)
        status = DiagnosticStatus(name='hand_sim: physics', hardware_id='pybullet')
        level, msg = DiagnosticStatus.OK, 'running'
        if s.paused:
            msg = 'paused'
        if s.rejected:
            level, msg = DiagnosticStatus.WARN, f'{msg}; rejected commands: {s.rejected_reason}'
        if s.blowups:
            level, msg = DiagnosticStatus.WARN, f'{msg}; last blow-up: {s.last_blowup}'
        status.level, status.message = level, msg
        values = {
            'sim_time': f'{s.clock:.3f}', 'real_time_factor': f'{rtf:.2f}',
            'steps': str(w.steps), 'mode': s.mode, 'paused': str(s.paused),
            'realtime': str(self.p.realtime), 'rejected_commands': str(s.rejected),
            'last_rejection': s.rejected_reason, 'clamped_values': str(s.clamped),
            'saturated_steps': str(w.saturated),
            'blowups': str(s.blowups), 'last_blowup': s.last_blowup,
            'overruns': str(s.overruns), 'command_timeouts': str(s.timeouts),
            'command_age': f'{s.command_age(now):.3f}',
            'object_radius': f'{w.obj.radius:g}', 'object_mass': f'{w.obj.mass:g}',
            'object_stiffness': f'{w.obj.stiffness:g}', 'object_friction': f'{w.obj.friction:g}',
            'sigma': f'{w.sigma():.4f}',
        }
        status.values = [KeyValue(key=k, value=v) for k, v in values.items()]
        arr = DiagnosticArray()
        arr.header.stamp = self.get_clock().now().to_msg()
        arr.status = [status]
        self.pub_diag.publish(arr)

    def close(self):
        """Close the viewer and disconnect PyBullet."""
        if self.view is not None:
            self.view.close()
        self.world.close()


def main(args=None):
    """Run the hand_sim node."""
    return run_node(HandSim, args)


"""Messages of the simulator's state built for publishing (rclpy's, or the generated codec's)."""

from array import array
import math
from typing import Any, Iterator

from builtin_interfaces.msg import Time
import numpy as np
from rclpy.serialization import serialize_message
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState

from graspil_interfaces.msg import ContactState, FingertipForceCommand, GraspTension
from graspil_ros.bags import cdr
from graspil_ros.hand.layout import ACTUATORS, FINGERS, GraspType, JOINTS, MASTER_JOINT, PINCH
from graspil_ros.ros import codec
from graspil_ros.ros.markers import pose, world_markers
from graspil_ros.ros.markers import vector as _vector
from graspil_ros.sim.grasp_state import tension_report

_encode_contacts = None


def doubles(values):
    """Return float64 ``values`` (an array or a list) as the ``array('d')`` a message field keeps.

    rclpy's setter of a ``float64[]`` field takes an ``array('d')`` as it is; a list is
    checked element by element in Python first.
    """
    return array('d', np.asarray(values, float).tobytes())


def grasp_tension(report, stamp, frame):
    """Return the GraspTension of a :class:`~graspil_ros.sim.grasp_state.TensionReport`.

    rclpy's message: the generated codec's build and encode measured 1.16-1.74x faster
    (``bench/controller_bench.py``, codec table, ``GraspTension encode``; below 1.5x in one
    of five measurements), not reliably the 1.5x that would justify it; it decodes the message
    (1.6-2.1x).
    """
    msg = GraspTension(link_a=report.link_a, link_b=report.link_b, sigma=report.sigma,
                       e12=[_vector(e) for e in report.e12], finger_names=report.finger_names,
                       internal_forces=[_vector(f) for f in report.internal_forces],
                       external_force=_vector(report.external_force))
    msg.header.stamp, msg.header.frame_id = stamp, frame
    return msg


def _header(g, stamp, frame):
    return g['std_msgs/msg/Header'](stamp=g['builtin_interfaces/msg/Time'](
        sec=stamp.sec, nanosec=stamp.nanosec), frame_id=frame)


def contact_state(stamp, frame, contacts, ground_force):
    """Return the serialized ContactState of ``World.contacts()``.

    Built with the generated codec: ros/codec.py measured rclpy's path >= 1.5x slower.
    """
    global _encode_contacts
    if _encode_contacts is None:
        _encode_contacts = codec.encoder(ContactState)
    g = codec.generated_types()
    P, V = g['geometry_msgs/msg/Point'], g['geometry_msgs/msg/Vector3']
    contact = g['graspil_interfaces/msg/Contact']
    header = _header(g, stamp, frame)
    return _encode_contacts(g['graspil_interfaces/msg/ContactState'](
        header=header, contacts=[contact(
            finger=c.finger, in_contact=bool(c.in_contact), sliding=bool(c.sliding),
            point=P(*c.point.tolist()), proxy_position=P(*c.proxy.tolist()),
            normal=V(*c.normal.tolist()), normal_force=float(c.normal_force),
            friction_force=V(*c.friction_force.tolist()), force=V(*c.force.tolist()))
            for c in contacts], object_on_ground=ground_force > 0.0, ground_force=ground_force))


def stamp(t: float) -> Time:
    """Return simulated time ``t`` (s) as a builtin_interfaces/Time."""
    sec = int(math.floor(t))
    return Time(sec=sec, nanosec=int((t - sec) * 1e9))


class SimState:
    """hand_sim's state topics of one step, in publishing order (its one path).

    :meth:`build` yields ``(topic key, message)``, each as soon as it is built, so a node
    that publishes while iterating sends the first before the next is computed. The order
    is what a lock-step controller needs first: ``joint_states``, ``tension`` (it answers
    on those two), then (full) ``palm_pose``, ``object_pose``, ``contacts`` and
    ``fingertip_forces`` (it keeps them for the coming periods, as between two full
    states), ``clock``, and ``markers`` if asked.

    The three messages of every step (``joint_states``, ``tension``, ``clock``) come
    serialized, written in place into a message rclpy serialized once
    (:class:`graspil_ros.bags.cdr.Template`: rclpy's own bytes for the same values, a
    fraction of its cost to build and publish: ``bench/controller_bench.py``'s codec
    table); the rest are messages (or bytes, ``contacts``) as before. Bytes are immutable:
    a pipelined lock-step may hold one step's while the one before is sent again.
    """

    def __init__(self) -> None:
        self._js = cdr.joint_state_template(serialize_message(JointState(
            name=list(JOINTS), position=[0.0] * len(JOINTS), velocity=[0.0] * len(JOINTS),
            effort=[0.0] * len(JOINTS))))
        self._effort = np.zeros(len(JOINTS))
        self._rows = np.array([JOINTS.index(MASTER_JOINT[a]) for a in ACTUATORS])
        self._clock = cdr.clock_template(serialize_message(Clock()))
        self._tension = {}             # (frame, links, fingers) -> its GraspTension template

    def _tension_bytes(self, report, t, frame):
        key = (frame, tuple(report.link_a), tuple(report.link_b), tuple(report.finger_names))
        template = self._tension.get(key)
        if template is None:
            template = self._tension[key] = cdr.grasp_tension_template(
                serialize_message(grasp_tension(report, t, frame)))
        return template.write((t.sec, t.nanosec), sigma=report.sigma, e12=report.e12,
                              internal_forces=report.internal_forces,
                              external_force=report.external_force)

    def build(self, w: Any, clock: float, frame: str, full: bool = True,
              markers: bool = False, feedback_gain: float = 1.0,
              grasp: GraspType = PINCH) -> Iterator[tuple[str, Any]]:
        """Yield the messages of World ``w``'s state at simulated time ``clock`` (s).

        ``full=False``: joints, tension and /clock only. ``feedback_gain`` scales the
        fingertip force (N) into the CyberGrasp command. ``grasp``: whose L links the
        tension carries. The world must not step until the last one is taken.
        """
        t = stamp(clock)
        sec = (t.sec, t.nanosec)
        self._effort[self._rows] = w.torques
        yield 'joint_states', self._js.write(sec, position=w.joint_positions(),
                                             velocity=w.joint_velocities(),
                                             effort=self._effort)
        yield 'tension', self._tension_bytes(tension_report(w, grasp), t, frame)
        if full:
            yield 'palm_pose', pose(t, frame, *w.palm_pose())
            yield 'object_pose', pose(t, frame, *w.object_pose())
            contacts = w.contacts()
            yield 'contacts', contact_state(t, frame, contacts, float(w.ground_force[2]))
            ff = FingertipForceCommand(finger_names=list(FINGERS), forces=[
                float(feedback_gain * np.linalg.norm(c.force)) for c in contacts])
            ff.header.stamp, ff.header.frame_id = t, frame
            yield 'fingertip_forces', ff
        yield 'clock', self._clock.write(sec)
        if full and markers:
            yield 'markers', world_markers(w, t, frame, contacts)

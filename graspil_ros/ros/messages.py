"""Messages of the simulator's state built for publishing (rclpy's, or the generated codec's)."""

from array import array

import numpy as np

from graspil_interfaces.msg import ContactState, GraspTension
from graspil_ros.ros import codec
from graspil_ros.ros.markers import vector as _vector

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

"""Messages of the simulator's state built for publishing (rclpy's, or the generated codec's)."""

from graspil_interfaces.msg import ContactState, GraspTension
from graspil_ros.ros import codec
from graspil_ros.ros.markers import vector

_encode_contacts = None


def grasp_tension(report, stamp, frame):
    """Return the GraspTension of a :class:`graspil_ros.sim.grasp_state.TensionReport`."""
    msg = GraspTension(link_a=report.link_a, link_b=report.link_b, sigma=report.sigma,
                       e12=[vector(e) for e in report.e12], finger_names=report.finger_names,
                       internal_forces=[vector(f) for f in report.internal_forces],
                       external_force=vector(report.external_force))
    msg.header.stamp, msg.header.frame_id = stamp, frame
    return msg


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
    header = g['std_msgs/msg/Header'](stamp=g['builtin_interfaces/msg/Time'](
        sec=stamp.sec, nanosec=stamp.nanosec), frame_id=frame)
    return _encode_contacts(g['graspil_interfaces/msg/ContactState'](
        header=header, contacts=[contact(
            finger=c.finger, in_contact=bool(c.in_contact), sliding=bool(c.sliding),
            point=P(*c.point.tolist()), proxy_position=P(*c.proxy.tolist()),
            normal=V(*c.normal.tolist()), normal_force=float(c.normal_force),
            friction_force=V(*c.friction_force.tolist()), force=V(*c.force.tolist()))
            for c in contacts], object_on_ground=ground_force > 0.0, ground_force=ground_force))

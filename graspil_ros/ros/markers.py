"""RViz markers of the simulated hand and sphere (visualization_msgs/MarkerArray)."""

from geometry_msgs.msg import Point, PoseStamped, Vector3
import numpy as np
from std_msgs.msg import ColorRGBA
from visualization_msgs.msg import Marker, MarkerArray

from graspil_ros.hand.chain import palm_columns


def point(v):
    """Return a geometry_msgs/Point of a 3-sequence."""
    return Point(x=float(v[0]), y=float(v[1]), z=float(v[2]))


def vector(v):
    """Return a geometry_msgs/Vector3 of a 3-sequence."""
    return Vector3(x=float(v[0]), y=float(v[1]), z=float(v[2]))


def pose(stamp, frame, pos, orn):
    """Return a PoseStamped of a position (3,) and a quaternion (x, y, z, w)."""
    msg = PoseStamped()
    msg.header.stamp, msg.header.frame_id = stamp, frame
    msg.pose.position = point(pos)
    o = msg.pose.orientation
    o.x, o.y, o.z, o.w = (float(v) for v in orn)
    return msg


def world_markers(w, stamp, frame, contacts):
    """Return the MarkerArray of world ``w``.

    Sphere, palm, finger bones and joints, fingertips, proxies and the contact forces
    (arrows on the object).
    """
    out = MarkerArray()

    def marker(ns, mid, kind, rgba, scale):
        m = Marker()
        m.header.stamp, m.header.frame_id = stamp, frame
        m.ns, m.id, m.type, m.action = ns, mid, kind, Marker.ADD
        m.pose.orientation.w = 1.0
        m.scale = vector(scale)
        m.color = ColorRGBA(r=rgba[0], g=rgba[1], b=rgba[2], a=rgba[3])
        out.markers.append(m)
        return m

    pos, orn = w.objectpose()
    d = 2 * w.obj.radius
    m = marker('object', 0, Marker.SPHERE, (0.2, 0.45, 0.85, 0.8), (d, d, d))
    m.pose = pose(stamp, frame, pos, orn).pose
    ppos, porn = w.palmpose()
    sx, sy, sz = w.kin.palm_size
    m = marker('palm', 0, Marker.CUBE, (0.55, 0.57, 0.62, 1.0), (sx, sy, sz))
    R = np.array(palm_columns(porn)).T      # columns -> matrix
    m.pose = pose(stamp, frame, ppos + R @ np.array([sx / 2, 0, 0]), porn).pose
    bones = marker('fingers', 0, Marker.LINE_LIST, (0.8, 0.8, 0.84, 1.0), (0.012, 0, 0))
    joints = marker('joints', 0, Marker.SPHERE_LIST, (0.3, 0.3, 0.35, 1.0),
                    (0.014, 0.014, 0.014))
    for pts in w.finger_points():
        for a, b in zip(pts[:-1], pts[1:]):
            bones.points += [point(a), point(b)]
        joints.points += [point(q) for q in pts[1:-1]]
    r = 2 * w.kin.fingertip_radius
    tips = marker('fingertips', 0, Marker.SPHERE_LIST, (0.85, 0.35, 0.25, 1.0), (r, r, r))
    tips.points = [point(t) for t in w.fingertip_positions()]
    prox = marker('proxies', 0, Marker.SPHERE_LIST, (0.9, 0.1, 0.1, 1.0),
                  (0.008, 0.008, 0.008))
    prox.points = [point(c.proxy) for c in contacts if c.in_contact]
    for k, c in enumerate(contacts):
        a = marker('forces', k, Marker.ARROW, (0.95, 0.8, 0.1, 1.0), (0.003, 0.006, 0.01))
        if not c.in_contact:
            a.action = Marker.DELETE
            continue
        a.points = [point(c.point), point(c.point - 0.02 * c.force)]  # on the object
    return out


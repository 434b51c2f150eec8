"""The simulator's state messages, serialized for publishing (bags/cdr.py templates of rclpy's)."""

from typing import Any, Iterator

from builtin_interfaces.msg import Time
import numpy as np
from rclpy.serialization import serialize_message
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import Header

from graspil_interfaces.msg import Contact, ContactState, FingertipForceCommand, GraspTension
from graspil_ros.bags import cdr
from graspil_ros.hand.layout import ACTUATORS, GraspType, JOINTS, MASTER_JOINT, PINCH
from graspil_ros.ros.markers import point, pose, world_markers
from graspil_ros.ros.markers import vector as _vector
from graspil_ros.sim.grasp_state import tension_report
from graspil_ros.sim.kernels import R_E12, R_EXTERNAL, R_INTERNAL, R_SIGMA, R_WIDTH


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


def contact_state(stamp, frame, contacts, ground_force):
    """Return the ContactState (rclpy's message) of ``World.contacts()``."""
    return ContactState(header=Header(stamp=stamp, frame_id=frame), contacts=[Contact(
        finger=c.finger, in_contact=bool(c.in_contact), sliding=bool(c.sliding),
        point=point(c.point), proxy_position=point(c.proxy), normal=_vector(c.normal),
        normal_force=float(c.normal_force), friction_force=_vector(c.friction_force),
        force=_vector(c.force)) for c in contacts], object_on_ground=ground_force > 0.0,
        ground_force=float(ground_force))


def fingertip_forces(stamp, frame, contacts, feedback_gain):
    """Return the FingertipForceCommand (rclpy's message): ``feedback_gain`` x |force| (N)."""
    return FingertipForceCommand(
        header=Header(stamp=stamp, frame_id=frame), finger_names=[c.finger for c in contacts],
        forces=[float(feedback_gain * np.linalg.norm(c.force)) for c in contacts])


def stamp_parts(t: float) -> tuple[int, int]:
    """Return simulated time ``t`` (s, >= 0) as builtin_interfaces/Time's (sec, nanosec).

    The nearest nanosecond: the clock is a sum of floats (``SimSession.clock``), and
    truncating it stamped a step 1 ns early whenever the sum fell just below its
    millisecond (8.936999999 s for step 8937 of a later episode).
    """
    sec, nanosec = divmod(round(t * 1e9), 1_000_000_000)
    return sec, nanosec


def stamp(t: float) -> Time:
    """Return simulated time ``t`` (s) as a builtin_interfaces/Time."""
    sec, nanosec = stamp_parts(t)
    return Time(sec=sec, nanosec=nanosec)


class SimState:
    """hand_sim's state topics of one step, in publishing order (its one path).

    :meth:`build` yields ``(topic key, message)``, each as soon as it is built, so a node
    that publishes while iterating sends the first before the next is computed. The order
    is what a lock-step controller needs first: ``joint_states``, ``tension`` (it answers
    on those two), then (full) ``palm_pose``, ``object_pose``, ``contacts`` and
    ``fingertip_forces`` (it keeps them for the coming periods, as between two full
    states), ``clock``, and ``markers`` if asked.

    Every message but the markers comes serialized, written in place into a message rclpy
    serialized once (:class:`graspil_ros.bags.cdr.Template`, one per topic, frame and the
    names it carries: rclpy's own bytes for the same values, a fraction of its cost to
    build and to publish: ``bench/controller_bench.py``'s codec table). Bytes are
    immutable: a pipelined lock-step may hold one step's while the one before is sent
    again.
    """

    def __init__(self) -> None:
        self._js = cdr.joint_state_template(serialize_message(JointState(
            name=list(JOINTS), position=[0.0] * len(JOINTS), velocity=[0.0] * len(JOINTS),
            effort=[0.0] * len(JOINTS))))
        self._effort = np.zeros(len(JOINTS))
        self._rows = np.array([JOINTS.index(MASTER_JOINT[a]) for a in ACTUATORS])
        self._clock = cdr.clock_template(serialize_message(Clock()))
        self._templates = {}      # (topic, frame, names or grasp) -> its messages' Template
        # a two-contact grasp's tension fields (World.pair_report) and their views
        self._pair = p = np.zeros(R_WIDTH)
        self._pair_fields = {'sigma': p[R_SIGMA:R_SIGMA + 1],
                             'e12': p[R_E12:R_E12 + 3].reshape(1, 3),
                             'internal_forces': p[R_INTERNAL:R_INTERNAL + 6].reshape(2, 3),
                             'external_force': p[R_EXTERNAL:R_EXTERNAL + 3]}

    def _template(self, key, make, prototype):
        """Return the template of ``key``, made once from ``prototype()`` (rclpy's bytes)."""
        template = self._templates.get(key)
        if template is None:
            template = self._templates[key] = make(serialize_message(prototype()))
        return template

    def _tension(self, w, sec, frame, grasp):
        # the report's link and finger names are the grasp's (tension_report)
        template = self._template(('tension', frame, grasp), cdr.grasp_tension_template,
                                  lambda: grasp_tension(tension_report(w, grasp), Time(),
                                                        frame))
        if len(grasp.fingers) == 2:       # two contacts (the pinch): one compiled call
            w.pair_report(grasp.fingers, self._pair)
            return template.write(sec, **self._pair_fields)
        report = tension_report(w, grasp)
        return template.write(sec, sigma=report.sigma, e12=report.e12,
                              internal_forces=report.internal_forces,
                              external_force=report.external_force)

    def _pose(self, sec, frame, position, orientation):
        return self._template(('pose', frame), cdr.pose_stamped_template,
                              lambda: pose(Time(), frame, position, orientation)).write(
            sec, pose=(*position, *orientation))

    def _contacts(self, sec, frame, contacts, ground_force, feedback_gain):
        names = tuple(c.finger for c in contacts)
        state = self._template(('contacts', frame, names), cdr.contact_state_template,
                               lambda: contact_state(Time(), frame, contacts, ground_force))
        forces = self._template(('fingertip_forces', frame, names),
                                cdr.fingertip_force_template,
                                lambda: fingertip_forces(Time(), frame, contacts, feedback_gain))
        rows = [np.concatenate((c.point, c.proxy, c.normal, (c.normal_force,),
                                c.friction_force, c.force)) for c in contacts]
        return (state.write(sec, in_contact=[c.in_contact for c in contacts],
                            sliding=[c.sliding for c in contacts], contacts=rows,
                            object_on_ground=(ground_force > 0.0,),
                            ground_force=(ground_force,)),
                forces.write(sec, forces=[feedback_gain * np.linalg.norm(c.force)
                                          for c in contacts]))

    def build(self, w: Any, clock: float, frame: str, full: bool = True,
              markers: bool = False, feedback_gain: float = 1.0,
              grasp: GraspType = PINCH) -> Iterator[tuple[str, Any]]:
        """Yield the messages of World ``w``'s state at simulated time ``clock`` (s).

        ``full=False``: joints, tension and /clock only. ``feedback_gain`` scales the
        fingertip force (N) into the CyberGrasp command. ``grasp``: whose L links the
        tension carries. The world must not step until the last one is taken.
        """
        sec = stamp_parts(clock)
        self._effort[self._rows] = w.torques
        q, qd = w.joint_states()
        yield 'joint_states', self._js.write(sec, position=q, velocity=qd, effort=self._effort)
        yield 'tension', self._tension(w, sec, frame, grasp)
        if full:
            yield 'palm_pose', self._pose(sec, frame, *w.palm_pose())
            yield 'object_pose', self._pose(sec, frame, *w.object_pose())
            contacts = w.contacts()
            state, forces = self._contacts(sec, frame, contacts, float(w.ground_force[2]),
                                           feedback_gain)
            yield 'contacts', state
            yield 'fingertip_forces', forces
        yield 'clock', self._clock.write(sec)
        if full and markers:
            yield 'markers', world_markers(w, stamp(clock), frame, contacts)

"""The controller's measured state from the simulator's messages (no ROS in here).

The controller node receives ``sensor_msgs/JointState``, ``geometry_msgs/PoseStamped``
(palm, sphere), ``graspil_interfaces/ContactState`` and ``graspil_interfaces/GraspTension``
and calls :class:`StateFromMessages` with them; it builds the
:class:`~.controller.HandState` of each control period. Any object with the message's
attribute names works (rclpy messages, rosbags' generated classes).

Sign conventions, as the simulator publishes them:

* ``Contact.force`` is the force *on the fingertip*; the object gets its negative, and
  :class:`HandState.contact_forces` holds the forces on the object;
* ``GraspTension.sigma[0]`` / ``e12[0]`` are the thumb-index link (thumb -> index),
  ``internal_forces`` follow ``finger_names``; sigma is taken only while thumb and index
  both touch (0 otherwise, as the two-contact min-rule gives).

The grasp whose state is built is :attr:`StateFromMessages.grasp` (the pinch until a
reproduction of another grasp sets it). For a grasp of more links, each of its links
(``GraspType.links``) is looked up in the GraspTension by its fingers' names
(``link_a``, ``link_b``; a link named the other way round has its e12 reversed) and taken
as hand_sim computed it (its grasp's :func:`graspil_ros.grasp.contact_linkage`, as the
in-process runner's state: sigma 0 N for a link to a finger off the object); a link the
message lacks has sigma 0 N and e12 NaN (the controller takes its fingertips'); the
internal forces follow ``finger_names`` (0 N for a finger not named).
"""

import math
from typing import Any, Callable

import numpy as np

from graspil_ros.hand.layout import GraspType, JOINTS, PINCH
from graspil_ros.reproduction.controller import HandState

GRASP_PAIR = PINCH.fingers


def stamp_of(msg: Any) -> tuple[int, int]:
    """``header.stamp`` of a stamped message as (sec, nanosec)."""
    s = msg.header.stamp
    return (int(s.sec), int(s.nanosec))


def seconds(stamp: tuple[int, int]) -> float:
    """Return a (sec, nanosec) stamp in seconds."""
    return stamp[0] + stamp[1] * 1e-9


def nanoseconds(stamp: tuple[int, int]) -> int:
    """Return a (sec, nanosec) stamp in ns (exact, for comparing stamps)."""
    return stamp[0] * 1_000_000_000 + stamp[1]


class StateFromMessages:
    """Keep the newest decoded state messages; build :class:`HandState` from them."""

    def __init__(self) -> None:
        self._names = None
        self._index = None
        self.q = self.qd = None
        self.joint_stamp = None          # (sec, nanosec) of the newest valid joint state
        self.palm = None
        self.object_position = None
        self.grasp = PINCH
        self.touching = (False, False)
        self.contact_forces = np.zeros((2, 3))
        self._contacts = {}              # finger -> force on the object, while touching
        self.tension = None
        self.rejected = 0
        self.rejected_reason = ''

    def _reject(self, reason):
        self.rejected += 1
        self.rejected_reason = reason
        return reason

    def joint_states(self, msg: Any) -> str:
        """Take a JointState (any joint order, the 20 JOINTS among them); return an error or ''.

        Positions with NaN or inf, or a position / velocity list of the wrong length, are
        refused (counted; the previous state stays).
        """
        names = list(msg.name)
        if names != self._names:
            try:
                index = [names.index(j) for j in JOINTS]
            except ValueError:
                return self._reject('joint_states without all 20 JOINTS')
            self._names, self._index = names, np.array(index, np.intp)
        pos = np.asarray(msg.position, float)
        vel = np.asarray(msg.velocity, float)
        if pos.shape != (len(names),):
            return self._reject(f'joint_states has {pos.size} positions for {len(names)} names')
        pos = pos[self._index]
        vel = vel[self._index] if vel.shape == (len(names),) else np.zeros(len(JOINTS))
        if not (np.isfinite(pos).all() and np.isfinite(vel).all()):
            return self._reject('joint_states holds NaN or inf')
        self.q, self.qd = pos, vel
        self.joint_stamp = stamp_of(msg)
        return ''

    def palm_pose(self, msg: Any) -> None:
        """Take the palm PoseStamped."""
        p, o = msg.pose.position, msg.pose.orientation
        self.palm = (np.array((p.x, p.y, p.z)), np.array((o.x, o.y, o.z, o.w)))

    def object_pose(self, msg: Any) -> None:
        """Take the sphere PoseStamped."""
        p = msg.pose.position
        self.object_position = np.array((p.x, p.y, p.z))

    def set_grasp(self, grasp: GraspType) -> None:
        """Build the states of ``grasp``'s contacts from now on (the contacts already in)."""
        self.grasp = grasp
        self._select()

    def contacts(self, msg: Any) -> None:
        """Take a ContactState: which fingers touch, and their forces on the object."""
        # the message has the force on the fingertip; the object gets its negative
        self._contacts = {c.finger: (-c.force.x, -c.force.y, -c.force.z)
                          for c in msg.contacts if c.in_contact}
        self._select()

    def _select(self):
        fingers = self.grasp.fingers
        self.touching = tuple(f in self._contacts for f in fingers)
        self.contact_forces = np.array([self._contacts.get(f, (0.0, 0.0, 0.0))
                                        for f in fingers], float)

    def grasp_tension(self, msg: Any) -> tuple[int, int]:
        """Take a GraspTension; return its stamp (sec, nanosec)."""
        self.tension = msg
        return stamp_of(msg)

    def hand_state(self) -> HandState | None:
        """Return the :class:`HandState` of the newest messages (None before joints and palm)."""
        if self.q is None or self.palm is None:
            return None
        if self.grasp != PINCH:
            return self._links_state()
        f_int, sigma, e12 = None, 0.0, None
        t = self.tension
        if t is not None and len(t.sigma) and all(self.touching):
            sigma = float(t.sigma[0])
            if not math.isfinite(sigma):
                sigma = 0.0
            if len(t.e12):
                e12 = np.array((t.e12[0].x, t.e12[0].y, t.e12[0].z))
            names = list(t.finger_names)
            if all(n in names for n in GRASP_PAIR) and len(t.internal_forces) == len(names):
                f = [t.internal_forces[names.index(n)] for n in GRASP_PAIR]
                f_int = np.array([[v.x, v.y, v.z] for v in f])
        return HandState(q=self.q, qd=self.qd, palm_position=self.palm[0],
                         palm_orientation=self.palm[1], touching=self.touching,
                         contact_forces=self.contact_forces, internal_forces=f_int,
                         sigma=sigma, e12=e12)

    def _links_state(self):
        """:meth:`hand_state` of a grasp of more than one link (see the module docstring)."""
        fingers, links = self.grasp.fingers, self.grasp.links
        sigma = np.zeros(len(links))
        e12 = np.full((len(links), 3), np.nan)
        f_int = None
        t = self.tension
        if t is not None:
            found = {}
            for k, (a, b) in enumerate(zip(t.link_a, t.link_b)):
                if k < len(t.sigma) and k < len(t.e12):
                    e = t.e12[k]
                    found[(a, b)] = (float(t.sigma[k]), (e.x, e.y, e.z), 1.0)
                    found.setdefault((b, a), (float(t.sigma[k]), (e.x, e.y, e.z), -1.0))
            for k, (a, b) in enumerate(links):
                s, e, sign = found.get((fingers[a], fingers[b]), (None, None, 1.0))
                if s is not None and math.isfinite(s) and all(map(math.isfinite, e)):
                    sigma[k], e12[k] = s, (sign * e[0], sign * e[1], sign * e[2])
            names = list(t.finger_names)
            if len(t.internal_forces) == len(names):
                f_int = np.zeros((len(fingers), 3))
                for i, f in enumerate(fingers):
                    if f in names:
                        v = t.internal_forces[names.index(f)]
                        f_int[i] = (v.x, v.y, v.z)
        return HandState(q=self.q, qd=self.qd, palm_position=self.palm[0],
                         palm_orientation=self.palm[1], touching=self.touching,
                         contact_forces=self.contact_forces, internal_forces=f_int,
                         sigma=sigma, e12=e12)


class Inbox:
    """The newest serialized message per state topic, decoded only when it is needed.

    ``decoders``: key -> function bytes -> message. :meth:`fresh` decodes a message once,
    when it changed since the last decode, and (unless ``every_tick``) at most every
    ``every[key]`` ticks: a free-running 1 kHz loop reads the 250 Hz poses and contacts
    without decoding a message it has already seen.
    """

    def __init__(self, decoders: dict[str, Callable[[bytes], Any]],
                 every: dict[str, int] | None = None) -> None:
        self.decode = decoders
        self.every = every or {}
        self.raw = dict.fromkeys(decoders)
        self._parsed = {}
        self._tick = {}

    def put(self, key: str, data: bytes) -> None:
        """Keep ``data`` (bytes) as the newest message of ``key``."""
        self.raw[key] = data

    def fresh(self, key: str, tick: int, every_tick: bool = False) -> Any:
        """Return the decoded newest message of ``key`` if it changed and is due, else None."""
        data = self.raw[key]
        if data is None or data is self._parsed.get(key):
            return None
        if not every_tick:        # (lock-step: every message; a tick is 5 ms there)
            every = self.every.get(key, 1)
            if tick - self._tick.get(key, -every) < every:
                return None
        self._tick[key] = tick
        self._parsed[key] = data
        return self.decode[key](data)


def divergences_of(status: Any) -> tuple | None:
    """Return (count, last reason) of the simulator's divergences, or None.

    ``status``: a DiagnosticStatus; hand_sim's ``hand_sim: physics`` one carries them as
    ``blowups`` and ``last_blowup``.
    """
    if status.name != 'hand_sim: physics':
        return None
    values = {kv.key: kv.value for kv in status.values}
    if not values.get('blowups', '').isdigit():
        return None
    return int(values['blowups']), values.get('last_blowup', '')

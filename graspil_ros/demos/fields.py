"""Read only the fields the demonstration loader needs from serialized (CDR) messages.

Why not rosbags: its ``Typestore.deserialize_cdr`` builds every field of a message as
Python objects and validates every string; the loader needs a handful of numbers per
message. ``bench/learn_bench.py`` measures both in the same run (its ``bags`` section,
``deserialise`` against ``fields``): on the shipped bags a JointState (20 joints) took
~25 us through rosbags, a GraspTension ~15 us, a ContactState ~37 us, and loading one bag
spent about a third of its time there. Rosbags still opens the bags, iterates their
messages and decodes anything these readers decline.

Each reader walks XCDR1 little-endian bytes (the 4-byte encapsulation header, then the
fields in order, each aligned to its size counted from the end of that header) as far as
the last field it returns, and gives a small object with the attribute names of the
message class (``msg.name``, ``msg.position``, ``msg.pose.position.x`` ...), so the
loader's extraction functions take either. Anything unexpected (big-endian data, a
length past the end, bad UTF-8) raises :class:`FieldError`; the loader then
deserialises that message with rosbags. ``test/test_demo_fields.py`` checks every
message of every shipped bag against rosbags' own deserialisation.
"""

import struct
from types import SimpleNamespace

_U32 = struct.Struct('<I')
_D7 = struct.Struct('<7d')


class FieldError(ValueError):
    """The bytes are not little-endian CDR of the expected type."""


class _Walk:
    """Sequential reader over one serialized message."""

    __slots__ = ('b', 'o', 'n')

    def __init__(self, data):
        if len(data) < 12 or data[0] != 0 or data[1] != 1:
            raise FieldError('not little-endian CDR')
        self.b, self.o, self.n = data, 4, len(data)

    def align(self, k):
        r = (self.o - 4) % k
        if r:
            self.o += k - r

    def u32(self):
        self.align(4)
        v = _U32.unpack_from(self.b, self.o)[0]
        self.o += 4
        return v

    def skip_string(self):
        n = self.u32()
        self.o += n
        if n == 0 or self.o > self.n:
            raise FieldError('bad string length')

    def string(self):
        n = self.u32()
        end = self.o + n
        if n == 0 or end > self.n:
            raise FieldError('bad string length')
        s = self.b[self.o:end - 1].decode()
        self.o = end
        return s

    def strings(self):
        count = self.u32()
        if count > self.n:
            raise FieldError('bad sequence length')
        return [self.string() for _ in range(count)]

    def doubles(self):
        count = self.u32()
        self.align(8)
        end = self.o + 8 * count
        if end > self.n:
            raise FieldError('truncated float64 sequence')
        v = struct.unpack_from(f'<{count}d', self.b, self.o)
        self.o = end
        return v

    def header(self):
        self.o = 12                  # stamp: int32 sec, uint32 nanosec
        self.skip_string()           # frame_id


def _guard(reader):
    def read(data):
        try:
            return reader(bytes(data))
        except (struct.error, UnicodeDecodeError, IndexError) as error:
            raise FieldError(str(error)) from None
    read.__name__, read.__doc__ = reader.__name__, reader.__doc__
    return read


_LAST = {}     # reader -> (offset, bytes, value) of the last string block it decoded


def _cached_strings(w, key):
    """``w.strings()``, reusing the last decoded list when its bytes repeat at this offset.

    A publisher's joint and link names do not change between messages.
    """
    at, block, value = _LAST.get(key, (None, b'', None))
    start = w.o
    if start == at and w.b[start:start + len(block)] == block:
        w.o = start + len(block)
        return value
    value = w.strings()
    _LAST[key] = (start, w.b[start:w.o], value)
    return value


@_guard
def joint_state(data: bytes) -> SimpleNamespace:
    """``name`` (list) and ``position`` (tuple) of a sensor_msgs/JointState."""
    w = _Walk(data)
    w.header()
    names = _cached_strings(w, 'joint_state')
    return SimpleNamespace(name=names, position=w.doubles())


@_guard
def grasp_tension(data: bytes) -> SimpleNamespace:
    """``link_a``, ``link_b`` (lists) and ``sigma`` (tuple) of a GraspTension."""
    w = _Walk(data)
    w.header()
    link_a = _cached_strings(w, 'link_a')
    link_b = _cached_strings(w, 'link_b')
    return SimpleNamespace(link_a=link_a, link_b=link_b, sigma=w.doubles())


@_guard
def contact_state(data: bytes) -> SimpleNamespace:
    """``contacts``, each with ``finger``, ``in_contact``, ``normal_force``, of a ContactState."""
    w = _Walk(data)
    w.header()
    count = w.u32()
    if count > w.n:
        raise FieldError('bad sequence length')
    contacts = []
    for _ in range(count):
        finger = w.string()
        in_contact = w.b[w.o] != 0   # then bool sliding
        w.o += 2
        w.align(8)
        w.o += 72                    # point, proxy_position, normal (3 x 3 float64)
        normal_force = struct.unpack_from('<d', w.b, w.o)[0]
        w.o += 56                    # normal_force, friction_force, force
        contacts.append(SimpleNamespace(finger=finger, in_contact=in_contact,
                                        normal_force=normal_force))
    if w.o > w.n:
        raise FieldError('truncated contact')
    return SimpleNamespace(contacts=contacts)


@_guard
def pose_stamped(data: bytes) -> SimpleNamespace:
    """``pose.position`` (x, y, z) and ``pose.orientation`` (x, y, z, w) of a PoseStamped."""
    w = _Walk(data)
    w.header()
    w.align(8)
    px, py, pz, qx, qy, qz, qw = _D7.unpack_from(w.b, w.o)
    return SimpleNamespace(pose=SimpleNamespace(
        position=SimpleNamespace(x=px, y=py, z=pz),
        orientation=SimpleNamespace(x=qx, y=qy, z=qz, w=qw)))


#: message type -> reader
READERS = {
    'sensor_msgs/msg/JointState': joint_state,
    'graspil_interfaces/msg/GraspTension': grasp_tension,
    'graspil_interfaces/msg/ContactState': contact_state,
    'geometry_msgs/msg/PoseStamped': pose_stamped,
}

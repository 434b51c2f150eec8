"""Serialized (CDR) messages read and written in place: the demonstration loader, the 1 kHz loop.

**Readers** return only the fields their callers need, as a small object with the attribute
names of the message class (``msg.name``, ``msg.position``, ``msg.pose.position.x`` ...), so
code that takes a message takes either. Why not rosbags or rclpy: rosbags'
``Typestore.deserialize_cdr`` builds every field of a message as Python objects and
validates every string, and rclpy's ``deserialize_message`` converts every field of its C
message into Python. ``bench/learn_bench.py`` measures rosbags against these readers in the
same run (its ``bags`` section, ``deserialise`` against ``fields``): on the shipped bags a
JointState (20 joints) took ~25 us through rosbags, a GraspTension ~15 us, a ContactState
~37 us, and loading one bag spent about a third of its time there. ``bench/
controller_bench.py``'s codec table measures rclpy and rosbags against the readers and the
templates below on the 1 kHz loop's messages (the controller reads a JointState and a
GraspTension per period, hand_sim a Float64MultiArray).

**Templates** (:class:`Template`) write the messages whose layout does not change from one
message to the next (hand_sim's JointState with its 20 names, its GraspTension with one
grasp's links, /clock, the controller's 9 efforts): a message serialized once by the
caller's library (rclpy's ``serialize_message``) is kept as bytes, and each new message
overwrites its stamp and its float64 numbers in place; the bytes are the library's for the
same values (``test/test_cdr.py`` compares them with rclpy's for every template).

Each reader walks XCDR1 little-endian bytes (the 4-byte encapsulation header, then the
fields in order, each aligned to its size counted from the end of that header) as far as
the last field it returns. Anything unexpected (big-endian data, a length past the end, bad
UTF-8) raises :class:`FieldError`; the caller then deserialises that message with its
library (the loader with rosbags, the nodes with rclpy: ``ros/codec.py`` ``decoder``).
``test/test_cdr.py`` checks every message of every shipped bag against rosbags' own
deserialisation.
"""

import struct
from types import SimpleNamespace
from typing import Any

import numpy as np

_U32 = struct.Struct('<I')
_D3 = struct.Struct('<3d')
_D7 = struct.Struct('<7d')
_STAMP = struct.Struct('<iI')      # builtin_interfaces/Time: int32 sec, uint32 nanosec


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

    def run(self, width=1):
        """Skip a sequence of ``width``-double items; return (offset, count)."""
        count = self.u32()
        self.align(8)
        at, self.o = self.o, self.o + 8 * width * count
        if self.o > self.n:
            raise FieldError('truncated float64 sequence')
        return at, count

    def vector(self):
        """Skip a geometry_msgs/Vector3 (not a sequence); return its offset."""
        self.align(8)
        at, self.o = self.o, self.o + 24
        if self.o > self.n:
            raise FieldError('truncated Vector3')
        return at

    def array_layout(self):
        """Skip a std_msgs/MultiArrayLayout: its dimensions (label, size, stride), offset."""
        for _ in range(self.u32()):
            self.skip_string()
            self.o += 8
        self.u32()

    def vectors(self):
        """Read a geometry_msgs/Vector3[]: a list of namespaces with x, y, z."""
        at, count = self.run(3)
        return [SimpleNamespace(x=x, y=y, z=z)
                for x, y, z in struct.iter_unpack('<3d', self.b[at:at + 24 * count])]

    def skip_strings(self):
        for _ in range(self.u32()):
            self.skip_string()

    def header(self):
        self.o = 12                  # stamp: int32 sec, uint32 nanosec
        self.skip_string()           # frame_id

    def stamp(self):
        """Read the header's stamp: a namespace with ``sec`` and ``nanosec``."""
        sec, nanosec = _STAMP.unpack_from(self.b, 4)
        return SimpleNamespace(stamp=SimpleNamespace(sec=sec, nanosec=nanosec))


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

    A publisher's joint and link names do not change between messages. The block holds
    the alignment padding, which rclpy's serializer leaves undefined: its messages may miss
    the cache (they are decoded, as without it); the templates' bytes repeat.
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
    """Read ``header.stamp``, ``name`` (list), ``position``, ``velocity`` (tuples): JointState."""
    w = _Walk(data)
    w.header()
    names = _cached_strings(w, 'joint_state')
    return SimpleNamespace(header=w.stamp(), name=names, position=w.doubles(),
                           velocity=w.doubles())


@_guard
def grasp_tension(data: bytes) -> SimpleNamespace:
    """Every field of a GraspTension but ``header.frame_id``.

    ``header.stamp``; ``link_a``, ``link_b``, ``finger_names`` (lists); ``sigma`` (tuple);
    ``e12``, ``internal_forces`` (lists) and ``external_force``, with x, y, z.
    """
    w = _Walk(data)
    w.header()
    link_a = _cached_strings(w, 'link_a')
    link_b = _cached_strings(w, 'link_b')
    sigma = w.doubles()
    e12 = w.vectors()
    x, y, z = _D3.unpack_from(w.b, w.vector())
    names = _cached_strings(w, 'finger_names')
    forces = w.vectors()
    return SimpleNamespace(header=w.stamp(), link_a=link_a, link_b=link_b, sigma=sigma,
                           e12=e12, finger_names=names, internal_forces=forces,
                           external_force=SimpleNamespace(x=x, y=y, z=z))


@_guard
def contact_state(data: bytes) -> SimpleNamespace:
    """``header.stamp`` and ``contacts`` (``finger``, ``in_contact``, ``normal_force``, ``force``).

    ``force`` (x, y, z): the force on the fingertip, as ``Contact.force``.
    """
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
        fx, fy, fz = _D3.unpack_from(w.b, w.o + 32)     # after friction_force
        w.o += 56                    # normal_force, friction_force, force
        contacts.append(SimpleNamespace(finger=finger, in_contact=in_contact,
                                        normal_force=normal_force,
                                        force=SimpleNamespace(x=fx, y=fy, z=fz)))
    if w.o > w.n:
        raise FieldError('truncated contact')
    return SimpleNamespace(header=w.stamp(), contacts=contacts)


@_guard
def pose_stamped(data: bytes) -> SimpleNamespace:
    """``header.stamp``, ``pose.position`` and ``pose.orientation`` (x, y, z, w): PoseStamped."""
    w = _Walk(data)
    w.header()
    w.align(8)
    px, py, pz, qx, qy, qz, qw = _D7.unpack_from(w.b, w.o)
    return SimpleNamespace(header=w.stamp(), pose=SimpleNamespace(
        position=SimpleNamespace(x=px, y=py, z=pz),
        orientation=SimpleNamespace(x=qx, y=qy, z=qz, w=qw)))


@_guard
def float64_array(data: bytes) -> SimpleNamespace:
    """Read ``data`` (tuple) of a std_msgs/Float64MultiArray (its layout skipped)."""
    w = _Walk(data)
    w.array_layout()
    return SimpleNamespace(data=w.doubles())


#: message type -> reader
READERS = {
    'sensor_msgs/msg/JointState': joint_state,
    'graspil_interfaces/msg/GraspTension': grasp_tension,
    'graspil_interfaces/msg/ContactState': contact_state,
    'geometry_msgs/msg/PoseStamped': pose_stamped,
}


class Template:
    """A serialized message whose stamp, float64 and bool fields change, its layout not.

    ``data``: the message serialized once (any values; the strings and sequence lengths
    are the template's for good); ``stamp``: the byte offset of its ``builtin_interfaces/
    Time`` (None: no stamp); ``runs``: field name -> (byte offset, count, width) of a
    float64 sequence or array (width 3: a Vector3 per item); ``rows``: field name -> the
    (byte offset, count) of each item's float64 run, for a sequence of messages with
    strings between them (a ContactState's contacts); ``bools``: field name -> the byte
    offset of each item's bool. Made by the functions below.
    """

    def __init__(self, data: bytes, stamp: int | None,
                 runs: dict[str, tuple[int, int, int]],
                 rows: dict[str, list[tuple[int, int]]] | None = None,
                 bools: dict[str, list[int]] | None = None) -> None:
        self._buf = buf = bytearray(data)
        self._stamp = stamp
        self._targets = {}       # name -> an array view, a list of row views, or bool offsets
        for name, (at, count, width) in runs.items():
            view = np.frombuffer(buf, '<f8', count * width, at)
            self._targets[name] = view.reshape(count, width) if width > 1 else view
        for name, items in (rows or {}).items():
            self._targets[name] = [np.frombuffer(buf, '<f8', count, at) for at, count in items]
        self._bools = frozenset(bools or ())
        self._targets.update(bools or {})

    def write(self, stamp: tuple[int, int] | None = None, **values: Any) -> bytes:
        """Return the message with ``stamp`` (sec, nanosec) and these fields' values.

        ``values``: field name -> numbers of the template's length (a Vector3 field: that
        many 3-sequences; a ``rows`` field: one sequence per item; a ``bools`` field: one
        truth value per item); a field not given keeps its last value. Raises ValueError
        on another length.
        """
        buf = self._buf
        if stamp is not None:
            _STAMP.pack_into(buf, self._stamp, *stamp)
        for name, v in values.items():
            target = self._targets[name]
            if len(v) != len(target):
                raise ValueError(f'{name}: {len(v)} values for a template of {len(target)}')
            if name in self._bools:
                for at, b in zip(target, v):
                    buf[at] = 1 if b else 0
            elif type(target) is list:
                for row, r in zip(target, v):
                    row[...] = r
            else:
                target[...] = v
        return bytes(buf)


@_guard
def joint_state_template(data: bytes) -> Template:
    """Return a JointState's :class:`Template`: ``position``, ``velocity``, ``effort``."""
    w = _Walk(data)
    w.header()
    w.skip_strings()
    runs = {k: (*w.run(), 1) for k in ('position', 'velocity', 'effort')}
    return Template(data, 4, runs)


@_guard
def grasp_tension_template(data: bytes) -> Template:
    """Return a GraspTension's :class:`Template`.

    Its fields: ``sigma``, ``e12``, ``internal_forces``, ``external_force``.
    """
    w = _Walk(data)
    w.header()
    w.skip_strings()
    w.skip_strings()
    runs = {'sigma': (*w.run(), 1), 'e12': (*w.run(3), 3), 'external_force': (w.vector(), 3, 1)}
    w.skip_strings()
    runs['internal_forces'] = (*w.run(3), 3)
    return Template(data, 4, runs)


@_guard
def float64_array_template(data: bytes) -> Template:
    """Return a Float64MultiArray's :class:`Template` (no stamp): ``data``."""
    w = _Walk(data)
    w.array_layout()
    return Template(data, None, {'data': (*w.run(), 1)})


@_guard
def pose_stamped_template(data: bytes) -> Template:
    """Return a PoseStamped's :class:`Template`: ``pose`` (x, y, z, qx, qy, qz, qw)."""
    w = _Walk(data)
    w.header()
    w.align(8)
    if w.o + 56 > w.n:
        raise FieldError('truncated pose')
    return Template(data, 4, {'pose': (w.o, 7, 1)})


@_guard
def fingertip_force_template(data: bytes) -> Template:
    """Return a graspil_interfaces/FingertipForceCommand's :class:`Template`: ``forces``."""
    w = _Walk(data)
    w.header()
    w.skip_strings()
    return Template(data, 4, {'forces': (*w.run(), 1)})


@_guard
def contact_state_template(data: bytes) -> Template:
    """Return a ContactState's :class:`Template`.

    Its fields: ``in_contact``, ``sliding`` (a bool per contact); ``contacts`` (16 numbers
    per contact: point, proxy_position, normal, normal_force, friction_force, force);
    ``object_on_ground`` (one bool) and ``ground_force`` (one number).
    """
    w = _Walk(data)
    w.header()
    rows, flags = [], {'in_contact': [], 'sliding': []}
    for _ in range(w.u32()):
        w.skip_string()
        flags['in_contact'].append(w.o)
        flags['sliding'].append(w.o + 1)
        w.o += 2
        w.align(8)
        rows.append((w.o, 16))
        w.o += 128
    flags['object_on_ground'] = [w.o]
    w.o += 1
    w.align(8)
    if w.o + 8 > w.n:
        raise FieldError('truncated contact state')
    return Template(data, 4, {'ground_force': (w.o, 1, 1)}, {'contacts': rows}, flags)


@_guard
def clock_template(data: bytes) -> Template:
    """Return a rosgraph_msgs/Clock's :class:`Template`: its stamp only."""
    _Walk(data)
    return Template(data, 4, {})

"""Read the few fields the 1 kHz controller needs straight from serialized messages.

rclpy's ``deserialize_message`` builds every field as Python objects (a JointState with
its 20 names ~30 us, a ContactState with five contacts ~200 us on this machine); the
lock-step controller needs a handful of numbers per state. These readers take them from
the CDR bytes (XCDR1, little-endian: the 4-byte encapsulation header, then the fields,
each aligned to its size counted from the end of that header). Anything else (big-endian
data, a truncated message) raises :class:`CdrError`; the caller then deserializes it the
ordinary way. Types: ``sensor_msgs/JointState``, ``graspil_interfaces/GraspTension``,
``graspil_interfaces/ContactState``, ``geometry_msgs/PoseStamped`` (tested against
rclpy's own deserialization).
"""

from collections import namedtuple
import struct

V3 = namedtuple('V3', 'x y z')

_I = struct.Struct('<I')
_TIME = struct.Struct('<iI')
_D3 = struct.Struct('<3d')
_D7 = struct.Struct('<7d')


class CdrError(ValueError):
    """The bytes are not little-endian CDR of the expected type."""


class Reader:
    """Sequential reader over one serialized message."""

    __slots__ = ('b', 'o')

    def __init__(self, data):
        if len(data) < 4 or data[0] != 0 or data[1] != 1:
            raise CdrError('not little-endian CDR')
        self.b = data
        self.o = 4

    def _align(self, n):
        r = (self.o - 4) % n
        if r:
            self.o += n - r

    def u32(self):
        """Read one uint32."""
        self._align(4)
        v = _I.unpack_from(self.b, self.o)[0]
        self.o += 4
        return v

    def boolean(self):
        """Read one bool."""
        v = self.b[self.o]
        self.o += 1
        return v != 0

    def stamp(self):
        """header.stamp as (sec, nanosec); skips frame_id."""
        self._align(4)
        t = _TIME.unpack_from(self.b, self.o)
        self.o += 8
        self.string()
        return t

    def string(self):
        """Read one string (UTF-8, without its NUL)."""
        n = self.u32()
        if n == 0 or self.o + n > len(self.b):
            raise CdrError('bad string length')
        s = bytes(self.b[self.o:self.o + n - 1]).decode()
        self.o += n
        return s

    def strings(self):
        """Read one string[]."""
        return [self.string() for _ in range(self.u32())]

    def doubles(self):
        """Read one float64[] (a list)."""
        n = self.u32()
        self._align(8)
        end = self.o + 8 * n
        if end > len(self.b):
            raise CdrError('truncated')
        v = list(struct.unpack_from(f'<{n}d', self.b, self.o))
        self.o = end
        return v

    def double(self):
        """Read one float64."""
        self._align(8)
        v = struct.unpack_from('<d', self.b, self.o)[0]
        self.o += 8
        return v

    def vec3(self):
        """Read one Vector3 / Point (a V3)."""
        self._align(8)
        v = V3(*_D3.unpack_from(self.b, self.o))
        self.o += 24
        return v

    def vec3s(self):
        """Read one Vector3[]."""
        return [self.vec3() for _ in range(self.u32())]


_NAMES = [None, None, None]     # the last JointState's names: offset, bytes, list


def joint_state(data):
    """Return ``(stamp s, names, positions, velocities)`` of a serialized JointState.

    The names of a publisher do not change: a names block equal to the last one is not
    decoded again (the names list returned is then the same object).
    """
    try:
        r = Reader(data)
        sec, nsec = r.stamp()
        at, block, names = _NAMES
        start = r.o
        if start == at and data[start:start + len(block)] == block:
            r.o = start + len(block)
        else:
            names = r.strings()
            _NAMES[:] = [start, bytes(data[start:r.o]), names]
        return sec + nsec * 1e-9, names, r.doubles(), r.doubles()
    except (struct.error, UnicodeDecodeError) as error:
        raise CdrError(str(error)) from None


Tension = namedtuple('Tension', 'sigma e12 finger_names internal_forces')


def grasp_tension(data):
    """Return a :class:`Tension` (the fields the controller reads) of a GraspTension."""
    try:
        r = Reader(data)
        r.stamp()
        r.strings()                  # link_a
        r.strings()                  # link_b
        sigma = r.doubles()
        e12 = r.vec3s()
        r.vec3()                     # external_force
        names = r.strings()
        return Tension(sigma, e12, names, r.vec3s())
    except (struct.error, UnicodeDecodeError) as error:
        raise CdrError(str(error)) from None


Contact = namedtuple('Contact', 'finger in_contact force')


def contact_state(data):
    """Return ``{finger: Contact(finger, in_contact, force V3)}`` of a ContactState."""
    try:
        r = Reader(data)
        r.stamp()
        out = {}
        for _ in range(r.u32()):
            finger = r.string()
            in_contact = r.boolean()
            r.boolean()              # sliding
            r._align(8)
            r.o += 24 * 3 + 8 + 24   # point, proxy_position, normal, normal_force, friction
            out[finger] = Contact(finger, in_contact, r.vec3())
        if r.o > len(data):
            raise CdrError('truncated')
        return out
    except (struct.error, UnicodeDecodeError) as error:
        raise CdrError(str(error)) from None


def pose_stamped(data):
    """Return ``(position (x, y, z), orientation (x, y, z, w))`` of a PoseStamped."""
    try:
        r = Reader(data)
        r.stamp()
        r._align(8)
        v = _D7.unpack_from(data, r.o)
        return v[:3], v[3:]
    except (struct.error, UnicodeDecodeError) as error:
        raise CdrError(str(error)) from None


class Writer:
    """Build one serialized message (little-endian XCDR1), field by field.

    The lock-step simulator publishes its per-step state as bytes built here (rclpy
    would build and convert every nested Python message object first); rclpy's
    ``deserialize_message`` reads them back as the same message (tested; padding is
    zeros here, where rclpy's own serializer leaves whatever was in its buffer).
    """

    __slots__ = ('buf',)

    def __init__(self, prefix=b'\x00\x01\x00\x00'):
        self.buf = bytearray(prefix)

    def _align(self, n):
        r = (len(self.buf) - 4) % n
        if r:
            self.buf += bytes(n - r)

    def u32(self, v):
        """Write one uint32."""
        self._align(4)
        self.buf += _I.pack(v)

    def boolean(self, v):
        """Write one bool."""
        self.buf.append(1 if v else 0)

    def stamp(self, sec, nanosec, frame_id=''):
        """Write a std_msgs/Header."""
        self._align(4)
        self.buf += _TIME.pack(sec, nanosec)
        self.string(frame_id)

    def string(self, s):
        """Write one string."""
        b = s.encode()
        self.u32(len(b) + 1)
        self.buf += b
        self.buf.append(0)

    def strings(self, items):
        """Write a string[]."""
        self.u32(len(items))
        for s in items:
            self.string(s)

    def doubles(self, values):
        """Write a float64[]."""
        n = len(values)
        self.u32(n)
        if n:
            self._align(8)
            self.buf += struct.pack(f'<{n}d', *values)

    def double(self, v):
        """Write one float64."""
        self._align(8)
        self.buf += struct.pack('<d', v)

    def vec3(self, v):
        """Write a Vector3 / Point from a 3-sequence."""
        self._align(8)
        self.buf += _D3.pack(v[0], v[1], v[2])

    def vec3s(self, items):
        """Write a Vector3[]."""
        self.u32(len(items))
        for v in items:
            self.vec3(v)

    def data(self):
        """Return the serialized message (bytes)."""
        return bytes(self.buf)

"""The project's CAN mapping of the CyberGlove, Flock of Birds and CyberGrasp (ours).

None of the three devices has a public CAN interface; this is graspil's definition, for a
CAN gateway in front of each device. It is documented, with the same numbers, in
``docs/can.md``. Classic CAN, 11-bit identifiers, little-endian fields, every data frame
starts with an 8-bit sequence counter (gaps count as dropped frames). Each device has a
base identifier (configurable) and uses offsets from it:

==========  ======  ==========  ======================================================
device      offset  direction   payload
==========  ======  ==========  ======================================================
glove       +0..+7  dev->host   seq, 3 x uint16 sensor value (normalised, 1/65535), status
glove       +0x0E   host->dev   command tunnel: len (1..7), the serial command bytes
glove       +0x0F   dev->host   reply tunnel: len (1..7), the serial reply bytes
fob         +0      dev->host   seq, x, y, z int16 (0.1 mm)
fob         +1      dev->host   seq, azimuth, elevation, roll int16 (pi/32768 rad), button
fob         +0x0E   host->dev   command tunnel (serial Flock commands)
fob         +0x0F   dev->host   reply tunnel
grasp       +0      host->dev   FORCE: seq, 5 x uint8 force (0.05 N, thumb..little)
grasp       +1      dev->host   STATUS: seq, 5 x uint8 applied force (0.05 N), enabled, faults
grasp       +2      host->dev   ENABLE: seq, 0/1
grasp       +3      host->dev   STATUS request: seq
grasp       +4      host->dev   CLEAR FAULTS: seq
==========  ======  ==========  ======================================================

A glove record is complete when frames +0..+7 of one sequence number have arrived (sensor
``3k+j`` is in frame ``k``, slot ``j``; slots beyond the last sensor carry 0); a Flock record
when +0 and +1 of one sequence number have. A newer sequence number abandons an incomplete
record (counted in ``dropped_frames``).
"""

from dataclasses import dataclass
import struct
from typing import Any, Sequence

import can

from graspil_ros.devices import cybergrasp, fob
from graspil_ros.devices.base import DecoderStats, SequenceTracker
from graspil_ros.devices.cyberglove import GloveFrame


@dataclass(frozen=True)
class CanMap:
    """Base identifiers and fixed-point scales (the table of the module docstring)."""

    glove_base: int = 0x300
    fob_base: int = 0x320
    grasp_base: int = 0x340
    tunnel_tx: int = 0x0E           # host -> device command tunnel offset
    tunnel_rx: int = 0x0F           # device -> host reply tunnel offset
    glove_frames: int = 8           # 3 sensors per frame, 22 sensors
    glove_scale: float = 65535.0    # normalised value = u16 / 65535
    fob_position_m: float = 1e-4    # 0.1 mm per count
    fob_angle_rad: float = 3.141592653589793 / 32768.0
    grasp_force_n: float = 0.05     # 0.05 N per count (255 = 12.75 N)


DEFAULT = CanMap()


def _msg(arb_id, data):
    return can.Message(arbitration_id=arb_id, data=bytes(data), is_extended_id=False)


def device_ids(device: str, cmap: 'CanMap' = DEFAULT) -> list[int]:
    """Every identifier ``device`` uses ('cyberglove', 'fob', 'cybergrasp')."""
    if device == 'cyberglove':
        base = cmap.glove_base
        return [base + k for k in range(cmap.glove_frames)] + [base + cmap.tunnel_tx,
                                                               base + cmap.tunnel_rx]
    if device == 'fob':
        base = cmap.fob_base
        return [base, base + 1, base + cmap.tunnel_tx, base + cmap.tunnel_rx]
    if device == 'cybergrasp':
        return [cmap.grasp_base + k for k in range(5)]
    raise ValueError(f'unknown device {device!r}; use cyberglove, fob or cybergrasp')


def filters(device: str, cmap: 'CanMap' = DEFAULT) -> list:
    """python-can ``can_filters`` accepting only ``device``'s identifiers."""
    return [{'can_id': i, 'can_mask': 0x7FF, 'extended': False}
            for i in device_ids(device, cmap)]


# -- command tunnel -------------------------------------------------------------------------
def tunnel_frames(base: int, offset: int, data: bytes) -> list:
    """Split serial bytes into tunnel frames (``len`` + up to 7 bytes each)."""
    data = bytes(data)
    return [_msg(base + offset, bytes([len(data[k:k + 7])]) + data[k:k + 7])
            for k in range(0, len(data), 7)]


def tunnel_bytes(msg: can.Message) -> bytes:
    """Return the serial bytes one tunnel frame carries (b'' if malformed)."""
    d = bytes(msg.data)
    if not d or not 1 <= d[0] <= 7 or len(d) < 1 + d[0]:
        return b''
    return d[1:1 + d[0]]


# -- glove ----------------------------------------------------------------------------------
def encode_glove(seq: int, normalised: Sequence[float], status: int = 0,
                 cmap: 'CanMap' = DEFAULT) -> list:
    """Encode one glove record (0..1 values) as its data frames."""
    values = [min(65535, max(0, int(round(v * cmap.glove_scale)))) for v in normalised]
    values += [0] * (3 * cmap.glove_frames - len(values))
    return [_msg(cmap.glove_base + k,
                 struct.pack('<B3HB', seq & 0xFF, *values[3 * k:3 * k + 3], status & 0xFF))
            for k in range(cmap.glove_frames)]


def encode_fob(seq: int, position_m: tuple[float, float, float],
               angles_rad: tuple[float, float, float], button: int = 0,
               cmap: 'CanMap' = DEFAULT) -> list:
    """Encode one Flock position/angles record as its two frames."""
    def clip(v, scale):
        return max(-32768, min(32767, int(round(v / scale))))
    pos = [clip(v, cmap.fob_position_m) for v in position_m]
    ang = [clip(v, cmap.fob_angle_rad) for v in angles_rad]
    return [_msg(cmap.fob_base, struct.pack('<B3h', seq & 0xFF, *pos)),
            _msg(cmap.fob_base + 1, struct.pack('<B3hB', seq & 0xFF, *ang, button & 0xFF))]


def _grasp_counts(forces_n, cmap):
    return [min(255, max(0, int(round((0.0 if f != f else f) / cmap.grasp_force_n))))
            for f in forces_n]


def encode_grasp(ftype: int, seq: int, payload: bytes = b'', cmap: 'CanMap' = DEFAULT,
                 proto: cybergrasp.GraspProtocol = cybergrasp.DEFAULT) -> list:
    """Encode a CyberGrasp frame (serial type and payload, see cybergrasp.py) as CAN."""
    base = cmap.grasp_base
    if ftype == proto.t_force:
        forces = [v * proto.force_unit_n for v in struct.unpack('<5H', payload)]
        return [_msg(base, bytes([seq & 0xFF]) + bytes(_grasp_counts(forces, cmap)))]
    if ftype == proto.t_status:
        forces = [v * proto.force_unit_n for v in struct.unpack_from('<5H', payload)]
        return [_msg(base + 1, bytes([seq & 0xFF]) + bytes(_grasp_counts(forces, cmap))
                     + bytes(payload[10:12]))]
    offset = {proto.t_enable: 2, proto.t_status_request: 3, proto.t_clear_faults: 4}[ftype]
    return [_msg(base + offset, bytes([seq & 0xFF]) + bytes(payload))]


# -- decoders --------------------------------------------------------------------------------
class GloveCanDecoder:
    """Assemble glove records from CAN frames; tunnel replies go to :attr:`replies`."""

    def __init__(self, n_sensors: int = 22, cmap: 'CanMap' = DEFAULT) -> None:
        self.n_sensors = n_sensors
        self.cmap = cmap
        self.stats = DecoderStats()
        self._seq = SequenceTracker(self.stats)
        self.replies = bytearray()
        self._current = None
        self._parts = {}

    def reset(self) -> None:
        """Forget partial records."""
        self._current, self._parts = None, {}
        self._seq.reset()

    def feed(self, messages: list[Any]) -> list:
        """Decode CAN ``messages``; return completed :class:`GloveFrame` records."""
        out = []
        base, nf = self.cmap.glove_base, self.cmap.glove_frames
        for msg in messages:
            k = msg.arbitration_id - base
            if k == self.cmap.tunnel_rx:
                self.replies += tunnel_bytes(msg)
                continue
            if not 0 <= k < nf:
                continue
            d = bytes(msg.data)
            if len(d) != 8 or msg.is_error_frame:
                self.stats.errors += 1
                continue
            seq = d[0]
            if seq != self._current:
                if self._parts:
                    self.stats.dropped_frames += nf - len(self._parts)
                self._current, self._parts = seq, {}
            self._parts[k] = d
            if len(self._parts) == nf:
                values = []
                for j in range(nf):
                    values += struct.unpack_from('<3H', self._parts[j], 1)
                raw = tuple(values[:self.n_sensors])
                status = self._parts[0][7]
                self._parts = {}
                self._current = None
                self._seq.see(seq)
                out.append(GloveFrame(raw=raw, bits=0, status=status,
                                      normalised=tuple(v / self.cmap.glove_scale for v in raw)))
                self.stats.records += 1
        return out


class FobCanDecoder:
    """Assemble Flock position/angles records from CAN frames."""

    def __init__(self, cmap: 'CanMap' = DEFAULT) -> None:
        self.cmap = cmap
        self.stats = DecoderStats()
        self._seq = SequenceTracker(self.stats)
        self.replies = bytearray()
        self._current, self._parts = None, {}

    def reset(self) -> None:
        """Forget partial records."""
        self._current, self._parts = None, {}
        self._seq.reset()

    def feed(self, messages: list[Any]) -> list:
        """Decode CAN ``messages``; return completed :class:`~.fob.FobRecord` records."""
        out = []
        base = self.cmap.fob_base
        for msg in messages:
            k = msg.arbitration_id - base
            if k == self.cmap.tunnel_rx:
                self.replies += tunnel_bytes(msg)
                continue
            if k not in (0, 1):
                continue
            d = bytes(msg.data)
            if len(d) != (7 if k == 0 else 8) or msg.is_error_frame:
                self.stats.errors += 1
                continue
            if d[0] != self._current:
                if self._parts:
                    self.stats.dropped_frames += 2 - len(self._parts)
                self._current, self._parts = d[0], {}
            self._parts[k] = d
            if len(self._parts) == 2:
                pos = struct.unpack_from('<3h', self._parts[0], 1)
                ang = struct.unpack_from('<3hB', self._parts[1], 1)
                self._seq.see(self._current)
                self._parts, self._current = {}, None
                rec = fob.FobRecord(
                    fmt='position_angles', words=tuple(pos + ang[:3]),
                    position_m=tuple(v * self.cmap.fob_position_m for v in pos),
                    angles_rad=tuple(v * self.cmap.fob_angle_rad for v in ang[:3]),
                    button=ang[3])
                out.append(rec)
                self.stats.records += 1
        return out


class GraspCanDecoder:
    """Decode CyberGrasp CAN frames (either direction) into :class:`~.cybergrasp.GraspFrame`."""

    def __init__(self, cmap: 'CanMap' = DEFAULT,
                 proto: cybergrasp.GraspProtocol = cybergrasp.DEFAULT,
                 direction: str = 'device') -> None:
        self.cmap = cmap
        self.proto = proto
        self.stats = DecoderStats()
        self._seq = SequenceTracker(self.stats)
        self.replies = bytearray()
        # frames the host receives (STATUS) or the device receives (the others)
        self._accept = {1} if direction == 'device' else {0, 2, 3, 4}

    def reset(self) -> None:
        """Forget sequence state."""
        self._seq.reset()

    def feed(self, messages: list[Any]) -> list:
        """Decode CAN ``messages``; return the GraspFrame list."""
        out = []
        p, scale = self.proto, self.cmap.grasp_force_n
        lengths = {0: 6, 1: 8, 2: 2, 3: 1, 4: 1}
        types = {0: p.t_force, 1: p.t_status, 2: p.t_enable, 3: p.t_status_request,
                 4: p.t_clear_faults}
        for msg in messages:
            k = msg.arbitration_id - self.cmap.grasp_base
            if k not in self._accept:
                continue
            d = bytes(msg.data)
            if len(d) != lengths[k] or msg.is_error_frame:
                self.stats.errors += 1
                continue
            seq = d[0]
            if k in (0, 1):
                forces = [c * scale / p.force_unit_n for c in d[1:6]]
                payload = struct.pack('<5H', *(int(round(f)) for f in forces)) + d[6:8]
            else:
                payload = d[1:]
            self._seq.see(seq)
            out.append(cybergrasp.GraspFrame(types[k], seq, payload))
            self.stats.records += 1
        return out

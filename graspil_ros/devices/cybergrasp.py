"""CyberGrasp force-feedback exoskeleton: this project's own serial framing, both directions.

No public wire protocol exists for the CyberGrasp (it is reached through the proprietary
VirtualHand SDK, ``vhtCyberGrasp::setForce(double[5])``, about 12 N per finger), so graspil
defines one, documented in ``docs/devices.md``, keeping the SDK's model: one pulling force per
finger, enable/disable, fault status. Every constant is in :class:`GraspProtocol`.

Frame::

    A5 5A | type | seq | len | payload (len bytes) | CRC-16/CCITT-FALSE (big-endian)

The CRC covers type, seq, len and payload. Types: host -> device ``0x01`` FORCE (5 x uint16
little-endian, millinewtons, thumb..little), ``0x02`` ENABLE (1 byte: 1 on, 0 off), ``0x03``
STATUS request (empty), ``0x04`` CLEAR FAULTS (empty); device -> host ``0x81`` STATUS
(5 x uint16 applied forces in mN, enabled byte, fault bits byte).
"""

import binascii
from dataclasses import dataclass, replace
import struct
from typing import Any, Sequence

from graspil_ros.devices.base import DecoderStats, ResyncTracker, SequenceTracker

FINGERS = ('thumb', 'index', 'middle', 'ring', 'little')

FAULTS = {
    0x01: 'over_force',        # a command above the device limit was clamped
    0x02: 'host_timeout',      # no FORCE frame within the device's own watchdog
    0x04: 'over_temperature',
    0x08: 'actuator',          # cable or actuator fault
    0x10: 'emergency_stop',
}


@dataclass(frozen=True)
class GraspProtocol:
    """Every CyberGrasp framing constant (ours) and device limit (VirtualHand SDK docs)."""

    baudrate: int = 115200
    sync: bytes = b'\xa5\x5a'
    t_force: int = 0x01
    t_enable: int = 0x02
    t_status_request: int = 0x03
    t_clear_faults: int = 0x04
    t_status: int = 0x81
    max_payload: int = 32
    force_unit_n: float = 0.001            # mN on the wire
    max_force_n: float = 12.0              # ~12 N per finger (VirtualHand SDK)
    device_watchdog_s: float = 0.5         # the emulated device zeroes forces after this

    def configured(self, **changes: Any) -> 'GraspProtocol':
        """Return a copy with ``changes`` applied."""
        return replace(self, **changes)


DEFAULT = GraspProtocol()


def crc16(data: bytes, crc: int = 0xFFFF) -> int:
    """CRC-16/CCITT-FALSE (poly 0x1021, init 0xFFFF, no reflection)."""
    for b in data:
        crc ^= b << 8
        for _ in range(8):
            crc = ((crc << 1) ^ 0x1021) if crc & 0x8000 else crc << 1
            crc &= 0xFFFF
    return crc


def crc16_fast(data: bytes, crc: int = 0xFFFF) -> int:
    """:func:`crc16` in C (``binascii.crc_hqx`` is the same polynomial, no reflection)."""
    return binascii.crc_hqx(bytes(data), crc)


@dataclass
class GraspFrame:
    """One decoded frame of either direction."""

    type: int
    seq: int
    payload: bytes

    @property
    def kind(self) -> str:
        """Name of the frame type."""
        return {0x01: 'force', 0x02: 'enable', 0x03: 'status_request', 0x04: 'clear_faults',
                0x81: 'status'}.get(self.type, 'unknown')

    def forces_n(self, proto: 'GraspProtocol' = DEFAULT) -> tuple:
        """Return the forces of a FORCE or STATUS frame, newtons."""
        return tuple(v * proto.force_unit_n for v in struct.unpack_from('<5H', self.payload))

    @property
    def enabled(self) -> bool:
        """Enable flag of an ENABLE or STATUS frame."""
        return bool(self.payload[10] if self.type == DEFAULT.t_status else self.payload[0])

    @property
    def faults(self) -> int:
        """Fault bits of a STATUS frame."""
        return self.payload[11] if self.type == DEFAULT.t_status else 0

    def fault_names(self) -> list:
        """Names of the set fault bits."""
        return [name for bit, name in FAULTS.items() if self.faults & bit]

    def to_json(self, proto: 'GraspProtocol' = DEFAULT) -> dict:
        """JSON-ready dict (what ``graspil decode cybergrasp`` prints)."""
        out = {'type': self.kind, 'seq': self.seq}
        if self.type in (proto.t_force, proto.t_status):
            out['forces_n'] = [round(f, 6) for f in self.forces_n(proto)]
        if self.type in (proto.t_enable, proto.t_status):
            out['enabled'] = self.enabled
        if self.type == proto.t_status:
            out['faults'] = self.fault_names()
        return out


def encode(ftype: int, seq: int, payload: bytes = b'', proto: 'GraspProtocol' = DEFAULT) -> bytes:
    """Encode one frame."""
    payload = bytes(payload)
    if len(payload) > proto.max_payload:
        raise ValueError(f'payload of {len(payload)} bytes > {proto.max_payload}')
    body = bytes([ftype, seq & 0xFF, len(payload)]) + payload
    return proto.sync + body + crc16_fast(body).to_bytes(2, 'big')


def _force_words(forces_n, proto):
    if len(forces_n) != 5:
        raise ValueError(f'the CyberGrasp takes 5 finger forces, got {len(forces_n)}')
    words = []
    for f in forces_n:
        f = 0.0 if f != f else min(max(float(f), 0.0), 65.535)
        words.append(int(round(f / proto.force_unit_n)))
    return struct.pack('<5H', *words)


def encode_force(seq: int, forces_n: Sequence[float], proto: 'GraspProtocol' = DEFAULT) -> bytes:
    """FORCE frame (host -> device): 5 pulling forces in N, thumb..little."""
    return encode(proto.t_force, seq, _force_words(forces_n, proto), proto)


def encode_enable(seq: int, on: bool, proto: 'GraspProtocol' = DEFAULT) -> bytes:
    """ENABLE frame (host -> device)."""
    return encode(proto.t_enable, seq, bytes([1 if on else 0]), proto)


def encode_status_request(seq: int, proto: 'GraspProtocol' = DEFAULT) -> bytes:
    """STATUS request (host -> device)."""
    return encode(proto.t_status_request, seq, b'', proto)


def encode_clear_faults(seq: int, proto: 'GraspProtocol' = DEFAULT) -> bytes:
    """CLEAR FAULTS (host -> device)."""
    return encode(proto.t_clear_faults, seq, b'', proto)


def encode_status(seq: int, forces_n: Sequence[float], enabled: bool, faults: int = 0,
                  proto: 'GraspProtocol' = DEFAULT) -> bytes:
    """STATUS frame (device -> host)."""
    payload = _force_words(forces_n, proto) + bytes([1 if enabled else 0, faults & 0xFF])
    return encode(proto.t_status, seq, payload, proto)


_PAYLOAD_LEN = {0x01: 10, 0x02: 1, 0x03: 0, 0x04: 0, 0x81: 12}


class StreamDecoder:
    """Incremental decoder of either direction; resynchronises on the sync word and CRC.

    A frame with a good CRC but an unknown type or a payload length that does not match its
    type counts as an error; sequence gaps count as dropped frames. Never raises.
    """

    def __init__(self, proto: 'GraspProtocol' = DEFAULT) -> None:
        self.proto = proto
        self.stats = DecoderStats()
        self._sync = ResyncTracker(self.stats)
        self._seq = SequenceTracker(self.stats)
        self._buf = b''

    def reset(self) -> None:
        """Forget partial input; counters are kept."""
        self._buf = b''
        self._sync.good()
        self._seq.reset()

    def feed(self, data: bytes) -> list:
        """Decode ``data``; return the completed :class:`GraspFrame` list."""
        buf = self._buf + bytes(data) if self._buf else bytes(data)
        p = self.proto
        sync = p.sync
        s0, s1 = sync[0], sync[1]
        max_payload = p.max_payload
        crc = binascii.crc_hqx
        sync_tracker, seq_tracker, stats = self._sync, self._seq, self.stats
        out = []
        i, end = 0, len(buf)
        while i < end:
            if not (buf[i] == s0 and i + 1 < end and buf[i + 1] == s1):
                j = buf.find(sync, i)
                if j < 0:
                    keep = end - 1 if buf[-1] == s0 else end
                    sync_tracker.drop(keep - i)
                    i = keep
                    break
                sync_tracker.drop(j - i)
                i = j
            if end - i < 5:
                break
            n = buf[i + 4]
            if n > max_payload:
                sync_tracker.drop(1)
                i += 1
                continue
            total = 7 + n
            if end - i < total:
                break
            body = buf[i + 2:i + 5 + n]
            if crc(body, 0xFFFF) != (buf[i + 5 + n] << 8 | buf[i + 6 + n]):
                sync_tracker.drop(1)
                i += 1
                continue
            ftype, seq = body[0], body[1]
            sync_tracker.good()
            i += total
            if _PAYLOAD_LEN.get(ftype) != n:
                stats.errors += 1
                continue
            seq_tracker.see(seq)
            out.append(GraspFrame(ftype, seq, body[3:]))
            stats.records += 1
        self._buf = buf[i:]
        return out


def forces_from_command(finger_names: Sequence[str], forces: Sequence[float],
                        limit_n: float = DEFAULT.max_force_n) -> tuple:
    """Order a named force command as 5 finger forces, clamped to ``[0, limit_n]``.

    Returns ``(forces, problems)``: unknown finger names, non-finite and out-of-range values are
    listed in ``problems`` (the caller counts them); missing fingers get 0 N.
    """
    problems = []
    out = [0.0] * 5
    if len(finger_names) != len(forces):
        problems.append(f'{len(finger_names)} finger names for {len(forces)} forces')
    for name, f in zip(finger_names, forces):
        if name not in FINGERS:
            problems.append(f'unknown finger {name!r}')
            continue
        f = float(f)
        if f != f or f in (float('inf'), float('-inf')):
            problems.append(f'{name}: non-finite force {f}')
            f = 0.0
        elif f < 0.0:
            problems.append(f'{name}: negative force {f:.3f} N set to 0')
            f = 0.0
        elif f > limit_n:
            problems.append(f'{name}: {f:.3f} N clamped to {limit_n} N')
            f = limit_n
        out[FINGERS.index(name)] = f
    return out, problems

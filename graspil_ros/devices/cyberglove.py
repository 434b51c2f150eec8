r"""CyberGlove serial protocol: frames, poll, commands; encoder and resynchronising decoder.

Written for this project from the publicly described behaviour of the glove (see
``docs/devices.md``); no code was taken from the drivers the facts come from. Every wire
constant is in :class:`GloveProtocol`, so a glove whose firmware differs is one override away
(the driver exposes the common ones as parameters).

Frames (host <- glove)
    8-bit stream / poll: ``lead`` (``S`` streaming, ``G`` poll reply) + n sensor bytes
    (1..254; 0 is reserved for the terminator) [+ 5-byte timestamp] [+ status byte] + ``0x00``.
    CyberGlove III 16-bit: ``0D 0A 00`` + 14-byte time + ``S`` + n big-endian 12-bit values
    (1..4094).
    Error reply: ``e`` + ``s`` (sensor) or ``g`` (glove not plugged) [+ ``0x00``].
Commands (host -> glove)
    ``S`` stream, ``G`` poll, ``0x03`` stop, ``0x12`` restart, set = command + value (answered
    by its echo + ``0x00``), get = ``?`` + command (answered by ``?`` + command + value +
    ``0x00``), sample period ``t A B\r`` (rate = 115200 / (A * B) Hz), 16-bit mode ``1eu`` then
    ``1S``.
"""

from dataclasses import dataclass, field, replace
import struct
from typing import Any, Optional, Sequence

from graspil_ros.devices.base import DecoderStats, ResyncTracker

# the sensor layout is the mapping's (mapping/glove.py); named here too for the codec's users
from graspil_ros.mapping.glove import sensor_names, SENSORS_18, SENSORS_22  # noqa: F401


@dataclass(frozen=True)
class GloveProtocol:
    """Every CyberGlove wire constant, in one place.

    Sources (facts only, see docs/devices.md): shadow-robot ``sr_teleop_devices``
    ``cyberglove/src/serial_glove.cpp``; asr-ros ``asr_cyberglove_lib`` ``gloveDevice.cc``,
    ``serial.cc``, ``gloveConstants.h``. Marked *ours* where no source fixes a detail and this
    project chose one (the timestamp byte encoding, the 16-bit time text, value lengths of
    set commands the sources do not spell out).
    """

    baudrate: int = 115200                 # 8N1 (sources)
    n_sensors: int = 22                    # 18-sensor models exist (sources)
    timestamp: bool = False                # 'D' command appends a 5-byte timestamp (sources)
    status_byte: bool = False              # newer firmware: status byte before 0x00 (sources)
    stream_lead: int = ord('S')
    poll_lead: int = ord('G')
    terminator: int = 0x00
    min_value: int = 1                     # 8-bit values are 1..254 (0 = terminator)
    max_value: int = 254
    norm_offset: float = 1.0               # normalised = (v - 1) / 254 (sources)
    norm_scale: float = 254.0
    timestamp_len: int = 5
    stop: int = 0x03                       # Ctrl-C stops streaming
    restart: int = 0x12                    # Ctrl-R restarts
    get_prefix: int = ord('?')
    error_lead: int = ord('e')
    error_codes: bytes = b'sg'             # e s: sensor error, e g: glove not plugged
    status_wrist_button: int = 0x02        # status bit 1 (sources)
    status_light: int = 0x04               # status bit 2 (sources)
    period_clock: float = 115200.0         # 't 1152 1' = 100 Hz, 't 11520 1' = 10 Hz
    # CyberGlove III 16-bit mode
    header16: bytes = b'\r\n\x00'
    time16_len: int = 14                   # 14-byte time field (sources); text is ours
    min_value16: int = 1
    max_value16: int = 4094
    norm_scale16: float = 4094.0
    enable16: bytes = b'1eu'
    stream16: bytes = b'1S'
    #: Value length of each set command (B baud, C calibration, D timestamp, F filter,
    #: K/M sensor masks, N number of sensors, T sample period as two 16-bit words, U status).
    set_lengths: dict = field(default_factory=lambda: {
        'B': 1, 'C': 1, 'D': 1, 'F': 1, 'K': 3, 'M': 3, 'N': 1, 'T': 4, 'U': 1})

    @property
    def frame_len(self) -> int:
        """Bytes in one 8-bit stream or poll frame."""
        return (2 + self.n_sensors + (self.timestamp_len if self.timestamp else 0)
                + (1 if self.status_byte else 0))

    @property
    def frame16_len(self) -> int:
        """Bytes in one 16-bit frame."""
        return len(self.header16) + self.time16_len + 1 + 2 * self.n_sensors

    def configured(self, **changes: Any) -> 'GloveProtocol':
        """Return a copy with ``changes`` applied (e.g. ``status_byte=True``)."""
        return replace(self, **changes)


DEFAULT = GloveProtocol()


# -- records ------------------------------------------------------------------------------
@dataclass
class GloveFrame:
    """One decoded sensor frame."""

    raw: tuple                    # device values (1..254, or 1..4094 in 16-bit mode)
    normalised: tuple             # 0..1 per sensor
    bits: int = 8
    polled: bool = False
    status: Optional[int] = None
    timestamp: Optional[int] = None    # device ticks (8-bit mode with timestamps)
    time_s: Optional[float] = None     # 16-bit mode time of day, s

    def wrist_button(self, proto: 'GloveProtocol' = DEFAULT) -> bool:
        """Return True if the status byte says the wrist button is pressed."""
        return bool(self.status is not None and self.status & proto.status_wrist_button)

    def light(self, proto: 'GloveProtocol' = DEFAULT) -> bool:
        """Return True if the status byte says the light is on."""
        return bool(self.status is not None and self.status & proto.status_light)

    def to_json(self) -> dict:
        """JSON-ready dict (what ``graspil decode cyberglove`` prints)."""
        out = {'raw': list(self.raw)}
        if self.bits != 8:
            out['bits'] = self.bits
        if self.polled:
            out['polled'] = True
        if self.status is not None:
            out['status'] = self.status
        if self.timestamp is not None:
            out['timestamp'] = self.timestamp
        if self.time_s is not None:
            out['time_s'] = round(self.time_s, 6)
        return out


@dataclass
class GloveError:
    """An error reply of the glove (``e s`` sensor error, ``e g`` glove not plugged)."""

    code: str

    @property
    def meaning(self) -> str:
        """Human-readable meaning of the code."""
        return {'s': 'sensor error', 'g': 'glove not plugged in'}.get(self.code, 'unknown')

    def to_json(self) -> dict:
        """JSON-ready dict."""
        return {'error': self.code, 'meaning': self.meaning}


# -- encoding (emulator side and host commands) -------------------------------------------
def normalise(raw: Sequence[int], proto: 'GloveProtocol' = DEFAULT, bits: int = 8) -> tuple:
    """Map device values to 0..1."""
    if bits == 16:
        return tuple((v - proto.min_value16) / proto.norm_scale16 for v in raw)
    return tuple((v - proto.norm_offset) / proto.norm_scale for v in raw)


def denormalise(values: Sequence[float], proto: 'GloveProtocol' = DEFAULT, bits: int = 8) -> tuple:
    """Map 0..1 values to device values, clipped to the valid range."""
    if bits == 16:
        lo, hi, scale, off = (proto.min_value16, proto.max_value16, proto.norm_scale16,
                              proto.min_value16)
    else:
        lo, hi, scale, off = proto.min_value, proto.max_value, proto.norm_scale, proto.norm_offset
    return tuple(min(hi, max(lo, int(round(v * scale + off)))) for v in values)


def _timestamp_bytes(ticks, n):
    # ours: base-255 digits + 1, most significant first, so no byte is the 0x00 terminator
    out = bytearray(n)
    for i in range(n - 1, -1, -1):
        ticks, digit = divmod(ticks, 255)
        out[i] = digit + 1
    return bytes(out)


def _timestamp_value(data):
    ticks = 0
    for b in data:
        ticks = ticks * 255 + (b - 1)
    return ticks


def encode_frame(raw: Sequence[float], proto: 'GloveProtocol' = DEFAULT, status: int | None = None,
                 timestamp: int | None = None, polled: bool = False) -> bytes:
    """Encode one 8-bit frame (``S``/``G`` + values [+ timestamp] [+ status] + 0x00)."""
    if len(raw) != proto.n_sensors:
        raise ValueError(f'{len(raw)} values for a {proto.n_sensors}-sensor glove')
    out = bytearray([proto.poll_lead if polled else proto.stream_lead])
    for v in raw:
        if not proto.min_value <= v <= proto.max_value:
            raise ValueError(f'8-bit glove value {v} outside {proto.min_value}..{proto.max_value}')
        out.append(v)
    if proto.timestamp:
        out += _timestamp_bytes(int(timestamp or 0), proto.timestamp_len)
    if proto.status_byte:
        out.append(int(status or 0) & 0xFF)
    out.append(proto.terminator)
    return bytes(out)


def _time16_text(t, n):
    # ours: time of day as 'HH:MM:SS.fffff' (14 ASCII characters)
    t = t % 86400.0
    h, rem = divmod(t, 3600.0)
    m, s = divmod(rem, 60.0)
    text = f'{int(h):02d}:{int(m):02d}:{s:08.5f}'
    return text.encode('ascii')[:n].ljust(n, b'0')


def _time16_value(data):
    try:
        return int(data[0:2]) * 3600 + int(data[3:5]) * 60 + float(data[6:])
    except ValueError:
        return None


def encode_frame16(raw: Sequence[float], proto: 'GloveProtocol' = DEFAULT,
                   time_s: float = 0.0) -> bytes:
    """Encode one CyberGlove III 16-bit frame."""
    if len(raw) != proto.n_sensors:
        raise ValueError(f'{len(raw)} values for a {proto.n_sensors}-sensor glove')
    out = bytearray(proto.header16)
    out += _time16_text(time_s, proto.time16_len)
    out.append(proto.stream_lead)
    for v in raw:
        if not proto.min_value16 <= v <= proto.max_value16:
            raise ValueError(f'16-bit glove value {v} outside 1..4094')
        out += int(v).to_bytes(2, 'big')
    return bytes(out)


def encode_error(code: str, proto: 'GloveProtocol' = DEFAULT) -> bytes:
    """Encode an error reply (``e`` + code + 0x00)."""
    return bytes([proto.error_lead, ord(code), proto.terminator])


def encode_set(command: str, value: bytes, proto: 'GloveProtocol' = DEFAULT) -> bytes:
    """Encode a set command: the command character and its value bytes."""
    value = bytes(value)
    want = proto.set_lengths.get(command)
    if want is None:
        raise ValueError(f'unknown set command {command!r}; known: {sorted(proto.set_lengths)}')
    if len(value) != want:
        raise ValueError(f'set command {command!r} takes {want} value bytes, got {len(value)}')
    return command.encode('ascii') + value


def encode_get(command: str, proto: 'GloveProtocol' = DEFAULT) -> bytes:
    """Encode a get command (``?`` + command)."""
    return bytes([proto.get_prefix]) + command.encode('ascii')


def encode_set_reply(command_bytes: bytes, proto: 'GloveProtocol' = DEFAULT) -> bytes:
    """Encode the glove's answer to a set command: its echo + 0x00."""
    return bytes(command_bytes) + bytes([proto.terminator])


def encode_get_reply(command: str, value: bytes, proto: 'GloveProtocol' = DEFAULT) -> bytes:
    """Encode the glove's answer to a get command: ``?`` + command + value + 0x00."""
    return (bytes([proto.get_prefix]) + command.encode('ascii') + bytes(value)
            + bytes([proto.terminator]))


def sample_period_command(rate_hz: int, proto: 'GloveProtocol' = DEFAULT) -> bytes:
    """Encode the sample-period command for ``rate_hz`` (``t 1152 1`` + CR is 100 Hz)."""
    if not 0 < rate_hz <= 1000:
        raise ValueError(f'glove sample rate {rate_hz} Hz outside (0, 1000]')
    ticks = proto.period_clock / rate_hz
    b = 1
    while ticks / b > 65535:
        b += 1
    return f't {int(round(ticks / b))} {b}\r'.encode('ascii')


def parse_sample_period(command: bytes, proto: 'GloveProtocol' = DEFAULT) -> float | None:
    """Return the rate in Hz of a ``t A B`` + CR command, or None if it is not one."""
    try:
        _, a, b = command.decode('ascii').strip().split()
        return proto.period_clock / (int(a) * int(b))
    except (UnicodeDecodeError, ValueError, ZeroDivisionError):
        return None


def parse_reply(reply: bytes, proto: 'GloveProtocol' = DEFAULT) -> tuple:
    """Split a reply (terminator included or not) into ``(command, value)``.

    ``?Xvalue`` gives ``('X', value)``; a set echo ``Xvalue`` gives ``('X', value)``;
    an error ``e s`` raises ValueError naming the error.
    """
    reply = bytes(reply)
    if reply.endswith(bytes([proto.terminator])):
        reply = reply[:-1]
    if not reply:
        raise ValueError('empty reply')
    if reply[0] == proto.error_lead and len(reply) >= 2 and reply[1] in proto.error_codes:
        raise ValueError(f'glove error: {GloveError(chr(reply[1])).meaning}')
    if reply[0] == proto.get_prefix:
        if len(reply) < 2:
            raise ValueError(f'truncated get reply {reply!r}')
        return chr(reply[1]), reply[2:]
    return chr(reply[0]), reply[1:]


# -- decoding -----------------------------------------------------------------------------
class StreamDecoder:
    """Incremental decoder of the glove's byte stream (frames and error replies).

    ``feed(data)`` returns the records completed by ``data``. Anything that is not a valid
    frame is dropped byte by byte until the next valid frame; each run of dropped bytes counts
    as one resync. Never raises on any input.
    """

    def __init__(self, proto: 'GloveProtocol' = DEFAULT, bits: int = 8) -> None:
        if bits not in (8, 16):
            raise ValueError(f'bits must be 8 or 16, not {bits}')
        self.proto = proto
        self.bits = bits
        self.stats = DecoderStats()
        self._sync = ResyncTracker(self.stats)
        self._buf = b''
        self._leads = bytes([proto.stream_lead, proto.poll_lead, proto.error_lead])
        self._max_keep = 4 * max(proto.frame_len, proto.frame16_len)
        self._unpack16 = struct.Struct(f'>{proto.n_sensors}H').unpack_from

    def reset(self) -> None:
        """Forget partial input (after a reconnect); counters are kept."""
        self._buf = b''
        self._sync.good()

    def feed(self, data: bytes) -> list:
        """Decode ``data``; return the list of completed records."""
        buf = self._buf + bytes(data) if self._buf else bytes(data)
        out = []
        pos = self._feed16(buf, out) if self.bits == 16 else self._feed8(buf, out)
        self._buf = buf[pos:]
        return out

    def _next_candidate(self, buf, start):
        best = -1
        for lead in self._leads:
            j = buf.find(lead, start)
            if j >= 0 and (best < 0 or j < best):
                best = j
        return best

    def _feed8(self, buf, out):
        p = self.proto
        n, length, term = p.n_sensors, p.frame_len, p.terminator
        lo, hi = p.min_value, p.max_value
        ts_len = p.timestamp_len if p.timestamp else 0
        i, end = 0, len(buf)
        stream, poll, elead = p.stream_lead, p.poll_lead, p.error_lead
        while i < end:
            b = buf[i]
            if b == stream or b == poll:
                if end - i < length:
                    break
                if buf[i + length - 1] == term:
                    values = buf[i + 1:i + 1 + n]
                    if min(values) >= lo and max(values) <= hi:
                        pos = i + 1 + n
                        ts = None
                        if ts_len:
                            ts_bytes = buf[pos:pos + ts_len]
                            pos += ts_len
                            if 0 in ts_bytes:
                                self._drop(1)
                                i += 1
                                continue
                            ts = _timestamp_value(ts_bytes)
                        status = buf[pos] if p.status_byte else None
                        raw = tuple(values)
                        out.append(GloveFrame(
                            raw=raw, normalised=normalise(raw, p), polled=(b == poll),
                            status=status, timestamp=ts))
                        self.stats.records += 1
                        self._sync.good()
                        i += length
                        continue
                self._drop(1)
                i += 1
            elif b == elead:
                if end - i < 3:
                    break
                if buf[i + 1] in p.error_codes:
                    out.append(GloveError(chr(buf[i + 1])))
                    self.stats.errors += 1
                    self._sync.good()
                    i += 3 if buf[i + 2] == term else 2
                    continue
                self._drop(1)
                i += 1
            else:
                j = self._next_candidate(buf, i + 1)
                j = end if j < 0 else j
                self._drop(j - i)
                i = j
        return self._trim(buf, i)

    def _feed16(self, buf, out):
        p = self.proto
        header, length = p.header16, p.frame16_len
        tl = p.time16_len
        unpack16 = self._unpack16
        i, end = 0, len(buf)
        while i < end:
            j = buf.find(header, i)
            if j < 0:
                keep = max(i, end - len(header) + 1)
                self._drop(keep - i)
                i = keep
                break
            if j > i:
                self._drop(j - i)
                i = j
            if end - i < length:
                break
            start = i + len(header)
            ok = buf[start + tl] == p.stream_lead
            raw = None
            if ok:
                raw = unpack16(buf, start + tl + 1)
                ok = min(raw) >= p.min_value16 and max(raw) <= p.max_value16
            if not ok:
                self._drop(1)
                i += 1
                continue
            out.append(GloveFrame(raw=raw, normalised=normalise(raw, p, 16), bits=16,
                                  time_s=_time16_value(buf[start:start + tl])))
            self.stats.records += 1
            self._sync.good()
            i += length
        return self._trim(buf, i)

    def _trim(self, buf, i):
        # a partial frame never needs more than a few frames' worth of bytes
        if len(buf) - i > self._max_keep:
            cut = len(buf) - self._max_keep
            self._drop(cut - i)
            i = cut
        return i

    def _drop(self, n):
        self._sync.drop(n)


# -- host command parsing (emulator side) -------------------------------------------------
@dataclass
class GloveCommand:
    """One command the glove received."""

    kind: str          # stream poll stop restart set get period enable16 stream16 unknown
    command: str = ''
    value: bytes = b''
    raw: bytes = b''


class CommandParser:
    """Incremental parser of host-to-glove commands (what an emulated glove listens to)."""

    def __init__(self, proto: 'GloveProtocol' = DEFAULT) -> None:
        self.proto = proto
        self._buf = b''

    def feed(self, data: bytes) -> list:
        """Parse ``data``; return the completed commands."""
        buf = self._buf + bytes(data)
        p = self.proto
        out = []
        i = 0
        while i < len(buf):
            c = buf[i]
            ch = chr(c)
            rest = len(buf) - i
            if c == p.stream_lead:
                out.append(GloveCommand('stream', 'S', raw=buf[i:i + 1]))
                i += 1
            elif c == p.poll_lead:
                out.append(GloveCommand('poll', 'G', raw=buf[i:i + 1]))
                i += 1
            elif c == p.stop:
                out.append(GloveCommand('stop', raw=buf[i:i + 1]))
                i += 1
            elif c == p.restart:
                out.append(GloveCommand('restart', raw=buf[i:i + 1]))
                i += 1
            elif ch == 't':
                j = buf.find(b'\r', i)
                if j < 0:
                    if rest > 32:
                        out.append(GloveCommand('unknown', raw=buf[i:i + 1]))
                        i += 1
                        continue
                    break
                out.append(GloveCommand('period', 't', buf[i + 1:j], buf[i:j + 1]))
                i = j + 1
            elif ch == '1':
                if rest < 2:
                    break
                if buf[i:i + 2] == p.stream16:
                    out.append(GloveCommand('stream16', raw=p.stream16))
                    i += 2
                elif rest < 3:
                    break
                elif buf[i:i + 3] == p.enable16:
                    out.append(GloveCommand('enable16', raw=p.enable16))
                    i += 3
                else:
                    out.append(GloveCommand('unknown', raw=buf[i:i + 1]))
                    i += 1
            elif c == p.get_prefix:
                if rest < 2:
                    break
                out.append(GloveCommand('get', chr(buf[i + 1]), raw=buf[i:i + 2]))
                i += 2
            elif ch in p.set_lengths:
                n = p.set_lengths[ch]
                if rest < 1 + n:
                    break
                out.append(GloveCommand('set', ch, buf[i + 1:i + 1 + n], buf[i:i + 1 + n]))
                i += 1 + n
            else:
                out.append(GloveCommand('unknown', ch, raw=buf[i:i + 1]))
                i += 1
        self._buf = buf[i:]
        return out

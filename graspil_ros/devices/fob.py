"""Ascension Flock of Birds RS-232 protocol: commands, records, scaling; both directions.

Written for this project from the publicly described protocol (see ``docs/devices.md``); no
code was taken from the drivers the facts come from. Every constant is in :class:`FobProtocol`.

Records are 16-bit words sent as two 7-bit bytes, least significant first. Only the first
byte of a record has its most significant bit set (the *phasing bit*): after garbage or a
lost byte the decoder waits for the next byte with the phasing bit and checks that the
record's other bytes do not have it. A word is ``((msb << 8) | (lsb << 1)) << 1`` read as a
signed 16-bit number, so its two least significant bits are always 0.

After the data words a record may carry the button byte (button mode ``M 1``) and then the
bird's address byte (group mode). The protocol has no checksum: a flipped data bit that keeps
the phasing pattern is undetectable; the decoder only guarantees it never loses frame phase
for long and never raises.
"""

from dataclasses import dataclass, replace
import math
from typing import Any, Optional, Sequence

from numpy.typing import ArrayLike

from graspil_ros.devices.base import DecoderStats, ResyncTracker

INCH = 0.0254


@dataclass(frozen=True)
class FobProtocol:
    """Every Flock of Birds constant in one place.

    Sources (facts only): Kitware/IGSTK ``igstkFlockOfBirdsCommandInterpreter.{h,cxx}`` (BSD);
    flatlandvr ``FlockTrackerClient/Bird.cc``.
    """

    baudrate: int = 38400            # 2400-115200 by DIP switch; flatland uses 38400 8N2
    stopbits: int = 2
    range_inches: float = 36.0       # standard range; 72 with the extended-range transmitter
    word_scale: float = 32768.0      # position = raw * range / 32768, angle = raw * pi / 32768
    phase_bit: int = 0x80
    # one-byte commands
    point: int = ord('B')
    stream: int = ord('@')
    button_mode: int = ord('M')      # + 1 byte (0 off, 1 on)
    button_read: int = ord('N')      # answered by 1 byte
    hemisphere: int = ord('L')       # + 1 word
    angle_align: int = ord('J')
    angle_align2: int = ord('q')
    ref_frame: int = ord('H')
    ref_frame2: int = ord('r')
    run: int = ord('F')
    sleep: int = ord('G')
    sync: int = ord('A')             # + 1 byte
    xon: int = 0x11
    xoff: int = 0x13
    fbb_reset: int = ord('/')
    examine: int = ord('O')          # + parameter number; answered by its value
    change: int = ord('P')           # + parameter number + value
    fbb_address_base: int = 0xF0     # 0xF0 + address selects one bird on the Fast Bird Bus
    param_group_mode: int = 0x23
    param_auto_config: int = 0x32
    # report rate: every 1, 2, 8 or 32 measurement cycles
    report_rates: tuple = ((ord('Q'), 1), (ord('R'), 2), (ord('S'), 8), (ord('T'), 32))
    measurement_rate_hz: float = 144.0   # quoted Flock measurement rate
    auto_config_pause_s: float = 0.3     # > 300 ms pauses around auto-configuration

    def configured(self, **changes: Any) -> 'FobProtocol':
        """Return a copy with ``changes`` applied (e.g. ``range_inches=72.0``)."""
        return replace(self, **changes)

    @property
    def position_scale(self) -> float:
        """Metres per position count."""
        return self.range_inches * INCH / self.word_scale

    @property
    def angle_scale(self) -> float:
        """Radians per angle count."""
        return math.pi / self.word_scale


DEFAULT = FobProtocol()

#: Output formats: name -> (command byte, words per record).
FORMATS = {
    'position': (ord('V'), 3),
    'angles': (ord('W'), 3),
    'matrix': (ord('X'), 9),
    'position_angles': (ord('Y'), 6),
    'position_matrix': (ord('Z'), 12),
    'quaternion': (ord('\\'), 4),
    'position_quaternion': (ord(']'), 7),
}
FORMAT_BY_COMMAND = {cmd: name for name, (cmd, _) in FORMATS.items()}


@dataclass(frozen=True)
class RecordLayout:
    """What one record holds: output format, button byte, group-mode address byte."""

    fmt: str = 'position_angles'
    button: bool = False
    group: bool = False

    def __post_init__(self):
        if self.fmt not in FORMATS:
            raise ValueError(f'unknown Flock output format {self.fmt!r}; use one of '
                             f'{sorted(FORMATS)}')

    @property
    def words(self) -> int:
        """Data words per record."""
        return FORMATS[self.fmt][1]

    @property
    def length(self) -> int:
        """Bytes per record."""
        return 2 * self.words + int(self.button) + int(self.group)


@dataclass
class FobRecord:
    """One decoded record in SI units (metres, radians, unitless matrix/quaternion)."""

    fmt: str
    words: tuple
    position_m: Optional[tuple] = None
    angles_rad: Optional[tuple] = None       # azimuth (Z), elevation (Y), roll (X)
    matrix: Optional[tuple] = None           # 9 elements in wire order
    quaternion: Optional[tuple] = None       # q0 (scalar), q1, q2, q3
    button: Optional[int] = None
    address: Optional[int] = None

    def to_json(self) -> dict:
        """JSON-ready dict (what ``graspil decode fob`` prints)."""
        out = {}
        for key in ('position_m', 'angles_rad', 'matrix', 'quaternion'):
            value = getattr(self, key)
            if value is not None:
                out[key] = [round(v, 9) for v in value]
        if self.button is not None:
            out['button'] = self.button
        if self.address is not None:
            out['address'] = self.address
        return out


# -- words and bytes ----------------------------------------------------------------------
def pack_words(words: Sequence[float], proto: 'FobProtocol' = DEFAULT) -> bytes:
    """Pack signed 16-bit words into 7-bit byte pairs; the first byte gets the phasing bit."""
    out = bytearray()
    for w in words:
        w = int(w) & 0xFFFF
        out.append((w >> 2) & 0x7F)
        out.append((w >> 9) & 0x7F)
    if out:
        out[0] |= proto.phase_bit
    return bytes(out)


def unpack_words(data: bytes, proto: 'FobProtocol' = DEFAULT) -> tuple:
    """Unpack byte pairs into signed 16-bit words (the phasing bit is ignored)."""
    mask = ~proto.phase_bit & 0xFF
    out = []
    for k in range(0, len(data) - 1, 2):
        w = ((((data[k + 1] & mask) << 8) | ((data[k] & mask) << 1)) << 1) & 0xFFFF
        out.append(w - 0x10000 if w & 0x8000 else w)
    return tuple(out)


def _to_word(value, scale):
    # the two least significant bits never reach the wire: round to a multiple of 4
    count = 4 * int(round(value / scale / 4.0))
    return max(-32768, min(32764, count))


def record_words(fmt: str, position_m: ArrayLike | None = None,
                 angles_rad: ArrayLike | None = None, matrix: Sequence[float] | None = None,
                 quaternion: tuple[float, float, float, float] | None = None,
                 proto: 'FobProtocol' = DEFAULT) -> list:
    """Convert SI values to the data words of a ``fmt`` record."""
    words = []
    if fmt.startswith('position'):
        words += [_to_word(v, proto.position_scale) for v in position_m]
    if fmt.endswith('angles'):
        words += [_to_word(v, proto.angle_scale) for v in angles_rad]
    if fmt.endswith('matrix'):
        words += [_to_word(v, 1.0 / proto.word_scale) for v in matrix]
    if fmt.endswith('quaternion'):
        words += [_to_word(v, 1.0 / proto.word_scale) for v in quaternion]
    if len(words) != FORMATS[fmt][1]:
        raise ValueError(f'{fmt} needs {FORMATS[fmt][1]} words, the values give {len(words)}')
    return words


def encode_record(layout: 'RecordLayout', words: Sequence[float], button: int = 0,
                  address: int = 1, proto: 'FobProtocol' = DEFAULT) -> bytes:
    """Encode one record: packed words [+ button byte] [+ address byte]."""
    if len(words) != layout.words:
        raise ValueError(f'{layout.fmt} records have {layout.words} words, got {len(words)}')
    out = bytearray(pack_words(words, proto))
    if layout.button:
        out.append(int(button) & 0x7F)
    if layout.group:
        out.append(int(address) & 0x7F)
    return bytes(out)


def decode_words(layout: 'RecordLayout', words: Any,
                 proto: 'FobProtocol' = DEFAULT) -> 'FobRecord':
    """Scale a record's words to SI units."""
    rec = FobRecord(fmt=layout.fmt, words=tuple(words))
    w = list(words)
    fmt = layout.fmt
    if fmt.startswith('position'):
        rec.position_m = tuple(v * proto.position_scale for v in w[:3])
        w = w[3:]
    if fmt.endswith('angles'):
        rec.angles_rad = tuple(v * proto.angle_scale for v in w[:3])
    elif fmt.endswith('matrix'):
        rec.matrix = tuple(v / proto.word_scale for v in w[:9])
    elif fmt.endswith('quaternion'):
        rec.quaternion = tuple(v / proto.word_scale for v in w[:4])
    return rec


# -- commands -----------------------------------------------------------------------------
def cmd_format(fmt: str) -> bytes:
    """Return the one-byte command selecting output format ``fmt``."""
    return bytes([FORMATS[fmt][0]])


def cmd_report_rate(divisor: int, proto: 'FobProtocol' = DEFAULT) -> bytes:
    """Return the report-rate command for every ``divisor``-th measurement (1, 2, 8 or 32)."""
    for cmd, d in proto.report_rates:
        if d == divisor:
            return bytes([cmd])
    raise ValueError(f'report rate divisor {divisor} not one of '
                     f'{[d for _, d in proto.report_rates]}')


def report_divisor_for(rate_hz: float, proto: 'FobProtocol' = DEFAULT) -> int:
    """Return the report-rate divisor whose rate is closest to ``rate_hz``."""
    return min((d for _, d in proto.report_rates),
               key=lambda d: abs(proto.measurement_rate_hz / d - rate_hz))


def cmd_button_mode(on: bool, proto: 'FobProtocol' = DEFAULT) -> bytes:
    """Button mode on or off (appends the button byte to every record)."""
    return bytes([proto.button_mode, 1 if on else 0])


def cmd_change(param: int, value: bytes, proto: 'FobProtocol' = DEFAULT) -> bytes:
    """CHANGE VALUE of parameter ``param`` (e.g. group mode 0x23) to ``value`` bytes."""
    return bytes([proto.change, param]) + bytes(value)


def cmd_examine(param: int, proto: 'FobProtocol' = DEFAULT) -> bytes:
    """EXAMINE VALUE of parameter ``param``."""
    return bytes([proto.examine, param])


#: HEMISPHERE data (axis byte, sign byte) per hemisphere. Source: the Flock of Birds
#: Installation and Operation Guide as remembered, NOT in the public driver code the rest of
#: this module follows: check it against your bird's manual before relying on it.
HEMISPHERES = {
    'forward': (0x00, 0x00), 'aft': (0x00, 0x01), 'upper': (0x0C, 0x01),
    'lower': (0x0C, 0x00), 'left': (0x06, 0x01), 'right': (0x06, 0x00),
}


def cmd_hemisphere(hemisphere: str, proto: 'FobProtocol' = DEFAULT) -> bytes:
    """HEMISPHERE command for a hemisphere name (see :data:`HEMISPHERES`)."""
    if hemisphere not in HEMISPHERES:
        raise ValueError(f'unknown hemisphere {hemisphere!r}; use one of {sorted(HEMISPHERES)}')
    return bytes([proto.hemisphere, *HEMISPHERES[hemisphere]])


def cmd_address(address: int, proto: 'FobProtocol' = DEFAULT) -> bytes:
    """Prefix byte addressing bird ``address`` on the Fast Bird Bus."""
    if not 0 <= address <= 14:
        raise ValueError(f'bird address {address} outside 0..14')
    return bytes([proto.fbb_address_base + address])


# -- decoding -----------------------------------------------------------------------------
class StreamDecoder:
    """Incremental decoder of a Flock record stream of one known :class:`RecordLayout`.

    Resynchronises on the phasing bit; every run of dropped bytes is one resync. Never raises.
    """

    def __init__(self, layout: 'RecordLayout' = RecordLayout(),
                 proto: 'FobProtocol' = DEFAULT) -> None:
        self.layout = layout
        self.proto = proto
        self.stats = DecoderStats()
        self._sync = ResyncTracker(self.stats)
        self._buf = b''

    def reset(self) -> None:
        """Forget partial input; counters are kept."""
        self._buf = b''
        self._sync.good()

    def feed(self, data: bytes) -> list:
        """Decode ``data``; return the completed :class:`FobRecord` list."""
        buf = self._buf + bytes(data) if self._buf else bytes(data)
        layout, proto = self.layout, self.proto
        length, nw, bit = layout.length, 2 * layout.words, proto.phase_bit
        out = []
        i, end = 0, len(buf)
        while i < end:
            if not buf[i] & bit:
                j = i + 1
                while j < end and not buf[j] & bit:
                    j += 1
                self._sync.drop(j - i)
                i = j
                continue
            if end - i < length:
                break
            rec = buf[i:i + length]
            if length > 1 and max(rec[1:]) & bit:
                bad = next(k for k in range(1, length) if rec[k] & bit)
                self._sync.drop(bad)
                i += bad
                continue
            r = decode_words(layout, unpack_words(rec[:nw], proto), proto)
            k = nw
            if layout.button:
                r.button = rec[k]
                k += 1
            if layout.group:
                r.address = rec[k]
            out.append(r)
            self.stats.records += 1
            self._sync.good()
            i += length
        self._buf = buf[i:]
        return out


@dataclass
class FobCommand:
    """One host command as the bird received it."""

    kind: str
    value: bytes = b''
    address: Optional[int] = None


class CommandParser:
    """Incremental parser of host-to-bird commands (what an emulated bird listens to)."""

    def __init__(self, proto: 'FobProtocol' = DEFAULT) -> None:
        self.proto = proto
        self._buf = b''
        p = proto
        self._simple = {p.point: 'point', p.stream: 'stream', p.button_read: 'button_read',
                        p.run: 'run', p.sleep: 'sleep', p.xon: 'xon', p.xoff: 'xoff',
                        p.fbb_reset: 'fbb_reset', p.angle_align: 'angle_align',
                        p.ref_frame: 'ref_frame'}
        self._rates = dict(p.report_rates)
        # value bytes after the command byte
        self._args = {p.button_mode: ('button_mode', 1), p.hemisphere: ('hemisphere', 2),
                      p.sync: ('sync', 1), p.examine: ('examine', 1),
                      p.angle_align2: ('angle_align2', 6), p.ref_frame2: ('ref_frame2', 6)}

    def feed(self, data: bytes) -> list:
        """Parse ``data``; return the completed :class:`FobCommand` list."""
        buf = self._buf + bytes(data)
        p = self.proto
        out = []
        i = 0
        while i < len(buf):
            start = i
            address = None
            if p.fbb_address_base <= buf[i] <= p.fbb_address_base + 14:
                if len(buf) - i < 2:
                    break
                address = buf[i] - p.fbb_address_base
                i += 1
            c = buf[i]
            rest = len(buf) - i
            if c in FORMAT_BY_COMMAND:
                out.append(FobCommand('format', FORMAT_BY_COMMAND[c].encode(), address))
                i += 1
            elif c in self._rates:
                out.append(FobCommand('report_rate', bytes([self._rates[c]]), address))
                i += 1
            elif c in self._simple:
                out.append(FobCommand(self._simple[c], b'', address))
                i += 1
            elif c in self._args:
                kind, n = self._args[c]
                if rest < 1 + n:
                    i = start
                    break
                out.append(FobCommand(kind, buf[i + 1:i + 1 + n], address))
                i += 1 + n
            elif c == p.change:
                if rest < 2:
                    i = start
                    break
                n = 1 if buf[i + 1] in (p.param_group_mode, p.param_auto_config) else 2
                if rest < 2 + n:
                    i = start
                    break
                out.append(FobCommand('change', buf[i + 1:i + 2 + n], address))
                i += 2 + n
            else:
                out.append(FobCommand('unknown', bytes([c]), address))
                i += 1
        self._buf = buf[i:]
        return out

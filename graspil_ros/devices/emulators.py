"""Emulated CyberGlove, Flock of Birds and CyberGrasp on a pseudo-terminal or a CAN bus.

Each emulator answers its device's commands (see the codec modules) and, driven by a scripted
human reach-grasp-lift-hold motion (the one operator model,
:class:`graspil_ros.operator.model.Operator`), streams what the real
device would. They are the hardware of the tests and of the demo; they can inject garbage
bytes and flipped bits to exercise the drivers' resynchronisation.

Run one as a process::

    python -m graspil_ros.devices.emulators cyberglove --pty /tmp/glove.tty
    python -m graspil_ros.devices.emulators fob --pty /tmp/fob.tty --rate 100
    python -m graspil_ros.devices.emulators cybergrasp --pty /tmp/grasp.tty
    python -m graspil_ros.devices.emulators cyberglove --can graspil --can-interface socketcan

``--pty LINK`` creates a pseudo-terminal and points the symlink ``LINK`` at its slave side
(a restarted emulator re-points it, which is how a driver sees the device come back). The
process prints ``READY <path>`` once it listens. python-can's ``virtual`` interface only
connects buses of one process: use :meth:`Emulator.start_thread` in-process for it.
"""

import argparse
import errno
import os
from pathlib import Path
import random
import select
import signal
import sys
import threading
import time
import tty
from typing import Any, Sequence

import numpy as np

from graspil_ros.devices import canmap, cyberglove, cybergrasp, fob
from graspil_ros.devices.capture import CaptureWriter
from graspil_ros.mapping.calibration import Calibration
from graspil_ros.mapping.palm import fob_angles_from_quaternion, FOB_TO_WORLD, Transform
from graspil_ros.operator.model import Operator


# -- endpoints ------------------------------------------------------------------------------
class PtyEndpoint:
    """The device end of a pseudo-terminal; the host opens :attr:`path` (or the symlink)."""

    medium = 'bytes'

    def __init__(self, link: Path | None = None) -> None:
        self.master, self._slave = os.openpty()
        tty.setraw(self._slave)
        os.set_blocking(self.master, False)
        self.path = os.ttyname(self._slave)
        self.link = Path(link) if link else None
        self.dropped = 0
        if self.link:
            tmp = self.link.with_name(self.link.name + f'.{os.getpid()}.tmp')
            if tmp.is_symlink() or tmp.exists():
                tmp.unlink()
            os.symlink(self.path, tmp)
            os.replace(tmp, self.link)

    @property
    def name(self) -> str:
        """Path a host should open."""
        return str(self.link or self.path)

    def read(self, timeout: float) -> bytes:
        """Return what the host wrote within ``timeout`` s."""
        ready, _, _ = select.select([self.master], [], [], max(0.0, timeout))
        if not ready:
            return b''
        try:
            return os.read(self.master, 4096)
        except OSError as error:
            if error.errno in (errno.EAGAIN, errno.EIO):
                return b''
            raise

    def write(self, data: bytes) -> None:
        """Write bytes to the host; drop what does not fit (nobody reading)."""
        try:
            n = os.write(self.master, data)
            self.dropped += len(data) - n
        except BlockingIOError:
            self.dropped += len(data)

    def close(self, unlink: bool = True) -> None:
        """Close both ends (the host sees the device vanish)."""
        for fd in (self.master, self._slave):
            try:
                os.close(fd)
            except OSError:
                pass
        if unlink and self.link and self.link.is_symlink() and \
                os.readlink(self.link) == self.path:
            self.link.unlink()


class CanEndpoint:
    """A python-can bus the emulated device sits on."""

    medium = 'can'

    def __init__(self, channel: str = 'graspil', interface: str = 'virtual',
                 bitrate: int = 1000000) -> None:
        import can
        kwargs = {'interface': interface, 'channel': channel}
        if interface != 'virtual':
            kwargs['bitrate'] = bitrate
        self.bus = can.Bus(**kwargs)
        self.name = f'{interface}:{channel}'

    def read(self, timeout: float) -> list:
        """Return the messages received within ``timeout`` s."""
        out = []
        msg = self.bus.recv(max(0.0, timeout))
        while msg is not None:
            out.append(msg)
            msg = self.bus.recv(0.0)
        return out

    def write(self, msgs: list) -> None:
        """Send messages."""
        for m in msgs:
            self.bus.send(m)

    def close(self, unlink: bool = True) -> None:
        """Shut the bus down."""
        self.bus.shutdown()


# -- emulator base --------------------------------------------------------------------------
class Emulator:
    """Event loop shared by the three devices: read commands, emit at the stream rate."""

    def __init__(self, endpoint: 'CanEndpoint | PtyEndpoint', rate_hz: float = 100.0,
                 garbage_rate: float = 0.0, corrupt_rate: float = 0.0, seed: int = 0,
                 capture: CaptureWriter | None = None) -> None:
        self.endpoint = endpoint
        self.medium = endpoint.medium
        self.rate_hz = float(rate_hz)
        self.streaming = False
        self.garbage_rate = garbage_rate
        self.corrupt_rate = corrupt_rate
        self._rng = random.Random(seed)
        self.frames_sent = 0
        self.garbage_sent = 0
        self.corrupted = 0
        self.seq = 0
        self._stop = threading.Event()
        self._thread = None
        self._t0 = time.monotonic()
        self._capture = capture
        self.commands = []          # every command received (tests look at them)

    @property
    def t(self) -> float:
        """Seconds since the emulator started (the motion script's clock)."""
        return time.monotonic() - self._t0

    # overridden by devices
    def on_input(self, data: bytes | list) -> None:
        """Handle host input (bytes, or CAN messages)."""

    def frame(self, t: float) -> bytes:
        """Return what to send at time ``t`` while streaming (bytes or CAN messages)."""
        return b''

    def tick(self, now: float) -> None:
        """Per-loop housekeeping (watchdogs)."""

    # sending with optional fault injection
    def send(self, data: bytes | list) -> None:
        """Send device output (bytes or CAN messages), injecting faults if asked."""
        if self.medium == 'bytes' and data:
            data = bytearray(data)
            if self.corrupt_rate and self._rng.random() < self.corrupt_rate:
                k = self._rng.randrange(len(data))
                data[k] ^= 1 << self._rng.randrange(8)
                self.corrupted += 1
            if self.garbage_rate and self._rng.random() < self.garbage_rate:
                junk = bytes(self._rng.randrange(256) for _ in range(self._rng.randint(1, 12)))
                data = bytearray(junk) + data
                self.garbage_sent += 1
            data = bytes(data)
            if self._capture:
                self._capture.write(data)
        if data:
            self.endpoint.write(data)

    def run(self, duration: float | None = None) -> None:
        """Serve until :meth:`stop` (or ``duration`` s)."""
        end = None if duration is None else time.monotonic() + duration
        next_frame = time.monotonic()
        while not self._stop.is_set():
            now = time.monotonic()
            if end is not None and now >= end:
                break
            wait = max(0.0, next_frame - now) if self.streaming else 0.02
            data = self.endpoint.read(min(wait, 0.02))
            if data:
                self.on_input(data)
            now = time.monotonic()
            self.tick(now)
            if self.streaming and now >= next_frame:
                self.send(self.frame(now - self._t0))
                self.frames_sent += 1
                self.seq = (self.seq + 1) & 0xFF
                next_frame += 1.0 / self.rate_hz
                if next_frame < now:
                    next_frame = now + 1.0 / self.rate_hz
            elif not self.streaming:
                next_frame = now

    def start_thread(self) -> 'Emulator':
        """Run in a daemon thread (in-process tests, virtual CAN)."""
        self._thread = threading.Thread(target=self.run, name=type(self).__name__, daemon=True)
        self._thread.start()
        return self

    def stop(self, close: bool = True) -> None:
        """Stop the loop (and close the endpoint)."""
        self._stop.set()
        if self._thread is not None:
            self._thread.join(5)
        if close:
            self.endpoint.close()

    def _commands_from(self, data, parser, base):
        if self.medium == 'bytes':
            return parser.feed(data)
        payload = b''.join(canmap.tunnel_bytes(m) for m in data
                           if m.arbitration_id == base + canmap.DEFAULT.tunnel_tx)
        return parser.feed(payload) if payload else []

    def _reply(self, data, base):
        if self.medium == 'bytes':
            self.endpoint.write(data)
        else:
            self.endpoint.write(canmap.tunnel_frames(base, canmap.DEFAULT.tunnel_rx, data))


# -- CyberGlove -----------------------------------------------------------------------------
class GloveEmulator(Emulator):
    """A CyberGlove: 8-bit or 16-bit frames, poll, set/get commands, sample period."""

    def __init__(self, endpoint: 'CanEndpoint | PtyEndpoint', motion: Any = None,
                 calibration: Calibration | None = None,
                 proto: cyberglove.GloveProtocol = cyberglove.DEFAULT, rate_hz: float = 100.0,
                 stream: bool = False, unplugged: bool = False, **kw: Any) -> None:
        super().__init__(endpoint, rate_hz, **kw)
        self.proto = proto
        self.motion = motion or Operator.stand_alone(cyberglove.SENSORS_22)
        cal = calibration or Calibration.load()
        self.names = cyberglove.sensor_names(proto.n_sensors)
        self.calibration = cal.subset(self.names)
        self._index = [cyberglove.SENSORS_22.index(n) for n in self.names]
        self.parser = cyberglove.CommandParser(proto)
        self.bits = 8
        self.streaming = stream
        self.unplugged = unplugged
        self.status = 0
        self.values = {'D': bytes([1 if proto.timestamp else 0]),
                       'U': bytes([1 if proto.status_byte else 0]),
                       'N': bytes([proto.n_sensors]), 'F': b'\x00', 'B': b'\x01', 'C': b'A',
                       'K': b'\xff\xff\xff', 'M': b'\xff\xff\xff', 'T': b'\x04\x80\x00\x01',
                       'V': b'graspil-emulator 1.0'}

    def normalised(self, t: float) -> np.ndarray:
        """Normalised sensor readings the motion script gives at ``t``."""
        angles = self.motion.glove_angles(t)[self._index]
        return np.clip(self.calibration.invert(angles), 0.0, 1.0)

    def raw(self, t: float) -> tuple:
        """Device values at ``t`` (8-bit or 16-bit)."""
        return cyberglove.denormalise(self.normalised(t), self.proto, self.bits)

    def frame(self, t: float, polled: bool = False) -> bytes | list:
        """One frame at ``t``."""
        if self.unplugged:
            return cyberglove.encode_error('g', self.proto)
        if self.medium == 'can':
            norm = cyberglove.normalise(self.raw(t), self.proto, self.bits)
            return canmap.encode_glove(self.seq, norm, self.status)
        if self.bits == 16:
            return cyberglove.encode_frame16(self.raw(t), self.proto, time_s=t)
        return cyberglove.encode_frame(self.raw(t), self.proto, status=self.status,
                                       timestamp=int(t * 1000), polled=polled)

    def on_input(self, data: bytes | list) -> None:
        """Answer the host's commands."""
        base = canmap.DEFAULT.glove_base
        for cmd in self._commands_from(data, self.parser, base):
            self.commands.append(cmd)
            if cmd.kind == 'stream':
                self.bits, self.streaming = 8, True
            elif cmd.kind == 'stream16':
                self.bits, self.streaming = 16, True
            elif cmd.kind == 'stop':
                self.streaming = False
            elif cmd.kind == 'poll':
                self.send(self.frame(self.t, polled=True))
            elif cmd.kind == 'restart':
                self.streaming, self.bits = False, 8
            elif cmd.kind == 'set':
                self.values[cmd.command] = cmd.value
                if cmd.command == 'D':
                    self.proto = self.proto.configured(timestamp=bool(cmd.value[0]))
                elif cmd.command == 'U':
                    self.proto = self.proto.configured(status_byte=bool(cmd.value[0]))
                self._reply(cyberglove.encode_set_reply(cmd.raw, self.proto), base)
            elif cmd.kind == 'get':
                value = self.values.get(cmd.command)
                if value is None:
                    self._reply(cyberglove.encode_error('s', self.proto), base)
                else:
                    self._reply(cyberglove.encode_get_reply(cmd.command, value, self.proto),
                                base)
            elif cmd.kind == 'period':
                rate = cyberglove.parse_sample_period(cmd.raw, self.proto)
                if rate:
                    self.rate_hz = rate
                self._reply(cyberglove.encode_set_reply(cmd.raw, self.proto), base)
            elif cmd.kind == 'enable16':
                self._reply(cyberglove.encode_set_reply(cmd.raw, self.proto), base)


# -- Flock of Birds -------------------------------------------------------------------------
class FobEmulator(Emulator):
    """A Flock of Birds bird: output formats, POINT/STREAM, button and group mode."""

    def __init__(self, endpoint: 'CanEndpoint', motion: Any = None,
                 proto: fob.FobProtocol = fob.DEFAULT, rate_hz: float = 100.0,
                 tracker_to_world: Transform = FOB_TO_WORLD,
                 sensor_to_palm: Transform | None = None, address: int = 1, stream: bool = False,
                 **kw: Any) -> None:
        super().__init__(endpoint, rate_hz, **kw)
        self.proto = proto
        self.motion = motion or Operator.stand_alone(cyberglove.SENSORS_22)
        self.world_to_tracker = tracker_to_world.inverse()
        self.palm_to_sensor = (sensor_to_palm or Transform()).inverse()
        self.layout = fob.RecordLayout()
        self.address = address
        self.parser = fob.CommandParser(proto)
        self.streaming = stream
        self.paused = False
        self.button = 0
        self.measurement_rate = float(rate_hz)

    def sensor_pose(self, t: float) -> tuple:
        """Receiver pose in the transmitter frame at ``t``: (position m, quaternion xyzw)."""
        p, q = self.motion.palm_pose(t)
        palm = self.world_to_tracker.compose(Transform(p, q))
        sensor = palm.compose(self.palm_to_sensor)
        return sensor.translation, sensor.rotation

    def frame(self, t: float) -> bytes | list:
        """One record at ``t``."""
        if self.paused:
            return b'' if self.medium == 'bytes' else []
        pos, quat = self.sensor_pose(t)
        angles = fob_angles_from_quaternion(quat)
        if self.medium == 'can':
            return canmap.encode_fob(self.seq, pos, angles, self.button)
        fmt = self.layout.fmt
        matrix = quaternion = None
        if fmt.endswith('matrix'):
            from scipy.spatial.transform import Rotation
            matrix = Rotation.from_quat(quat).as_matrix().ravel()
        if fmt.endswith('quaternion'):
            quaternion = [quat[3], quat[0], quat[1], quat[2]]
        words = fob.record_words(fmt, pos, angles, matrix, quaternion, self.proto)
        return fob.encode_record(self.layout, words, self.button, self.address, self.proto)

    def on_input(self, data: bytes | list) -> None:
        """Answer the host's commands."""
        base = canmap.DEFAULT.fob_base
        for cmd in self._commands_from(data, self.parser, base):
            self.commands.append(cmd)
            k = cmd.kind
            if k == 'format':
                self.layout = fob.RecordLayout(cmd.value.decode(), self.layout.button,
                                               self.layout.group)
            elif k == 'point':
                self.send(self.frame(self.t))
            elif k == 'stream':
                self.streaming, self.paused = True, False
            elif k in ('sleep', 'fbb_reset'):
                self.streaming = False
            elif k == 'xoff':
                self.paused = True
            elif k == 'xon':
                self.paused = False
            elif k == 'report_rate':
                self.rate_hz = self.measurement_rate / cmd.value[0]
            elif k == 'button_mode':
                self.layout = fob.RecordLayout(self.layout.fmt, bool(cmd.value[0]),
                                               self.layout.group)
            elif k == 'button_read':
                self._reply(bytes([self.button]), base)
            elif k == 'change' and cmd.value[0] == self.proto.param_group_mode:
                self.layout = fob.RecordLayout(self.layout.fmt, self.layout.button,
                                               bool(cmd.value[1]))
            elif k == 'examine':
                value = int(self.layout.group) if cmd.value[0] == self.proto.param_group_mode \
                    else 0
                self._reply(bytes([value, 0]), base)


# -- CyberGrasp -----------------------------------------------------------------------------
class GraspEmulator(Emulator):
    """A CyberGrasp: applies clamped forces when enabled, reports STATUS, own watchdog."""

    def __init__(self, endpoint: 'CanEndpoint',
                 proto: cybergrasp.GraspProtocol = cybergrasp.DEFAULT, rate_hz: float = 100.0,
                 **kw: Any) -> None:
        super().__init__(endpoint, rate_hz, **kw)
        self.proto = proto
        self.decoder = (cybergrasp.StreamDecoder(proto) if self.medium == 'bytes'
                        else canmap.GraspCanDecoder(direction='host', proto=proto))
        self.enabled = False
        self.applied = [0.0] * 5
        self.faults = 0
        self.last_force = time.monotonic()
        self.streaming = True          # status frames flow from power-on
        self.forces_seen = []          # (t, forces) of every FORCE frame received

    def status_frame(self) -> bytes | list:
        """Build the STATUS frame of the current state."""
        payload_frame = cybergrasp.encode_status(self.seq, self.applied, self.enabled,
                                                 self.faults, self.proto)
        if self.medium == 'bytes':
            return payload_frame
        body = payload_frame[len(self.proto.sync) + 3:-2]
        return canmap.encode_grasp(self.proto.t_status, self.seq, body)

    def frame(self, t: float) -> bytes | list:
        """Periodic STATUS."""
        return self.status_frame()

    def on_input(self, data: bytes | list) -> None:
        """Apply the host's frames."""
        p = self.proto
        for f in self.decoder.feed(data):
            self.commands.append(f)
            if f.type == p.t_force:
                forces = list(f.forces_n(p))
                if any(v > p.max_force_n for v in forces):
                    self.faults |= 0x01
                forces = [min(max(v, 0.0), p.max_force_n) for v in forces]
                self.forces_seen.append((self.t, forces))
                self.last_force = time.monotonic()
                self.applied = forces if self.enabled else [0.0] * 5
            elif f.type == p.t_enable:
                self.enabled = f.enabled
                if not self.enabled:
                    self.applied = [0.0] * 5
            elif f.type == p.t_status_request:
                self.send(self.status_frame())
            elif f.type == p.t_clear_faults:
                self.faults = 0

    def tick(self, now: float) -> None:
        """Device watchdog: zero forces when the host stops sending."""
        if any(self.applied) and now - self.last_force > self.proto.device_watchdog_s:
            self.applied = [0.0] * 5
            self.faults |= 0x02


# -- as a child process (tests, demo) --------------------------------------------------------
class EmulatorProcess:
    """An emulator in a child process on a pty symlink; :meth:`kill` and :meth:`start` again.

    ``EmulatorProcess('cyberglove', '/tmp/glove.tty', '--garbage-rate', 0.1)`` returns once
    the emulator printed ``READY``. Killing it makes the device vanish for the driver;
    starting it again re-points the same symlink at a new pseudo-terminal.
    """

    def __init__(self, device: str, link: Path | str, *args: Any, start: bool = True) -> None:
        self.device, self.link, self.args = device, str(link), [str(a) for a in args]
        self.proc = None
        if start:
            self.start()

    def start(self, timeout: float = 20.0) -> 'EmulatorProcess':
        """Start the emulator and wait for its READY line."""
        import subprocess
        self.proc = subprocess.Popen(
            [sys.executable, '-m', 'graspil_ros.devices.emulators', self.device, '--pty',
             self.link, *self.args], stdout=subprocess.PIPE, text=True)
        ready, _, _ = select.select([self.proc.stdout], [], [], timeout)
        line = self.proc.stdout.readline() if ready else ''
        if not line.startswith('READY'):
            self.kill()
            raise RuntimeError(f'{self.device} emulator did not start (said {line!r})')
        return self

    def alive(self) -> bool:
        """Return True while the process runs."""
        return self.proc is not None and self.proc.poll() is None

    def kill(self) -> None:
        """SIGKILL: the device vanishes mid-stream."""
        if self.alive():
            self.proc.kill()
            self.proc.wait(10)

    def stop(self) -> None:
        """SIGTERM, then SIGKILL."""
        if self.alive():
            self.proc.terminate()
            try:
                self.proc.wait(5)
            except Exception:  # noqa: BLE001 - TimeoutExpired
                self.kill()


# -- process entry point --------------------------------------------------------------------
def build(device: str, endpoint: 'CanEndpoint | PtyEndpoint',
          args: Any) -> 'GraspEmulator | FobEmulator | GloveEmulator':
    """Build the emulator ``device`` on ``endpoint`` from parsed arguments."""
    motion = Operator.stand_alone(cyberglove.SENSORS_22, loop=not args.no_loop,
                                  tremor_rad=args.jitter, seed=args.seed)
    kw = {'garbage_rate': args.garbage_rate, 'corrupt_rate': args.corrupt_rate,
          'seed': args.seed}
    if device == 'cyberglove':
        cal = Calibration.load(args.calibration or None)
        return GloveEmulator(endpoint, motion, cal, rate_hz=args.rate or 100.0,
                             stream=args.stream, **kw)
    if device == 'fob':
        return FobEmulator(endpoint, motion, rate_hz=args.rate or 100.0, stream=args.stream,
                           **kw)
    return GraspEmulator(endpoint, rate_hz=args.rate or 100.0, **kw)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Emulator command-line options (also used by ``graspil emulate``)."""
    parser.add_argument('device', choices=('cyberglove', 'fob', 'cybergrasp'))
    where = parser.add_mutually_exclusive_group()
    where.add_argument('--pty', metavar='LINK',
                       help='create a pseudo-terminal, symlink LINK to it (default)')
    where.add_argument('--can', metavar='CHANNEL', help='sit on a CAN bus channel')
    parser.add_argument('--can-interface', default='socketcan',
                        help='python-can interface with --can (default socketcan)')
    parser.add_argument('--rate', type=float, default=0.0, help='stream rate, Hz')
    parser.add_argument('--duration', type=float, default=None, help='stop after S seconds')
    parser.add_argument('--stream', action='store_true',
                        help='stream from power-on (no start command needed)')
    parser.add_argument('--no-loop', action='store_true', help='one motion cycle, then hold')
    parser.add_argument('--jitter', type=float, default=0.0,
                        help='physiological tremor at the finger joints, rad (the palm '
                        'trembles 0.2 m/rad of it, at 10 Hz)')
    parser.add_argument('--garbage-rate', type=float, default=0.0,
                        help='probability per frame of garbage bytes before it')
    parser.add_argument('--corrupt-rate', type=float, default=0.0,
                        help='probability per frame of one flipped bit')
    parser.add_argument('--seed', type=int, default=0)
    parser.add_argument('--calibration', default='', help='glove calibration YAML')
    parser.add_argument('--capture', default='', help='also write what is sent to a .grcap')


def run(args: Any) -> int:
    """Run one emulator until SIGINT/SIGTERM or ``--duration``."""
    if args.can:
        endpoint = CanEndpoint(args.can, args.can_interface)
    else:
        endpoint = PtyEndpoint(args.pty)
    capture = CaptureWriter(args.capture, device=args.device, source='emulator') \
        if args.capture else None
    emulator = build(args.device, endpoint, args)
    emulator._capture = capture

    def _stop(*_):
        emulator._stop.set()
    signal.signal(signal.SIGTERM, _stop)
    signal.signal(signal.SIGINT, _stop)
    print(f'READY {endpoint.name}', flush=True)
    try:
        emulator.run(args.duration)
    finally:
        endpoint.close()
        if capture:
            capture.close()
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m graspil_ros.devices.emulators DEVICE ...``."""
    parser = argparse.ArgumentParser(prog='python -m graspil_ros.devices.emulators',
                                     description='Emulate a CyberGlove, Flock of Birds or '
                                     'CyberGrasp on a pseudo-terminal or CAN bus.')
    add_arguments(parser)
    return run(parser.parse_args(argv))


if __name__ == '__main__':
    sys.exit(main())

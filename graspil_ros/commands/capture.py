"""``graspil capture PORT FILE``: record the raw bytes a serial port sends, with timestamps.

PORT is any pyserial URL (``/dev/ttyUSB0``, a pty path, ``loop://``). FILE gets the
``.grcap`` format of :mod:`graspil_ros.devices.capture`, which ``graspil decode`` and the
drivers' ``replay`` transport read. ``--send`` writes start commands first (e.g. ``S`` for a
CyberGlove stream, ``Y@`` for a Flock POSITION/ANGLES stream).
"""

import sys
import time

from graspil_ros.devices.capture import CaptureWriter
from graspil_ros.devices.transports import SerialTransport, TransportConfig, TransportError

NAME = 'capture'
HELP = 'record raw bytes from a serial port into a timestamped .grcap capture'


def add_arguments(parser):
    """Register the options."""
    parser.add_argument('port', help='pyserial URL or device path')
    parser.add_argument('file', help='capture file to write (.grcap)')
    parser.add_argument('--baudrate', type=int, default=115200)
    parser.add_argument('--stopbits', type=int, choices=(1, 2), default=1)
    parser.add_argument('--duration', type=float, default=None, help='stop after S seconds')
    parser.add_argument('--send', default='', help='bytes to send first; \\xNN escapes work')
    parser.add_argument('--device', default='', help='device name stored in the header')
    parser.add_argument('--quiet', action='store_true', help='no progress on stderr')


def run(args):
    """Capture until Ctrl-C or --duration."""
    config = TransportConfig(kind='serial', port=args.port, baudrate=args.baudrate,
                             stopbits=args.stopbits)
    port = SerialTransport(config)
    try:
        port.open()
    except TransportError as error:
        print(f'graspil capture: {error}', file=sys.stderr)
        return 2
    start = time.monotonic()
    shown = start
    with CaptureWriter(args.file, device=args.device, source=args.port,
                       baudrate=args.baudrate) as writer:
        try:
            if args.send:
                port.write(args.send.encode('latin-1').decode('unicode_escape')
                           .encode('latin-1'))
            while args.duration is None or time.monotonic() - start < args.duration:
                data = port.read(0.05)
                if data:
                    writer.write(data)
                now = time.monotonic()
                if not args.quiet and now - shown >= 1.0:
                    shown = now
                    print(f'\rcapture: {writer.bytes} bytes in {writer.chunks} chunks, '
                          f'{now - start:.0f} s', end='', file=sys.stderr, flush=True)
                    writer.flush()
        except KeyboardInterrupt:
            pass
        except TransportError as error:
            print(f'\ngraspil capture: port lost: {error}', file=sys.stderr)
            return 1
        finally:
            port.close()
        if not args.quiet:
            print(f'\rcapture: {writer.bytes} bytes in {writer.chunks} chunks written to '
                  f'{args.file}', file=sys.stderr)
    return 0

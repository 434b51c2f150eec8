r"""The raw byte capture file (``.grcap``): what a port sent, chunk by chunk, with timestamps.

Layout (all integers little-endian)::

    b'GRCAP1\n'                       magic, 7 bytes
    one line of JSON + b'\n'          header: {"device", "source", "baudrate",
                                       "started_unix", "format": "graspil-capture-1"}
    repeated chunk records:
        float64  t                     seconds since the capture started (monotonic clock)
        uint32   n                     number of bytes
        n bytes                        exactly as read from the port

A file without the magic is read as a plain byte dump (one chunk at t = 0), so
``graspil decode`` also takes ``cat /dev/ttyUSB0 > dump.bin`` files.
"""

import json
from pathlib import Path
import struct
import time

MAGIC = b'GRCAP1\n'
_CHUNK = struct.Struct('<dI')


class CaptureWriter:
    """Append timestamped chunks to a capture file."""

    def __init__(self, path: Path | str, device: str = '', source: str = '',
                 baudrate: int = 0) -> None:
        self.path = Path(path)
        self._file = open(self.path, 'wb')
        self._t0 = time.monotonic()
        header = {'format': 'graspil-capture-1', 'device': device, 'source': source,
                  'baudrate': baudrate, 'started_unix': time.time()}
        self._file.write(MAGIC + json.dumps(header).encode() + b'\n')
        self.chunks = 0
        self.bytes = 0

    def write(self, data: bytes, t: float | None = None) -> None:
        """Record ``data`` read at ``t`` (seconds since start; now if None)."""
        if not data:
            return
        if t is None:
            t = time.monotonic() - self._t0
        self._file.write(_CHUNK.pack(float(t), len(data)) + bytes(data))
        self.chunks += 1
        self.bytes += len(data)

    def flush(self) -> None:
        """Flush to disk."""
        self._file.flush()

    def close(self) -> None:
        """Close the file."""
        self._file.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def read_capture(path: Path | str) -> tuple:
    """Return ``(header, [(t, bytes), ...])`` of a capture file (or of a plain byte dump).

    A truncated last chunk is returned as far as it goes (a capture cut by a crash is still
    readable).
    """
    data = Path(path).read_bytes()
    if not data.startswith(MAGIC):
        return {'format': 'raw'}, [(0.0, data)] if data else []
    end = data.find(b'\n', len(MAGIC))
    if end < 0:
        raise ValueError(f'{path}: capture header is not terminated')
    try:
        header = json.loads(data[len(MAGIC):end])
    except json.JSONDecodeError as error:
        raise ValueError(f'{path}: capture header is not JSON ({error})') from None
    chunks = []
    pos = end + 1
    while pos + _CHUNK.size <= len(data):
        t, n = _CHUNK.unpack_from(data, pos)
        pos += _CHUNK.size
        chunks.append((t, data[pos:pos + n]))
        pos += n
    return header, chunks


def write_capture(path: Path | str, chunks: list[tuple[float, bytes]], device: str = '',
                  source: str = '') -> None:
    """Write ``[(t, bytes), ...]`` as a capture file (tests, emulators)."""
    with CaptureWriter(path, device=device, source=source) as w:
        for t, data in chunks:
            w.write(data, t)

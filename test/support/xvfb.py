"""A private X server for GUI tests: Xvfb with its screen memory-mapped to a file.

``Xvfb -fbdir DIR`` keeps the screen in ``DIR/Xvfb_screen0`` in X's own XWD dump format,
so a test reads what is on the screen at any moment (a screenshot no client takes).
"""

import os
from pathlib import Path
import shutil
import subprocess
import time

import numpy as np


def available():
    """True if the Xvfb binary is installed (``make xvfb``: Debian package xvfb)."""
    return shutil.which('Xvfb') is not None


class Xvfb:
    """Start ``Xvfb :N`` on a free display number; ``.env`` has its DISPLAY."""

    def __init__(self, directory, width=1024, height=768):
        self.directory = Path(directory)
        self.directory.mkdir(parents=True, exist_ok=True)
        self.proc = None
        for n in range(150, 250):
            if Path(f'/tmp/.X11-unix/X{n}').exists() or Path(f'/tmp/.X{n}-lock').exists():
                continue
            proc = subprocess.Popen(
                ['Xvfb', f':{n}', '-screen', '0', f'{width}x{height}x24', '-fbdir',
                 str(self.directory), '-nolisten', 'tcp'],
                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            deadline = time.monotonic() + 20
            while time.monotonic() < deadline and proc.poll() is None:
                if Path(f'/tmp/.X11-unix/X{n}').exists() and self.screen_file.exists():
                    self.proc, self.display = proc, f':{n}'
                    return
                time.sleep(0.05)
            proc.kill()
            proc.wait()
        raise RuntimeError('could not start Xvfb on any display :150-:249')

    @property
    def screen_file(self):
        return self.directory / 'Xvfb_screen0'

    @property
    def env(self):
        return {**os.environ, 'DISPLAY': self.display}

    def screenshot(self):
        """Return the screen as an (H, W, 3) uint8 RGB array."""
        return read_xwd(self.screen_file.read_bytes())

    def stop(self):
        if self.proc is not None:
            self.proc.terminate()
            self.proc.wait(timeout=10)
            self.proc = None


def read_xwd(data):
    """Decode a 24/32-bit TrueColor ZPixmap XWD dump into an (H, W, 3) uint8 RGB array."""
    head = np.frombuffer(data[:100], dtype='>u4')
    header_size, version, fmt, depth, width, height = (int(v) for v in head[:6])
    byte_order, bits_per_pixel, bytes_per_line = int(head[7]), int(head[11]), int(head[12])
    ncolors = int(head[19])
    if version != 7 or fmt != 2 or bits_per_pixel != 32 or depth != 24:
        raise ValueError(f'unsupported XWD dump (version {version}, format {fmt}, depth '
                         f'{depth}, {bits_per_pixel} bits per pixel)')
    start = header_size + 12 * ncolors
    rows = np.frombuffer(data, dtype=np.uint8, count=height * bytes_per_line, offset=start)
    pixels = rows.reshape(height, bytes_per_line)[:, :4 * width].reshape(height, width, 4)
    # masks red 0xff0000, green 0xff00, blue 0xff: in LSB order the bytes are B, G, R, X
    return pixels[:, :, [2, 1, 0]] if byte_order == 0 else pixels[:, :, [1, 2, 3]]

"""A device link: a transport joined to the codec of one device on that transport's medium.

Drivers talk to a :class:`DeviceLink` only: ``read()`` gives decoded records, ``command()``
sends serial command bytes (tunnelled on CAN, see :mod:`.canmap`), ``request()`` sends a command
and waits for its reply, ``send_grasp()`` sends a CyberGrasp frame. Which transport is behind
(serial, CAN, replay, CAN log) is a configuration detail.
"""

import time
from typing import Any

from graspil_ros.devices import canmap, cyberglove, cybergrasp, fob
from graspil_ros.devices.base import DecoderStats
from graspil_ros.devices.transports import make_transport, TransportConfig

DEVICES = ('cyberglove', 'fob', 'cybergrasp')


class DeviceLink:
    """One device behind one transport."""

    def __init__(self, device: str, config: TransportConfig, *,
                 glove: cyberglove.GloveProtocol = cyberglove.DEFAULT, glove_bits: int = 8,
                 fob_layout: fob.RecordLayout | None = None,
                 fob_proto: fob.FobProtocol = fob.DEFAULT,
                 grasp: cybergrasp.GraspProtocol = cybergrasp.DEFAULT,
                 cmap: canmap.CanMap = canmap.DEFAULT, direction: str = 'host') -> None:
        if device not in DEVICES:
            raise ValueError(f'unknown device {device!r}; use one of {list(DEVICES)}')
        self.device = device
        self.config = config
        self.cmap = cmap
        self.grasp = grasp
        self.medium = config.medium
        self._direction = direction
        self._make_decoder = {
            ('cyberglove', 'bytes'): lambda: cyberglove.StreamDecoder(glove, glove_bits),
            ('cyberglove', 'can'): lambda: canmap.GloveCanDecoder(glove.n_sensors, cmap),
            ('fob', 'bytes'): lambda: fob.StreamDecoder(fob_layout or fob.RecordLayout(),
                                                         fob_proto),
            ('fob', 'can'): lambda: canmap.FobCanDecoder(cmap),
            ('cybergrasp', 'bytes'): lambda: cybergrasp.StreamDecoder(grasp),
            ('cybergrasp', 'can'): lambda: canmap.GraspCanDecoder(
                cmap, grasp, 'device' if direction == 'host' else 'host'),
        }[(device, self.medium)]
        self.decoder = self._make_decoder()
        self.totals = DecoderStats()          # counters of decoders of earlier connections
        self.transport = make_transport(
            config, canmap.filters(device, cmap) if self.medium == 'can' else None)
        self._listening = False
        self._restarts = 0
        self._replies = bytearray()
        self._base = {'cyberglove': cmap.glove_base, 'fob': cmap.fob_base,
                      'cybergrasp': cmap.grasp_base}[device]

    # -- state --------------------------------------------------------------------------
    @property
    def is_open(self) -> bool:
        """Return True while the transport is open."""
        return self.transport.is_open

    def stats(self) -> DecoderStats:
        """Return the decoder counters summed over every connection so far."""
        total = DecoderStats()
        total.add(self.totals)
        total.add(self.decoder.stats)
        return total

    def open(self) -> None:
        """Open the transport with a fresh decoder (counters carry over)."""
        self.transport.open()
        self.totals.add(self.decoder.stats)
        self.decoder = self._make_decoder()

    def close(self) -> None:
        """Close the transport."""
        self.transport.close()

    # -- data ---------------------------------------------------------------------------
    def read(self, timeout: float = 0.05) -> list[Any]:
        """Return the records decoded from what arrives within ``timeout`` s."""
        chunk = self.transport.read(timeout)
        restarts = getattr(self.transport, 'restarts', 0)
        if restarts != self._restarts:          # a looping replay started over
            self._restarts = restarts
            self.decoder.reset()
        if not chunk:
            return []
        if self._listening and self.medium == 'bytes':
            self._replies += chunk     # a reply, not a stream: keep it from the decoder
            return []
        return self.decoder.feed(chunk)

    def read_raw(self, timeout: float = 0.05) -> bytes | list:
        """Return undecoded input (bytes or CAN messages) for captures."""
        return self.transport.read(timeout)

    # -- commands -----------------------------------------------------------------------
    def command(self, data: bytes) -> None:
        """Send serial command bytes to the device (CAN: through the command tunnel)."""
        if self.medium == 'bytes':
            self.transport.write(bytes(data))
        else:
            self.transport.write(canmap.tunnel_frames(self._base, self.cmap.tunnel_tx, data))

    def reply(self, data: bytes) -> None:
        """Send reply bytes from the device side (emulators on CAN use the reply tunnel)."""
        if self.medium == 'bytes':
            self.transport.write(bytes(data))
        else:
            self.transport.write(canmap.tunnel_frames(self._base, self.cmap.tunnel_rx, data))

    def request(self, data: bytes, until: bytes = b'\x00', size: int | None = None,
                timeout: float = 0.3) -> tuple[bytes | None, list]:
        """Send ``data`` and return the reply up to ``until`` (or ``size`` bytes), or None.

        Records decoded meanwhile are returned too: ``(reply, records)``.
        """
        self._replies.clear()
        if self.medium == 'can':
            self.decoder.replies.clear()
        self._listening = True
        records = []
        try:
            self.command(data)
            deadline = time.monotonic() + timeout
            while time.monotonic() < deadline:
                records += self.read(min(0.02, max(0.0, deadline - time.monotonic())))
                buf = self._replies if self.medium == 'bytes' else self.decoder.replies
                if size is not None and len(buf) >= size:
                    return bytes(buf[:size]), records
                if until is not None and size is None:
                    j = buf.find(until)
                    if j >= 0:
                        return bytes(buf[:j + len(until)]), records
            return None, records
        finally:
            self._listening = False

    def flush_input(self, settle: float = 0.05) -> None:
        """Read and drop input for ``settle`` s (after stopping a stream)."""
        deadline = time.monotonic() + settle
        while time.monotonic() < deadline:
            self.transport.read(0.01)
        self.transport.reset_input()

    def send_grasp(self, ftype: int, seq: int, payload: bytes = b'') -> None:
        """Send one CyberGrasp frame (type, sequence number, serial payload)."""
        if self.medium == 'bytes':
            self.transport.write(cybergrasp.encode(ftype, seq, payload, self.grasp))
        else:
            self.transport.write(canmap.encode_grasp(ftype, seq, payload, self.cmap, self.grasp))

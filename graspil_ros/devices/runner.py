"""Run a device link in its own thread: connect, configure, read, reconnect (no rclpy).

The ROS executor never touches the transport: :class:`DeviceRunner` owns the link in a reader
thread, puts decoded records (with their arrival time) in a queue and calls ``notify()``
(the node triggers a guard condition with it), or hands them to ``on_records`` right in the
reader thread (lowest latency: the node publishes from there). When the device disappears
(port closed, pty gone, bus down) it closes the link and retries every ``reconnect_period``
s, running ``configure(link)`` again once it is back. ``periodic(link, now)`` is called every
loop turn (the CyberGrasp driver sends its forces from there). :meth:`DeviceRunner.replace_link`
moves the runner onto another link (another port, transport or codec setting) the same way:
the reader thread closes the old link and connects the new one.
"""

from collections import deque
from dataclasses import dataclass
import threading
import time
from typing import Callable

from graspil_ros import scheduling
from graspil_ros.devices.link import DeviceLink
from graspil_ros.devices.transports import EndOfReplay, TransportError


@dataclass
class RunnerState:
    """What the diagnostics report besides the decoder counters."""

    connected: bool = False
    connects: int = 0
    disconnects: int = 0
    last_error: str = ''
    last_data: float = 0.0          # monotonic time of the last record
    finished: bool = False          # a replay ran to its end
    stalls: int = 0                 # configure retried because data stopped


class DeviceRunner:
    """A reader thread around a :class:`~.link.DeviceLink`."""

    def __init__(self, link: DeviceLink, configure: Callable[[DeviceLink], None] | None = None,
                 notify: Callable[[], None] | None = None,
                 periodic: Callable[[DeviceLink, float], None] | None = None,
                 reconnect_period: float = 1.0, data_timeout: float = 1.0,
                 read_timeout: float = 0.02, expect_data: bool = True,
                 log: Callable[[str, str], None] | None = None,
                 on_records: Callable[[list], None] | None = None, priority: int = 0) -> None:
        self.link = link
        self.configure = configure or (lambda link: None)
        self.notify = notify or (lambda: None)
        self.periodic = periodic
        self.reconnect_period = reconnect_period
        self.data_timeout = data_timeout
        self.read_timeout = read_timeout
        self.expect_data = expect_data
        self._log = log or (lambda level, text: None)
        self.on_records = on_records        # called in the reader thread, bypassing the queue
        self.priority = priority            # SCHED_FIFO priority of the reader thread (0: no)
        self.state = RunnerState()
        self.records = deque(maxlen=10000)
        self._stop = threading.Event()
        self._reconnect = threading.Event()
        self._next = None               # (link, before_close) waiting for the reader thread
        self._next_lock = threading.Lock()
        self._thread = None

    def log(self, level: str, text: str) -> None:
        """Log through the owner's logger; a failing logger never stops the thread."""
        try:
            self._log(level, text)
        except Exception:  # noqa: BLE001
            pass

    def start(self) -> 'DeviceRunner':
        """Start the reader thread."""
        self._thread = threading.Thread(target=self._run, name=f'{self.link.device}-reader',
                                        daemon=True)
        self._thread.start()
        return self

    def stop(self, before_close: Callable[[], None] | None = None) -> None:
        """Stop the thread, run ``before_close(link)`` if connected, close the link."""
        self._stop.set()
        if self._thread is not None:
            self._thread.join(3.0)
        if before_close and self.link.is_open:
            try:
                before_close(self.link)
            except (TransportError, OSError):
                pass
        self.link.close()

    def request_reconnect(self) -> None:
        """Close the link and connect (and configure) again, from the reader thread."""
        self.state.finished = False
        self._reconnect.set()

    def replace_link(self, link: DeviceLink,
                     before_close: Callable[[], None] | None = None) -> None:
        """Use ``link`` from now on (a live transport or codec change).

        The reader thread runs ``before_close(old_link)`` if it is open (e.g. zero the
        forces), closes it and connects ``link`` (configuring it) as on a reconnect; the
        decoder counters of the old link carry over into ``link.totals``.
        """
        with self._next_lock:
            self._next = (link, before_close)
        self.request_reconnect()

    def drain(self) -> list:
        """Return and remove the queued ``(arrival_time, record)`` pairs."""
        out = []
        while self.records:
            out.append(self.records.popleft())
        return out

    # -- thread -------------------------------------------------------------------------
    def _connect(self):
        st = self.state
        try:
            self.link.open()
            self.configure(self.link)
        except TransportError as error:
            self.link.close()
            if str(error) != st.last_error:
                self.log('warn', f'{self.link.config.describe()}: {error}; retrying every '
                         f'{self.reconnect_period} s')
            st.last_error = str(error)
            return False
        st.connected = True
        st.connects += 1
        st.last_data = time.monotonic()
        self.log('info', f'connected to {self.link.config.describe()}'
                 + (f' (reconnect {st.connects - 1})' if st.connects > 1 else ''))
        return True

    def _lost(self, error):
        st = self.state
        self.link.close()
        st.connected = False
        st.disconnects += 1
        st.last_error = str(error)
        self.log('error', f'device lost: {error}')
        self.notify()

    def _set_priority(self):
        if not self.priority:
            return
        try:
            scheduling.set_fifo(self.priority)
            self.log('info', f'reader thread runs SCHED_FIFO priority {self.priority}')
        except (OSError, AttributeError) as error:
            self.log('warn', f'cannot give the reader thread SCHED_FIFO priority '
                     f'{self.priority} ({error}); it runs with normal priority (needs '
                     f'{scheduling.NEEDS})')

    def _run(self):
        self._set_priority()
        st = self.state
        while not self._stop.is_set():
            if self._reconnect.is_set():
                self._reconnect.clear()
                with self._next_lock:
                    nxt, self._next = self._next, None
                if nxt is not None and nxt[1] is not None and self.link.is_open:
                    try:
                        nxt[1](self.link)
                    except (TransportError, OSError):
                        pass
                if self.link.is_open:
                    self.link.close()
                    st.connected = False
                    self.log('info', 'reconnecting on request')
                if nxt is not None:
                    nxt[0].totals.add(self.link.stats())
                    self.link = nxt[0]
                    st.last_error = ''
                    self.log('info', f'now using {self.link.config.describe()}')
            if not self.link.is_open:
                if st.finished:
                    self._stop.wait(0.2)
                    continue
                if not self._connect():
                    self._stop.wait(self.reconnect_period)
                    continue
            try:
                records = self.link.read(self.read_timeout)
                now = time.monotonic()
                if records:
                    st.last_data = now
                    wall = time.time()
                    if self.on_records is not None:
                        self.on_records([(wall, r) for r in records])
                    else:
                        self.records.extend((wall, r) for r in records)
                        self.notify()
                elif (self.expect_data and now - st.last_data > self.data_timeout):
                    st.stalls += 1
                    st.last_data = now
                    self.log('warn', f'no data for {self.data_timeout} s; configuring again')
                    self.configure(self.link)
                if self.periodic:
                    self.periodic(self.link, now)
            except EndOfReplay as error:
                st.finished = True
                self._lost(error)
            except TransportError as error:
                self._lost(error)
            except Exception as error:  # noqa: BLE001 - the thread must survive anything
                self.log('error', f'reader thread: {type(error).__name__}: {error}')
                self._lost(error)
                self._stop.wait(self.reconnect_period)

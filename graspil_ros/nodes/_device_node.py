"""What the three device driver nodes share (a private module, not a node).

Transport parameters, the reader thread's hand-off to the executor (a guard condition),
the /diagnostics report and the ``~/reconnect`` service (std_srvs/Trigger: close the port,
open it again and configure the device, e.g. after power-cycling it).
"""

import time

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from std_srvs.srv import Trigger

from graspil_ros.devices.runner import DeviceRunner
from graspil_ros.devices.transports import KINDS, TransportConfig
from graspil_ros.ros import qos
from graspil_ros.ros.params import Param


def transport_params(port, baudrate, stopbits=1, can_channel='graspil'):
    """Parameter rows selecting and configuring the transport."""
    return [
        Param('transport', 'serial', 'serial (pyserial URL), can (python-can), replay (raw '
              'capture .grcap with its timing) or canlog (python-can log file)', choices=KINDS),
        Param('port', port, 'pyserial URL or device: /dev/ttyUSB0, a pty path, loop://'),
        Param('baudrate', baudrate, 'serial baud rate', low=300, high=4000000),
        Param('stopbits', stopbits, 'serial stop bits (1 or 2)', low=1, high=2),
        Param('can.interface', 'socketcan', 'python-can interface (socketcan, pcan, virtual, '
              '...)'),
        Param('can.channel', can_channel, 'python-can channel (can0, ...)'),
        Param('can.bitrate', 1000000, 'CAN bit rate, bit/s', low=10000, high=8000000),
        Param('replay.file', '', 'capture (.grcap) or python-can log to replay'),
        Param('replay.speed', 1.0, 'replay speed factor (raw captures)', low=0.01, high=100.0),
        Param('replay.loop', False, 'start the replay again at its end'),
        Param('replay.delay', 0.0, 'seconds to wait before a replay starts (let subscribers '
              'connect)', low=0.0, high=600.0),
        Param('reconnect_period', 1.0, 'seconds between attempts to reach a lost device',
              low=0.05, high=60.0),
        Param('data_timeout', 1.0, 'seconds without data before the device is configured '
              'again', low=0.05, high=60.0),
        Param('reader_priority', 0, 'SCHED_FIFO priority of the reader thread, 1..99 (0: '
              'normal scheduling; needs CAP_SYS_NICE or an rtprio limit)', low=0, high=99),
        Param('diagnostics_period', 1.0, 'seconds between /diagnostics reports',
              low=0.05, high=60.0),
        Param('configure_device', True, 'send the configuration commands on (re)connect'),
        Param('publish_in_reader_thread', True, 'publish decoded records from the reader '
              'thread (lowest latency) instead of handing them to the executor'),
    ]


def transport_config(p):
    """TransportConfig from declared parameter values."""
    return TransportConfig(
        kind=p.transport, port=p.port, baudrate=p.baudrate, stopbits=p.stopbits,
        can_interface=p.can_interface, can_channel=p.can_channel, can_bitrate=p.can_bitrate,
        replay_file=p.replay_file, replay_speed=p.replay_speed, replay_loop=p.replay_loop,
        replay_delay=p.replay_delay)


class DeviceNodeMixin:
    """Reader thread + guard condition + diagnostics timer for an rclpy Node."""

    #: rclpy's EventsExecutor cannot run guard conditions (ros/run.py)
    EXECUTOR = 'single'

    def start_device(self, link, device_label, configure=None, periodic=None,
                     expect_data=True, read_timeout=0.02):
        """Start the reader thread and the diagnostics timer."""
        p = self.p
        self.device_label = device_label
        self.link = link
        self._guard = self.create_guard_condition(self._on_records)
        self.runner = DeviceRunner(
            link, configure=configure, notify=self._guard.trigger, periodic=periodic,
            reconnect_period=p.reconnect_period, data_timeout=p.data_timeout,
            read_timeout=read_timeout, expect_data=expect_data, log=self._log_from_thread,
            on_records=self._publish_guarded if p.publish_in_reader_thread else None,
            priority=p.reader_priority)
        self.diag_pub = self.create_publisher(DiagnosticArray, '/diagnostics', qos.RELIABLE)
        self._diag_last = (time.monotonic(), link.stats())
        self.extra_diagnostics = {}
        self.create_timer(p.diagnostics_period, self._publish_diagnostics)
        self.create_service(Trigger, '~/reconnect', self._on_reconnect)
        self.runner.start()

    def _on_reconnect(self, request, response):
        self.runner.request_reconnect()
        response.success = True
        response.message = (f'reconnecting to {self.link.config.describe()} (watch '
                            f'/diagnostics: connects counts up once it is back)')
        return response

    def _log_from_thread(self, level, text):
        # one call site per severity: rclpy refuses a severity change at one call site
        logger = self.get_logger()
        if level == 'info':
            logger.info(text)
        elif level == 'warn':
            logger.warning(text)
        else:
            logger.error(text)

    def _publish_guarded(self, records):
        if not self.context.ok():
            return                      # shutting down (Ctrl-C): the publishers are gone
        try:
            self.handle_records(records)
        except Exception as error:  # noqa: BLE001 - shutdown races: the context is gone
            if self.context.ok():
                self._log_from_thread('error', f'publishing failed: {error}')

    def _on_records(self):
        records = self.runner.drain()
        if records:
            self.handle_records(records)

    def handle_records(self, records):
        """Publish ``[(wall_time, record), ...]`` (overridden by each driver)."""

    def _publish_diagnostics(self):
        now = time.monotonic()
        stats = self.link.stats()
        t_prev, prev = self._diag_last
        dt = max(1e-6, now - t_prev)
        self._diag_last = (now, stats)
        st = self.runner.state
        rate = (stats.records - prev.records) / dt
        new_resyncs = stats.resyncs - prev.resyncs
        new_errors = stats.errors - prev.errors
        new_drops = stats.dropped_frames - prev.dropped_frames
        since = now - st.last_data if st.last_data else float('inf')
        status = DiagnosticStatus()
        status.name = f'{self.get_name()}: {self.device_label}'
        status.hardware_id = self.link.config.describe()
        if st.finished:
            status.level, status.message = DiagnosticStatus.OK, 'replay finished'
        elif not st.connected:
            status.level = DiagnosticStatus.ERROR
            status.message = f'device not connected: {st.last_error or "connecting"}'
        elif self.runner.expect_data and since > self.p.data_timeout:
            status.level, status.message = DiagnosticStatus.WARN, f'no data for {since:.1f} s'
        elif new_resyncs or new_errors or new_drops:
            status.level = DiagnosticStatus.WARN
            status.message = (f'{new_resyncs} resyncs, {new_errors} errors, {new_drops} '
                              f'dropped frames in the last {dt:.1f} s')
        else:
            status.level, status.message = DiagnosticStatus.OK, f'streaming at {rate:.1f} Hz'
        values = {
            'connected': st.connected, 'transport': self.link.config.describe(),
            'rate_hz': round(rate, 2), 'records': stats.records,
            'dropped_bytes': stats.dropped_bytes, 'resyncs': stats.resyncs,
            'errors': stats.errors, 'dropped_frames': stats.dropped_frames,
            'connects': st.connects, 'reconnects': max(0, st.connects - 1),
            'disconnects': st.disconnects, 'stalls': st.stalls,
            'seconds_since_data': round(since, 3) if since != float('inf') else -1.0,
            'last_error': st.last_error,
        }
        values.update(self.extra_diagnostics)
        status.values = [KeyValue(key=k, value=str(v)) for k, v in values.items()]
        msg = DiagnosticArray()
        msg.header.stamp = self.get_clock().now().to_msg()
        msg.status = [status]
        self.diag_pub.publish(msg)

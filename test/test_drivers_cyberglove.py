"""cyberglove_driver over DDS against an emulated glove on a real pseudo-terminal."""

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
import numpy as np
import pytest
from sensor_msgs.msg import JointState
from std_srvs.srv import Trigger
from support.diagnostics import diag_values
import yaml

from graspil_ros.devices.cyberglove import SENSORS_22
from graspil_ros.devices.emulators import EmulatorProcess
from graspil_ros.mapping.calibration import Calibration
from graspil_ros.ros import qos

pytestmark = pytest.mark.ros


def _start(ros_graph, tmp_path, link, **params):
    base = {'port': str(link), 'calibration_file': str(tmp_path / 'user_cal.yaml'),
            'diagnostics_period': 0.2, 'reconnect_period': 0.2, 'data_timeout': 0.5}
    base.update(params)
    return ros_graph.start('cyberglove_driver', params=base,
                           wait_topics=['/cyberglove/joint_states', '/cyberglove/raw'])


def _subscribe(ros_graph):
    raw, cal, diags = [], [], []
    node = ros_graph.node
    node.create_subscription(JointState, '/cyberglove/raw', raw.append, qos.SENSOR)
    node.create_subscription(JointState, '/cyberglove/joint_states', cal.append, qos.SENSOR)
    node.create_subscription(DiagnosticArray, '/diagnostics', diags.append, qos.RELIABLE)
    return raw, cal, diags


def test_raw_and_calibrated_joint_states_and_recovery_from_a_killed_glove(ros_graph, tmp_path):
    link = tmp_path / 'glove.tty'
    emu = EmulatorProcess('cyberglove', link, '--garbage-rate', 0.2, '--seed', 4)
    try:
        raw, cal, diags = _subscribe(ros_graph)
        _start(ros_graph, tmp_path, link)
        assert ros_graph.spin_until(lambda: len(cal) > 30 and len(raw) > 30, 15)
        assert list(raw[-1].name) == list(SENSORS_22) == list(cal[-1].name)
        r = np.array(raw[-1].position)
        assert np.all((r >= 0) & (r <= 1))
        default = Calibration.load()
        pairs = {m.header.stamp.nanosec: m for m in raw}
        match = [m for m in cal if m.header.stamp.nanosec in pairs][-1]
        expect = default.apply(pairs[match.header.stamp.nanosec].position)
        assert np.array(match.position) == pytest.approx(expect, abs=1e-9)
        # the emulated hand stays within its joint ranges (quantisation ~0.01 rad)
        assert np.all(np.array(cal[-1].position)[:20] > -0.1)
        assert ros_graph.spin_until(
            lambda: (d := diag_values(diags, 'CyberGlove')) and int(d[2]['resyncs']) > 0, 10)

        emu.kill()                                    # the device vanishes mid-stream
        assert ros_graph.spin_until(
            lambda: (d := diag_values(diags, 'CyberGlove')) and d[0] == DiagnosticStatus.ERROR
            and d[2]['connected'] == 'False' and int(d[2]['disconnects']) >= 1, 15)
        before = len(cal)
        emu.start()                                   # ... and comes back on the same link
        assert ros_graph.spin_until(lambda: len(cal) > before + 30, 20), 'no data after restart'
        assert ros_graph.spin_until(
            lambda: (d := diag_values(diags, 'CyberGlove')) and d[2]['connected'] == 'True'
            and int(d[2]['reconnects']) >= 1, 10)
    finally:
        emu.kill()


def test_polls_with_status_byte_and_reloads_calibration(ros_graph, tmp_path):
    link = tmp_path / 'glove.tty'
    emu = EmulatorProcess('cyberglove', link)
    try:
        raw, cal, diags = _subscribe(ros_graph)
        # POLL mode: one G per record; the status byte is only there once U 1 was sent
        _start(ros_graph, tmp_path, link, rate_hz=50.0, status_byte=True, stream=False)
        assert ros_graph.spin_until(lambda: len(cal) > 10, 15)
        assert ros_graph.spin_until(
            lambda: (d := diag_values(diags, 'CyberGlove')) and 'wrist_button' in d[2], 10)
        level, _, values = diag_values(diags, 'CyberGlove')
        assert values['resyncs'] == '0' and values['errors'] == '0'
        res = ros_graph.call(Trigger, '/cyberglove_driver/reconnect', Trigger.Request())
        assert res.success and 'glove.tty' in res.message
        assert ros_graph.spin_until(
            lambda: (d := diag_values(diags, 'CyberGlove')) and d[2]['connects'] == '2', 10)
        n = len(cal)
        assert ros_graph.spin_until(lambda: len(cal) > n + 5, 10)   # polling again
        # a per-user calibration appears: every joint reads gain 0, offset 0.5
        user = {'sensors': {s: {'gain': 0.0, 'offset': 0.5} for s in SENSORS_22}}
        (tmp_path / 'user_cal.yaml').write_text(yaml.safe_dump(user))
        assert ros_graph.spin_until(
            lambda: cal and np.allclose(cal[-1].position, 0.5), 10), 'calibration not reloaded'
    finally:
        emu.kill()


def test_can_log_replay_through_the_driver(ros_graph, tmp_path):
    import can

    from graspil_ros.devices import canmap
    log = tmp_path / 'glove.asc'
    writer = can.Logger(str(log))
    for seq in range(10):
        for m in canmap.encode_glove(seq, [0.05 * seq] * 22):
            m.timestamp = 1000.0 + 0.01 * seq
            writer.on_message_received(m)
    writer.stop()
    raw, cal, diags = _subscribe(ros_graph)
    _start(ros_graph, tmp_path, 'unused', transport='canlog', **{'replay.file': str(log),
                                                                 'replay.loop': True})
    want = [round(0.05 * k, 3) for k in range(10)]

    def one_whole_cycle():
        xs = [round(m.position[0], 3) for m in raw]
        return any(xs[i:i + 10] == want for i in range(len(xs)))
    assert ros_graph.spin_until(one_whole_cycle, 20)
    assert ros_graph.spin_until(
        lambda: (d := diag_values(diags, 'CyberGlove')) and int(d[2]['records']) >= 10, 10)
    values = diag_values(diags, 'CyberGlove')[2]
    assert values['errors'] == '0'
    assert values['dropped_frames'] == '0'      # a loop restart is not a sequence gap

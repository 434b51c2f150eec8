"""fob_driver over DDS: a pty-emulated bird, the palm pose, hand_mapper, capture replay."""

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped
import numpy as np
import pytest
from rclpy.qos import QoSProfile, ReliabilityPolicy
from support.diagnostics import diag_values

from graspil_ros.devices import fob
from graspil_ros.devices.capture import write_capture
from graspil_ros.devices.cyberglove import SENSORS_22
from graspil_ros.devices.emulators import EmulatorProcess
from graspil_ros.operator.model import Operator
from graspil_ros.ros import qos

pytestmark = pytest.mark.ros


BEST_EFFORT = QoSProfile(depth=100, reliability=ReliabilityPolicy.BEST_EFFORT)


def _path_distance(motion, p):
    ts = np.linspace(0.0, motion.period, 2000)
    return min(np.linalg.norm(motion.palm_position(t) - p) for t in ts)


def test_palm_pose_follows_the_emulated_arm_and_reaches_hand_mapper(ros_graph, tmp_path):
    link = tmp_path / 'fob.tty'
    emu = EmulatorProcess('fob', link)
    try:
        poses, sensor, targets = [], [], []
        node = ros_graph.node
        node.create_subscription(PoseStamped, '/fob/pose', poses.append, qos.SENSOR)
        node.create_subscription(PoseStamped, '/fob/sensor_pose', sensor.append, qos.SENSOR)
        node.create_subscription(PoseStamped, '/hand_sim/palm_target', targets.append,
                                 qos.SENSOR)
        ros_graph.start('fob_driver', params={'port': str(link), 'format': 'position_quaternion'},
                        wait_topics=['/fob/pose'])
        ros_graph.start('hand_mapper', params={'palm.offset': [0.0, 0.0, 0.01]},
                        wait_topics=['/hand_sim/palm_target'])
        assert ros_graph.spin_until(lambda: len(poses) > 40 and len(targets) > 5, 20)
        motion = Operator.stand_alone(SENSORS_22)
        for msg in poses[-40::8]:
            p = msg.pose.position
            assert msg.header.frame_id == 'world'
            assert _path_distance(motion, np.array([p.x, p.y, p.z])) < 0.003
            o = msg.pose.orientation                 # palm down in the world
            assert abs(o.x) == pytest.approx(1.0, abs=1e-3)
        s = sensor[-1]
        assert s.header.frame_id == 'fob_transmitter'
        assert s.pose.position.z < 0                 # the transmitter frame has z down
        t = targets[-1]
        src = [m for m in poses if m.header.stamp == t.header.stamp][0]
        assert t.pose.position.z == pytest.approx(src.pose.position.z + 0.01, abs=1e-9)
        assert t.pose.position.x == pytest.approx(src.pose.position.x, abs=1e-9)
    finally:
        emu.kill()


def test_replay_of_a_capture_publishes_every_record(ros_graph, tmp_path):
    layout = fob.RecordLayout('position_angles')
    chunks = []
    for k in range(20):
        words = fob.record_words('position_angles', (0.01 * k, 0.0, -0.2), (0.0, 0.0, 0.0))
        data = fob.encode_record(layout, words)
        chunks.append((0.01 * k, (b'\x11' if k == 10 else b'') + data))   # one garbage byte
    cap = tmp_path / 'bird.grcap'
    write_capture(cap, chunks, device='fob')
    poses, diags = [], []
    ros_graph.node.create_subscription(PoseStamped, '/fob/pose', poses.append, BEST_EFFORT)
    ros_graph.node.create_subscription(DiagnosticArray, '/diagnostics', diags.append,
                                       qos.RELIABLE)
    ros_graph.start('fob_driver', params={'transport': 'replay', 'replay.file': str(cap),
                                          'replay.loop': True, 'diagnostics_period': 0.2},
                    wait_topics=['/fob/pose'])
    want = [round(0.01 * k, 3) for k in range(20)]

    def one_whole_cycle():
        xs = [round(m.pose.position.x, 3) for m in poses]
        return any(xs[i:i + 20] == want for i in range(len(xs)))
    # discovery may miss the first cycle; a later one arrives whole and in order
    assert ros_graph.spin_until(one_whole_cycle, 20)
    assert poses[-1].pose.position.z == pytest.approx(0.2, abs=1e-3)
    assert ros_graph.spin_until(
        lambda: (d := diag_values(diags, 'Flock')) and int(d[2]['resyncs']) >= 2, 10)
    _, _, values = diag_values(diags, 'Flock')
    assert int(values['dropped_bytes']) == int(values['resyncs'])   # one byte per cycle
    assert values['errors'] == '0'

"""hand_mapper over DDS: actuator targets from glove joint states, calibration services."""

import numpy as np
import pytest
from sensor_msgs.msg import JointState
from std_srvs.srv import Trigger

from graspil_ros.hand.layout import ACTUATORS
from graspil_ros.mapping.calibration import Calibration
from graspil_ros.mapping.glove import SENSORS_22
from graspil_ros.ros import qos

pytestmark = pytest.mark.ros


def test_joint_targets_and_calibration_procedure(ros_graph, tmp_path):
    out = tmp_path / 'me.yaml'
    targets = []
    node = ros_graph.node
    node.create_subscription(JointState, '/hand_sim/joint_targets', targets.append, qos.SENSOR)
    glove = node.create_publisher(JointState, '/cyberglove/joint_states', qos.SENSOR)
    raw = node.create_publisher(JointState, '/cyberglove/raw', qos.SENSOR)
    ros_graph.start('hand_mapper', params={'calibration.file': str(out),
                                           'calibration.window': 0.5},
                    wait_services=['/hand_mapper/calibrate', '/hand_mapper/calibrate/fist'])

    q = np.zeros(22)
    q[SENSORS_22.index('index_mcp')] = 0.7
    q[SENSORS_22.index('thumb_mcp')] = 0.2
    q[SENSORS_22.index('thumb_ip')] = 0.4
    msg = JointState(name=list(SENSORS_22), position=q.tolist())

    def published():
        glove.publish(msg)
        return bool(targets)
    assert ros_graph.spin_until(published, 10)
    t = dict(zip(targets[-1].name, targets[-1].position))
    assert list(targets[-1].name) == list(ACTUATORS)
    assert t['index_mcp'] == pytest.approx(0.7) and t['thumb_flexion'] == pytest.approx(0.3)

    res = ros_graph.call(Trigger, '/hand_mapper/calibrate', Trigger.Request(), resend=5.0)
    assert not res.success and 'record' in res.message
    res = ros_graph.call(Trigger, '/hand_mapper/calibrate/fist', Trigger.Request(),
                         resend=5.0)
    assert not res.success and '/cyberglove/raw' in res.message

    nominal = Calibration.load()
    user = Calibration(nominal.sensors, nominal.gain * 1.2, nominal.offset - 0.05,
                       nominal.poses)
    for pose in ('flat_hand', 'fist', 'thumb'):
        angles = np.array([nominal.poses[pose].get(s, 0.0) for s in SENSORS_22])
        reading = JointState(name=list(SENSORS_22), position=user.invert(angles).tolist())
        # hold the pose longer than the averaging window (0.5 s), as a user would
        ros_graph.spin_until(lambda r=reading: raw.publish(r) and False, 0.8)
        res = ros_graph.call(Trigger, f'/hand_mapper/calibrate/{pose}', Trigger.Request())
        assert res.success, res.message
    assert 'call ~/calibrate' in res.message
    res = ros_graph.call(Trigger, '/hand_mapper/calibrate', Trigger.Request(), resend=5.0)
    assert res.success and str(out) in res.message
    fitted = Calibration.load(out)
    i = SENSORS_22.index('index_mcp')
    assert fitted.gain[i] == pytest.approx(user.gain[i], rel=1e-3)
    assert fitted.offset[i] == pytest.approx(user.offset[i], abs=1e-3)

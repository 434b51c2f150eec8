"""Live parameters over DDS: set on running nodes (SetParameters), the change is observed."""

import time

import pytest
from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
from rcl_interfaces.srv import SetParameters
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

from graspil_interfaces.srv import Reproduce
from graspil_ros.reproduction import pipeline
from graspil_ros.ros import qos
from graspil_ros.ros.params import HAND_SIM_LOCKSTEP as LOCKSTEP_PARAMS

pytestmark = pytest.mark.ros


def _value(v):
    if isinstance(v, bool):
        return ParameterValue(type=ParameterType.PARAMETER_BOOL, bool_value=v)
    if isinstance(v, float):
        return ParameterValue(type=ParameterType.PARAMETER_DOUBLE, double_value=v)
    if isinstance(v, str):
        return ParameterValue(type=ParameterType.PARAMETER_STRING, string_value=v)
    return ParameterValue(type=ParameterType.PARAMETER_DOUBLE_ARRAY, double_array_value=v)


def _set(graph, node, **values):
    req = SetParameters.Request(parameters=[Parameter(name=k.replace('__', '.'),
                                                      value=_value(v))
                                            for k, v in values.items()])
    return graph.call(SetParameters, f'/{node}/set_parameters', req).results


def _rate(graph, box, seconds=1.0):
    """Messages per second arriving in ``box`` over ``seconds`` (spinning meanwhile)."""
    n0 = len(box)
    t0 = time.monotonic()
    graph.spin_until(lambda: time.monotonic() - t0 >= seconds, seconds + 5)
    return (len(box) - n0) / (time.monotonic() - t0)


def test_hand_sim_state_rate_set_live_and_bad_values_refused(ros_graph):
    ros_graph.start('hand_sim', params={'state_rate': 200.0, 'marker_rate': 0.0},
                    wait_services=['/hand_sim/reset'], timeout=60)
    joints = []
    ros_graph.node.create_subscription(JointState, '/hand_sim/joint_states', joints.append,
                                       qos.SENSOR)
    assert ros_graph.spin_until(lambda: len(joints) > 20, 20)
    before = _rate(ros_graph, joints)
    res = _set(ros_graph, 'hand_sim', state_rate=20.0)
    assert res[0].successful, res[0].reason
    after = _rate(ros_graph, joints, 2.0)
    # sim time follows the wall clock here; 200 Hz then 20 Hz of it (a loaded machine may
    # slow both, never raise the second above the first's half)
    assert after < 0.5 * before and after > 0, (before, after)
    # refused with the reason, nothing changed
    res = _set(ros_graph, 'hand_sim', state_rate=-5.0)
    assert not res[0].successful and 'state_rate' in res[0].reason
    res = _set(ros_graph, 'hand_sim', physics_rate=500.0)
    assert not res[0].successful and 'read-only' in res[0].reason
    res = _set(ros_graph, 'hand_sim', servo__kp=-1.0)
    assert not res[0].successful and 'servo.kp' in res[0].reason
    res = _set(ros_graph, 'hand_sim', object__mass=float('nan'))
    assert not res[0].successful
    assert _rate(ros_graph, joints, 1.0) < 0.5 * before


def test_controller_gain_set_live_during_a_reproduction(ros_graph, tmp_path):
    demos = pipeline.demonstration_vectors('simulated', n=2, seed=3, scale=0.8)
    pipeline.learn(demos, 'tension', n_states=4).save(tmp_path / 'tension.npz')
    ros_graph.start('hand_sim', params=LOCKSTEP_PARAMS, wait_services=['/hand_sim/reset'])
    ros_graph.start('controller', params={'model_directory': str(tmp_path), 'record': False,
                                          'lockstep': True, 'hold_time': 0.5,
                                          'approach_time': 0.3},
                    wait_services=['/controller/reproduce'])
    commands = []
    ros_graph.node.create_subscription(Float64MultiArray, '/hand_sim/commands',
                                       lambda m: commands.append(list(m.data)), qos.COMMANDS)
    # bad values first: refused with the reason, the reproduction below runs unchanged
    res = _set(ros_graph, 'controller', torque_limits=[0.01] * 4)
    assert not res[0].successful and 'torque_limits' in res[0].reason
    res = _set(ros_graph, 'controller', ki=-1.0)
    assert not res[0].successful and 'ki' in res[0].reason
    res = _set(ros_graph, 'controller', watchdog_action='drop')
    assert not res[0].successful and 'hold' in res[0].reason
    client = ros_graph.node.create_client(Reproduce, '/controller/reproduce')
    assert ros_graph.spin_until(client.service_is_ready, 10)
    future = client.call_async(Reproduce.Request(model='tension', object_radius=0.04,
                                                 object_mass=0.4, force_control=True))
    assert ros_graph.spin_until(lambda: len(commands) > 200, 60), 'no commands streamed'
    assert max(abs(u) for c in commands[-50:] for u in c) > 0.002
    # a gain set now acts on the running reproduction: every torque within the new limit
    res = _set(ros_graph, 'controller', torque_limits=[0.002] * 9)
    assert res[0].successful, res[0].reason
    n = len(commands)
    assert ros_graph.spin_until(lambda: len(commands) > n + 100, 30)
    assert max(abs(u) for c in commands[-50:] for u in c) <= 0.002 + 1e-12
    assert ros_graph.spin_until(future.done, 120)
    assert 'saturated' in future.result().message

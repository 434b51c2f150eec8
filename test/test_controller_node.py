"""The controller node against the hand_sim node, separate processes over DDS."""

import math

import pytest

from graspil_interfaces.srv import Reproduce
from graspil_ros.reproduction import pipeline
from graspil_ros.ros.params import HAND_SIM_LOCKSTEP as LOCKSTEP_PARAMS

pytestmark = pytest.mark.ros

#: hand_sim for torque control from another process: one physics step per command.
SIM = LOCKSTEP_PARAMS


@pytest.fixture(scope='module')
def models(tmp_path_factory):
    """A tension and a motion-only model learned from quick simulated demonstrations."""
    directory = tmp_path_factory.mktemp('models')
    demos = pipeline.demonstration_vectors('simulated', n=2, seed=3, scale=0.8)
    for mode in ('tension', 'kinematic'):
        pipeline.learn(demos, mode, n_states=4).save(directory / f'{mode}.npz')
    return directory


def _start(graph, models, tmp_path, sim=SIM, **params):
    graph.start('hand_sim', params=sim, wait_services=['/hand_sim/reset'])
    params = dict({'model_directory': str(models), 'bag_directory': str(tmp_path / 'bags'),
                   'hold_time': 1.0, 'approach_time': 0.3, 'lockstep': True}, **params)
    return graph.start('controller', params=params,
                       wait_services=['/controller/reproduce'])


def _request(model='tension', radius=0.04, mass=0.40, force_control=True):
    return Reproduce.Request(model=model, object_radius=radius, object_mass=mass,
                             force_control=force_control, smoothing=0.0)


@pytest.mark.parametrize('delay', [0, 1])
def test_reproduction_over_dds_lifts_and_holds_at_the_learned_tension(ros_graph, models,
                                                                      tmp_path, delay):
    """Strict lock-step (delay 0) and pipelined (hand_sim ``lockstep_delay: 1``).

    With a diagnostics period longer than the reproduction, the controller's status still
    comes as each phase starts (what ``graspil reproduce`` prints as progress).
    """
    from diagnostic_msgs.msg import DiagnosticArray

    from graspil_ros.learning.model import SkillModel

    statuses = []
    diag = ros_graph.node.create_subscription(
        DiagnosticArray, '/diagnostics',
        lambda msg: statuses.extend(s for s in msg.status if s.name == 'controller'), 10)
    _start(ros_graph, models, tmp_path, sim=dict(SIM, lockstep_delay=delay),
           diagnostics_period=60.0)
    assert ros_graph.spin_until(lambda: diag.get_publisher_count() >= 2, 10)  # both nodes
    learned = SkillModel.load(models / 'tension.npz')
    sigma_learned = float(learned.predict([learned.duration_])[0][
        learned.dimension_names_.index('sigma')])
    res = ros_graph.call(Reproduce, '/controller/reproduce', _request(), timeout=120)
    assert res.success, res.message
    phases = [{kv.key: kv.value for kv in s.values}.get('phase') for s in statuses]
    assert phases == ['approach', 'skill'], phases
    assert res.mean_sigma == pytest.approx(sigma_learned, rel=0.15), res.message
    assert res.max_sigma >= res.mean_sigma
    assert 0.0 <= res.contact_dt < 0.15
    assert 'control rate' in res.message
    # the bag of the reproduction is a real rosbag2 bag with the state and the commands
    from rosbags.highlevel import AnyReader

    with AnyReader([__import__('pathlib').Path(res.bag_path)]) as reader:
        topics = {c.topic: c.msgcount for c in reader.connections}
    assert topics['/hand_sim/commands'] > 500
    assert topics['/hand_sim/joint_states'] > 500 and topics['/hand_sim/tension'] > 0


def test_bad_requests_are_refused_with_a_reason(ros_graph, models, tmp_path):
    _start(ros_graph, models, tmp_path)
    call = lambda req: ros_graph.call(Reproduce, '/controller/reproduce', req)  # noqa: E731
    res = call(_request(model='no_such_model'))
    assert not res.success and 'unknown model' in res.message and 'tension' in res.message
    res = call(_request(radius=0.0))
    assert not res.success and 'object_radius is 0.0; it must be >= 0.001' in res.message
    res = call(_request(mass=-1.0))
    assert not res.success and 'object_mass is -1.0; it must be >= 0.01' in res.message
    res = call(_request(model='kinematic', force_control=True))
    assert not res.success and 'force_control=false' in res.message
    assert math.isnan(res.max_sigma)


def test_a_second_request_while_reproducing_is_busy(ros_graph, models, tmp_path):
    _start(ros_graph, models, tmp_path)
    client = ros_graph.node.create_client(Reproduce, '/controller/reproduce')
    assert ros_graph.spin_until(client.service_is_ready, 10)
    first = client.call_async(_request())
    # the controller's service thread has the first request once it resets the simulator;
    # a second request is answered at once
    second = None
    assert ros_graph.spin_until(lambda: False, 1.0) is False
    second = client.call_async(_request())
    assert ros_graph.spin_until(second.done, 10)
    assert not second.result().success and 'another reproduction' in second.result().message
    assert ros_graph.spin_until(first.done, 120)
    ros_graph.node.destroy_client(client)


def test_watchdog_fails_the_reproduction_when_the_simulator_stops(ros_graph, models,
                                                                 tmp_path):
    _start(ros_graph, models, tmp_path, abort_after=0.3)
    client = ros_graph.node.create_client(Reproduce, '/controller/reproduce')
    assert ros_graph.spin_until(client.service_is_ready, 10)
    from rclpy.qos import qos_profile_sensor_data
    from std_msgs.msg import Float64MultiArray

    commands = []
    sub = ros_graph.node.create_subscription(Float64MultiArray, '/hand_sim/commands',
                                             commands.append, qos_profile_sensor_data)
    future = client.call_async(_request())
    # the torque loop runs (not still resetting the simulator) before hand_sim dies
    assert ros_graph.spin_until(lambda: len(commands) >= 100, 30), 'no commands streamed'
    ros_graph.processes[0].kill()                              # hand_sim dies
    assert ros_graph.spin_until(future.done, 30)
    res = future.result()
    assert not res.success and 'older than 50 ms' in res.message
    ros_graph.node.destroy_client(client)
    ros_graph.node.destroy_subscription(sub)

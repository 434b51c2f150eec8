"""The controller node against the hand_sim node, separate processes over DDS."""

from contextlib import contextmanager
import math

import pytest

from graspil_interfaces.srv import Reproduce
from graspil_ros.nodes.hand_sim import LOCKSTEP_PARAMS
from graspil_ros.reproduction import pipeline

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


def _start(graph, models, tmp_path, **params):
    graph.start('hand_sim', params=SIM, wait_services=['/hand_sim/reset'])
    params = dict({'model_directory': str(models), 'bag_directory': str(tmp_path / 'bags'),
                   'hold_time': 1.0, 'approach_time': 0.3, 'lockstep': True}, **params)
    return graph.start('controller', params=params,
                       wait_services=['/controller/reproduce'])


def _request(model='tension', radius=0.04, mass=0.40, force_control=True):
    return Reproduce.Request(model=model, object_radius=radius, object_mass=mass,
                             force_control=force_control, smoothing=0.0)


def test_reproduction_over_dds_lifts_and_holds_at_the_learned_tension(ros_graph, models,
                                                                      tmp_path):
    from graspil_ros.learning.model import SkillModel

    _start(ros_graph, models, tmp_path)
    learned = SkillModel.load(models / 'tension.npz')
    sigma_learned = float(learned.predict([learned.duration_])[0][
        learned.dimension_names_.index('sigma')])
    res = ros_graph.call(Reproduce, '/controller/reproduce', _request(), timeout=120)
    assert res.success, res.message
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
    assert not res.success and 'object_radius must be' in res.message
    res = call(_request(mass=-1.0))
    assert not res.success and 'object_mass must be' in res.message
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


@contextmanager
def _lockstep_hand_sim(models):
    """An in-process lock-step HandSim node and the periods of a tension reproduction in it.

    Yields ``(sim, periods)``; iterating ``periods`` gives ``(k, state)`` for every control
    period and steps the world with the controller's command after the caller looked.
    """
    import rclpy

    from graspil_ros.learning.model import SkillModel
    from graspil_ros.nodes.hand_sim import HandSim
    from graspil_ros.reproduction.controller import GraspController
    from graspil_ros.reproduction.runner import hand_state
    from graspil_ros.reproduction.skill import SkillTrajectory

    traj = SkillTrajectory.from_model(SkillModel.load(models / 'tension.npz'))
    rclpy.init(args=['hand_sim', '--ros-args', '-p', 'lockstep:=true',
                     '-p', 'object.friction:=1.5'])
    try:
        sim = HandSim()
        world = sim.world
        ctl = GraspController(traj, world.kin, 'tension')
        a0, p0, q0 = ctl.start_posture()
        world.reset(palm_position=tuple(p0), palm_orientation=tuple(q0), q_act=a0)

        def periods():
            for k in range(int(traj.duration / world.dt)):
                state = hand_state(world)
                yield k, state
                cmd = ctl.step(world.time, world.dt, state)
                world.set_palm_target(cmd.palm_position.tolist(),
                                      cmd.palm_orientation.tolist())
                world.step(cmd.u.tolist())

        yield sim, periods()
        sim.close()
        sim.destroy_node()
    finally:
        rclpy.shutdown()


def test_lockstep_tension_message_equals_the_general_one(models):
    """hand_sim's per-step GraspTension (floats) is the one of World.tension()/contacts()."""
    from builtin_interfaces.msg import Time
    import numpy as np

    with _lockstep_hand_sim(models) as (sim, periods):
        world = sim.world
        compared = 0
        for k, state in periods:
            if k % 40 == 0:
                fast = sim._tension_fast(Time(), 'world')
                if all(state.touching):
                    ref = sim._tension_msg(Time(), 'world', world.contacts())
                    assert list(fast.link_a) == list(ref.link_a)
                    assert list(fast.finger_names) == list(ref.finger_names)
                    assert np.allclose(fast.sigma, ref.sigma, atol=1e-12)
                    for a, b in zip(list(fast.e12) + list(fast.internal_forces)
                                    + [fast.external_force],
                                    list(ref.e12) + list(ref.internal_forces)
                                    + [ref.external_force]):
                        assert np.allclose([a.x, a.y, a.z], [b.x, b.y, b.z], atol=1e-12)
                    compared += 1
                elif not any(state.touching):
                    # e12 between the current fingertips (World.contacts() gives a free
                    # fingertip as rendered before the last step)
                    tips = world.fingertip_positions()
                    e = (tips[1] - tips[0]) / np.linalg.norm(tips[1] - tips[0])
                    assert list(fast.sigma) == [0.0]
                    assert np.allclose([fast.e12[0].x, fast.e12[0].y, fast.e12[0].z], e)
        assert compared > 5

def test_cdr_readers_match_rclpy_deserialization():
    """The controller's fast readers give the fields rclpy's deserializer gives."""
    from geometry_msgs.msg import Point, PoseStamped, Vector3
    from rclpy.serialization import serialize_message
    from sensor_msgs.msg import JointState

    from graspil_interfaces.msg import Contact, ContactState, GraspTension
    from graspil_ros.hand.layout import JOINTS
    from graspil_ros.ros import cdr

    for frame in ('', 'w', 'world'):            # every padding of the names block
        js = JointState()
        js.header.frame_id, js.header.stamp.sec, js.header.stamp.nanosec = frame, 7, 250
        js.name = list(JOINTS)
        js.position = [0.01 * i for i in range(20)]
        js.velocity = [-0.02 * i for i in range(20)]
        for _ in range(2):                       # decoded, then from the names cache
            stamp, names, pos, vel = cdr.joint_state(serialize_message(js))
            assert stamp == 7 + 250e-9 and names == list(JOINTS)
            assert pos == list(js.position) and vel == list(js.velocity)
    t = GraspTension(link_a=['thumb', 'thumb'], link_b=['index', 'middle'], sigma=[1.5, 0.2],
                     e12=[Vector3(x=0.0, y=1.0, z=0.0), Vector3(x=1.0)],
                     external_force=Vector3(z=-3.9), finger_names=['thumb', 'index'],
                     internal_forces=[Vector3(x=0.1, y=1.5), Vector3(y=-1.5, z=0.2)])
    t.header.frame_id = 'world'
    fast = cdr.grasp_tension(serialize_message(t))
    assert fast.sigma == [1.5, 0.2] and fast.finger_names == ['thumb', 'index']
    assert fast.e12 == [(0.0, 1.0, 0.0), (1.0, 0.0, 0.0)]
    assert fast.internal_forces == [(0.1, 1.5, 0.0), (0.0, -1.5, 0.2)]
    cs = ContactState(object_on_ground=True, ground_force=2.0)
    cs.contacts = [Contact(finger=f, in_contact=k != 1, sliding=k == 2,
                           point=Point(x=0.1 * k), proxy_position=Point(y=1.0),
                           normal=Vector3(z=1.0), normal_force=3.0 + k,
                           friction_force=Vector3(x=0.5),
                           force=Vector3(x=float(k), y=-1.0, z=2.0))
                   for k, f in enumerate(('thumb', 'index', 'middle'))]
    fast = cdr.contact_state(serialize_message(cs))
    assert list(fast) == ['thumb', 'index', 'middle']
    assert [c.in_contact for c in fast.values()] == [True, False, True]
    assert fast['middle'].force == (2.0, -1.0, 2.0)
    pose = PoseStamped()
    pose.header.frame_id = 'world'
    pose.pose.position.x, pose.pose.orientation.x, pose.pose.orientation.w = 0.3, 0.6, 0.8
    assert cdr.pose_stamped(serialize_message(pose)) == ((0.3, 0.0, 0.0), (0.6, 0.0, 0.0, 0.8))
    with pytest.raises(cdr.CdrError):
        cdr.joint_state(b'\x00\x00\x00\x00' + b'\x00' * 8)     # big-endian header


def test_lockstep_state_bytes_deserialize_to_the_usual_messages(models):
    """hand_sim's lock-step path publishes bytes that read back as the typed messages."""
    from rclpy.serialization import deserialize_message

    def capture(sim):
        out = {}
        for key in ('clock', 'joints', 'palm', 'object', 'contacts', 'tension', 'forces'):
            pub = getattr(sim, f'pub_{key}')
            pub.publish = lambda m, key=key, t=pub.msg_type: out.__setitem__(
                key, deserialize_message(m, t) if isinstance(m, bytes) else m)
        return out

    with _lockstep_hand_sim(models) as (sim, periods):
        held = 0
        for k, state in periods:
            if k % 500 == 0 or (all(state.touching) and held < 2):
                held += all(state.touching)
                raw = capture(sim)
                sim._publish_state(full=True)
                sim.p.lockstep = False
                typed = capture(sim)
                sim._publish_state(full=True)
                sim.p.lockstep = True
                typed['tension'] = sim._tension_fast(typed['joints'].header.stamp,
                                                     sim.p.frame_id)
                for key, msg in typed.items():
                    assert str(raw[key]) == str(msg), key
        assert held >= 2                # compared while thumb and index held the sphere

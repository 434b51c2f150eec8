"""Live parameters over DDS: set on running nodes (SetParameters), the change is observed.

One test per node class: a live parameter set on the running node changes what it does,
and invalid sets are refused with their reason while the node goes on unchanged.
"""

from pathlib import Path
import time

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped
import pytest
from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
from rcl_interfaces.srv import SetParameters
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray
from support.diagnostics import diag_values
from test_bag_player import make_bag
from test_viewer_node import _advertised, _client, _collect, _free_port

from graspil_interfaces.msg import FingertipForceCommand, SkillTrajectory
from graspil_interfaces.srv import Learn, Reproduce, StartRecording, StopRecording
from graspil_ros.demos import synthetic
from graspil_ros.devices.emulators import EmulatorProcess
from graspil_ros.reproduction import pipeline
from graspil_ros.ros import qos
from graspil_ros.ros.params import HAND_SIM_LOCKSTEP as LOCKSTEP_PARAMS
from graspil_ros.ros.qos import LATCHED

pytestmark = pytest.mark.ros


def _value(v):
    if isinstance(v, bool):
        return ParameterValue(type=ParameterType.PARAMETER_BOOL, bool_value=v)
    if isinstance(v, int):
        return ParameterValue(type=ParameterType.PARAMETER_INTEGER, integer_value=v)
    if isinstance(v, float):
        return ParameterValue(type=ParameterType.PARAMETER_DOUBLE, double_value=v)
    if isinstance(v, str):
        return ParameterValue(type=ParameterType.PARAMETER_STRING, string_value=v)
    if v and all(isinstance(x, str) for x in v):
        return ParameterValue(type=ParameterType.PARAMETER_STRING_ARRAY,
                              string_array_value=v)
    return ParameterValue(type=ParameterType.PARAMETER_DOUBLE_ARRAY, double_array_value=v)


def _set(graph, node, **values):
    req = SetParameters.Request(parameters=[Parameter(name=k.replace('__', '.'),
                                                      value=_value(v))
                                            for k, v in values.items()])
    return graph.call(SetParameters, f'/{node}/set_parameters', req, resend=5.0).results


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


def _refused(results, *words):
    """The set was refused and its reason names every one of ``words``."""
    return (not results[0].successful and all(w in results[0].reason for w in words),
            results[0].reason)


# -- device drivers (one reader-thread shell, nodes/_device_node.py) -------------------------
def test_cyberglove_driver_moves_to_a_new_port_set_live(ros_graph, tmp_path):
    first, second = tmp_path / 'glove_a.tty', tmp_path / 'glove_b.tty'
    emu_a = EmulatorProcess('cyberglove', first)
    emu_b = EmulatorProcess('cyberglove', second)
    try:
        joints, diags = [], []
        ros_graph.node.create_subscription(JointState, '/cyberglove/joint_states',
                                           joints.append, qos.SENSOR)
        ros_graph.node.create_subscription(DiagnosticArray, '/diagnostics', diags.append,
                                           qos.RELIABLE)
        ros_graph.start('cyberglove_driver', params={
            'port': str(first), 'calibration_file': str(tmp_path / 'none.yaml'),
            'diagnostics_period': 0.2, 'reconnect_period': 0.2},
            wait_topics=['/cyberglove/joint_states'])
        assert ros_graph.spin_until(lambda: len(joints) > 20, 15)

        def glove():
            return diag_values(diags, 'CyberGlove') or (None, None, {})
        assert ros_graph.spin_until(lambda: int(glove()[2].get('records', 0)) > 0, 5)
        records = int(glove()[2]['records'])
        res = _set(ros_graph, 'cyberglove_driver', port=str(second))
        assert res[0].successful, res[0].reason
        assert ros_graph.spin_until(lambda: 'glove_b' in glove()[2].get('transport', '')
                                    and glove()[2]['connected'] == 'True', 10), glove()
        emu_a.kill()                    # data now flows from the second glove only
        n = len(joints)
        assert ros_graph.spin_until(lambda: len(joints) > n + 30, 10), 'no data after the move'
        connects = glove()[2]['connects']
        assert int(connects) >= 2
        assert int(glove()[2]['records']) > records + 30     # counters carried over the move
        # refused with the reason; the driver stays where it is
        assert _refused(_set(ros_graph, 'cyberglove_driver', transport='usb'), 'serial')[0]
        assert _refused(_set(ros_graph, 'cyberglove_driver', bits=12), '8 or 16')[0]
        assert _refused(_set(ros_graph, 'cyberglove_driver', transport='replay'),
                        'replay.file')[0]
        assert _refused(_set(ros_graph, 'cyberglove_driver', reader_priority=5),
                        'read-only')[0]
        assert _refused(_set(ros_graph, 'cyberglove_driver', rate_hz=0.0), 'rate_hz')[0]
        n = len(joints)
        assert ros_graph.spin_until(lambda: len(joints) > n + 30, 10)
        assert 'glove_b' in glove()[2]['transport'] and glove()[2]['connects'] == connects
    finally:
        emu_a.kill()
        emu_b.kill()


def test_fob_driver_transform_and_format_set_live(ros_graph, tmp_path):
    link = tmp_path / 'fob.tty'
    emu = EmulatorProcess('fob', link)
    try:
        poses, diags = [], []
        ros_graph.node.create_subscription(PoseStamped, '/fob/pose', poses.append, qos.SENSOR)
        ros_graph.node.create_subscription(DiagnosticArray, '/diagnostics', diags.append,
                                           qos.RELIABLE)
        ros_graph.start('fob_driver', params={'port': str(link), 'diagnostics_period': 0.2},
                        wait_topics=['/fob/pose'])
        assert ros_graph.spin_until(lambda: len(poses) > 10, 15)
        assert abs(poses[-1].pose.position.x) < 3.0       # within the tracker's range
        # the transmitter 10 m along x: every palm pose after the set moves with it
        res = _set(ros_graph, 'fob_driver', tracker_to_world__translation=[10.0, 0.0, 0.0])
        assert res[0].successful, res[0].reason
        assert ros_graph.spin_until(lambda: poses[-1].pose.position.x > 7.0, 5)
        # another output format: a new decoder, the bird configured again, poses again
        res = _set(ros_graph, 'fob_driver', format='position_quaternion')
        assert res[0].successful, res[0].reason
        assert ros_graph.spin_until(
            lambda: (d := diag_values(diags, 'Flock')) and d[2]['connects'] == '2'
            and d[2]['connected'] == 'True', 10)
        n = len(poses)
        assert ros_graph.spin_until(lambda: len(poses) > n + 20, 10)
        assert poses[-1].pose.position.x > 7.0
        # refused: a zero quaternion, a short translation, an unknown format
        assert _refused(_set(ros_graph, 'fob_driver',
                             tracker_to_world__rotation=[0.0, 0.0, 0.0, 0.0]),
                        'invalid transform')[0]
        assert _refused(_set(ros_graph, 'fob_driver',
                             sensor_to_palm__translation=[0.0, 0.0]), 'needs 3')[0]
        assert _refused(_set(ros_graph, 'fob_driver', format='euler'),
                        'position_angles')[0]
        n = len(poses)
        assert ros_graph.spin_until(lambda: len(poses) > n + 20, 10)
        assert poses[-1].pose.position.x > 7.0
        assert diag_values(diags, 'Flock')[2]['connects'] == '2'
    finally:
        emu.kill()


def test_cybergrasp_driver_force_limit_set_live(ros_graph, tmp_path):
    link = tmp_path / 'grasp.tty'
    emu = EmulatorProcess('cybergrasp', link)
    try:
        applied = []
        node = ros_graph.node
        node.create_subscription(FingertipForceCommand, '/cybergrasp/applied_forces',
                                 applied.append, qos.SENSOR)
        pub = node.create_publisher(FingertipForceCommand, '/cybergrasp/command', qos.SENSOR)
        ros_graph.start('cybergrasp_driver', params={'port': str(link)},
                        wait_topics=['/cybergrasp/applied_forces'])
        cmd = FingertipForceCommand(finger_names=['thumb', 'index'], forces=[4.0, 6.0])

        def applying(forces):
            def check():
                pub.publish(cmd)
                return applied and list(applied[-1].forces)[:2] == pytest.approx(forces,
                                                                                 abs=1e-2)
            return check
        assert ros_graph.spin_until(applying([4.0, 6.0]), 15), applied[-1:]
        res = _set(ros_graph, 'cybergrasp_driver', max_force_n=5.0)
        assert res[0].successful, res[0].reason
        assert ros_graph.spin_until(applying([4.0, 5.0]), 5), applied[-1:]
        # above the device limit, or a watchdog of 0 s: refused, the 5 N limit stays
        assert _refused(_set(ros_graph, 'cybergrasp_driver', max_force_n=20.0),
                        'max_force_n', '12')[0]
        assert _refused(_set(ros_graph, 'cybergrasp_driver', watchdog_timeout=0.0),
                        'watchdog_timeout')[0]
        n = len(applied)
        assert ros_graph.spin_until(lambda: applying([4.0, 5.0])() and len(applied) > n + 10,
                                    5)
    finally:
        emu.kill()


# -- the operator side and the data path ------------------------------------------------------
def test_hand_mapper_palm_scale_set_live(ros_graph):
    palm = []
    node = ros_graph.node
    node.create_subscription(PoseStamped, '/hand_sim/palm_target', palm.append, qos.SENSOR)
    pose_pub = node.create_publisher(PoseStamped, '/fob/pose', qos.SENSOR)
    ros_graph.start('hand_mapper', params={'palm.centre': [0.0, 0.0, 0.0]},
                    wait_services=['/hand_mapper/calibrate'])
    human = PoseStamped()
    human.header.frame_id = 'world'
    human.pose.position.x, human.pose.position.y, human.pose.position.z = 0.1, 0.2, 0.3
    human.pose.orientation.w = 1.0

    def robot_at(xyz):
        def check():
            pose_pub.publish(human)
            p = palm[-1].pose.position if palm else None
            return p is not None and [p.x, p.y, p.z] == pytest.approx(xyz, abs=1e-9)
        return check
    assert ros_graph.spin_until(robot_at([0.1, 0.2, 0.3]), 10)
    res = _set(ros_graph, 'hand_mapper', palm__scale=2.0)
    assert res[0].successful, res[0].reason
    assert ros_graph.spin_until(robot_at([0.2, 0.4, 0.6]), 5)
    # refused with the reason; the map stays at scale 2
    assert _refused(_set(ros_graph, 'hand_mapper', palm__scale=0.0), 'palm.scale')[0]
    assert _refused(_set(ros_graph, 'hand_mapper', palm__rotation=[0.0, 0.0, 0.0, 0.0]),
                    'invalid transform')[0]
    assert _refused(_set(ros_graph, 'hand_mapper', mapping__index_mcp__sensors=['elbow']),
                    'elbow')[0]
    assert _refused(_set(ros_graph, 'hand_mapper', calibration__nominal='/no/such.yaml'),
                    'cannot read')[0]
    n = len(palm)
    assert ros_graph.spin_until(lambda: robot_at([0.2, 0.4, 0.6])() and len(palm) > n + 3, 5)


def test_learner_default_smoothing_set_live(ros_graph, tmp_path):
    synthetic.write_bags(tmp_path / 'bags', n=2, seed=7)
    trajectories = []
    ros_graph.node.create_subscription(SkillTrajectory, '/learner/trajectory',
                                       trajectories.append, LATCHED)
    ros_graph.start('learner', params={'model_directory': str(tmp_path / 'models')},
                    wait_services=['/learner/learn'], timeout=60)
    request = Learn.Request(bags=[str(tmp_path / 'bags')], mode='kinematic', n_states=3,
                            smoothing=0.0, model_name='')

    def learn():
        n = len(trajectories)
        res = ros_graph.call(Learn, '/learner/learn', request, timeout=60)
        assert res.success, res.message
        assert ros_graph.spin_until(lambda: len(trajectories) > n, 10)
        return trajectories[-1]
    first = learn()
    assert first.smoothing == pytest.approx(1.0)
    res = _set(ros_graph, 'learner', default_smoothing=4.0)
    assert res[0].successful, res[0].reason
    second = learn()
    assert second.smoothing == pytest.approx(4.0)
    assert second.means != pytest.approx(first.means, abs=1e-6)   # epsilon acts on GMR
    # refused with the reason: the next request still learns with 4.0
    assert _refused(_set(ros_graph, 'learner', default_smoothing=-1.0),
                    'default_smoothing')[0]
    assert _refused(_set(ros_graph, 'learner', auto_min_states=20), 'auto_max_states')[0]
    assert _refused(_set(ros_graph, 'learner', alignment='warp'), 'dtw')[0]
    assert learn().smoothing == pytest.approx(4.0)


def test_bag_player_rate_set_live(ros_graph, tmp_path):
    bag = make_bag(tmp_path / 'bag', n=400)        # /a at 100 Hz for 4 s, looped
    got = []
    ros_graph.node.create_subscription(
        JointState, '/a', got.append, QoSProfile(depth=200,
                                                 reliability=ReliabilityPolicy.RELIABLE))
    ros_graph.start('bag_player', params={'bag': str(bag), 'loop': True},
                    wait_topics=['/a'])
    assert ros_graph.spin_until(lambda: len(got) > 20, 10)
    before = _rate(ros_graph, got)
    res = _set(ros_graph, 'bag_player', rate=3.0)
    assert res[0].successful, res[0].reason
    after = _rate(ros_graph, got)
    # 100 then 300 messages/s of /a (a loaded machine may slow both; never the second below
    # twice the first)
    assert after > 2.0 * before, (before, after)
    # refused with the reason; the playback goes on at rate 3
    assert _refused(_set(ros_graph, 'bag_player', rate=0.0), 'rate')[0]
    assert _refused(_set(ros_graph, 'bag_player', bag=str(tmp_path / 'missing')),
                    'does not exist')[0]
    assert _refused(_set(ros_graph, 'bag_player', topics=['/nope']), '/nope')[0]
    assert _refused(_set(ros_graph, 'bag_player', remap=['/a=/b']), 'FROM:=TO')[0]
    assert _refused(_set(ros_graph, 'bag_player', start_paused=True), 'read-only')[0]
    assert _rate(ros_graph, got) > 2.0 * before


def test_recorder_topics_set_live_during_a_recording(ros_graph, tmp_path):
    out = tmp_path / 'bags'
    node = ros_graph.node
    pubs = {t: node.create_publisher(JointState, t, 10) for t in ('/t/a', '/t/b')}
    ros_graph.start('recorder', params={'output_dir': str(out), 'topics': ['/t/a'],
                                        'discovery_period': 0.1, 'sim_node': ''},
                    wait_services=['/recorder/start'])
    assert ros_graph.spin_until(lambda: pubs['/t/a'].get_subscription_count() > 0, 10)
    res = ros_graph.call(StartRecording, '/recorder/start',
                         StartRecording.Request(name='live', object_radius=0.04,
                                                object_mass=0.4))
    assert res.success, res.message

    def publish_until(predicate, timeout=10.0):
        def check():
            for pub in pubs.values():
                pub.publish(JointState(name=['j'], position=[1.0]))
            return predicate()
        return ros_graph.spin_until(check, timeout)

    def publish_for(seconds):
        publish_until(lambda: False, seconds)
    res = _set(ros_graph, 'recorder', topics=['/t/a', '/t/b'])
    assert res[0].successful, res[0].reason
    assert publish_until(lambda: pubs['/t/b'].get_subscription_count() > 0)
    publish_for(0.5)                                         # some of both into the bag
    res = _set(ros_graph, 'recorder', topics=['/t/b'])       # /t/a dropped: unsubscribed
    assert res[0].successful, res[0].reason
    assert publish_until(lambda: pubs['/t/a'].get_subscription_count() == 0)
    # refused with the reason: the topic list stays ['/t/b']
    assert _refused(_set(ros_graph, 'recorder', topics=['t/relative']), 'absolute')[0]
    assert _refused(_set(ros_graph, 'recorder', storage='hdf5'), 'mcap')[0]
    assert _refused(_set(ros_graph, 'recorder', qos_depth=5), 'read-only')[0]
    assert _refused(_set(ros_graph, 'recorder', flush_period=5.0), 'flush_period')[0]
    publish_for(0.5)
    assert pubs['/t/b'].get_subscription_count() > 0
    assert pubs['/t/a'].get_subscription_count() == 0
    stop = ros_graph.call(StopRecording, '/recorder/stop', StopRecording.Request())
    assert stop.success, stop.message
    from rosbags.highlevel import AnyReader
    with AnyReader([Path(stop.bag_path)]) as reader:
        counts = {c.topic: c.msgcount for c in reader.connections}
        last = {}
        for conn, stamp, _ in reader.messages():
            last[conn.topic] = stamp
    assert counts.get('/t/a', 0) > 0 and counts.get('/t/b', 0) > 0, counts
    assert last['/t/a'] < last['/t/b']          # /t/a stopped when it left the list


def test_viewer_frame_id_set_live(ros_graph):
    port = _free_port()
    node = ros_graph.node
    joints = node.create_publisher(JointState, '/hand_sim/joint_states', qos.SENSOR)
    palm = node.create_publisher(PoseStamped, '/hand_sim/palm_pose', qos.SENSOR)
    ros_graph.start('viewer', params={'port': port, 'rate': 20.0},
                    wait_topics=['/hand_sim/palm_pose'])
    assert ros_graph.spin_until(lambda: joints.get_subscription_count() > 0
                                and palm.get_subscription_count() > 0, 10)
    pose = PoseStamped()
    pose.pose.orientation.w = 1.0

    def transforms():
        """Newest /tf payload the viewer sends (it resends the latest state)."""
        for _ in range(3):
            joints.publish(JointState(name=['index_mcp'], position=[0.1]))
            palm.publish(pose)
            ros_graph.spin_until(lambda: False, 0.05)
        with _client(port) as ws:
            tf = [c for c in _advertised(ws).values() if c['topic'] == '/tf']
            return _collect(ws, tf)['/tf'][-1]
    assert b'world' in transforms()
    res = _set(ros_graph, 'viewer', frame_id='lab_bench')
    assert res[0].successful, res[0].reason
    assert b'lab_bench' in transforms()
    assert _refused(_set(ros_graph, 'viewer', rate=0.5), 'rate')[0]
    assert _refused(_set(ros_graph, 'viewer', port=9999), 'read-only')[0]
    assert b'lab_bench' in transforms()


def test_operator_emulator_diagnostics_period_set_live(ros_graph, tmp_path):
    diags = []
    ros_graph.node.create_subscription(
        DiagnosticArray, '/diagnostics',
        lambda m: diags.extend(s for s in m.status if s.name.startswith('operator_emulator')),
        qos.RELIABLE)
    ros_graph.start('operator_emulator', params={
        'follow_clock': False, 'diagnostics_period': 1.0,
        **{f'{d}_port': str(tmp_path / f'{d}.tty') for d in ('glove', 'fob', 'grasp')}},
        wait_services=['/operator_emulator/perform'], timeout=60)
    assert ros_graph.spin_until(lambda: len(diags) >= 1, 10)
    before = _rate(ros_graph, diags, 2.0)

    def fast(label):
        """Five reports within 3 s: at 10 Hz (at 1 Hz they take 4 s at least).

        A count within a deadline, not a rate over a fixed 1 s window: that window failed
        2 of 12 runs here, and 1 of 8 on the code before that day's changes (Dec 24), when the
        emulator's threads starved its executor for a moment (3 Hz measured at 10 Hz).
        """
        n = len(diags)
        assert ros_graph.spin_until(lambda: len(diags) >= n + 5, 3.0), (
            label, before, len(diags) - n)

    res = _set(ros_graph, 'operator_emulator', diagnostics_period=0.1)
    assert res[0].successful, res[0].reason
    fast('after the set')                                      # 1 Hz, then 10 Hz
    assert _refused(_set(ros_graph, 'operator_emulator', approach_height=-0.1),
                    'approach_height')[0]
    assert _refused(_set(ros_graph, 'operator_emulator', object_radius=0.05), 'read-only')[0]
    assert _refused(_set(ros_graph, 'operator_emulator', diagnostics_period=0.0),
                    'diagnostics_period')[0]
    fast('after the refused sets')                             # still 10 Hz
    assert before < 1.5                                        # it was 1 Hz

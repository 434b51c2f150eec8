"""hand_sim over real DDS, driven from another process (the test's probe node)."""

import math

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped
import pytest
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray
from std_srvs.srv import SetBool, Trigger

from graspil_interfaces.msg import ContactState, FingertipForceCommand, GraspTension
from graspil_interfaces.srv import SetObject
from graspil_ros.hand import kinematics
from graspil_ros.hand.layout import ACTUATORS, JOINTS
from graspil_ros.ros import qos
from graspil_ros.sim.scripted import plan_grasp

pytestmark = pytest.mark.ros

TOPICS = ['/hand_sim/joint_states', '/hand_sim/tension', '/hand_sim/contacts',
          '/hand_sim/object_pose', '/hand_sim/palm_pose', '/hand_sim/fingertip_forces',
          '/clock']
SERVICES = ['/hand_sim/reset', '/hand_sim/set_object', '/hand_sim/pause', '/hand_sim/step']


def _object(**fields):
    """A SetObject request: the given fields, NaN (= keep) for the others."""
    req = SetObject.Request(radius=math.nan, mass=math.nan, stiffness=math.nan,
                            damping=math.nan, friction=math.nan)
    for k, v in fields.items():
        setattr(req, k, v)
    return req


def _closer(graph, plan, wait):
    """A function that publishes the targets closing ``plan``'s hand onto the sphere.

    The open posture for ``wait`` s (of the test's clock, from now), then smoothly to the
    posture inside the sphere within 1 s; call it while spinning.
    """
    targets = graph.node.create_publisher(JointState, '/hand_sim/joint_targets', qos.SENSOR)
    start = graph.node.get_clock().now().nanoseconds * 1e-9

    def close():
        now = graph.node.get_clock().now().nanoseconds * 1e-9
        s = min(max(now - start - wait, 0.0), 1.0)
        q = plan.q_open + s * (plan.q_inside - plan.q_open)
        targets.publish(JointState(name=list(ACTUATORS), position=[float(v) for v in q]))
    return close


def _latest(graph, kind, topic, profile):
    box = []
    graph.node.create_subscription(kind, topic, box.append, profile)
    return box


def test_commands_in_joint_states_and_tension_out(ros_graph):
    kin = kinematics.load()
    plan = plan_grasp(kin, 0.04)
    ros_graph.start('hand_sim', params={'palm_start': [float(v) for v in plan.palm_position],
                                        'posture_start': [float(v) for v in plan.q_open]},
                    wait_topics=TOPICS, wait_services=SERVICES, timeout=60)
    joints = _latest(ros_graph, JointState, '/hand_sim/joint_states', qos.SENSOR)
    tension = _latest(ros_graph, GraspTension, '/hand_sim/tension', qos.RELIABLE)
    contacts = _latest(ros_graph, ContactState, '/hand_sim/contacts', qos.RELIABLE)
    forces = _latest(ros_graph, FingertipForceCommand, '/hand_sim/fingertip_forces',
                     qos.SENSOR)
    clock = _latest(ros_graph, Clock, '/clock', 10)
    assert ros_graph.spin_until(lambda: joints and tension and clock and forces, 20)
    js = joints[-1]
    assert list(js.name) == list(JOINTS)
    assert len(js.position) == len(js.velocity) == len(js.effort) == 20

    # teleoperation: joint-position targets close thumb and index on the sphere
    close = _closer(ros_graph, plan, 1.0)

    def squeezing():
        close()
        return bool(tension) and tension[-1].sigma[0] > 0.5

    assert ros_graph.spin_until(squeezing, 30), 'no tension built up'
    t = tension[-1]
    assert list(t.link_a) == ['thumb'] and list(t.link_b) == ['index']
    assert abs(math.hypot(t.e12[0].x, t.e12[0].y, t.e12[0].z) - 1.0) < 1e-9
    assert ros_graph.spin_until(lambda: contacts and contacts[-1].contacts[0].in_contact, 5)
    # the fingertip forces of a squeezing state (best effort: they may arrive after its tension)
    assert ros_graph.spin_until(lambda: forces[-1].forces[0] > 0.5
                                and forces[-1].forces[1] > 0.5, 5)
    stamps = [m.header.stamp.sec + m.header.stamp.nanosec * 1e-9 for m in joints[-20:]]
    assert stamps == sorted(stamps) and stamps[-1] > stamps[0]

    # effort commands: open the index finger with a negative index_mcp torque
    commands = ros_graph.node.create_publisher(Float64MultiArray, '/hand_sim/commands',
                                               qos.COMMANDS)
    mcp = JOINTS.index('index_mcp')
    before = joints[-1].position[mcp]
    effort = [0.0] * 9
    effort[ACTUATORS.index('index_mcp')] = -0.3

    def opened():
        commands.publish(Float64MultiArray(data=effort))
        return joints[-1].position[mcp] < before - 0.2

    assert ros_graph.spin_until(opened, 20), 'effort commands did not move index_mcp'

    # the joint state reports the commanded effort while commands keep arriving (on a
    # loaded host the newest state may follow a gap past command_timeout, which zeroes it)
    def reported():
        commands.publish(Float64MultiArray(data=effort))
        return joints[-1].effort[mcp] == pytest.approx(-0.3)

    assert ros_graph.spin_until(reported, 10), \
        f'index_mcp effort reported {joints[-1].effort[mcp]}, commanded -0.3'


def test_bad_input_services_pause_and_step(ros_graph):
    ros_graph.start('hand_sim', wait_topics=TOPICS, wait_services=SERVICES, timeout=60)
    diags = _latest(ros_graph, DiagnosticArray, '/diagnostics', qos.RELIABLE)
    clock = _latest(ros_graph, Clock, '/clock', 10)
    objects = _latest(ros_graph, PoseStamped, '/hand_sim/object_pose', qos.SENSOR)
    commands = ros_graph.node.create_publisher(Float64MultiArray, '/hand_sim/commands',
                                               qos.COMMANDS)

    def rejected():
        commands.publish(Float64MultiArray(data=[0.0] * 8))
        commands.publish(Float64MultiArray(data=[float('nan')] + [0.0] * 8))
        for d in diags:
            for s in d.status:
                if s.name == 'hand_sim: physics':
                    values = {kv.key: kv.value for kv in s.values}
                    if int(values['rejected_commands']) >= 2:
                        return True
        return False

    assert ros_graph.spin_until(rejected, 20), 'bad commands were not counted'

    bad = ros_graph.call(SetObject, '/hand_sim/set_object',
                         _object(radius=0.0, mass=0.4), resend=5.0)
    assert not bad.success and 'radius' in bad.message
    bad = ros_graph.call(SetObject, '/hand_sim/set_object', _object(radius=0.05, mass=-1.0),
                         resend=5.0)
    assert not bad.success and 'mass' in bad.message
    good = ros_graph.call(SetObject, '/hand_sim/set_object',
                          _object(radius=0.056, mass=0.48, friction=0.8), resend=5.0)
    assert good.success, good.message
    assert ros_graph.spin_until(
        lambda: objects and abs(objects[-1].pose.position.z - 0.056) < 1e-3, 10)
    # issue 16: physical upper bounds, and NaN keeps every field (friction too)
    for field, value in (('radius', 1e6), ('mass', 1e9), ('stiffness', 1e300)):
        bad = ros_graph.call(SetObject, '/hand_sim/set_object', _object(**{field: value}),
                             resend=5.0)
        assert not bad.success and field in bad.message and 'must lie in' in bad.message
    kept = ros_graph.call(SetObject, '/hand_sim/set_object', _object(), resend=5.0)
    assert kept.success and 'radius 0.0560 m' in kept.message and 'friction 0.8' in kept.message

    assert ros_graph.call(SetBool, '/hand_sim/pause', SetBool.Request(data=True),
                          resend=5.0).success
    ros_graph.spin_until(lambda: False, 0.3)
    clock.clear()
    ros_graph.spin_until(lambda: False, 0.3)
    assert not clock, '/clock advanced while paused'
    res = ros_graph.call(Trigger, '/hand_sim/step', Trigger.Request())
    assert res.success
    assert ros_graph.spin_until(lambda: clock, 5)
    t0 = clock[-1].clock.sec + clock[-1].clock.nanosec * 1e-9
    clock.clear()
    assert ros_graph.call(Trigger, '/hand_sim/step', Trigger.Request()).success
    assert ros_graph.spin_until(lambda: clock, 5)
    t1 = clock[-1].clock.sec + clock[-1].clock.nanosec * 1e-9
    assert t1 - t0 == pytest.approx(0.001, abs=1e-6)
    assert ros_graph.call(SetBool, '/hand_sim/pause', SetBool.Request(data=False),
                          resend=5.0).success
    not_paused = ros_graph.call(Trigger, '/hand_sim/step', Trigger.Request())
    assert not not_paused.success and 'pause' in not_paused.message
    reset = ros_graph.call(Trigger, '/hand_sim/reset', Trigger.Request(), resend=5.0)
    assert reset.success
    clock.clear()
    assert ros_graph.spin_until(lambda: len(clock) > 2, 5)
    t2 = clock[-1].clock.sec + clock[-1].clock.nanosec * 1e-9
    assert t2 >= t1, 'sim time went backwards across a reset'


@pytest.mark.parametrize('lockstep', [False, True])
def test_huge_commands_and_targets_are_bounded_and_the_node_keeps_stepping(ros_graph, lockstep):
    """Issue 16: 1.7e308 efforts, a 1e308 joint target and a 1e300 palm target."""
    from graspil_ros.sim.bounds import WORKSPACE
    params = {'lockstep': True, 'command_timeout': 0.005} if lockstep else {}
    proc = ros_graph.start('hand_sim', params=params, wait_topics=TOPICS,
                           wait_services=SERVICES, timeout=60)
    joints = _latest(ros_graph, JointState, '/hand_sim/joint_states', qos.SENSOR)
    palms = _latest(ros_graph, PoseStamped, '/hand_sim/palm_pose', qos.SENSOR)
    diags = _latest(ros_graph, DiagnosticArray, '/diagnostics', qos.RELIABLE)
    commands = ros_graph.node.create_publisher(Float64MultiArray, '/hand_sim/commands',
                                               qos.COMMANDS)
    targets = ros_graph.node.create_publisher(JointState, '/hand_sim/joint_targets',
                                              qos.SENSOR)
    palm = ros_graph.node.create_publisher(PoseStamped, '/hand_sim/palm_target', qos.SENSOR)
    far = PoseStamped()
    far.pose.position.x = far.pose.position.y = far.pose.position.z = 1e300
    far.pose.orientation.x = 1.0

    def stamp(js):
        return js.header.stamp.sec + js.header.stamp.nanosec * 1e-9

    def clamped():
        for d in reversed(diags):       # the newest report (the oldest says 0)
            for s in d.status:
                if s.name == 'hand_sim: physics':
                    return int({kv.key: kv.value for kv in s.values}['clamped_values'])
        return 0

    assert ros_graph.spin_until(lambda: joints, 20)
    t0 = stamp(joints[-1])

    def survives():
        palm.publish(far)
        if not lockstep:
            targets.publish(JointState(name=['index_mcp'], position=[1e308]))
        commands.publish(Float64MultiArray(data=[1.7e308, 1.7e308] + [0.0] * 7))
        # full torque on the thumb may outrun the world's joint-speed check: that is a
        # counted divergence and a reset, and the clock goes on (lock-step: only then)
        return (joints and stamp(joints[-1]) > t0 + 0.3 and clamped() >= 3
                and (lockstep or palms and palms[-1].pose.position.z > 0.5))

    assert ros_graph.spin_until(survives, 40), (
        f'hand_sim stopped stepping: sim time {stamp(joints[-1]) - t0:.3f} s on, clamped '
        f'{clamped()}, palm z {palms[-1].pose.position.z if palms else None}')
    assert proc.alive()

    def inside(msg):
        p = msg.pose.position
        return all(lo - 0.05 <= v <= hi + 0.05 for v, (lo, hi) in zip((p.x, p.y, p.z),
                                                                        WORKSPACE))

    # the target is clamped into the workspace; the palm body, accelerated toward it by a
    # force-limited constraint, may overshoot on the way: it must come back and stay
    def stays_inside():
        palm.publish(far)
        commands.publish(Float64MultiArray(data=[1.7e308, 1.7e308] + [0.0] * 7))
        return len(palms) >= 50 and all(inside(m) for m in list(palms)[-50:])

    assert ros_graph.spin_until(stays_inside, 20), (
        f'the palm left the workspace: {palms[-1].pose.position}')
    assert all(math.isfinite(v) for v in joints[-1].position)
    # the lock-step start-up line names its pacing right
    assert ros_graph.spin_until(lambda: 'hand_sim:' in proc.log(), 5)
    assert ('wall-clock locked' in proc.log()) != lockstep


@pytest.mark.parametrize('delay', [0, 1])
def test_lockstep_delay_is_the_period_a_command_acts_after(ros_graph, delay):
    """Lock-step: a torque shows in the state its command releases (0) or the next one (1)."""
    from graspil_ros.hand.layout import MASTER_JOINT
    # a long command_timeout: no idle republish between the probe's commands
    ros_graph.start('hand_sim', params={'lockstep': True, 'lockstep_delay': delay,
                                        'command_timeout': 2.0, 'marker_rate': 0.0},
                    wait_topics=TOPICS, wait_services=SERVICES, timeout=60)
    joints = _latest(ros_graph, JointState, '/hand_sim/joint_states', qos.SENSOR)
    contacts = _latest(ros_graph, ContactState, '/hand_sim/contacts', qos.RELIABLE)
    commands = ros_graph.node.create_publisher(Float64MultiArray, '/hand_sim/commands',
                                               qos.COMMANDS)
    assert ros_graph.spin_until(lambda: joints and commands.get_subscription_count(), 20)
    row, col = JOINTS.index(MASTER_JOINT['index_mcp']), ACTUATORS.index('index_mcp')

    def stamp(js):
        return js.header.stamp.sec + js.header.stamp.nanosec * 1e-9

    def answer(u):
        """Send the efforts ``u``; return the state that comes back (newer than any before).

        A command lost on the way (best effort: e.g. the first, while hand_sim's reader has
        not yet matched this publisher though this side has) is sent again after 1 s, as the
        controller's pacer does (``resend_after``).
        """
        newest = stamp(joints[-1])
        for _ in range(10):
            commands.publish(Float64MultiArray(data=u))
            if ros_graph.spin_until(lambda: stamp(joints[-1]) > newest, 1.0):
                return joints[-1]
        raise AssertionError('no state came back for a lock-step command sent 10 times')

    zero = [0.0] * len(ACTUATORS)
    # CI (Dec 24) saw no state come back within 10 s for one of the first commands: answer
    # resends. A first command sent twice steps twice: before the probe, wait for the idle
    # republish (the newest state repeated: every command sent has been answered)
    first = answer(zero)
    count = len(joints)
    assert ros_graph.spin_until(lambda: len(joints) > count
                                and stamp(joints[-1]) == stamp(joints[-2]) >= stamp(first),
                                10), 'no idle republish after the first command'
    states = [answer(zero) for _ in range(6)]
    assert all(stamp(b) - stamp(a) == pytest.approx(0.001, abs=1e-6)
               for a, b in zip(states, states[1:])), 'one step per command'
    push = list(zero)
    push[col] = 0.1
    before, first, second = states[-1], answer(push), answer(zero)
    jump_first = abs(first.velocity[row] - before.velocity[row])
    jump_second = abs(second.velocity[row] - first.velocity[row])
    print(f'delay {delay}: velocity change {jump_first:.4f} then {jump_second:.4f} rad/s')
    shows, quiet = (jump_first, jump_second) if delay == 0 else (jump_second, jump_first)
    assert shows > 0.5 and quiet < 0.2 * shows, (
        f'lockstep_delay {delay}: the torque should show in the '
        f'{"first" if delay == 0 else "second"} state: changes {jump_first:.4f}, '
        f'{jump_second:.4f} rad/s')
    if round(stamp(second) * 1000) % 4 == 0:    # a step that sends the full state:
        second = answer(zero)                   # one that sends joints and tension alone
    # no command for command_timeout: the idle republish repeats the newest state out (a
    # newer one would put a second command in the loop), and the newest contacts out, of
    # the last full state (state_rate 250 Hz: every 4th step), not this step's: those
    # would reach a lock-step controller early, when the wall clock says (Dec 24)
    count, seen = len(joints), len(contacts)
    assert ros_graph.spin_until(lambda: len(joints) > count and len(contacts) > seen, 10), (
        'no idle republish')
    assert stamp(joints[-1]) == stamp(second)
    assert [round(stamp(c) * 1000) % 4 for c in contacts] == [0] * len(contacts)
    assert stamp(contacts[-1]) < stamp(second)


def test_joint_rate_sends_joints_and_tension_between_full_states(ros_graph):
    """joint_rate 500 Hz beside state_rate 50 Hz: joints and tension 10x as often as poses."""
    import numpy as np
    ros_graph.start('hand_sim', params={'state_rate': 50.0, 'joint_rate': 500.0,
                                        'marker_rate': 0.0},
                    wait_topics=TOPICS, wait_services=SERVICES, timeout=60)
    joints = _latest(ros_graph, JointState, '/hand_sim/joint_states', qos.SENSOR)
    tension = _latest(ros_graph, GraspTension, '/hand_sim/tension', qos.RELIABLE)
    palms = _latest(ros_graph, PoseStamped, '/hand_sim/palm_pose', qos.SENSOR)
    assert ros_graph.spin_until(lambda: len(palms) > 20 and len(joints) > 200, 30)

    def gap(msgs):
        t = [m.header.stamp.sec + m.header.stamp.nanosec * 1e-9 for m in list(msgs)[2:]]
        return float(np.median(np.diff(t)))

    assert gap(palms) == pytest.approx(0.02, rel=0.25)
    assert gap(joints) == pytest.approx(0.002, rel=0.25)
    assert gap(tension) == pytest.approx(0.002, rel=0.25)


def test_tripod_tension_carries_its_three_links_over_dds(ros_graph):
    """``grasp: tripod``: ~/tension has the tripod's 3 links and 3 fingers from E^+ once the
    three fingertips squeeze the sphere; ~/contacts lists all five fingertips; set live to
    ``five`` the message has 10 links, an unknown grasp is refused."""
    from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
    from rcl_interfaces.srv import SetParameters

    from graspil_ros.hand.layout import GRASPS
    from graspil_ros.operator.model import plan_grasp as plan_any

    tripod = GRASPS['tripod']
    plan = plan_any(kinematics.load(), 0.04, grasp=tripod)
    ros_graph.start('hand_sim', params={'grasp': 'tripod',
                                        'palm_start': [float(v) for v in plan.palm_position],
                                        'posture_start': [float(v) for v in plan.q_open]},
                    wait_topics=TOPICS, wait_services=SERVICES, timeout=60)
    tension = _latest(ros_graph, GraspTension, '/hand_sim/tension', qos.RELIABLE)
    contacts = _latest(ros_graph, ContactState, '/hand_sim/contacts', qos.RELIABLE)
    assert ros_graph.spin_until(lambda: tension, 20)
    links = [(a, b) for a, b in zip(tension[-1].link_a, tension[-1].link_b)]
    assert links == [('thumb', 'index'), ('thumb', 'middle'), ('index', 'middle')]
    assert list(tension[-1].sigma) == [0.0, 0.0, 0.0]     # open: no contact yet
    close = _closer(ros_graph, plan, 0.5)

    def squeezing():
        close()
        # the thumb opposes both fingers; index and middle side by side squeeze each other
        # only by their contacts' tilt towards one another (a fraction of a newton)
        sigma = tension[-1].sigma
        return min(sigma[:2]) > 0.3 and sigma[2] > 0.0

    assert ros_graph.spin_until(squeezing, 30), f'no tripod tension: {tension[-1].sigma}'
    t = tension[-1]
    assert list(t.finger_names) == ['thumb', 'index', 'middle']
    assert len(t.sigma) == len(t.e12) == 3 and len(t.internal_forces) == 3
    assert all(abs(math.hypot(e.x, e.y, e.z) - 1.0) < 1e-9 for e in t.e12)
    # internal forces have no resultant
    for axis in 'xyz':
        assert abs(sum(getattr(f, axis) for f in t.internal_forces)) < 1e-9
    assert ros_graph.spin_until(
        lambda: contacts and [c.in_contact for c in contacts[-1].contacts]
        == [True, True, True, False, False], 5)
    assert [c.finger for c in contacts[-1].contacts] == ['thumb', 'index', 'middle', 'ring',
                                                          'little']

    def set_grasp(name):
        req = SetParameters.Request(parameters=[Parameter(name='grasp', value=ParameterValue(
            type=ParameterType.PARAMETER_STRING, string_value=name))])
        return ros_graph.call(SetParameters, '/hand_sim/set_parameters', req,
                              resend=5.0).results[0]

    refused = set_grasp('power')
    assert not refused.successful and 'pinch' in refused.reason
    assert set_grasp('five').successful
    assert ros_graph.spin_until(lambda: len(tension[-1].sigma) == 10, 10)
    t = tension[-1]
    assert list(t.finger_names) == ['thumb', 'index', 'middle', 'ring', 'little']
    five = dict(zip(zip(t.link_a, t.link_b), t.sigma))
    # ring and little do not touch: their links carry nothing; the three that touch do
    assert all(five[k] == 0.0 for k in five if {'ring', 'little'} & set(k))
    assert min(five[('thumb', 'index')], five[('thumb', 'middle')]) > 0.3
    assert five[('index', 'middle')] > 0.0

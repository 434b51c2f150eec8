"""The core behind the thin 1 kHz nodes, without DDS: state from messages, watchdog, pacing,
the generated codec, parameter checks."""

import math

import numpy as np
import pytest

from graspil_ros.hand.layout import JOINTS


def _joint_state(names=JOINTS, position=None, velocity=None, stamp=(3, 5)):
    from sensor_msgs.msg import JointState

    msg = JointState(name=list(names))
    msg.header.stamp.sec, msg.header.stamp.nanosec = stamp
    msg.position = [0.01 * i for i in range(len(names))] if position is None else position
    msg.velocity = [0.0] * len(names) if velocity is None else velocity
    return msg


def test_state_from_messages_orders_joints_and_keeps_the_sign_conventions():
    from geometry_msgs.msg import Point, PoseStamped, Vector3

    from graspil_interfaces.msg import Contact, ContactState, GraspTension
    from graspil_ros.reproduction.messages import seconds, StateFromMessages

    st = StateFromMessages()
    assert st.hand_state() is None
    names = list(reversed(JOINTS))
    assert st.joint_states(_joint_state(names, [float(i) for i in range(20)])) == ''
    assert st.q[JOINTS.index(names[0])] == 0.0 and st.q[JOINTS.index(names[19])] == 19.0
    assert seconds(st.joint_stamp) == pytest.approx(3 + 5e-9)
    pose = PoseStamped()
    pose.pose.position.x, pose.pose.orientation.w = 0.2, 1.0
    st.palm_pose(pose)
    cs = ContactState(contacts=[
        Contact(finger='thumb', in_contact=True, point=Point(), force=Vector3(x=1.0, y=2.0)),
        Contact(finger='index', in_contact=True, point=Point(), force=Vector3(x=-1.0)),
        Contact(finger='middle', in_contact=True, force=Vector3(z=9.0))])
    st.contacts(cs)
    st.grasp_tension(GraspTension(sigma=[1.25], e12=[Vector3(y=1.0)],
                                  finger_names=['thumb', 'index'],
                                  internal_forces=[Vector3(y=1.25), Vector3(y=-1.25)]))
    state = st.hand_state()
    assert state.touching == (True, True)
    # the message has the force on the fingertip; the state the force on the object
    assert state.contact_forces.tolist() == [[-1.0, -2.0, -0.0], [1.0, -0.0, -0.0]]
    assert state.sigma == 1.25 and state.e12.tolist() == [0.0, 1.0, 0.0]
    assert state.internal_forces.tolist() == [[0.0, 1.25, 0.0], [0.0, -1.25, 0.0]]
    # sigma only counts while both touch
    cs.contacts[1].in_contact = False
    st.contacts(cs)
    assert st.hand_state().sigma == 0.0 and st.hand_state().internal_forces is None


def test_state_from_messages_refuses_bad_joint_states_and_keeps_the_last():
    from graspil_ros.reproduction.messages import StateFromMessages

    st = StateFromMessages()
    assert st.joint_states(_joint_state()) == ''
    q = st.q.copy()
    assert 'NaN or inf' in st.joint_states(_joint_state(position=[math.nan] * 20))
    assert 'NaN or inf' in st.joint_states(_joint_state(velocity=[math.inf] * 20))
    assert 'positions for 20 names' in st.joint_states(_joint_state(position=[0.0] * 3))
    assert 'without all 20 JOINTS' in st.joint_states(_joint_state(names=JOINTS[:5]))
    assert st.rejected == 4 and np.array_equal(st.q, q)


def test_watchdog_holds_or_zeroes_then_aborts_and_waits_in_lockstep():
    from graspil_ros.reproduction.session import Watchdog

    class S:
        watchdog, stale_time, done, aborted = False, 0.0, False, ''

        def abort(self, reason):
            self.done, self.aborted = True, reason

    for action in ('hold', 'zero'):
        s, w = S(), Watchdog(0.05, action, 0.01)
        assert w.decide(s, 0.001, 0.001) == ('control', '')
        what, message = w.decide(s, 0.2, 0.001)
        assert what == action and '200 ms old' in message and w.trips == 1
        assert w.decide(s, 0.2, 0.001) == (action, '')         # logged once per trip
        assert w.decide(s, 0.2, 0.02)[0] == 'abort' and 'older than 50 ms' in s.aborted
    # one long period (this process starved) counts only the timeout towards abort_after
    s, w = S(), Watchdog(0.05, 'hold', 0.5)
    assert w.decide(s, 1.0, 0.9)[0] == 'hold' and s.stale_time == 0.05
    s, w = S(), Watchdog(0.05, 'hold', 1.0, lockstep=True)
    assert w.decide(s, 0.2, 0.001)[0] == 'wait'
    assert w.decide(s, 0.0, 0.001)[0] == 'control' and not s.watchdog
    with pytest.raises(ValueError, match='watchdog_action'):
        Watchdog(0.05, 'drop', 1.0)


def test_pacer_answers_each_complete_state_once_and_resends_a_lost_command():
    from graspil_ros.reproduction.session import Pacer

    p = Pacer(resend_after=0.1)
    assert not p.due((1, 0), None, 0.0)             # the tension of the step not yet in
    assert p.due((1, 0), (1, 0), 0.0)
    p.answer((1, 0), 10.0)
    assert not p.due((1, 0), (1, 0), 0.0)           # answered
    assert p.due((1, 1000), (1, 0), 0.06)           # its tension is late: taken alone
    p.answer((1, 1000), 10.001)
    assert p.periods == [pytest.approx(0.001)]
    assert not p.resend_due(10.05) and p.resend_due(10.2) and not p.resend_due(10.21)
    assert p.incomplete == 1


def test_pacer_waits_for_the_full_state_of_the_newest_step_before_a_state():
    """hand_sim's poses and contacts every 4 ms (full_every 4e6 ns): a state is complete
    with the full state of the newest step before it, whatever order they came in; one of
    a step not yet answered is for the periods after it."""
    from graspil_ros.reproduction.session import Pacer

    p = Pacer(resend_after=0.1)
    p.reset(full_every=4_000_000)
    ms = [(0, k * 1_000_000) for k in range(10)]
    assert p.usable(ms[5])                             # the state a reproduction starts from
    assert not p.due(ms[0], ms[0], 0.0, None)          # a full-state topic not heard yet
    assert p.due(ms[0], ms[0], 0.0, ms[0])
    p.answer(ms[0], 0.0)
    assert p.usable(ms[0]) and not p.usable(ms[4])     # step 4's: after step 4's answer
    for k in (1, 2, 3, 4):                             # step 4 answered with step 0's
        assert p.due(ms[k], ms[k], 0.0, ms[0])
        p.answer(ms[k], k * 1e-3)
    assert p.usable(ms[4])
    assert not p.due(ms[5], ms[5], 0.0, ms[0])         # step 4's has not come yet
    assert p.due(ms[5], ms[5], 0.0, ms[4])
    p.answer(ms[5], 0.005)
    assert not p.due(ms[9], ms[9], 0.0, ms[4])         # step 8's is missing
    assert p.due(ms[9], ms[9], 0.06, ms[4]) and p.incomplete == 1    # taken late, counted
    p.reset()
    assert p.due(ms[9], ms[9], 0.0, None) and p.incomplete == 0      # 0: no wait


def test_request_and_mode_checks_say_what_to_change():
    from graspil_ros.reproduction.session import check_request, control_mode

    check_request(0.04, 0.4, 0.0)                       # fine: no error
    for args, text in (((0.0, 0.4, 0.0), 'object_radius is 0.0; it must be >= 0.001'),
                       ((0.04, math.nan, 0.0), 'object_mass is nan; it must be finite'),
                       ((0.04, 0.4, -1.0), 'smoothing is -1.0; it must be >= 0.001'),
                       ((0.04, 0.4, 1e300), 'smoothing is 1e[+]300; it must be <= 100')):
        with pytest.raises(ValueError, match=text):
            check_request(*args)

    from graspil_ros.demos.vector import dimensions
    from graspil_ros.hand.layout import GRASPS

    class M:
        dimension_names_ = dimensions('tension')[0]

    assert control_mode(M, True) == 'tension'
    assert control_mode(M, False) == 'position'
    for grasp in GRASPS.values():       # the learned vector of any grasp
        for mode in ('tension', 'fingertip_forces'):
            M.dimension_names_ = dimensions(mode, grasp)[0]
            assert control_mode(M, True) == mode
        M.dimension_names_ = dimensions('kinematic', grasp)[0]
        with pytest.raises(ValueError, match='force_control=false'):
            control_mode(M, True, 'kin')
    M.dimension_names_ = ['a', 'sigma']                # no grasp's vector
    with pytest.raises(ValueError, match='cannot be reproduced: .* match no learning mode'):
        control_mode(M, False, 'odd')


def test_generated_codec_gives_rclpy_bytes_and_reads_them_back():
    from geometry_msgs.msg import Point, Vector3
    from rclpy.serialization import deserialize_message, serialize_message

    from graspil_interfaces.msg import Contact, ContactState
    from graspil_ros.ros import codec

    cs = ContactState(object_on_ground=True, ground_force=2.0)
    cs.header.frame_id, cs.header.stamp.sec, cs.header.stamp.nanosec = 'world', 4, 17
    cs.contacts = [Contact(finger=f, in_contact=k != 1, sliding=k == 2,
                           point=Point(x=0.1 * k), proxy_position=Point(y=1.0),
                           normal=Vector3(z=1.0), normal_force=3.0 + k,
                           friction_force=Vector3(x=0.5), force=Vector3(x=float(k), z=2.0))
                   for k, f in enumerate(('thumb', 'index', 'middle'))]
    g = codec.generated_types()
    P, V = g['geometry_msgs/msg/Point'], g['geometry_msgs/msg/Vector3']
    mine = g['graspil_interfaces/msg/ContactState'](
        header=g['std_msgs/msg/Header'](stamp=g['builtin_interfaces/msg/Time'](sec=4,
                                                                              nanosec=17),
                                        frame_id='world'),
        contacts=[g['graspil_interfaces/msg/Contact'](
            finger=c.finger, in_contact=c.in_contact, sliding=c.sliding,
            point=P(c.point.x, c.point.y, c.point.z),
            proxy_position=P(c.proxy_position.x, c.proxy_position.y, c.proxy_position.z),
            normal=V(c.normal.x, c.normal.y, c.normal.z), normal_force=c.normal_force,
            friction_force=V(c.friction_force.x, c.friction_force.y, c.friction_force.z),
            force=V(c.force.x, c.force.y, c.force.z)) for c in cs.contacts],
        object_on_ground=True, ground_force=2.0)
    data = codec.encoder(ContactState)(mine)
    # the same XCDR1 layout (only alignment padding bytes may differ: rclpy leaves them
    # unset), and each side reads the other's bytes as the same message
    theirs = serialize_message(cs)
    assert len(data) == len(theirs)
    assert str(codec.decoder(ContactState)(theirs)) == str(codec.decoder(ContactState)(data))
    back = codec.decoder(ContactState)(data)
    assert [c.finger for c in back.contacts] == ['thumb', 'index', 'middle']
    assert back.contacts[2].force.x == 2.0 and back.header.stamp.nanosec == 17
    assert str(deserialize_message(data, ContactState)) == str(cs)
    # the other types go through rclpy's own serialization
    from sensor_msgs.msg import JointState
    assert codec.encoder(JointState) is serialize_message
    js = _joint_state()
    assert list(codec.decoder(JointState)(serialize_message(js)).position) == list(js.position)


def test_param_checks_cover_arrays_lengths_and_non_finite_values():
    from graspil_ros.ros.params import CONTROLLER, controller_gains, HAND_SIM, Param

    p = Param('torque_limits', [0.0], 'x', low=0.0, length=(1, 9))
    assert p.check([0.0]) is None and p.check([0.5] * 9) is None
    assert 'needs 1 or 9' in p.check([0.5] * 3)
    assert 'NaN or inf' in p.check([math.nan] * 9)
    assert '>= 0.0' in p.check([-1.0] * 9)
    assert 'finite' in Param('ki', 1.0, 'x').check(math.inf)
    # every ControllerParams field is a controller parameter, defaults from ControllerParams
    from dataclasses import fields
    from types import SimpleNamespace

    from graspil_ros.reproduction.controller import ControllerParams

    names = {q.name for q in CONTROLLER}
    assert {f.name for f in fields(ControllerParams)} <= names
    values = SimpleNamespace(**{q.attr: q.default for q in CONTROLLER})
    g = controller_gains(values)
    assert g.kp == ControllerParams().kp and g.rest_posture == ControllerParams().rest_posture
    values.torque_limits = [-1.0] * 9
    with pytest.raises(ValueError, match='torque_limits'):
        controller_gains(values).check()
    ro = {q.name for q in HAND_SIM if q.read_only}
    assert {'physics_rate', 'lockstep'} <= ro and 'state_rate' not in ro

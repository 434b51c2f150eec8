"""bags/cdr.py: its readers equal rosbags' deserialisation on every shipped message, and its
templates write what rclpy serializes (the 1 kHz loop's messages)."""

from pathlib import Path

import numpy as np
import pytest
from rosbags.rosbag2 import Reader

from graspil_ros.bags import cdr as fields
from graspil_ros.bags.typestore import typestore
from graspil_ros.demos import loading

ROOT = Path(__file__).resolve().parents[1]
BAGS = sorted(p for d in ('paper', 'set10', 'tripod') for p in (ROOT / 'bags' / d).iterdir()
              if (p / 'metadata.yaml').is_file())


def messages(bag):
    with Reader(bag) as reader:
        conns = [c for c in reader.connections if c.msgtype in fields.READERS]
        for conn, _, raw in reader.messages(conns):
            yield conn.msgtype, bytes(raw)


def xyz(v):
    return (v.x, v.y, v.z)


def stamp(msg):
    return (msg.header.stamp.sec, msg.header.stamp.nanosec)


def same(fast, ref, msgtype):
    if msgtype.endswith('JointState'):
        return (list(fast.name) == list(ref.name) and stamp(fast) == stamp(ref)
                and np.array_equal(fast.position, ref.position)
                and np.array_equal(fast.velocity, ref.velocity))
    if msgtype.endswith('GraspTension'):
        return (list(fast.link_a) == list(ref.link_a) and list(fast.link_b) == list(ref.link_b)
                and np.array_equal(fast.sigma, ref.sigma, equal_nan=True)
                and stamp(fast) == stamp(ref)
                and list(fast.finger_names) == list(ref.finger_names)
                and np.array_equal([xyz(v) for v in fast.e12], [xyz(v) for v in ref.e12],
                                   equal_nan=True)
                and [xyz(v) for v in fast.internal_forces] == [xyz(v) for v in
                                                              ref.internal_forces]
                and xyz(fast.external_force) == xyz(ref.external_force))
    if msgtype.endswith('ContactState'):
        return [(c.finger, c.in_contact, c.normal_force, xyz(c.force)) for c in fast.contacts] \
            == [(c.finger, bool(c.in_contact), c.normal_force, xyz(c.force))
                for c in ref.contacts]
    p, q = fast.pose, ref.pose
    return ((p.position.x, p.position.y, p.position.z, p.orientation.x, p.orientation.y,
             p.orientation.z, p.orientation.w)
            == (q.position.x, q.position.y, q.position.z, q.orientation.x, q.orientation.y,
                q.orientation.z, q.orientation.w))


def test_every_message_of_every_shipped_bag_reads_like_rosbags():
    store = typestore()
    seen = dict.fromkeys(fields.READERS, 0)
    for bag in BAGS:
        for msgtype, raw in messages(bag):
            assert same(fields.READERS[msgtype](raw), store.deserialize_cdr(raw, msgtype),
                        msgtype), (bag, msgtype)
            seen[msgtype] += 1
    assert len(BAGS) == 18 and all(n > 1000 for n in seen.values()), seen


@pytest.mark.parametrize('mode', sorted(loading.NEEDED))
def test_demonstrations_load_identically_with_and_without_the_field_readers(mode,
                                                                             monkeypatch):
    for bag in (BAGS[0], BAGS[-1]):                  # a pinch and a tripod
        monkeypatch.setattr(loading, 'FIELD_READERS', True)
        fast = loading.load_demonstration(bag, mode)
        monkeypatch.setattr(loading, 'FIELD_READERS', False)
        ref = loading.load_demonstration(bag, mode)
        assert np.array_equal(fast.data, ref.data)


def test_bad_bytes_raise_field_error_and_the_loader_falls_back():
    msgtype, raw = next(m for m in messages(BAGS[0]) if m[0].endswith('JointState'))
    for bad in (raw[:20], b'\x00\x00' + raw[2:], raw[:4] + b'\xff' * (len(raw) - 4)):
        with pytest.raises(fields.FieldError):
            fields.joint_state(bad)
    # rosbags reads big-endian CDR; the field readers decline it
    store = typestore()
    msg = store.deserialize_cdr(raw, msgtype)
    big = store.serialize_cdr(msg, msgtype, little_endian=False)
    with pytest.raises(fields.FieldError):
        fields.joint_state(big)
    assert list(loading._deserialize(store, big, msgtype).name) == list(msg.name)


# -- templates: the 1 kHz loop's messages written in place ---------------------------------
def _rclpy():
    from rclpy.serialization import deserialize_message, serialize_message
    return serialize_message, deserialize_message


def test_a_joint_state_template_writes_what_rclpy_serializes():
    from sensor_msgs.msg import JointState

    from graspil_ros.hand.layout import JOINTS
    serialize, deserialize = _rclpy()
    zeros = [0.0] * len(JOINTS)
    template = fields.joint_state_template(serialize(JointState(
        name=list(JOINTS), position=zeros, velocity=zeros, effort=zeros)))
    rng = np.random.default_rng(3)
    for _ in range(5):
        q, qd, tau = rng.normal(size=(3, len(JOINTS)))
        sec, nsec = int(rng.integers(0, 2**31)), int(rng.integers(0, 10**9))
        data = template.write((sec, nsec), position=q, velocity=qd, effort=tau)
        ref = JointState(name=list(JOINTS), position=q.tolist(), velocity=qd.tolist(),
                         effort=tau.tolist())
        ref.header.stamp.sec, ref.header.stamp.nanosec = sec, nsec
        assert deserialize(data, JointState) == ref
        assert len(data) == len(serialize(ref))
        assert same(fields.joint_state(data), ref, 'sensor_msgs/msg/JointState')
    with pytest.raises(ValueError, match='19 values'):
        template.write(position=q[:19])


@pytest.mark.parametrize('grasp', ['pinch', 'tripod', 'five'])
def test_a_grasp_tension_template_writes_what_rclpy_serializes(grasp):
    from geometry_msgs.msg import Vector3

    from graspil_interfaces.msg import GraspTension
    from graspil_ros.hand.layout import GRASPS
    serialize, deserialize = _rclpy()
    g = GRASPS[grasp]
    links = [(g.fingers[a], g.fingers[b]) for a, b in g.links]
    n, L = len(g.fingers), len(links)

    def message(sigma, e12, forces, external, sec=0, nsec=0):
        msg = GraspTension(link_a=[a for a, _ in links], link_b=[b for _, b in links],
                           sigma=list(sigma), e12=[Vector3(x=x, y=y, z=z) for x, y, z in e12],
                           finger_names=list(g.fingers),
                           internal_forces=[Vector3(x=x, y=y, z=z) for x, y, z in forces],
                           external_force=Vector3(x=external[0], y=external[1],
                                                  z=external[2]))
        msg.header.stamp.sec, msg.header.stamp.nanosec = sec, nsec
        msg.header.frame_id = 'world'
        return msg
    template = fields.grasp_tension_template(serialize(message(
        [0.0] * L, [(0.0,) * 3] * L, [(0.0,) * 3] * n, (0.0,) * 3)))
    rng = np.random.default_rng(4)
    for _ in range(3):
        sigma, e12, forces, ext = (rng.normal(size=L), rng.normal(size=(L, 3)),
                                   rng.normal(size=(n, 3)), rng.normal(size=3))
        e12[0] = np.nan                        # a link off the sphere (NaN e12): as it is
        data = template.write((7, 123), sigma=sigma, e12=[tuple(e) for e in e12],
                              internal_forces=forces, external_force=tuple(ext))
        ref = message(sigma.tolist(), e12.tolist(), forces.tolist(), ext.tolist(), 7, 123)
        got = deserialize(data, GraspTension)
        assert np.array_equal([xyz(v) for v in got.e12], e12, equal_nan=True)
        got.e12, ref.e12 = [], []              # NaN != NaN in the messages' ==
        assert got == ref
        assert same(fields.grasp_tension(data), deserialize(data, GraspTension),
                    'graspil_interfaces/msg/GraspTension')


def test_float64_array_and_clock_templates_and_the_array_reader():
    from rosgraph_msgs.msg import Clock
    from std_msgs.msg import Float64MultiArray, MultiArrayDimension

    from graspil_ros.ros import codec
    serialize, deserialize = _rclpy()
    template = fields.float64_array_template(serialize(Float64MultiArray(data=[0.0] * 9)))
    u = np.linspace(-1.0, 2.0, 9)
    data = template.write(data=u)
    assert deserialize(data, Float64MultiArray) == Float64MultiArray(data=u.tolist())
    assert fields.float64_array(data).data == tuple(u)
    # a layout with dimensions (another publisher) is skipped, not misread
    msg = Float64MultiArray(data=u.tolist())
    msg.layout.dim = [MultiArrayDimension(label='efforts', size=9, stride=9)]
    msg.layout.data_offset = 0
    assert fields.float64_array(serialize(msg)).data == tuple(u)
    # what the reader declines is deserialized whole (ros/codec.py)
    decode = codec.decoder(Float64MultiArray, reader=fields.float64_array)
    with pytest.raises(fields.FieldError):
        fields.float64_array(data[:10])
    big = bytes(typestore().serialize_cdr(typestore().deserialize_cdr(data, codec.type_name(
        Float64MultiArray)), codec.type_name(Float64MultiArray), little_endian=False))
    with pytest.raises(fields.FieldError):
        fields.float64_array(big)
    assert list(decode(big).data) == u.tolist()
    clock = fields.clock_template(serialize(Clock()))
    ref = Clock()
    ref.clock.sec, ref.clock.nanosec = 12, 345
    assert deserialize(clock.write((12, 345)), Clock) == ref


def test_hand_sims_step_messages_are_the_rclpy_messages_of_the_same_state():
    """SimState's bytes equal rclpy's messages of the same state (what it built before)."""
    from geometry_msgs.msg import PoseStamped
    from rclpy.serialization import deserialize_message
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import JointState

    from graspil_interfaces.msg import ContactState, FingertipForceCommand, GraspTension
    from graspil_ros.hand.layout import ACTUATORS, GRASPS, JOINTS, MASTER_JOINT
    from graspil_ros.ros import messages
    from graspil_ros.sim import ObjectParams, World
    from graspil_ros.sim.grasp_state import tension_report
    from graspil_ros.sim.scripted import plan_grasp, ScriptedGrasp
    world = World(ObjectParams(radius=0.04, mass=0.40, friction=1.0))
    plan = plan_grasp(world.kin, 0.04)
    world.reset(palm_position=plan.palm_position, q_act=plan.q_open)
    ctl, state = ScriptedGrasp(plan), messages.SimState()
    checked = 0
    for k in range(1400):
        world.step(ctl(world))
        if k % 200:
            continue
        for grasp in ('pinch', 'tripod'):
            out = dict(state.build(world, 1.5 + k * 1e-3, 'world', full=True,
                                   feedback_gain=0.5, grasp=GRASPS[grasp]))
            t = messages.stamp(1.5 + k * 1e-3)
            js = deserialize_message(out['joint_states'], JointState)
            effort = np.zeros(len(JOINTS))
            for a, tau in zip(ACTUATORS, world.torques):
                effort[JOINTS.index(MASTER_JOINT[a])] = tau
            assert list(js.name) == list(JOINTS) and js.header.stamp == t
            assert np.array_equal(js.position, world.joint_positions())
            assert np.array_equal(js.velocity, world.joint_velocities())
            assert np.array_equal(js.effort, effort)
            ref = messages.grasp_tension(tension_report(world, GRASPS[grasp]), t, 'world')
            got = deserialize_message(out['tension'], GraspTension)
            assert np.array_equal([xyz(v) for v in got.e12], [xyz(v) for v in ref.e12],
                                  equal_nan=True)
            got.e12 = ref.e12 = []
            assert got == ref
            assert deserialize_message(out['clock'], Clock) == Clock(clock=t)
            for key, where in (('palm_pose', world.palm_pose()),
                               ('object_pose', world.object_pose())):
                assert deserialize_message(out[key], PoseStamped) == messages.pose(
                    t, 'world', *where)
            contacts = world.contacts()
            assert deserialize_message(out['contacts'], ContactState) == \
                messages.contact_state(t, 'world', contacts, float(world.ground_force[2]))
            assert deserialize_message(out['fingertip_forces'], FingertipForceCommand) == \
                messages.fingertip_forces(t, 'world', contacts, 0.5)
            checked += 1
    touching = sum(p.in_contact for p in world.proxies)
    assert checked == 14 and touching >= 2
    assert any(c.in_contact for c in contacts) and float(world.ground_force[2]) == 0.0


def test_hand_sims_stamps_are_the_nearest_nanosecond_of_its_clock():
    """Step k of an episode that began at 8.936 s is stamped 8.936 + k ms exactly (the
    clock, SimSession.clock, is the earlier episodes' time plus ``steps * dt``, a sum of
    floats; truncated, step 8937 was stamped 8.936999999 s)."""
    from graspil_ros.ros.messages import stamp, stamp_parts
    for origin_ms in (0, 8936, 17872, 3_600_000):
        for k in range(3000):
            ns = (origin_ms + k) * 1_000_000
            assert stamp_parts(origin_ms / 1000 + k * 0.001) == divmod(ns, 1_000_000_000)
    assert stamp_parts(0.9999999999) == (1, 0) and stamp_parts(2.5) == (2, 500_000_000)
    assert (stamp(8.937).sec, stamp(8.937).nanosec) == (8, 937_000_000)

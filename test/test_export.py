"""``graspil export``: CSV tables and a LeRobot v2.1 dataset from real demonstration bags."""

import csv
import json
import math
import os

import numpy as np
import pytest

from graspil_ros.bags.parquet import read_table, write_table
from graspil_ros.bags.typestore import typestore
from graspil_ros.bags.writer import BagWriter
from graspil_ros.cli import main
from graspil_ros.hand.layout import JOINTS

T0 = 1_700_000_000_000_000_000


def demo_bag(path, seconds=2.0, hz=100, squeeze=1.5):
    """A demonstration bag with the simulator's topics (header stamps = sim time)."""
    s = typestore()
    T = s.types
    Header, Time = T['std_msgs/msg/Header'], T['builtin_interfaces/msg/Time']
    V3, P, Q = (T['geometry_msgs/msg/Vector3'], T['geometry_msgs/msg/Point'],
                T['geometry_msgs/msg/Quaternion'])
    w = BagWriter(path, metadata={'operator': 'scripted', 'synthetic': 'true'}).open()
    topics = {'/hand_sim/joint_states': 'sensor_msgs/msg/JointState',
              '/hand_sim/tension': 'graspil_interfaces/msg/GraspTension',
              '/hand_sim/contacts': 'graspil_interfaces/msg/ContactState',
              '/hand_sim/palm_pose': 'geometry_msgs/msg/PoseStamped'}
    for topic, msgtype in topics.items():
        w.add_topic(topic, msgtype, [{'reliability': 'reliable'}])
    n = int(seconds * hz)
    for i in range(n):
        t = i / hz
        ns = int(t * 1e9)
        header = Header(stamp=Time(sec=ns // 10**9, nanosec=ns % 10**9), frame_id='world')
        q = np.array([0.3 * t + 0.01 * k for k in range(len(JOINTS))])
        msgs = {
            '/hand_sim/joint_states': T['sensor_msgs/msg/JointState'](
                header=header, name=list(JOINTS), position=q, velocity=np.zeros(len(q)),
                effort=np.zeros(len(q))),
            '/hand_sim/tension': T['graspil_interfaces/msg/GraspTension'](
                header=header, link_a=['thumb'], link_b=['index'],
                sigma=np.array([squeeze * min(1.0, t)]), e12=[V3(x=0.0, y=1.0, z=0.0)],
                external_force=V3(x=0.0, y=0.0, z=0.0), finger_names=['thumb', 'index'],
                internal_forces=[V3(x=0.0, y=1.0, z=0.0), V3(x=0.0, y=-1.0, z=0.0)]),
            '/hand_sim/contacts': T['graspil_interfaces/msg/ContactState'](
                header=header, contacts=[T['graspil_interfaces/msg/Contact'](
                    finger=f, in_contact=True, sliding=False, point=P(x=0.0, y=0.0, z=0.0),
                    proxy_position=P(x=0.0, y=0.0, z=0.0), normal=V3(x=0.0, y=1.0, z=0.0),
                    normal_force=1.0 + k, friction_force=V3(x=0.0, y=0.0, z=0.0),
                    force=V3(x=0.0, y=0.0, z=0.0)) for k, f in enumerate(('thumb', 'index'))],
                object_on_ground=True, ground_force=2.0),
            '/hand_sim/palm_pose': T['geometry_msgs/msg/PoseStamped'](
                header=header, pose=T['geometry_msgs/msg/Pose'](
                    position=P(x=0.1 * t, y=0.0, z=0.2), orientation=Q(x=0.0, y=0.0, z=0.0,
                                                                       w=1.0))),
        }
        for topic, msg in msgs.items():
            w.write(topic, T0 + ns + 1000, bytes(s.serialize_cdr(msg, topics[topic])))
    w.close()
    return path


def test_parquet_roundtrip_and_bad_input(tmp_path):
    cols = {'observation.state': np.arange(30, dtype=np.float32).reshape(10, 3),
            'frame_index': np.arange(10), 'x': np.linspace(0, 1, 10), 'done': np.arange(10) > 8}
    path = write_table(tmp_path / 'a.parquet', cols, {'k': 'v'})
    back, meta = read_table(path)
    assert meta == {'k': 'v'}
    for k, v in cols.items():
        assert back[k].dtype == v.dtype and np.array_equal(back[k], v), k
    assert path.read_bytes()[:4] == b'PAR1' and path.read_bytes()[-4:] == b'PAR1'
    with pytest.raises(Exception, match='different lengths'):
        write_table(tmp_path / 'b.parquet', {'a': np.zeros(3), 'b': np.zeros(4)})
    with pytest.raises(Exception, match='unsupported column dtype'):
        write_table(tmp_path / 'c.parquet', {'a': np.array(['x'])})


def test_lerobot_layout(tmp_path, capsys):
    bags = tmp_path / 'bags'
    demo_bag(bags / 'demo_01', seconds=2.0)
    demo_bag(bags / 'demo_02', seconds=1.5, squeeze=2.0)
    out = tmp_path / 'lerobot'
    assert main(['export', str(bags), '--format', 'lerobot', '--out', str(out),
                 '--fps', '20']) == 0
    info = json.loads((out / 'meta' / 'info.json').read_text())
    assert info['codebase_version'] == 'v2.1' and info['fps'] == 20
    assert info['total_episodes'] == 2 and info['splits'] == {'train': '0:2'}
    assert info['features']['observation.state']['shape'] == [13]
    assert info['features']['observation.state']['names'][5] == 'sigma'
    episodes = [json.loads(line) for line in
                (out / 'meta' / 'episodes.jsonl').read_text().splitlines()]
    assert [e['episode_index'] for e in episodes] == [0, 1]
    assert info['total_frames'] == sum(e['length'] for e in episodes)
    tasks = [json.loads(line) for line in
             (out / 'meta' / 'tasks.jsonl').read_text().splitlines()]
    assert tasks[0]['task_index'] == 0 and 'grasp' in tasks[0]['task']
    stats = [json.loads(line) for line in
             (out / 'meta' / 'episodes_stats.jsonl').read_text().splitlines()]
    index0 = 0
    for ep, episode in enumerate(episodes):
        path = out / info['data_path'].format(episode_chunk=0, episode_index=ep)
        cols, meta = read_table(path)
        n = episode['length']
        assert list(cols['frame_index']) == list(range(n))
        assert list(cols['index']) == list(range(index0, index0 + n))
        assert np.allclose(cols['timestamp'], np.arange(n) / 20.0)
        assert set(cols['episode_index']) == {ep}
        state = cols['observation.state']
        assert state.shape == (n, 13) and state.dtype == np.float32
        assert np.array_equal(cols['action'][:-1], state[1:])
        assert cols['next.done'][-1] and not cols['next.done'][:-1].any()
        sigma = state[:, 5]
        squeeze = 1.5 if ep == 0 else 2.0
        assert sigma.max() == pytest.approx(squeeze, abs=1e-3)
        assert stats[ep]['stats']['observation.state']['max'][5] == pytest.approx(
            float(sigma.max()), abs=1e-6)
        hf = json.loads(meta['huggingface'])['info']['features']
        assert hf['observation.state']['length'] == 13
        index0 += n
    assert 'synthetic operator' in (out / 'README.md').read_text()
    # never overwrite
    assert main(['export', str(bags), '--format', 'lerobot', '--out', str(out)]) == 2
    assert 'not empty' in capsys.readouterr().out


def test_csv_export(tmp_path):
    bag = demo_bag(tmp_path / 'bags' / 'demo_01', seconds=1.0)
    out = tmp_path / 'csv'
    assert main(['export', str(bag), '--format', 'csv', '--out', str(out)]) == 0
    rows = list(csv.DictReader(open(out / 'demo_01' / 'hand_sim__joint_states.csv')))
    assert len(rows) == 100
    assert float(rows[10]['position.thumb_mcp']) == pytest.approx(0.3 * 0.1 + 0.02)
    assert float(rows[10]['stamp']) == pytest.approx(0.1)
    contacts = list(csv.DictReader(open(out / 'demo_01' / 'hand_sim__contacts.csv')))
    assert float(contacts[0]['contacts[1].normal_force']) == 2.0
    assert contacts[0]['contacts[0].finger'] == 'thumb'
    vec = list(csv.reader(open(out / 'demo_01' / 'vector_tension.csv')))
    assert vec[0][0] == 'time' and vec[0][6] == 'sigma' and len(vec[0]) == 14
    assert all(math.isfinite(float(x)) for x in vec[1])
    meta = json.loads((out / 'demo_01' / 'metadata.json').read_text())
    assert meta['demonstration']['metadata']['operator'] == 'scripted'


def test_export_refuses_what_is_not_a_bag(tmp_path, capsys):
    empty = tmp_path / 'empty'
    os.makedirs(empty)
    assert main(['export', str(empty), '--format', 'csv', '--out', str(tmp_path / 'o')]) == 2
    assert 'no rosbag2 bags' in capsys.readouterr().out

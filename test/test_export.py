"""``graspil export``: CSV tables and a LeRobot v3.0 dataset from real demonstration bags."""

import csv
import json
import math
import os

import numpy as np
import pyarrow.parquet as pq
import pytest

from graspil_ros.bags.typestore import typestore
from graspil_ros.bags.writer import BagWriter
from graspil_ros.cli import main
from graspil_ros.hand.layout import ACTUATORS, JOINTS

T0 = 1_700_000_000_000_000_000


def demo_bag(path, seconds=2.0, hz=100, squeeze=1.5, omit=()):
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
              '/hand_sim/palm_pose': 'geometry_msgs/msg/PoseStamped',
              '/hand_sim/joint_targets': 'sensor_msgs/msg/JointState',
              '/hand_sim/palm_target': 'geometry_msgs/msg/PoseStamped'}
    topics = {t: m for t, m in topics.items() if t not in omit}
    for topic, msgtype in topics.items():
        w.add_topic(topic, msgtype, [{'reliability': 'reliable'}])
    n = int(seconds * hz)
    for i in range(n):
        t = i / hz
        ns = int(t * 1e9)
        header = Header(stamp=Time(sec=ns // 10**9, nanosec=ns % 10**9), frame_id='world')
        q = np.array([0.3 * t + 0.01 * k for k in range(len(JOINTS))])
        q[JOINTS.index('little_abduction')] = 0.0            # a joint that never moves
        command = np.array([0.35 * t + 0.02 * k for k in range(len(ACTUATORS))])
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
            '/hand_sim/joint_targets': T['sensor_msgs/msg/JointState'](
                header=header, name=list(ACTUATORS), position=command,
                velocity=np.zeros(0), effort=np.zeros(0)),
            '/hand_sim/palm_target': T['geometry_msgs/msg/PoseStamped'](
                header=header, pose=T['geometry_msgs/msg/Pose'](
                    position=P(x=0.1 * t + 0.01, y=0.0, z=0.2 + 0.05 * t),
                    orientation=Q(x=0.0, y=0.0, z=0.0, w=1.0))),
        }
        for topic, msg in msgs.items():
            if topic in omit:
                continue
            w.write(topic, T0 + ns + 1000, bytes(s.serialize_cdr(msg, topics[topic])))
    w.close()
    return path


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


def test_lerobot_v3_layout_read_back_with_pyarrow(tmp_path, capsys):
    bags = tmp_path / 'bags'
    demo_bag(bags / 'demo_01', seconds=2.0)
    demo_bag(bags / 'demo_02', seconds=1.5, squeeze=2.0)
    out = tmp_path / 'lerobot'
    assert main(['export', str(bags), '--format', 'lerobot', '--out', str(out),
                 '--fps', '20']) == 0
    meta = out / 'meta'
    info = json.loads((meta / 'info.json').read_text())
    assert info['codebase_version'] == 'v3.0' and info['fps'] == 20
    assert info['total_episodes'] == 2 and info['splits'] == {'train': '0:2'}
    assert info['data_path'] == 'data/chunk-{chunk_index:03d}/file-{file_index:03d}.parquet'
    state_names = info['features']['observation.state']['names']
    action_names = info['features']['action']['names']
    moving = [j for j in JOINTS if j != 'little_abduction']
    assert state_names == [f'{j}.pos' for j in moving] + ['tension.sigma', 'palm.x']
    assert action_names == [f'{a}.pos' for a in ACTUATORS] + ['palm.x', 'palm.z']
    assert info['features']['observation.state']['shape'] == [len(state_names)]
    constant = json.loads((meta / 'graspil.json').read_text())['constant_dimensions']
    assert constant['observation.state'] == pytest.approx({
        'little_abduction.pos': 0.0, 'palm.y': 0.0, 'palm.z': 0.2, 'palm.qx': 0.0,
        'palm.qy': 0.0, 'palm.qz': 0.0, 'palm.qw': 1.0})
    assert 'little_abduction.pos = 0' in (out / 'README.md').read_text()

    # both episodes in one data file, read back with pyarrow
    files = sorted((out / 'data').rglob('*.parquet'))
    assert [f.relative_to(out).as_posix() for f in files] == ['data/chunk-000/file-000.parquet']
    table = pq.read_table(files[0])
    vector = table.schema.field('observation.state').type
    assert vector.list_size == len(state_names) and str(vector.value_type) == 'float'
    hf = json.loads(table.schema.metadata[b'huggingface'])['info']['features']
    assert hf['action'] == {'feature': {'dtype': 'float32', '_type': 'Value'},
                            'length': len(action_names), '_type': 'Sequence'}
    cols = {name: table.column(name).to_numpy(zero_copy_only=False)
            for name in table.column_names}
    state = np.stack(cols['observation.state'])
    action = np.stack(cols['action'])
    assert state.dtype == action.dtype == np.float32
    episodes = pq.read_table(meta / 'episodes' / 'chunk-000' / 'file-000.parquet').to_pylist()
    assert [e['episode_index'] for e in episodes] == [0, 1]
    assert info['total_frames'] == len(table) == sum(e['length'] for e in episodes)
    assert list(cols['index']) == list(range(len(table)))
    for ep, e in enumerate(episodes):
        rows = slice(e['dataset_from_index'], e['dataset_to_index'])
        assert (e['data/chunk_index'], e['data/file_index']) == (0, 0)
        assert e['tasks'] == [tasks_text(meta)]
        n = e['length']
        assert list(cols['frame_index'][rows]) == list(range(n))
        assert set(cols['episode_index'][rows]) == {ep}
        assert np.allclose(cols['timestamp'][rows], np.arange(n) / 20.0)
        t = np.arange(n) / 20.0
        # the action is what the operator commanded (held at each frame), not the state
        for k, name in enumerate(ACTUATORS):
            assert np.allclose(action[rows, k], 0.35 * t + 0.02 * k, atol=1e-6), name
        assert np.allclose(action[rows, -1], 0.2 + 0.05 * t, atol=1e-6)     # palm target z
        sigma = state[rows, state_names.index('tension.sigma')]
        squeeze = 1.5 if ep == 0 else 2.0
        assert np.allclose(sigma, squeeze * np.minimum(1.0, t), atol=1e-6)
        assert e['stats/observation.state/max'][state_names.index('tension.sigma')] == \
            pytest.approx(float(sigma.max()), abs=1e-6)
        assert e['stats/action/count'] == [n]
    stats = json.loads((meta / 'stats.json').read_text())
    assert set(stats) == set(info['features'])
    assert set(stats['action']) == {'min', 'max', 'mean', 'std', 'count',
                                    'q01', 'q10', 'q50', 'q90', 'q99'}
    assert stats['action']['count'] == [len(table)]
    assert np.allclose(stats['action']['mean'], action.mean(0), atol=1e-6)

    # a non-empty output directory is refused, unless --overwrite
    assert main(['export', str(bags), '--format', 'lerobot', '--out', str(out)]) == 2
    assert 'not empty' in capsys.readouterr().out and (meta / 'info.json').exists()
    assert main(['export', str(bags / 'demo_01'), '--format', 'lerobot', '--out', str(out),
                 '--overwrite']) == 0
    assert json.loads((meta / 'info.json').read_text())['total_episodes'] == 1
    assert not list(tmp_path.glob('.lerobot.*'))


def tasks_text(meta):
    tasks = pq.read_table(meta / 'tasks.parquet')
    assert tasks.column('task_index').to_pylist() == [0]
    assert json.loads(tasks.schema.metadata[b'pandas'])['index_columns'] == ['task']
    return tasks.column('task').to_pylist()[0]


def test_lerobot_export_names_missing_command_topics(tmp_path, capsys):
    bag = demo_bag(tmp_path / 'bags' / 'old', seconds=0.5,
                   omit=('/hand_sim/joint_targets', '/hand_sim/palm_target'))
    out = tmp_path / 'o'
    assert main(['export', str(bag), '--format', 'lerobot', '--out', str(out)]) == 2
    text = capsys.readouterr().out
    assert '/hand_sim/joint_targets' in text and 'commanded' in text
    assert not list(out.iterdir()) if out.exists() else True


def test_lerobot_doctor_finds_no_fail(tmp_path):
    """``lerobot-doctor check`` (an independent validator, pyarrow only): no FAIL."""
    from pathlib import Path
    import shutil
    import subprocess
    import sys

    doctor = shutil.which('lerobot-doctor', path=str(Path(sys.executable).parent))
    assert doctor, 'lerobot-doctor is a test requirement (requirements/test.txt)'
    bags = tmp_path / 'bags'
    demo_bag(bags / 'demo_01', seconds=3.0)
    demo_bag(bags / 'demo_02', seconds=2.5, squeeze=2.0)
    out = tmp_path / 'lerobot'
    assert main(['export', str(bags), '--format', 'lerobot', '--out', str(out)]) == 0
    run = subprocess.run([doctor, 'check', str(out), '--json'], capture_output=True,
                         text=True, timeout=300, check=False)
    report = json.loads(run.stdout)
    print(json.dumps(report, indent=1)[:4000])
    fails = [c for c in report['checks'] if c['severity'] == 'FAIL']
    assert not fails, fails

"""Demonstrations are checked before they are learned (issue 16)."""

from pathlib import Path
import random
import shutil

import pytest
from rosbags.highlevel import AnyReader

from graspil_ros.bags.typestore import typestore
from graspil_ros.bags.writer import bag_role, BagWriter, REPRODUCTION
from graspil_ros.demos.learn import learn, LearnError, Settings
from graspil_ros.demos.loading import DemonstrationError, load_demonstration, load_demonstrations

ROOT = Path(__file__).resolve().parents[1]
SHIPPED = ROOT / 'bags' / 'paper'


def damage(src, dst, seed, n=64):
    """Copy bag ``src`` to ``dst`` and write ``n`` random bytes into the middle of its file."""
    shutil.copytree(src, dst)
    mcap = next(Path(dst).glob('*.mcap'))
    size = mcap.stat().st_size
    rng = random.Random(seed)
    with open(mcap, 'r+b') as f:
        f.seek(size // 2 + rng.randint(-50000, 50000))
        f.write(bytes(rng.getrandbits(8) for _ in range(n)))
    return Path(dst)


def copy_with_hole(src, dst, topic, a, b, role=None):
    """Rewrite bag ``src`` as ``dst`` without ``topic``'s messages from a to b s in."""
    meta = {'operator': 'test'}
    if role:
        meta['role'] = role
    w = BagWriter(dst, metadata=meta).open()
    with AnyReader([Path(src)], default_typestore=typestore()) as r:
        start = r.start_time
        for c in r.connections:
            w.add_topic(c.topic, c.msgtype)
        for c, t, raw in r.messages():
            if c.topic == topic and a <= (t - start) / 1e9 <= b:
                continue
            w.write(c.topic, t, bytes(raw))
    w.close()
    return Path(dst)


@pytest.mark.parametrize('seed', [1])
def test_random_bytes_in_a_shipped_bag_are_refused_naming_the_bag(tmp_path, seed):
    bag = damage(SHIPPED / 'demo_01', tmp_path / 'hit', seed)
    with pytest.raises(DemonstrationError) as info:
        load_demonstration(bag, 'tension')
    text = str(info.value)
    assert str(bag) in text and 'damaged' in text, text
    assert 'allow_pickle' not in text


def test_a_hole_in_the_joint_states_is_refused_with_its_span_unless_allowed(tmp_path):
    bag = copy_with_hole(SHIPPED / 'demo_01', tmp_path / 'holed', '/hand_sim/palm_pose',
                         3.0, 3.67)
    with pytest.raises(DemonstrationError, match=r'holed: damaged demonstration: '
                       r'/hand_sim/palm_pose has a 0\.\d+ s gap from \d\.\d+ s to'):
        load_demonstration(bag, 'tension')
    demo = load_demonstration(bag, 'tension', allow_gaps=True)
    assert [f.kind for f in demo.bridged] == ['gap']
    assert 0.3 < demo.bridged[0].end - demo.bridged[0].start < 0.75


def test_learn_refuses_damage_and_reproductions_and_lists_what_it_bridged(tmp_path):
    demos = tmp_path / 'demos'
    for k in (1, 2, 3):
        shutil.copytree(SHIPPED / f'demo_0{k}', demos / f'demo_0{k}')
    copy_with_hole(SHIPPED / 'demo_04', demos / 'demo_04', '/hand_sim/palm_pose', 3.0, 3.67)
    settings = Settings(model_directory=str(tmp_path / 'models'), alignment='time_scale',
                        max_iterations=5)
    with pytest.raises(LearnError, match='demo_04: damaged demonstration'):
        learn([demos], 'tension', 3, settings=settings)
    done = learn([demos], 'tension', 3, settings=settings, allow_gaps=True)
    assert len(done.bridged) == 1 and 'demo_04' in done.bridged[0] and 'gap' in done.bridged[0]
    assert done.path.is_absolute()

    reproductions = tmp_path / 'reproductions'
    for k in (1, 2):
        copy_with_hole(SHIPPED / f'demo_0{k}', reproductions / f'r{k}', '/none', 0, 0,
                       role=REPRODUCTION)
    assert bag_role(reproductions / 'r1') == REPRODUCTION
    with pytest.raises(LearnError, match='2 of the 2 bags are records of reproductions.*'
                       'allow_reproductions'):
        learn([reproductions], 'tension', 3, settings=settings)
    assert len(load_demonstrations([reproductions], 'tension', allow_reproductions=True)) == 2


def test_model_path_is_absolute_and_a_pickle_gets_no_unsafe_hint(tmp_path, monkeypatch):
    import numpy as np

    from graspil_ros.learning.model import ModelFormatError, SkillModel
    monkeypatch.chdir(tmp_path)
    settings = Settings(model_directory='models', alignment='time_scale', max_iterations=3)
    done = learn([SHIPPED], 'kinematic', 2, settings=settings)
    assert done.path.is_absolute() and done.path == tmp_path / 'models' / done.path.name
    evil = tmp_path / 'evil.npz'
    np.savez(evil, header=np.array([object()], dtype=object))
    with pytest.raises(ModelFormatError) as info:
        SkillModel.load(evil)
    assert 'allow_pickle' not in str(info.value) and 'never loads' in str(info.value)
    assert str(evil) in str(info.value)

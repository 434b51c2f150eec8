"""Human-to-robot mapping: calibration file and procedure, hand map, palm transforms."""

import numpy as np
import pytest
import yaml

from graspil_ros.hand.layout import ACTUATORS, JOINTS
from graspil_ros.mapping.calibration import Calibration, CalibrationProcedure
from graspil_ros.mapping.glove import SENSORS_22
from graspil_ros.mapping.hand import ActuatorMap, coupled_targets, DEFAULT_MAPPING, HandMapping
from graspil_ros.mapping.palm import (
    fob_angles_from_quaternion,
    palm_pose,
    quaternion_from_fob_angles,
    Transform,
    WorkspaceMap,
)


def test_default_calibration_loads_and_round_trips(tmp_path):
    cal = Calibration.load()
    assert cal.sensors == SENSORS_22
    assert set(cal.poses) == {'flat_hand', 'fist', 'thumb'}
    x = np.linspace(0.1, 0.9, 22)
    assert cal.invert(cal.apply(x)) == pytest.approx(x)
    path = cal.save(tmp_path / 'sub' / 'me.yaml')
    again = Calibration.load(path)
    assert again.gain == pytest.approx(cal.gain) and again.poses == cal.poses


def test_bad_calibration_files_say_what_to_fix(tmp_path):
    bad = tmp_path / 'bad.yaml'
    bad.write_text(yaml.safe_dump({'sensors': {'thumb_mcp': {'gain': 'x', 'offset': 0}}}))
    with pytest.raises(ValueError, match='thumb_mcp.*numeric gain'):
        Calibration.load(bad)
    bad.write_text('sensors: [1, 2]')
    with pytest.raises(ValueError, match='sensors'):
        Calibration.load(bad)
    bad.write_text(yaml.safe_dump({'sensors': {'a': {'gain': 1, 'offset': 0}},
                                   'poses': {'fist': {'b': 1.0}}}))
    with pytest.raises(ValueError, match='unknown sensors'):
        Calibration.load(bad)


def test_calibration_procedure_recovers_a_users_gain_and_offset():
    nominal = Calibration.load()
    rng = np.random.default_rng(1)
    true = Calibration(nominal.sensors, nominal.gain * rng.uniform(0.7, 1.3, 22),
                       nominal.offset + rng.uniform(-0.1, 0.1, 22), nominal.poses)
    proc = CalibrationProcedure(nominal)
    for pose, angles in nominal.poses.items():
        q = np.array([angles.get(s, 0.0) for s in nominal.sensors])
        readings = true.invert(q) + rng.normal(0, 1e-4, (50, 22))
        proc.record(pose, readings)
    assert proc.missing() == []
    fitted, report = proc.fit()
    two_pose = [i for i, s in enumerate(nominal.sensors) if report[s] == 'gain+offset']
    assert nominal.sensors.index('index_mcp') in two_pose
    assert fitted.gain[two_pose] == pytest.approx(true.gain[two_pose], rel=0.02)
    assert fitted.offset[two_pose] == pytest.approx(true.offset[two_pose], abs=0.01)
    one_pose = [i for i, s in enumerate(nominal.sensors) if report[s] == 'offset']
    assert nominal.sensors.index('palm_arch') in one_pose
    # a one-pose sensor keeps the nominal gain and is exact at its reference pose
    i = nominal.sensors.index('palm_arch')
    flat = proc.samples['flat_hand'][i]
    assert fitted.gain[i] == nominal.gain[i]
    assert fitted.gain[i] * flat + fitted.offset[i] == pytest.approx(0.0, abs=1e-3)
    with pytest.raises(ValueError, match='unknown calibration pose'):
        proc.record('peace_sign', readings)
    with pytest.raises(ValueError, match='shape'):
        proc.record('fist', np.zeros((3, 5)))


def test_hand_mapping_weights_limits_and_names():
    m = HandMapping(SENSORS_22)
    q = np.zeros(22)
    q[SENSORS_22.index('thumb_mcp')] = 0.4
    q[SENSORS_22.index('thumb_ip')] = 0.8
    q[SENSORS_22.index('index_mcp')] = 5.0          # beyond the limit
    q[SENSORS_22.index('thumb_rotation')] = -1.0    # below the limit
    t = dict(zip(ACTUATORS, m.targets(q)))
    assert t['thumb_flexion'] == pytest.approx(0.6)
    assert t['index_mcp'] == DEFAULT_MAPPING['index_mcp'].high
    assert t['thumb_rotation'] == 0.0
    # by name, in another order, with an 18-sensor glove (no DIPs) and a NaN
    names = [s for s in SENSORS_22 if not s.endswith('_dip')][::-1]
    values = [0.3 if n == 'index_pip' else (np.nan if n == 'middle_pip' else 0.0)
              for n in names]
    t = dict(zip(ACTUATORS, m.targets(values, names)))
    assert t['index_pip'] == pytest.approx(0.3) and t['middle_pip'] == 0.0
    with pytest.raises(ValueError, match='lack'):
        m.targets([0.1], ['index_pip'])
    with pytest.raises(ValueError, match='unknown glove sensor'):
        HandMapping(SENSORS_22, dict(DEFAULT_MAPPING, index_mcp=ActuatorMap(('knee',), (1,))))
    full = coupled_targets(m.targets(np.full(22, 0.5)))
    assert len(full) == len(JOINTS)
    assert full[JOINTS.index('index_dip')] == pytest.approx(0.67 * 0.5)


def test_fob_angles_and_transforms():
    q = quaternion_from_fob_angles(0.3, -0.2, 0.1)
    assert fob_angles_from_quaternion(q) == pytest.approx([0.3, -0.2, 0.1])
    # azimuth alone turns x towards y (about z)
    qa = quaternion_from_fob_angles(np.pi / 2, 0, 0)
    assert Transform((0, 0, 0), qa).R.apply([1, 0, 0]) == pytest.approx([0, 1, 0], abs=1e-9)
    tf = Transform((0.1, 0.2, 0.3), quaternion_from_fob_angles(0.5, 0.1, -0.4))
    ident = tf.compose(tf.inverse())
    assert ident.translation == pytest.approx([0, 0, 0], abs=1e-12)
    # the default tracker frame is z down: a receiver 0.3 m "below" is 0.3 m up in the world
    pos, quat = palm_pose([0.1, 0.2, -0.3], [0, 0, 0, 1])
    assert pos == pytest.approx([0.1, -0.2, 0.3])
    pos, _ = palm_pose([0, 0, 0], [0, 0, 0, 1], Transform(), Transform((0.0, 0.0, 0.05)))
    assert pos == pytest.approx([0, 0, 0.05])
    with pytest.raises(ValueError):
        Transform((0, 0, 0), (0, 0, 0, 0))


def test_workspace_map():
    ws = WorkspaceMap(scale=2.0, centre=(1.0, 0.0, 0.0), offset=(0.0, 0.0, 0.1))
    p, q = ws.map([2.0, 1.0, 0.0], [0, 0, 0, 1])
    assert p == pytest.approx([3.0, 2.0, 0.1]) and q == pytest.approx([0, 0, 0, 1])
    with pytest.raises(ValueError):
        WorkspaceMap(scale=0.0)


def test_an_18_sensor_glove_calibrates_on_its_own_sensors():
    from graspil_ros.mapping.glove import SENSORS_18
    cal = Calibration.load().subset(SENSORS_18)
    assert cal.sensors == SENSORS_18
    assert all('index_dip' not in angles for angles in cal.poses.values())
    proc = CalibrationProcedure(cal)
    for pose, angles in cal.poses.items():
        q = np.array([angles.get(s, 0.0) for s in cal.sensors])
        proc.record(pose, [cal.invert(q)])
    fitted, report = proc.fit()
    assert fitted.sensors == SENSORS_18 and report['index_mcp'] == 'gain+offset'
    assert fitted.gain == pytest.approx(cal.gain)

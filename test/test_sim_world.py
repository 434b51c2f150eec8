"""The PyBullet world: hand model, coupling, Jacobians, objects, bad input, blow-ups."""

import xml.etree.ElementTree as ET

import numpy as np
import pybullet as pb
import pytest

from graspil_ros.hand import kinematics
from graspil_ros.hand.layout import ACTUATORS, JOINTS, MASTER_JOINT
from graspil_ros.hand.urdf import urdf
from graspil_ros.sim import ObjectParams, SimulationDivergedError, World, WorldParams


@pytest.fixture(scope='module')
def kin():
    return kinematics.load()


@pytest.fixture
def world():
    w = World(ObjectParams(radius=0.04, mass=0.40, friction=1.0))
    yield w
    w.close()


def test_urdf_has_20_revolute_joints_and_matches_numpy_kinematics(kin, tmp_path):
    text = urdf(kin)
    root = ET.fromstring(text)
    revolute = [j.get('name') for j in root.iter('joint') if j.get('type') == 'revolute']
    assert revolute == list(JOINTS)
    path = tmp_path / 'hand.urdf'
    path.write_text(text)
    c = pb.connect(pb.DIRECT)
    try:
        h = pb.loadURDF(str(path), useFixedBase=True, physicsClientId=c)
        names = [pb.getJointInfo(h, i, physicsClientId=c)[1].decode()
                 for i in range(pb.getNumJoints(h, physicsClientId=c))]
        q = np.random.default_rng(3).uniform(-0.3, 1.2, len(JOINTS))
        for n, v in zip(JOINTS, q):
            pb.resetJointState(h, names.index(n), v, physicsClientId=c)
        tips = [names.index(f'{f}_tip_joint') for f in ('thumb', 'index', 'middle', 'ring',
                                                        'little')]
        got = np.array([s[0] for s in pb.getLinkStates(h, tips, computeForwardKinematics=1,
                                                       physicsClientId=c)])
    finally:
        pb.disconnect(c)
    np.testing.assert_allclose(got, kin.fingertips(q), atol=1e-9)


def test_coupling_matrix_has_9_masters_and_11_coupled_joints(kin):
    C = kin.coupling
    assert C.shape == (20, 9)
    for a, act in enumerate(ACTUATORS):
        assert C[JOINTS.index(MASTER_JOINT[act]), a] == 1.0
    assert np.count_nonzero((C != 0).sum(axis=1) == 1) + np.count_nonzero(
        (C != 0).sum(axis=1) == 0) == 20
    assert sum(1 for j in kin.joints if j.master != j.name) == 11


def test_bad_kinematics_is_refused_with_the_reason(kin):
    import yaml
    data = yaml.safe_load(kinematics.config_path().read_text())
    del data['coupling']['index_dip']
    with pytest.raises(ValueError, match='index_dip'):
        kinematics.from_dict(data)


def test_coupled_joints_follow_their_masters_under_load(world):
    rng = np.random.default_rng(1)
    tau = rng.uniform(-0.05, 0.05, 9)
    for _ in range(300):
        world.step(tau)
    q = world.joint_positions()
    np.testing.assert_allclose(q, world.kin.coupling @ world.actuator_positions(), atol=2e-3)


def test_jacobians_match_finite_differences_of_the_kinematics(world):
    q_act = np.array([0.3, 0.5, 0.8, 0.4, 0.5, 0.2, 0.3, 0.4, 0.5])
    world.reset(q_act=q_act)
    pos, orn = world.palm_pose()
    R = np.array(pb.getMatrixFromQuaternion(orn.tolist())).reshape(3, 3)
    kin = world.kin
    tips = kin.fingertips(kin.coupled(q_act), pos, R)
    np.testing.assert_allclose(world.fingertip_positions(), tips, atol=1e-6)
    for f, finger in enumerate(('thumb', 'index')):
        J = world.jacobian(finger)
        num = np.zeros((3, 9))
        for k in range(9):
            d = np.zeros(9)
            d[k] = 1e-6
            num[:, k] = (kin.fingertips(kin.coupled(q_act + d), pos, R)[f]
                         - kin.fingertips(kin.coupled(q_act - d), pos, R)[f]) / 2e-6
        np.testing.assert_allclose(J, num, atol=1e-5)
        force = np.array([0.3, -1.0, 2.0])
        np.testing.assert_allclose(world.jacobian_transpose(finger, force), J.T @ force,
                                   atol=1e-12)
        assert world.jacobian(finger, actuated=False).shape == (3, 20)


def test_sphere_rests_on_the_ground_spring(world):
    world.reset(palm_position=(-0.3, 0.0, 0.3))
    for _ in range(500):
        world.step()
    pos, _ = world.object_pose()
    assert pos[2] == pytest.approx(0.04 - 0.40 * 9.81 / world.obj.stiffness, abs=1e-4)
    assert world.ground_force[2] == pytest.approx(0.40 * 9.81, rel=1e-3)
    assert abs(pos[0]) < 1e-6 and abs(pos[1]) < 1e-6


def test_dropped_sphere_lands_without_passing_through(world):
    world.reset(palm_position=(-0.3, 0.0, 0.3))
    world.set_object_state(position=(0, 0, 0.2))
    low = 1.0
    for _ in range(1500):
        world.step()
        low = min(low, world.object_pose()[0][2])
    assert low > 0.02                      # never more than half the radius deep
    assert world.object_pose()[0][2] == pytest.approx(0.0398, abs=1e-3)


def test_torque_commands_are_checked_and_saturated(world):
    with pytest.raises(ValueError, match='9 torques'):
        world.step([0.0] * 8)
    with pytest.raises(ValueError, match='finite'):
        world.step([0.0] * 8 + [float('nan')])
    with pytest.raises(ValueError, match='finite'):
        world.step([float('inf')] + [0.0] * 8)
    assert world.steps == 0
    world.step([100.0] * 9)
    assert world.saturated == 1
    assert world.torques == pytest.approx(world.kin.max_torque.tolist())


def test_objects_with_bad_parameters_are_refused(world):
    for bad, word in ((ObjectParams(radius=0.0), 'radius'), (ObjectParams(mass=-1), 'mass'),
                      (ObjectParams(radius=float('nan')), 'radius')):
        with pytest.raises(ValueError, match=word):
            world.set_object(bad)
    with pytest.raises(ValueError, match='radius'):
        World(ObjectParams(radius=-0.01))
    world.set_object(ObjectParams(radius=0.06, mass=0.56, friction=0.5))
    assert world.obj.radius == 0.06
    assert world.object_pose()[0][2] == pytest.approx(0.06, abs=1e-3)


def test_deep_penetration_is_detected_as_a_blow_up(world):
    plan_tip = world.fingertip_positions()[1]
    # put the sphere so that the index fingertip is 3 cm inside its surface
    centre = plan_tip + np.array([0.0, 0.0, -(0.04 + 0.009 - 0.03)])
    world.set_object_state(position=centre)
    with pytest.raises(SimulationDivergedError, match='deep'):
        world.step()


def test_runaway_speed_is_detected_as_a_blow_up(world):
    world.set_object_state(velocity=(50.0, 0, 0))
    with pytest.raises(SimulationDivergedError, match='speed'):
        world.step()
    world.reset()
    world.step()      # usable again after a reset


def _hold_open(world, steps, q_d, extra=None):
    """PD-hold the hand at ``q_d`` for ``steps`` steps (``extra`` torques added)."""
    kp, kd = 1.5, 0.02
    for _ in range(steps):
        q, qd = world.actuator_state_lists()
        tau = [kp * (a - b) - kd * v for a, b, v in zip(q_d, q, qd)]
        if extra is not None:
            tau = [t + e for t, e in zip(tau, extra)]
        world.step(tau)


def test_still_fingers_outside_the_grasp_sleep_and_report_bullets_state(world):
    q_d = [0.2] * 9
    world.reset(palm_position=(-0.3, 0.0, 0.3), q_act=q_d)
    _hold_open(world, 1500, q_d)
    assert world.sleeping == ['middle', 'ring', 'little']     # thumb and index never sleep
    q = world.joint_positions()
    c = world.client
    for body, links, rows in zip(world.body_ids, world._body_links, world._body_rows):
        states = pb.getJointStates(body, links, physicsClientId=c)
        assert [s[0] for s in states] == pytest.approx(q[rows].tolist(), abs=0.0)
    asleep_q = q.copy()
    _hold_open(world, 300, q_d)
    assert world.joint_positions()[8:] == pytest.approx(asleep_q[8:], abs=0.0)
    assert world.joint_velocities()[8:].tolist() == [0.0] * 12


def test_a_changed_command_wakes_a_sleeping_finger_and_it_moves(world):
    q_d = [0.2] * 9
    world.reset(palm_position=(-0.3, 0.0, 0.3), q_act=q_d)
    _hold_open(world, 1500, q_d)
    assert 'ring' in world.sleeping
    before = world.actuator_positions()[ACTUATORS.index('ring_flexion')]
    q_d[ACTUATORS.index('ring_flexion')] = 0.6
    _hold_open(world, 400, q_d)
    after = world.actuator_positions()[ACTUATORS.index('ring_flexion')]
    assert after - before == pytest.approx(0.4, abs=0.05)
    assert any(not asleep for _, _, asleep in world.sleep_events)


def test_turning_the_palm_wakes_the_sleeping_fingers(world):
    q_d = [0.2] * 9
    world.reset(palm_position=(-0.3, 0.0, 0.3), q_act=q_d)
    _hold_open(world, 1500, q_d)
    assert world.sleeping
    world.set_palm_target((-0.3, 0.0, 0.3), (0.9238795, 0.0, 0.0, 0.3826834))  # 45 deg turn
    _hold_open(world, 20, q_d)
    assert world.sleeping == []


def test_no_sleeping_fingers_when_switched_off():
    w = World(ObjectParams(), WorldParams(sleep_fingers=()))
    try:
        q_d = [0.2] * 9
        w.reset(palm_position=(-0.3, 0.0, 0.3), q_act=q_d)
        _hold_open(w, 1500, q_d)
        assert w.sleeping == [] and not w.sleep_events
        with pytest.raises(ValueError, match='unknown fingers'):
            World(ObjectParams(), WorldParams(sleep_fingers=('pinky',)))
    finally:
        w.close()

"""Reproduction core: fingertip Jacobians, the controller law, metrics, in-process runs."""

import math
from types import SimpleNamespace

import numpy as np
import pytest

from graspil_ros.demos.vector import dimensions
from graspil_ros.hand import kinematics
from graspil_ros.hand.layout import ACTUATORS, GRASP_ACTUATORS
from graspil_ros.reproduction import demonstrate, pipeline
from graspil_ros.reproduction.controller import ControllerParams, GraspController, HandState
from graspil_ros.reproduction.fingers import FingerKinematics
from graspil_ros.reproduction.metrics import between, evaluate, MetricParams
from graspil_ros.reproduction.runner import reproduce, RunLog
from graspil_ros.reproduction.session import resolve_model
from graspil_ros.reproduction.skill import mode_of, SkillTrajectory
from graspil_ros.sim.world import ObjectParams, PALM_DOWN, World

KIN = kinematics.load()


def _flat_trajectory(mode='tension', angles=None, sigma=3.0, duration=1.0):
    names, _ = dimensions(mode)
    row = np.zeros(len(names))
    row[:5] = angles if angles is not None else [0.3, 0.0, 0.5, 0.4, 0.4]
    if mode == 'tension':
        row[names.index('sigma')] = sigma
    if mode == 'fingertip_forces':
        row[names.index('force_thumb')] = sigma
        row[names.index('force_index')] = sigma + 0.5
    row[names.index('palm_x'):names.index('palm_z') + 1] = [-0.14, 0.06, 0.09]
    row[names.index('palm_qx')] = 1.0
    return SkillTrajectory([0.0, duration], [row, row], names)


def test_fingertip_jacobian_matches_finite_differences_and_the_simulator():
    fk = FingerKinematics(KIN)
    rng = np.random.default_rng(1)
    with World(ObjectParams()) as world:
        world.reset(palm_position=(-0.1, 0.05, 0.2), palm_orientation=PALM_DOWN,
                    q_act=rng.uniform(0.0, 0.8, len(ACTUATORS)))
        pos, orn = world.palm_pose()
        q = world.joint_positions()
        for k, finger in enumerate(('thumb', 'index', 'middle')):
            tip, J = fk.tip_and_jacobian(finger, q, pos, orn)
            assert tip == pytest.approx(world.fingertip_positions()[k], abs=1e-5)
            assert J == pytest.approx(world.jacobian(finger, actuated=False), abs=1e-6)
            numeric = np.zeros_like(J)
            for i in range(len(q)):
                dq = q.copy()
                dq[i] += 1e-7
                numeric[:, i] = (fk.tip_and_jacobian(finger, dq, pos, orn)[0] - tip) / 1e-7
            assert J == pytest.approx(numeric, abs=1e-5)


def test_skill_trajectory_knows_its_mode_and_columns():
    for mode in ('kinematic', 'tension', 'fingertip_forces'):
        assert mode_of(dimensions(mode)[0]) == mode
    traj = _flat_trajectory('tension', sigma=3.2)
    a5, pos, quat = traj.start()
    assert a5 == pytest.approx([0.3, 0.0, 0.5, 0.4, 0.4])
    assert quat == pytest.approx([1.0, 0.0, 0.0, 0.0]) and traj.final_sigma() == 3.2
    with pytest.raises(ValueError, match='match no learning mode'):
        mode_of(['a', 'b'])


def _state(touching=(True, True), f_int=None, e12=(0.0, 1.0, 0.0)):
    q = KIN.coupled(np.array([0.3, 0.0, 0.5, 0.4, 0.4, 0.1, 0.1, 0.1, 0.1]))
    return HandState(q=q, qd=np.zeros(20), palm_position=np.array([-0.14, 0.06, 0.09]),
                     palm_orientation=np.array(PALM_DOWN), touching=touching,
                     contact_forces=np.zeros((2, 3)), internal_forces=f_int,
                     sigma=0.0, e12=None if e12 is None else np.array(e12))


def test_position_mode_is_pure_pd_and_tension_mode_adds_jacobian_transpose_force():
    traj = _flat_trajectory('tension', sigma=3.0)
    state = _state(f_int=np.zeros((2, 3)))
    pos = GraspController(traj, KIN, 'position').step(0.5, 0.001, state)
    assert np.all(pos.tau_f == 0) and pos.u == pytest.approx(np.clip(pos.tau_p, -1, 1))
    ctl = GraspController(traj, KIN, 'tension', ControllerParams(ki=0.0, force_gain=1.0))
    cmd = ctl.step(0.5, 0.001, state)
    # tau_f = C^T (J_thumb^T sigma e12 + J_index^T (-sigma e12))
    _, jac = ctl.tips_and_jacobians(state)
    e = np.array([0.0, 1.0, 0.0])
    expected = KIN.coupling.T @ (jac[0].T @ (3.0 * e) + jac[1].T @ (-3.0 * e))
    assert cmd.tau_f == pytest.approx(expected)
    assert cmd.tau_p == pytest.approx(pos.tau_p)
    assert cmd.force_desired == pytest.approx([3.0, 3.0])
    # the integral is off before the first contact and on after it
    ctl2 = GraspController(traj, KIN, 'tension', ControllerParams(ki=10.0))
    ctl2.step(0.5, 0.01, _state(touching=(False, False)))
    assert not ctl2.pi.active and np.all(ctl2.pi.integral == 0)
    ctl2.step(0.5, 0.01, _state(touching=(True, False)))
    assert ctl2.pi.active and np.any(ctl2.pi.integral != 0)


def test_fingertip_force_mode_compares_each_desired_force_with_the_virtual_linkage():
    """Equation (5) as written: f_int,a is the virtual linkage's +-sigma e12 for both
    fingers, whatever each finger's own contact force is; ``f_int='per-finger'`` (the
    departure) compares each finger with its own force along e12."""
    traj = _flat_trajectory('fingertip_forces', sigma=3.0)
    e = np.array([0.0, 1.0, 0.0])
    # the virtual linkage holds 2.8 N (the thumb's and the index's own forces 3.0 / 2.8 N)
    state = _state(f_int=np.array([2.8 * e, -2.8 * e]))
    state.contact_forces = np.array([3.0 * e, -2.8 * e])
    ctl = GraspController(traj, KIN, 'fingertip_forces', ControllerParams(ki=0.0))
    cmd = ctl.step(0.5, 0.001, state)
    assert cmd.force_desired == pytest.approx([3.0, 3.5])
    assert cmd.force_actual == pytest.approx([2.8, 2.8])
    _, jac = ctl.tips_and_jacobians(state)
    p = ctl.params.force_gain
    # thumb: (3.0 - 2.8) e, index: -(3.5 - 2.8) e
    expected = KIN.coupling.T @ (jac[0].T @ (p * 0.2 * e) + jac[1].T @ (p * -0.7 * e))
    assert cmd.tau_f == pytest.approx(expected)

    per = GraspController(traj, KIN, 'fingertip_forces',
                          ControllerParams(ki=0.0, f_int='per-finger'))
    both = _state(f_int=np.array([3.0 * e, -3.0 * e]))
    # both fingers already press with 3 N along e12: the thumb is satisfied, the index
    # (learned 3.5 N) still pushes
    both.contact_forces = np.array([3.0 * e, -3.0 * e])
    cmd = per.step(0.5, 0.001, both)
    assert cmd.force_actual == pytest.approx([3.0, 3.0])
    expected = KIN.coupling.T @ (jac[1].T @ (p * -0.5 * e))
    assert cmd.tau_f == pytest.approx(expected)
    with pytest.raises(ValueError, match='f_int'):
        GraspController(traj, KIN, 'fingertip_forces', ControllerParams(f_int='mean'))
    with pytest.raises(ValueError, match='force_thumb'):
        GraspController(_flat_trajectory('tension'), KIN, 'fingertip_forces')
    with pytest.raises(ValueError, match='unknown control mode'):
        GraspController(traj, KIN, 'impedance')


def test_commands_beyond_the_torque_limits_are_saturated_and_counted():
    traj = _flat_trajectory('kinematic', angles=[1.8, 1.7, 1.5, 1.5, 1.7])
    ctl = GraspController(traj, KIN, 'position', ControllerParams(kp=50.0))
    cmd = ctl.step(0.5, 0.001, _state())
    limits = np.asarray(KIN.max_torque)
    assert np.all(np.abs(cmd.u) <= limits + 1e-12)
    assert cmd.saturated > 0 and np.any(np.abs(cmd.u_raw) > limits)
    assert ctl.saturated_steps == 1 and ctl.saturated_counts.sum() == cmd.saturated


def _log(n=3000, dt=0.001, lifted=0.05, touch_at=(0.5, 0.52), sigma=3.2, drop_at=None):
    log = RunLog()
    log.object_rest = np.array([0.0, 0.0, 0.04])
    for k in range(n):
        t = k * dt
        touching = (t >= touch_at[0], t >= touch_at[1])
        if drop_at is not None and t >= drop_at:
            touching = (False, False)
        z = 0.04 + (lifted * min(1.0, max(0.0, (t - 1.0))) if drop_at is None else 0.0)
        log.t.append(t)
        log.sigma.append(sigma if all(touching) else 0.0)
        log.object_position.append(np.array([0.0, 0.0, z]))
        log.tips.append(np.array([[-0.05, 0.0, z], [0.05, 0.0, z]]))
        log.touching.append(touching)
        log.saturated.append(0)
    return log


def test_metrics_define_success_sigma_window_and_delta_t():
    m = evaluate(_log(), radius=0.04)
    assert m.success and m.held and m.lifted == pytest.approx(0.05)
    assert m.mean_sigma == pytest.approx(3.2) and m.max_sigma == pytest.approx(3.2)
    assert m.contact_dt == pytest.approx(0.02, abs=1e-9)
    dropped = evaluate(_log(drop_at=1.5), radius=0.04)
    assert not dropped.success and 'not held' in dropped.reason and 'cm above' in dropped.reason
    assert math.isnan(dropped.mean_sigma)
    never = evaluate(_log(touch_at=(0.5, 99.0)), radius=0.04)
    assert not never.success and 'index never touched' in never.reason
    assert math.isnan(never.contact_dt)
    strict = evaluate(_log(lifted=0.01), radius=0.04, params=MetricParams(lift_height=0.02))
    assert not strict.success
    assert between(np.zeros(3), np.array([-1.0, 0, 0]), np.array([1.0, 0, 0]), 0.1)
    assert not between(np.array([2.0, 0, 0]), np.array([-1.0, 0, 0]), np.array([1.0, 0, 0]), 1)


def test_resolve_model_says_what_to_change(tmp_path):
    with pytest.raises(FileNotFoundError, match='unknown model'):
        resolve_model('nope', tmp_path)
    with pytest.raises(ValueError, match='no model given'):
        resolve_model('', tmp_path)
    (tmp_path / 'bad.npz').write_bytes(b'not a model')
    with pytest.raises(ValueError, match='cannot be used'):
        resolve_model('bad', tmp_path)


@pytest.fixture(scope='module')
def quick_skills():
    """Two quick scripted demonstrations in the simulator, learned in two modes."""
    demos = pipeline.demonstration_vectors('simulated', n=2, seed=3, scale=0.8)
    out = {}
    for mode in ('tension', 'kinematic'):
        out[mode] = pipeline.trajectory(pipeline.learn(demos, mode, n_states=4))
    return demos, out


def test_simulated_demonstrations_are_physically_consistent(quick_skills):
    demos, _ = quick_skills
    assert demos.source == 'simulated' and len(demos.records) == 2
    for rec, vec in zip(demos.records, demos.vectors('tension')):
        z = rec['object_position'][:, 2]
        assert z[-1] - z[0] > 0.05                       # the demonstration lifted it
        # and held the grip its operator aimed at: a safety margin above the slip force
        # (the operator that only ever tightened held 1.4-2.0 times its target)
        assert rec['grip_target'] > demonstrate.slip_force() > 0.0
        assert np.mean(rec['sigma'][-10:]) == pytest.approx(rec['grip_target'], rel=0.1)
        assert vec.shape[1] == 1 + len(dimensions('tension')[0])
        # commanded finger angles go beyond the measured ones (into the sphere)
        beyond = rec['commanded'][-10:] - rec['joints'][-10:]
        assert np.mean(np.linalg.norm(beyond, axis=1)) > 0.05


def test_tension_reproduction_lifts_and_holds_at_the_learned_tension(quick_skills):
    _, trajs = quick_skills
    traj = trajs['tension']
    res = reproduce(traj, ObjectParams(radius=0.04, mass=0.40, friction=1.5),
                    mode='tension', hold=1.0)
    m = res.metrics
    assert m.success, m.reason
    assert m.mean_sigma == pytest.approx(traj.final_sigma(), rel=0.1)
    assert m.contact_dt < 0.1 and res.period == pytest.approx(0.001)
    assert res.steps == int(round((traj.duration + 1.0) / 0.001))


def test_position_only_reproduction_squeezes_a_smaller_sphere_less(quick_skills):
    """Position control presses by how far the learned angles go into the sphere.

    The operator model closes by feel beyond the 4.0 cm sphere's surface, far enough to
    reach one 4 mm smaller (as the shipped bags' position-only skill does, README Table
    II, 5 states: paper: not reached); a smaller sphere is squeezed less.
    """
    _, trajs = quick_skills
    sigma = {}
    for radius in (0.036, 0.040):
        res = reproduce(trajs['kinematic'], ObjectParams(radius=radius, mass=0.40,
                                                         friction=1.5),
                        mode='position', hold=0.5)
        assert not res.metrics.diverged
        sigma[radius] = res.metrics.mean_sigma if res.metrics.success else 0.0
    assert sigma[0.040] > 1.0 and sigma[0.036] < sigma[0.040]


def test_reproduce_rejects_impossible_objects(quick_skills):
    _, trajs = quick_skills
    with pytest.raises(ValueError, match='radius .*must lie in'):
        reproduce(trajs['tension'], ObjectParams(radius=-0.01))
    with pytest.raises(ValueError, match='mass .*must lie in'):
        reproduce(trajs['tension'], ObjectParams(mass=0.0))


def _tension_session(quick_skills, tmp_path, world, approach_time):
    """A ReproductionSession of a 4-state tension skill, from the world's reset state."""
    from graspil_ros.reproduction.metrics import MetricParams
    from graspil_ros.reproduction.runner import hand_state
    from graspil_ros.reproduction.session import ReproductionSession

    demos, _ = quick_skills
    model = pipeline.learn(demos, 'tension', n_states=4)
    path = model.save(tmp_path / 'grasp.npz')
    request = SimpleNamespace(object_radius=0.04, object_mass=0.4, smoothing=0.0)
    world.reset()
    return ReproductionSession(model, path, request, 'tension', GraspController, world.kin,
                               ControllerParams(), MetricParams(), approach_time=approach_time,
                               hold_time=1.0, start_state=hand_state(world))


def test_session_runs_a_reproduction_tick_by_tick_with_delay(quick_skills, tmp_path):
    """The node's ReproductionSession in-process, states 1 period late as over DDS."""
    from graspil_ros.reproduction.runner import hand_state

    with World(ObjectParams(friction=1.5)) as world:
        session = _tension_session(quick_skills, tmp_path, world, approach_time=0.3)
        session.open_bag(tmp_path / 'bags', '/hand_sim', {})          # raises if it cannot
        previous = None
        while not session.done:
            state = (hand_state(world), world.time, world.object_pose()[0])
            cmd = session.tick(*(previous or state))
            previous = state
            world.set_palm_target(tuple(cmd.palm_position), tuple(cmd.palm_orientation))
            world.step(cmd.u.tolist())
        result = session.close([0.001] * 100)
    assert result['success'], result['message']
    assert 'control rate 1000 Hz' in result['message']
    assert (tmp_path / 'bags').is_dir() and result['bag_path']
    assert result['mean_sigma'] == pytest.approx(session.trajectory.final_sigma(), rel=0.1)


def test_grasp_actuator_columns_are_the_learned_joints():
    traj = _flat_trajectory('tension')
    assert [traj.names[i] for i in traj.joint_columns] == list(GRASP_ACTUATORS)


def test_hand_state_from_the_proxies_equals_the_world_contacts_and_tension(quick_skills):
    """The runner's fast reads give what World.contacts() and World.tension() report."""
    from graspil_ros.grasp import two_contact_tension
    from graspil_ros.reproduction.runner import hand_state
    from graspil_ros.sim.grasp_state import tension_report

    _, trajs = quick_skills
    traj = trajs['tension']
    checked = 0
    with World(ObjectParams(radius=0.04, mass=0.40, friction=1.5)) as world:
        ctl = GraspController(traj, world.kin, 'tension')
        a0, p0, q0 = ctl.start_posture()
        world.reset(palm_position=tuple(p0), palm_orientation=tuple(q0), q_act=a0)
        for k in range(int(traj.duration / world.dt)):
            state = hand_state(world)
            if k % 50 == 0:
                cs = world.contacts()
                assert state.touching == (cs[0].in_contact, cs[1].in_contact)
                assert state.contact_forces == pytest.approx(-np.array([cs[0].force,
                                                                        cs[1].force]))
                if all(state.touching):
                    dec = world.tension()
                    assert state.sigma == pytest.approx(float(dec.sigma[0]), abs=1e-12)
                    assert state.e12 == pytest.approx(dec.e12[0], abs=1e-12)
                    assert state.internal_forces == pytest.approx(dec.internal_forces,
                                                                  abs=1e-12)
                    # hand_sim's GraspTension: the same linkage
                    rep = tension_report(world)
                    assert rep.sigma == pytest.approx([state.sigma], abs=1e-12)
                    assert rep.e12[0] == pytest.approx(dec.e12[0], abs=1e-12)
                    assert rep.internal_forces == pytest.approx(dec.internal_forces,
                                                                abs=1e-12)
                    assert rep.external_force == pytest.approx(dec.external_force,
                                                               abs=1e-12)
                    checked += 1
            cmd = ctl.step(world.time, world.dt, state)
            world.set_palm_target(cmd.palm_position.tolist(), cmd.palm_orientation.tolist())
            world.step(cmd.u.tolist())
    assert checked > 5                  # the grasp closed and was compared while held
    # coincident points are separated along x, as World.tension does
    f_int, sigma, e12 = two_contact_tension((0, 0, 0), (0, 0, 0), (1, 0, 0), (-1, 0, 0))
    assert sigma == pytest.approx(1.0) and e12 == pytest.approx([1, 0, 0])


def test_metrics_on_recorded_rows_match_every_period():
    """Sampling the geometric series every 5th period leaves the metrics unchanged here."""
    full = _log()
    sampled = _log()
    keep = list(range(0, len(full.t), 5)) + [len(full.t) - 1]
    sampled.ts = [full.t[i] for i in keep]
    sampled.object_position = [full.object_position[i] for i in keep]
    sampled.tips = [full.tips[i] for i in keep]
    a, b = evaluate(full, radius=0.04), evaluate(sampled, radius=0.04)
    assert b.success and a.as_dict() == b.as_dict()
    # a contact lost for one period in the hold window is still seen: contacts are per period
    sampled.touching[-3] = (True, False)
    lost = evaluate(sampled, radius=0.04)
    assert not lost.success and 'not held' in lost.reason


def test_session_time_starts_at_its_first_state_not_when_it_was_built(quick_skills, tmp_path):
    """A free-running simulator steps on while the session is built: no approach is skipped."""
    from graspil_ros.reproduction.runner import hand_state

    with World(ObjectParams(friction=1.5)) as world:
        session = _tension_session(quick_skills, tmp_path, world, approach_time=0.5)
        state = hand_state(world)
        cmd = session.tick(state, 11.0)     # the first state it sees: its t = -approach
        assert session.phase == 'approach' and session.t == pytest.approx(-0.5)
        assert not cmd.saturated                  # the approach starts where the hand is
        session.tick(state, 11.3)
        assert session.phase == 'approach' and session.t == pytest.approx(-0.2)
        session.tick(state, 11.6)
        assert session.phase == 'skill' and session.t == pytest.approx(0.1)


def test_a_sessions_commands_do_not_depend_on_where_the_simulators_clock_stood(
        quick_skills, tmp_path):
    """hand_sim's clock runs on across resets: a reproduction that starts at 8.936 s (its
    stamps exact nanoseconds, as messages.stamp_parts makes them) commands exactly what one
    starting at 0 does, period for period. Before Dec 24 its periods were differences of
    float seconds (8.937 - 8.936 = 0.0009999999999994 s) and its commands differed from the
    first period on."""
    from graspil_ros.reproduction.messages import seconds
    from graspil_ros.reproduction.runner import hand_state
    from graspil_ros.ros.messages import stamp_parts

    with World(ObjectParams(friction=1.5)) as world:
        states = []
        for _ in range(40):
            world.step([0.05] * 9)
            states.append(hand_state(world))
        runs = []
        for origin in (0.0, 8.936, 17.872):
            session = _tension_session(quick_skills, tmp_path, world, approach_time=0.01)
            us = []
            for k, state in enumerate(states):    # hand_sim's clock: offset + steps * dt
                us.append(session.tick(state, seconds(stamp_parts(origin + k * 0.001))).u.copy())
            runs.append((np.array(us), session.t))
    for us, t in runs[1:]:
        assert np.array_equal(us, runs[0][0]) and t == runs[0][1]
    assert runs[0][1] == pytest.approx(0.039 - 0.01)


def test_the_runners_compiled_pinch_period_equals_hand_state_and_step(quick_skills):
    """The runner's pinch period (``World.pair_period``: the state read and the period in one
    compiled call) commands exactly what ``hand_state`` + ``GraspController.step`` do: the
    same torques and tensions at every period of a reproduction that grasps, bit for bit."""
    from graspil_ros.reproduction.runner import hand_state
    _, trajs = quick_skills
    traj = trajs['tension']
    obj = ObjectParams(radius=0.04, mass=0.4)
    with World(obj) as world:     # each on a fresh world (a reused one carries its
        res = reproduce(traj, obj, 'tension', world=world, hold=0.2, record_every=1)
        log = res.log.arrays()
    with World(obj) as world:     # engine's state of the last run: docs/control.md)
        world.set_object(obj)
        ctl = GraspController(traj, world.kin, 'tension', ControllerParams())
        a0, palm_p, palm_q = ctl.start_posture()
        world.reset(palm_position=tuple(palm_p), palm_orientation=tuple(palm_q), q_act=a0)
        u, sigma, t_prev = [], [], world.time
        for k in range(res.steps):
            state = hand_state(world)
            t = world.time
            cmd = ctl.step(t, t - t_prev if k else world.dt, state)
            t_prev = t
            u.append(cmd.u.copy())
            sigma.append(state.sigma)
            world.set_palm_target(cmd.palm_position.tolist(), cmd.palm_orientation.tolist())
            world.step(cmd.u.tolist())
    assert res.steps > 1000 and max(sigma) > 0.5     # it touched and squeezed
    assert np.array_equal(log['u'], np.array(u))
    assert np.array_equal(log['sigma'], np.array(sigma))

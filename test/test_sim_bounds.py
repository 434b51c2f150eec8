"""The simulator survives any number: bounded commands, counted divergences (issue 16)."""

import math

from hypothesis import given, HealthCheck, settings
from hypothesis import strategies as st
import numpy as np
import pytest

from graspil_ros.hand.layout import ACTUATORS
from graspil_ros.sim import ObjectParams, World
from graspil_ros.sim.bounds import OBJECT_RANGES, WORKSPACE
from graspil_ros.sim.session import DIVERGENCES, SessionParams, SimSession


@pytest.fixture(scope='module')
def session():
    world = World(ObjectParams())
    yield SimSession(world, SessionParams(realtime=False, command_timeout=1e9))
    world.close()


def _steps_ok(session, n=20):
    """Step n times; every step either advances the world or is a counted divergence."""
    for _ in range(n):
        before, blowups = session.world.steps, session.blowups
        reason = session.step(0.0)
        if reason is None:
            assert session.world.steps == before + 1
        else:
            assert session.blowups == blowups + 1 and session.world.steps == 0
    try:        # a state read may find the divergence too: the node handles it the same way
        q = session.world.joint_positions()
    except DIVERGENCES as error:
        session.recover(error)
        q = session.world.joint_positions()
    assert np.all(np.isfinite(q))


def test_a_huge_finite_effort_is_a_full_torque_command(session):
    session.reset()
    ok, reason = session.command_efforts([1.7e308, 1.7e308] + [0.0] * 7, 0.0)
    assert ok, reason
    limits = session.bounds.max_torque
    assert session.efforts[:2] == [limits[0], limits[1]] and session.clamped >= 2
    _steps_ok(session, 50)


def test_joint_targets_are_clamped_at_the_joint_limits(session):
    session.reset()
    i = ACTUATORS.index('index_mcp')
    assert session.command_targets(['index_mcp'], [1e308], [-1e308])[0]
    assert session.targets[i] == session.bounds.upper[i]
    assert session.target_velocities[i] == -session.bounds.max_speed
    _steps_ok(session, 50)


def test_palm_targets_are_clamped_into_the_workspace(session):
    session.reset()
    assert session.command_palm((1e300, -1e300, 1e300), (1e308, 1e308, 0.0, 0.0))[0]
    pos, orn = session.world.palm_target
    assert pos == tuple(hi if k != 1 else lo for k, (lo, hi) in enumerate(WORKSPACE))
    assert math.isclose(sum(v * v for v in orn), 1.0)
    _steps_ok(session, 20)
    assert not session.command_palm((0, 0, 0.2), (0.0, 0.0, 0.0, 0.0))[0]
    assert not session.command_palm((math.nan, 0, 0.2), (0, 0, 0, 1))[0]


def test_an_arithmetic_error_in_a_step_is_a_counted_divergence(session, monkeypatch):
    session.reset()
    for _ in range(5):
        assert session.step(0.0) is None
    count = session.blowups

    def overflow(torques):
        raise OverflowError('math range error')

    monkeypatch.setattr(session.world, 'step', overflow)
    reason = session.step(0.0)
    assert reason and 'OverflowError' in reason and 'diverged' in reason
    assert session.blowups == count + 1 and f'divergence {count + 1}' in reason
    monkeypatch.undo()
    assert session.step(0.0) is None


NUMBERS = st.floats(allow_nan=True, allow_infinity=True, width=64)


@settings(max_examples=60, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(values=st.lists(NUMBERS, min_size=0, max_size=12),
       which=st.sampled_from(['efforts', 'targets', 'palm']))
def test_any_array_on_the_command_path_keeps_the_simulator_stepping(session, values, which):
    if which == 'efforts':
        session.command_efforts(values, 0.0)
    elif which == 'targets':
        names = list(ACTUATORS)[:len(values)]
        session.command_targets(names, values[:len(names)])
    else:
        session.command_palm(values[:3], values[3:7])
    _steps_ok(session, 3)


@pytest.mark.parametrize('field,value', [('radius', 1e6), ('radius', 1e300),
                                         ('mass', 1e9), ('stiffness', 1e300),
                                         ('radius', math.inf), ('mass', -math.inf),
                                         ('friction', -0.1), ('damping', 1e300)])
def test_set_object_refuses_values_outside_the_physical_range(session, field, value):
    session.reset()
    before = session.world.obj
    ok, message = session.update_object(**{field: value})
    assert not ok and field in message, message
    if not math.isnan(value):
        low, high, _, _ = OBJECT_RANGES[field]
        assert f'{low:g}' in message and f'{high:g}' in message
    assert session.world.obj == before


def test_set_object_nan_keeps_and_zero_means_zero(session):
    assert session.update_object(radius=0.05, mass=0.3, stiffness=10000.0, damping=30.0,
                                 friction=1.2)[0]
    ok, message = session.update_object(radius=0.045, mass=math.nan, stiffness=math.nan,
                                        damping=math.nan, friction=math.nan)
    assert ok, message
    obj = session.world.obj
    assert (obj.radius, obj.mass, obj.stiffness, obj.damping, obj.friction) == \
        (0.045, 0.3, 10000.0, 30.0, 1.2)
    ok, message = session.update_object(friction=0.0)
    assert ok and session.world.obj.friction == 0.0 and 'friction 0' in message
    ok, message = session.update_object(stiffness=0.0)
    assert not ok and 'stiffness' in message
    assert session.update_object(radius=0.04, mass=0.4, stiffness=20000.0, damping=40.0,
                                 friction=1.0)[0]


def test_object_parameters_and_set_object_share_one_table():
    pytest.importorskip('rclpy')
    from graspil_ros.nodes.hand_sim import PARAMS
    rows = {p.name[len('object.'):]: p for p in PARAMS if p.name.startswith('object.')}
    assert set(rows) == set(OBJECT_RANGES)
    for name, (low, high, _, _) in OBJECT_RANGES.items():
        assert (rows[name].low, rows[name].high) == (low, high)
        ObjectParams(**{name: rows[name].default}).check()        # valid: no error
        with pytest.raises(ValueError, match=f'{name} .* must lie in'):
            ObjectParams(**{name: high * 1.01 + 1e-3}).check()


def test_a_reproduction_that_hit_divergences_says_how_many():
    from graspil_ros.reproduction.session import ReproductionSession
    s = ReproductionSession.__new__(ReproductionSession)   # only its result matters here
    s.result = {'success': True, 'message': 'success: the sphere was lifted and held'}
    out = s.report_divergences(3, 'simulation diverged at t = 0.007 s: joint speed 83 rad/s')
    assert not out['success'] and 'diverged 3 time(s)' in out['message']
    assert 'joint speed' in out['message'] and 'lifted and held' in out['message']
    s.result = {'success': True, 'message': 'ok'}
    assert s.report_divergences(0)['success']

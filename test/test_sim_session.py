"""SimSession: command modes, validation, PD of equation (4), clock, blow-up recovery."""

import math

import numpy as np
import pytest

from graspil_ros.control.servo import HandServo
from graspil_ros.hand.layout import ACTUATORS
from graspil_ros.sim import ObjectParams, World
from graspil_ros.sim.session import SessionParams, SimSession


@pytest.fixture
def session():
    world = World(ObjectParams())
    yield SimSession(world, SessionParams(realtime=True, max_catch_up=20,
                                          command_timeout=0.1))
    world.close()


def test_bad_commands_are_rejected_and_counted(session):
    ok, reason = session.command_efforts([0.0] * 8, 0.0)
    assert not ok and '8 values' in reason and reason == session.rejected_reason
    assert not session.command_efforts([math.nan] + [0.0] * 8, 0.0)[0]
    assert not session.command_efforts([math.inf] + [0.0] * 8, 0.0)[0]
    assert not session.command_targets(['nope'], [0.1])[0]
    assert not session.command_targets(['index_mcp'], [math.nan])[0]
    assert not session.command_palm((0, 0, 0.2), (0, 0, 0, 0))[0]
    assert session.rejected == 6
    assert session.mode == 'position'          # nothing bad got through
    ok, _ = session.command_efforts([0.1] * 9, 0.0)
    assert ok and session.mode == 'effort' and session.torques(0.05) == [0.1] * 9


def test_stale_efforts_fall_back_to_holding_the_posture(session):
    session.command_efforts([0.2] * 9, 0.0)
    assert session.torques(0.05) == [0.2] * 9
    session.torques(0.5)                    # older than command_timeout
    assert session.mode == 'position' and session.timeouts == 1


def test_position_targets_are_tracked_by_the_pd_controller(session):
    q0 = session.world.actuator_positions()
    target = q0.copy()
    target[ACTUATORS.index('index_mcp')] += 0.4
    assert session.command_targets(ACTUATORS, target.tolist())[0]
    tau = session.torques(0.0)
    # the hand's one servo (equation (4) over the joints, C^T, motor limits), its set-point
    # ramping toward the target at servo_max_speed: the same servo as a reproduction's
    i = ACTUATORS.index('index_mcp')
    step = session.p.servo_max_speed * session.world.dt
    setpoint, rate = q0.copy(), np.zeros(9)
    setpoint[i] += step
    rate[i] = session.p.servo_max_speed
    expected = HandServo.for_hand(session.world.kin, session.p.servo).torques(
        setpoint, rate, session.world.joint_positions(), session.world.joint_velocities())
    assert np.allclose(tau, expected)
    for _ in range(800):
        session.step(0.0)
    assert session.world.actuator_positions()[ACTUATORS.index('index_mcp')] == \
        pytest.approx(target[ACTUATORS.index('index_mcp')], abs=0.03)


def test_wall_clock_lock_and_catch_up_limit(session):
    assert session.steps_due(10.0) == 0        # first call locks the clock
    assert session.steps_due(10.0105) == 10
    for _ in range(10):
        session.step(10.0105)
    assert session.steps_due(10.0105) == 0
    assert session.steps_due(20.0) == 20 and session.overruns == 1
    session.set_paused(True)
    assert session.steps_due(30.0) == 0
    fast = SimSession(session.world, SessionParams(realtime=False, fast_batch=7))
    assert fast.steps_due(0.0) == 7


def test_blow_up_is_reported_counted_and_reset_and_the_clock_keeps_going(session):
    for _ in range(30):
        session.step(0.0)
    before = session.clock
    session.world.set_object_state(velocity=(60.0, 0, 0))
    reason = session.step(0.0)
    assert reason and 'speed' in reason
    assert session.blowups == 1 and 'speed' in session.last_blowup
    assert session.world.steps == 0
    assert np.linalg.norm(session.world.object_velocity()[0]) == 0.0
    assert session.clock >= before
    assert session.step(0.0) is None


def test_set_object_refuses_bad_values_and_notes_the_papers_range(session):
    ok, msg = session.set_object(ObjectParams(radius=-0.01))
    assert not ok and 'radius' in msg
    ok, msg = session.set_object(ObjectParams(radius=0.05, mass=0.0))
    assert not ok and 'mass' in msg
    ok, msg = session.set_object(ObjectParams(radius=0.10, mass=1.0))
    assert ok and 'outside' in msg
    ok, msg = session.set_object(ObjectParams(radius=0.048, mass=0.32))
    assert ok and 'outside' not in msg and session.world.obj.radius == 0.048

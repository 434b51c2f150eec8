"""hand_sim's publication schedule and the pipelined lock-step's held messages (no ROS)."""

from graspil_ros.sim.schedule import Held, StateSchedule


def _due(schedule, steps):
    out = []
    for k in range(1, steps + 1):
        schedule.step(k)
        out.append((schedule.state, schedule.joints, schedule.markers))
        schedule.clear()
    return out


def test_rates_set_which_steps_are_due():
    s = StateSchedule()
    s.set_rates(1000.0, 250.0, 1000.0, 100.0)
    due = _due(s, 20)
    assert [k + 1 for k, d in enumerate(due) if d[0]] == [4, 8, 12, 16, 20]
    assert all(d[1] for d in due)                        # joints every step
    assert [k + 1 for k, d in enumerate(due) if d[2]] == [10, 20]


def test_joint_rate_zero_means_with_the_full_state_and_marker_rate_zero_never():
    s = StateSchedule()
    s.set_rates(1000.0, 250.0, 0.0, 0.0)
    due = _due(s, 12)
    assert [d[1] for d in due] == [d[0] for d in due]
    assert not any(d[2] for d in due)


def test_a_flag_stays_due_until_cleared():
    s = StateSchedule()
    s.set_rates(1000.0, 500.0, 0.0, 0.0)
    s.step(2)
    s.step(3)                      # a batch of steps: the state of step 2 is still due
    assert s.state and s.any
    s.clear()
    assert not s.any


def test_held_releases_once_and_repeats_the_newest_out_of_every_topic():
    h = Held()
    assert h.take() is None and h.again() is None
    for item in (('joints', 'j1'), ('contacts', 'c1'), ('joints', 'j2')):
        h.sent(*item)              # published: a full state, then joints alone
    h.hold([('joints', 'j3'), ('contacts', 'c3')])
    # idle: the newest of each topic out, not the held step, not a new state
    assert h.again() == [('joints', 'j2'), ('contacts', 'c1')]
    assert h.take() == [('joints', 'j3'), ('contacts', 'c3')] and h.take() is None
    h.hold([('joints', 'j4')])
    h.clear()
    assert h.take() is None and h.again() == [('joints', 'j2'), ('contacts', 'c1')]

"""Controllers of section V-C on analytic cases."""

import numpy as np
import pytest

from graspil_ros.control.actuation import command, motor_torques, saturate
from graspil_ros.control.pd import PDController
from graspil_ros.control.tension import TensionPI
from graspil_ros.control.trajectory import TrajectorySampler


def test_pd_is_equation_4():
    pd = PDController(kp=[2.0, 3.0], kd=[0.5, 0.1])
    tau = pd.torques([1.0, -1.0], [0.0, 2.0], np.array([0.5, 0.0]), np.array([1.0, 0.0]))
    assert tau == pytest.approx([2.0 * 0.5 + 0.5 * -1.0, 3.0 * -1.0 + 0.1 * 2.0])
    with pytest.raises(ValueError):
        PDController(kp=-1.0, kd=0.0, n=3)


def test_motor_torque_is_sum_of_coupled_joint_torques():
    # joints: a0 -> j0; a1 -> j1, j2 (ratio 1), j3 (ratio 0.5)
    C = np.array([[1, 0], [0, 1], [0, 1], [0, 0.5]], dtype=float)
    tau = np.array([1.0, 2.0, 3.0, 4.0])
    assert motor_torques(C, tau) == pytest.approx([1.0, 2.0 + 3.0 + 0.5 * 4.0])
    u, n = command(C, tau, np.ones(4), limits=[10.0, 5.0])
    assert u == pytest.approx([2.0, 5.0]) and n == 1
    clipped, n = saturate(np.array([-3.0, 0.2]), [1.0, 1.0])
    assert list(clipped) == [-1.0, 0.2] and n == 1


def test_tension_pi_integral_waits_for_first_contact_and_removes_offset():
    pi = TensionPI(ki=10.0, kp=1.0, integral_limit=100.0)
    e12 = np.array([0.0, 1.0, 0.0])
    fd = pi.desired_forces(3.2, e12)
    assert fd[0] == pytest.approx([0, 3.2, 0]) and fd[1] == pytest.approx([0, -3.2, 0])
    zero = np.zeros((2, 3))
    out = pi.finger_forces(fd, zero, touching=False, dt=0.001)
    assert not pi.active and np.all(pi.integral == 0) and out == pytest.approx(fd)
    # a plant whose internal force is a fraction of the command: the I part closes the gap
    f = zero
    for _ in range(5000):
        cmd = pi.finger_forces(fd, f, touching=True, dt=0.001)
        f = 0.5 * cmd
    assert pi.active
    assert f == pytest.approx(fd, abs=1e-3)
    pi.reset()
    assert not pi.active and np.all(pi.integral == 0)


def test_tension_torques_are_jacobian_transpose():
    J1 = np.array([[1.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, 0.0, 0.0]])
    J2 = np.array([[0.0, 0.0, 1.0], [0.0, 0.0, 1.0], [0.0, 0.0, 0.0]])
    F = np.array([[1.0, 1.0, 0.0], [0.0, 1.0, 0.0]])
    tau = TensionPI(ki=1.0).torques([J1, J2], F)
    assert tau == pytest.approx(J1.T @ F[0] + J2.T @ F[1])


def test_trajectory_sampler_interpolates_and_holds_ends():
    traj = TrajectorySampler([0.0, 1.0, 2.0], [[0.0, 1.0], [1.0, 1.0], [3.0, 1.0]], ['a', 'b'])
    v, dv = traj.sample(0.5)
    assert v == pytest.approx([0.5, 1.0]) and dv[1] == pytest.approx(0.0)
    v, dv = traj.sample(5.0)
    assert v == pytest.approx([3.0, 1.0]) and dv == pytest.approx([0.0, 0.0])
    v, _ = traj.sample(-1.0)
    assert v == pytest.approx([0.0, 1.0])
    assert traj.index('b') == 1 and traj.duration == 2.0
    with pytest.raises(ValueError, match='increasing'):
        TrajectorySampler([0.0, 0.0], [[0.0], [1.0]], ['a'])
    with pytest.raises(ValueError, match='NaN'):
        TrajectorySampler([0.0, 1.0], [[0.0], [np.nan]], ['a'])

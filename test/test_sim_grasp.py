"""The scripted grasp of the issue: close, squeeze to 3.2 N, lift 10 cm, hold 2 s."""

import numpy as np
import pytest

from graspil_ros.grasp import virtual_linkage
from graspil_ros.sim import ObjectParams, World
from graspil_ros.sim.scripted import plan_grasp, run_scripted_grasp

MASS = 0.40
G = 9.81


@pytest.fixture(scope='module')
def held():
    world = World(ObjectParams(radius=0.04, mass=MASS, friction=1.0))
    result = run_scripted_grasp(world, sigma_d=3.2, lift_height=0.10, hold_time=2.0, every=5)
    contacts = world.contacts()
    decomposition = world.tension()
    yield world, result, contacts, decomposition
    world.close()


def test_mu_1_holds_the_sphere_through_lift_and_hold(held):
    _, r, _, _ = held
    assert r.held
    assert r.lift == pytest.approx(0.10, abs=0.01)
    hold = np.array([p == 'hold' for p in r.phase])
    assert hold.sum() > 100 and r.both_in_contact[hold].all()
    assert (r.ground_force[hold] == 0).all()           # in the air all the time


def test_tension_is_regulated_to_3_2_newton(held):
    _, r, _, _ = held
    hold = np.array([p == 'hold' for p in r.phase])
    assert np.mean(r.sigma[hold]) == pytest.approx(3.2, abs=0.02)
    assert np.max(np.abs(r.sigma[hold] - 3.2)) < 0.15


def test_static_hold_fingertip_forces_balance_gravity(held):
    _, r, _, _ = held
    last = r.t >= r.t[-1] - 0.5
    lift = np.mean(r.contact_force_z[last])
    assert lift == pytest.approx(MASS * G, rel=0.02)


def test_the_proxy_never_leaves_the_surface(held):
    _, r, _, _ = held
    assert r.both_in_contact.any()
    assert np.max(r.proxy_radius_error) < 1e-9


def test_sigma_from_the_virtual_linkage_equals_the_analytic_value(held):
    world, _, contacts, d = held
    thumb, index = contacts[0], contacts[1]
    e12 = (index.point - thumb.point) / np.linalg.norm(index.point - thumb.point)
    f1, f2 = -thumb.force, -index.force          # forces on the object
    analytic = min(abs(f1 @ e12), abs(f2 @ e12))
    assert d.sigma[0] == pytest.approx(analytic, rel=1e-12)
    assert world.sigma() == pytest.approx(analytic, rel=1e-9)
    sigma, e = world.virtual_link()
    assert sigma == world.sigma()
    np.testing.assert_allclose(e, e12, atol=1e-12)
    again = virtual_linkage(thumb.point, index.point, f1, f2)
    np.testing.assert_allclose(again.internal_forces, d.internal_forces)
    np.testing.assert_allclose(d.external_force, f1 + f2)


def test_mu_0_2_drops_the_sphere():
    world = World(ObjectParams(radius=0.04, mass=MASS, friction=0.2))
    try:
        r = run_scripted_grasp(world, sigma_d=3.2, lift_height=0.10, hold_time=0.5)
    finally:
        world.close()
    assert not r.held
    assert r.lift < 0.02
    assert not r.both_in_contact[-1]


@pytest.mark.parametrize('radius', [0.036, 0.06])
def test_grasps_are_planned_over_the_papers_radius_range(radius):
    from graspil_ros.hand import kinematics
    kin = kinematics.load()
    plan = plan_grasp(kin, radius)
    tips = kin.fingertips(kin.coupled(plan.q_touch))
    rho = radius + kin.fingertip_radius
    for tip in tips[:2]:
        assert np.linalg.norm(tip - plan.centre_palm) == pytest.approx(rho, abs=2e-3)
    with pytest.raises(ValueError, match='cannot plan'):
        plan_grasp(kin, 0.2)


def test_sleeping_fingers_leave_the_grasp_unchanged(held):
    from graspil_ros.sim import WorldParams
    _, asleep, _, _ = held
    world = World(ObjectParams(radius=0.04, mass=MASS, friction=1.0),
                  WorldParams(sleep_fingers=()))
    try:
        awake = run_scripted_grasp(world, sigma_d=3.2, lift_height=0.10, hold_time=2.0,
                                   every=5)
    finally:
        world.close()
    assert awake.held and asleep.held
    hold_a = np.array([p == 'hold' for p in asleep.phase])
    hold_b = np.array([p == 'hold' for p in awake.phase])
    assert np.mean(asleep.sigma[hold_a]) == pytest.approx(np.mean(awake.sigma[hold_b]),
                                                          abs=0.005)
    assert asleep.lift == pytest.approx(awake.lift, abs=5e-4)
    assert asleep.phase_times['squeeze'] == pytest.approx(awake.phase_times['squeeze'],
                                                          abs=0.005)

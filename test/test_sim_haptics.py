"""God-object proxy and ground contact, on hand-made states (no PyBullet)."""

import math

import pytest

from graspil_ros.sim.haptics import ContactParams, ground_contact, Proxy, quat_rotate

P = ContactParams(c_f=2000.0, d_f=0.0, sliding_ratio=0.8)
R, RT = 0.04, 0.009
RHO = R + RT
ZERO = (0.0, 0.0, 0.0)
IDENT = (0.0, 0.0, 0.0, 1.0)


def render(proxy, tip, mu=1.0, vel=ZERO, centre=ZERO, orn=IDENT, lin=ZERO, ang=ZERO, p=P):
    return proxy.update(tip, vel, centre, orn, lin, ang, R, RT, mu, p)


def dist(a, b):
    return math.dist(a, b)


def test_free_fingertip_has_no_force_and_the_proxy_on_it():
    pr = Proxy('index')
    assert not render(pr, (RHO + 0.001, 0, 0))
    assert pr.force == ZERO and pr.proxy == (RHO + 0.001, 0, 0)


def test_penetration_gives_a_normal_spring_force_and_the_proxy_stays_on_the_surface():
    pr = Proxy('index')
    assert render(pr, (RHO - 0.002, 0, 0))
    assert pr.normal_force == pytest.approx(2000 * 0.002)
    assert pr.force[0] == pytest.approx(4.0) and abs(pr.force[1]) < 1e-12
    assert dist(pr.proxy, ZERO) == pytest.approx(RHO, abs=1e-12)
    assert dist(pr.point, ZERO) == pytest.approx(R, abs=1e-12)


def test_static_friction_sticks_inside_the_cone_and_slides_on_the_sliding_cone():
    pr = Proxy('index')
    render(pr, (RHO - 0.002, 0, 0), mu=1.0)
    # tangential displacement 1 mm with 2 mm depth: inside the static cone (mu = 1)
    render(pr, (RHO - 0.002, 0.001, 0), mu=1.0)
    assert not pr.sliding
    assert pr.proxy[1] == pytest.approx(0.0, abs=1e-12)        # stuck where it touched
    assert math.hypot(*pr.friction) == pytest.approx(2.0, rel=0.05)
    # 5 mm: outside; the proxy slides until |F_t| = mu_k F_n
    for _ in range(3):
        render(pr, (RHO - 0.002, 0.005, 0), mu=1.0)
        assert pr.sliding
        ft = math.hypot(*pr.friction)
        assert ft == pytest.approx(0.8 * pr.normal_force, rel=1e-3)
        assert dist(pr.proxy, ZERO) == pytest.approx(RHO, abs=1e-12)


def test_low_friction_slides_sooner():
    stick, slide = Proxy('a'), Proxy('b')
    for pr, mu in ((stick, 1.0), (slide, 0.2)):
        render(pr, (RHO - 0.002, 0, 0), mu=mu)
        render(pr, (RHO - 0.002, 0.001, 0), mu=mu)
    assert not stick.sliding and slide.sliding


def test_proxy_moves_with_the_sphere_when_it_sticks():
    pr = Proxy('index')
    render(pr, (RHO - 0.002, 0, 0))
    # the sphere turns by 90 deg about z and the fingertip follows: the proxy turns along
    q = (0.0, 0.0, math.sin(math.pi / 4), math.cos(math.pi / 4))
    tip = quat_rotate(q, (RHO - 0.002, 0, 0))
    render(pr, tip, orn=q)
    assert pr.proxy[0] == pytest.approx(0.0, abs=1e-9)
    assert pr.proxy[1] == pytest.approx(RHO, abs=1e-9)
    assert not pr.sliding


def test_damper_acts_on_velocity_relative_to_the_sphere_not_the_proxy():
    p = ContactParams(c_f=2000.0, d_f=3.0)
    a, b = Proxy('a'), Proxy('b')
    render(a, (RHO - 0.002, 0, 0), p=p)
    render(b, (RHO - 0.002, 0, 0), p=p)
    # fingertip pressing in at 0.1 m/s vs fingertip and sphere moving together
    render(a, (RHO - 0.002, 0, 0), vel=(-0.1, 0, 0), p=p)
    render(b, (RHO - 0.002, 0, 0), vel=(0, 0, 0.1), lin=(0, 0, 0.1), p=p)
    assert a.force[0] == pytest.approx(4.0 + 0.3)
    assert b.force == pytest.approx((4.0, 0.0, 0.0))


def test_contact_only_pushes_and_releases_when_the_fingertip_leaves():
    p = ContactParams(c_f=2000.0, d_f=50.0)
    pr = Proxy('index')
    render(pr, (RHO - 0.0005, 0, 0), p=p)
    render(pr, (RHO - 0.0005, 0, 0), vel=(1.0, 0, 0), p=p)   # pulling out fast
    assert pr.force[0] >= 0.0
    assert not render(pr, (RHO + 0.0001, 0, 0), p=p)
    assert not pr.in_contact and pr.force == ZERO


def test_ground_spring_damper_and_coulomb_limit():
    p = ContactParams(ground_damping=40.0, mu_ground=0.5)
    assert ground_contact((0, 0, R + 0.001), ZERO, ZERO, R, 1e4, 30.0, p) is None
    f = ground_contact((0, 0, R - 0.001), ZERO, ZERO, R, 1e4, 30.0, p)
    assert f == pytest.approx((0.0, 0.0, 10.0))
    f = ground_contact((0, 0, R - 0.001), (0, 0, -0.1), ZERO, R, 1e4, 30.0, p)
    assert f[2] == pytest.approx(13.0)
    # sliding fast: tangential force capped at mu * N
    f = ground_contact((0, 0, R - 0.001), (1.0, 0, 0), ZERO, R, 1e4, 30.0, p)
    assert f[0] == pytest.approx(-0.5 * 10.0)
    # rolling without slipping (v = w x R): no friction
    f = ground_contact((0, 0, R - 0.001), (0.1, 0, 0), (0, 0.1 / R, 0), R, 1e4, 30.0, p)
    assert f[0] == pytest.approx(0.0, abs=1e-12)

"""n contacts in the World: every fingertip rendered; the linkage of a tripod and a five-finger
grasp.

The hand closes with its servo (equation (4)) from the planned open posture to the one 6 mm
inside the sphere (the operator's tripod / five-finger plan, operator/model.py); the
sphere rests on the ground. Each fingertip of the grasp is then held on the surface by its
god-object proxy, and the World's decomposition of the grasp is E^+ of the rendered
contact forces (section IV).
"""

import numpy as np
import pytest

from graspil_ros.control.servo import HandServo
from graspil_ros.grasp import grasp_description_matrix
from graspil_ros.hand.layout import GRASPS, PINCH
from graspil_ros.operator.model import plan_grasp
from graspil_ros.sim import ObjectParams, World
from graspil_ros.sim.grasp_state import grasp_state, tension_report

RADIUS, MASS, MU = 0.04, 0.40, 1.0


@pytest.fixture(scope='module')
def squeezed():
    """Per grasp: the World's contacts, decomposition and state after closing on the sphere."""
    world = World(ObjectParams(radius=RADIUS, mass=MASS, friction=MU))
    servo = HandServo.for_hand(world.kin)
    out = {}
    try:
        for name in ('tripod', 'five'):
            grasp = GRASPS[name]
            plan = plan_grasp(world.kin, RADIUS, grasp=grasp)
            world.reset(palm_position=plan.palm_position, q_act=plan.q_open)
            proxy_error = point_error = 0.0
            for k in range(600):
                s = min(1.0, k / 300)
                q_d = plan.q_open + s * (plan.q_inside - plan.q_open)
                world.step(servo.torques(q_d, np.zeros(9), world.joint_positions(),
                                         world.joint_velocities()))
                for p in world.proxies:     # against the centre the proxy was rendered at
                    if p.in_contact:
                        proxy_error = max(proxy_error, abs(np.linalg.norm(
                            np.subtract(p.proxy, p.centre)) - RADIUS
                            - world.kin.fingertip_radius))
                        point_error = max(point_error, abs(np.linalg.norm(
                            np.subtract(p.point, p.centre)) - RADIUS))
            out[name] = {
                'contacts': world.contacts(), 'tension': world.tension(grasp),
                'report': tension_report(world, grasp), 'state': grasp_state(world, grasp),
                'pinch': tension_report(world, PINCH), 'sigma_ti': world.sigma(),
                'ground': np.array(world.ground_force), 'centre': world.object_pose()[0],
                'proxy_error': proxy_error, 'point_error': point_error}
    finally:
        world.close()
    return out


@pytest.mark.parametrize('name', ['tripod', 'five'])
def test_every_fingertip_of_the_grasp_is_rendered_with_friction(squeezed, name):
    r = squeezed[name]
    grasp = GRASPS[name]
    by = {c.finger: c for c in r['contacts']}
    assert [c.finger for c in r['contacts']] == ['thumb', 'index', 'middle', 'ring', 'little']
    for finger, c in by.items():
        if finger not in grasp.fingers:
            assert not c.in_contact and c.normal_force == 0.0
            continue
        assert c.in_contact, f'{finger} does not touch'
        assert c.normal_force > 0.3
        # the servo pushes 6 mm inside; the proxy keeps the fingertip near the surface
        assert 0.0 < c.penetration < 0.003
        # Coulomb: the tangential (friction) force stays within the cone
        assert np.linalg.norm(c.friction_force) <= MU * c.normal_force + 1e-9
    # proxy and contact point on the surface (of the sphere where it was rendered) throughout
    assert r['proxy_error'] < 1e-9 and r['point_error'] < 1e-9


@pytest.mark.parametrize('name', ['tripod', 'five'])
def test_the_worlds_linkage_is_e_plus_of_the_rendered_forces(squeezed, name):
    r = squeezed[name]
    grasp = GRASPS[name]
    on = [c for c in r['contacts'] if c.finger in grasp.fingers]
    points = np.array([c.point for c in on])
    forces = -np.array([c.force for c in on])           # the fingers' forces on the object
    E, links, _ = grasp_description_matrix(points)
    d = r['tension']
    assert d.links == links == list(grasp.links)
    np.testing.assert_allclose(d.sigma, np.linalg.pinv(E) @ forces.reshape(-1), atol=1e-12)
    np.testing.assert_allclose(d.internal_forces.reshape(-1), E @ d.sigma, atol=1e-12)
    # internal forces: no resultant and no moment; the external force is the resultant
    np.testing.assert_allclose(d.internal_forces.sum(axis=0), 0.0, atol=1e-12)
    np.testing.assert_allclose(np.cross(points, d.internal_forces).sum(axis=0), 0.0,
                               atol=1e-12)
    np.testing.assert_allclose(d.external_force, forces.sum(axis=0), atol=1e-12)
    # the sphere at rest: fingers + ground + gravity balance (vertically)
    assert d.external_force[2] + r['ground'][2] == pytest.approx(MASS * 9.81, abs=0.05)
    if name == 'tripod':                     # three contacts: every link squeezes
        assert (d.sigma > 0.1).all()
    # hand_sim's message and the controller's state carry the same decomposition
    rep, state = r['report'], r['state']
    assert list(zip(rep.link_a, rep.link_b)) == [tuple(n.split('-'))
                                                 for n in grasp.link_names]
    assert rep.finger_names == list(grasp.fingers)
    np.testing.assert_array_equal(rep.sigma, d.sigma)
    np.testing.assert_array_equal(state.sigma, d.sigma)
    np.testing.assert_array_equal(rep.internal_forces, d.internal_forces)
    assert state.touching == (True,) * len(grasp.fingers)


@pytest.mark.parametrize('name', ['tripod', 'five'])
def test_the_pinch_of_the_same_contacts_is_the_two_contact_rule(squeezed, name):
    """The pinch's analysis ignores the other fingers: thumb-index by the min rule, the
    compiled World.sigma's value, one link, whatever else touches."""
    r = squeezed[name]
    thumb, index = r['contacts'][0], r['contacts'][1]
    e = (index.point - thumb.point) / np.linalg.norm(index.point - thumb.point)
    expected = min(-thumb.force @ e, index.force @ e)
    pinch = r['pinch']
    assert pinch.link_a == ['thumb'] and pinch.link_b == ['index']
    assert pinch.sigma[0] == pytest.approx(expected, rel=1e-12)
    assert pinch.sigma[0] == pytest.approx(r['sigma_ti'], rel=1e-9)
    assert pinch.sigma[0] != pytest.approx(r['tension'].sigma[0], rel=1e-3)


def test_the_operator_performs_a_tripod_in_process_and_records_its_learned_vector():
    """The one operator model's in-process demonstration of a tripod (reproduction/
    demonstrate.py, the experiments' simulated demonstrations): it lifts the sphere and
    holds it with both thumb links squeezing; the record is the tripod's learned vector."""
    from graspil_ros.demos.vector import dimensions
    from graspil_ros.reproduction.demonstrate import (
        demonstrate,
        learned_vector,
        practised_plan,
        SimulatedOperator,
        succeeded,
    )

    tripod = GRASPS['tripod']
    plan = practised_plan().scaled(0.7)
    # the slip force docs/recording.md gives for the practised tripod (measuring it again
    # takes a minute): the grip target is a margin above it
    rec = demonstrate(SimulatedOperator(plan), ObjectParams(radius=RADIUS, mass=MASS),
                      slip_n=2.412, grasp=tripod)
    assert rec['grasp'] == 'tripod' and not rec['diverged']
    assert rec['sigma'].shape[1] == 3 and rec['forces'].shape[1] == 3
    assert succeeded(rec)
    held = rec['t'] >= rec['t'][-1] - 0.5
    assert (rec['sigma'][held][:, :2] > 1.0).all()
    for mode in ('tension', 'fingertip_forces', 'kinematic'):
        names = dimensions(mode, tripod)[0]
        assert learned_vector(rec, mode).shape == (len(rec['t']), 1 + len(names))
    vec = learned_vector(rec, 'tension')
    np.testing.assert_array_equal(vec[:, 8:11], rec['sigma'])


def test_the_compiled_pair_report_is_the_tension_report_of_two_contacts():
    """World.pair_report (hand_sim's GraspTension of a pinch, one compiled call) gives
    tension_report's values, bit for bit, at every step of a scripted pinch: both fingers
    off the sphere (the fingertips' points), one touching, both, and the lift."""
    from graspil_ros.sim.kernels import R_E12, R_EXTERNAL, R_INTERNAL, R_SIGMA, R_WIDTH
    from graspil_ros.sim.scripted import ScriptedGrasp
    world = World(ObjectParams(radius=RADIUS, mass=MASS, friction=MU))
    try:
        plan = plan_grasp(world.kin, RADIUS)
        world.reset(palm_position=plan.palm_position, q_act=plan.q_open)
        ctl, out = ScriptedGrasp(plan, hold_time=0.1), np.full(R_WIDTH, np.nan)
        seen = set()
        while not ctl.done:
            world.step(ctl(world))
            if world.steps % 2:           # every other step: the other one reads first
                ref = tension_report(world, PINCH)
            world.pair_report(PINCH.fingers, out)
            if world.steps % 2 == 0:
                ref = tension_report(world, PINCH)
            seen.add((world.proxies[0].in_contact, world.proxies[1].in_contact))
            assert out[R_SIGMA] == ref.sigma[0]
            assert tuple(out[R_E12:R_E12 + 3]) == ref.e12[0]
            assert [tuple(r) for r in out[R_INTERNAL:R_INTERNAL + 6].reshape(2, 3)] == \
                ref.internal_forces
            assert tuple(out[R_EXTERNAL:R_EXTERNAL + 3]) == ref.external_force
        assert {(False, False), (True, True)} <= seen and len(seen) >= 3 and out[R_SIGMA] > 2.0
        with pytest.raises(ValueError, match='two fingers'):
            world.pair_report(GRASPS['tripod'].fingers, out)
    finally:
        world.close()

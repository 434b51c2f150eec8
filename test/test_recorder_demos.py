"""The scripted operator of ``graspil record-demos`` and, slow, one demonstration end to end."""

from dataclasses import asdict
from pathlib import Path

import numpy as np
import pytest
import yaml

from graspil_ros.devices.cyberglove import SENSORS_22
from graspil_ros.operator.model import (
    felt_target,
    glove_geometry,
    grip_target,
    mapper_ranges,
    MAX_WAIT_S,
    Operator,
    OperatorPlan,
    sample_plan,
)

ROOT = Path(__file__).resolve().parents[1]
MAPPING = yaml.safe_load((ROOT / 'config' / 'hand_mapper.yaml').read_text())[
    'hand_mapper']['ros__parameters']['mapping']


def test_plans_vary_within_their_ranges_and_are_reproducible():
    rng = np.random.default_rng(3)
    plans = [sample_plan(rng, i) for i in range(50)]
    again = [sample_plan(np.random.default_rng(3), 0)]
    assert again[0] == plans[0]
    assert OperatorPlan.from_dict(asdict(plans[1])) == plans[1]     # as the metadata holds it
    with pytest.raises(ValueError, match='unknown operator plan fields'):
        OperatorPlan.from_dict({**asdict(plans[1]), 'speed': 2.0})
    for field, low, high in (('reach_s', 1.5, 2.6), ('lift_s', 2.4, 3.6),
                             ('safety_margin', 0.10, 0.40), ('tremor_hz', 8.0, 12.0),
                             ('closure', 0.9, 1.1), ('lift_height', 0.06, 0.10)):
        values = np.array([getattr(p, field) for p in plans])
        assert values.min() >= low and values.max() <= high, field
        assert values.std() > 0.02 * (high - low), f'{field} does not vary'


@pytest.fixture(scope='module')
def geo():
    return glove_geometry(0.04, MAPPING)       # inverse kinematics: compute it once


def test_geometry_maps_back_through_the_mapper(geo):
    overrides = mapper_ranges(MAPPING, geo)
    for name, rule in MAPPING.items():
        for posture in ('open', 'closed'):
            value = sum(w * geo[posture][s] for s, w in zip(rule['sensors'], rule['weights']))
            low = overrides.get(f'mapping.{name}.low', rule['low'])
            high = overrides.get(f'mapping.{name}.high', rule['high'])
            assert low <= value <= high, (name, posture, value)
    assert geo['palm'][2] > 0.04         # above the sphere's centre


@pytest.mark.parametrize('name', ['tripod', 'five'])
def test_the_geometry_of_other_grasps_moves_their_fingers_through_the_mapper(geo, name):
    """The glove postures of a tripod / five-finger grasp map back onto the planned actuator
    angles of every finger of the grasp (the pinch's move thumb and index only), as far as
    the glove measures them: the five-finger grasp's closed thumb abduction (1.22 rad for
    the 4 cm sphere) lies beyond the nominal calibration's range (up to 1.05 rad) and is
    held at its edge."""
    from graspil_ros.hand import kinematics
    from graspil_ros.hand.layout import ACTUATORS, GRASPS
    from graspil_ros.mapping.calibration import Calibration
    from graspil_ros.operator.model import plan_grasp

    grasp = GRASPS[name]
    other = glove_geometry(0.04, MAPPING, grasp=grasp)
    plan = plan_grasp(kinematics.load(), 0.04, grasp=grasp)
    cal = Calibration.load()
    floor = dict(zip(cal.sensors, np.asarray(cal.offset) + 0.02))
    top = dict(zip(cal.sensors, np.asarray(cal.offset) + np.asarray(cal.gain) - 0.02))
    overrides = mapper_ranges(MAPPING, other)
    clipped = []
    for actuator, rule in MAPPING.items():
        moved = {posture: sum(w * other[posture][s]
                              for s, w in zip(rule['sensors'], rule['weights']))
                 for posture in ('open', 'closed')}
        for posture, value in moved.items():
            low = overrides.get(f'mapping.{actuator}.low', rule['low'])
            high = overrides.get(f'mapping.{actuator}.high', rule['high'])
            assert low <= value <= high, (actuator, posture, value)
        pinch = [sum(w * geo[q][s] for s, w in zip(rule['sensors'], rule['weights']))
                 for q in ('open', 'closed')]
        assert (pinch[0] != pinch[1]) == (actuator in GRASPS['pinch'].actuators)
        if actuator not in grasp.actuators:
            continue
        for posture, q in (('open', plan.q_open), ('closed', plan.q_inside)):
            planned = q[ACTUATORS.index(actuator)]
            # each sensor reads the angle within what the glove measures
            measured = sum(w * float(np.clip(planned / sum(rule['weights']), floor[s], top[s]))
                           for s, w in zip(rule['sensors'], rule['weights']))
            assert moved[posture] == pytest.approx(measured, abs=1e-9)
            if abs(measured - planned) > 1e-9:
                clipped.append((actuator, posture))
    # the open thumb (abduction, flexion) is beyond the glove's range in the pinch too
    # (1.19, 1.53 rad); closed, only the five-finger grasp's thumb abduction is
    assert [c for c in clipped if c[1] == 'closed'] == (
        [] if name == 'tripod' else [('thumb_abduction', 'closed')])


class Clock:
    def __init__(self):
        self.t = 0.0


def test_operator_waits_for_a_firm_grip_and_regulates_it_both_ways(geo):
    """In glove angles, as the operator_emulator drives it: the grip settles at its target."""
    clock = Clock()
    state = {'closure': 0.0, 'touch': None}
    slip, weight = 2.7, 3.9

    def felt():             # a stiff spring: 40 N per closure past the touch; lag-free
        if state['touch'] is None:
            return [0.0, 0.0]
        return [40.0 * max(0.0, state['closure'] - state['touch'])] * 2

    op = Operator.from_geometry(geo, SENSORS_22, felt=felt, clock=lambda: clock.t,
                                slip_n=slip, weight_n=weight)
    plan = sample_plan(np.random.default_rng(1), 1)
    firm = []
    op.on_firm = firm.append
    op.set_plan(plan, 1.0)
    trace, palm_z = [], []
    for k in range(int((1.0 + plan.duration + MAX_WAIT_S + 1.0) * 100)):
        clock.t = k / 100.0
        t = clock.t - 1.0
        # contact half way through the nominal grasp, while the fingers close fast
        if state['touch'] is None and t > plan.reach_s + 0.5 * plan.grasp_s:
            state['touch'] = op.closure
        op.glove_angles()
        state['closure'] = op.closure
        trace.append(op.closure)
        palm_z.append(op.palm_pose()[0][2])
    assert trace[0] == trace[50] == 0.0                          # rests open before t0
    assert len(firm) == 1 and 0.0 <= firm[0] <= MAX_WAIT_S
    grasp_end = int((1.0 + plan.reach_s + plan.grasp_s + firm[0]) * 100)
    lowest = min(palm_z)
    assert palm_z[grasp_end - 5] == pytest.approx(lowest, abs=2e-3)   # not lifted yet
    assert max(palm_z[grasp_end:]) > lowest + 0.9 * plan.lift_height
    # the felt force at the end is the felt target of the grip target: this spring does
    # not carry the weight, so the operator settles where it feels hypot(G, W / 2)
    target = felt_target(grip_target(slip, plan.safety_margin), weight, 2, loaded=True)
    assert felt()[0] == pytest.approx(target, rel=0.01)
    closing = np.array(trace[int((1.0 + plan.reach_s) * 100) + 1:])
    # what it closed during the reaction time overshot the target: it opened again
    assert closing[-1] < closing.max() - 0.01


@pytest.mark.slow
@pytest.mark.ros
def test_one_demonstration_through_the_real_pipeline(tmp_path):
    import json

    from graspil_ros.cli import main
    from graspil_ros.commands.record_demos import grasp_check
    from graspil_ros.demos.loading import load_demonstration
    out, logs = tmp_path / 'bags', tmp_path / 'logs'
    assert main(['record-demos', '--out', str(out), '--sets', 'one:1', '--seed', '5',
                 '--logs', str(logs)]) == 0
    bag = out / 'one' / 'demo_01'
    side = yaml.safe_load((bag / 'graspil.yaml').read_text())
    assert side['metadata']['synthetic'] == 'true'
    assert side['metadata']['operator'].startswith('scripted-operator-')
    assert set(side['topics']) >= {'/hand_sim/joint_states', '/hand_sim/tension',
                                   '/cyberglove/joint_states', '/hand_sim/object_pose'}
    demo = load_demonstration(bag, 'tension')
    sigma = demo.data[:, 1 + demo.names.index('sigma')]
    assert sigma.max() > 1.0, 'the fingers never squeezed the sphere'
    from rosbags.highlevel import AnyReader

    from graspil_ros.bags.typestore import typestore
    with AnyReader([bag], default_typestore=typestore()) as reader:
        conns = [c for c in reader.connections if c.topic == '/hand_sim/object_pose']
        z = [reader.deserialize(raw, c.msgtype).pose.position.z
             for c, _, raw in reader.messages(connections=conns)]
    attempts = json.loads((out / 'record_demos.json').read_text())['attempts']
    kept = attempts[-1]
    # the manifest says what the bag shows
    assert grasp_check(bag, OperatorPlan.from_dict(kept['plan'])) == kept['check']
    if max(z) <= 0.04 + 0.03:        # say what every attempt did, with the nodes' logs
        for f in sorted(logs.glob('*.log')):
            print(f'----- {f.name}\n{f.read_text()[-3000:]}')
    assert max(z) > 0.04 + 0.03, f'the sphere was not lifted: {[a["check"] for a in attempts]}'

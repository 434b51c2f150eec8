"""The controller's period compiled once (issue 26): equal to the interpreted law it replaced.

``test/data/controller_law_states.npz`` holds, for the pinch, the tripod and five fingers,
100 consecutive states of an in-process reproduction (the runner's ``hand_state`` of a
World, from 10 periods before the first contact on: touching and not, 2 to n contacts, the
virtual linkage's internal forces, measured and unmeasured links, saturated periods), the
part of the learned tension and fingertip-force trajectories they were stepped at, and what
the interpreted law (``GraspController`` up to commit 183dabf: numpy PD, Python floats for
equation (5) and ``J^T F``) returned for each of them, in every mode, with both
``ControllerParams.f_int`` settings, and with an integral clamp and a PD prediction; the
integral before the first of them is stored too. The compiled period
(``graspil_ros.control.kernels.control_period``) must give the same commands within 1e-9.
"""

from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from graspil_ros.control import kernels
from graspil_ros.hand import kinematics
from graspil_ros.reproduction.controller import ControllerParams, GraspController, HandState
from graspil_ros.reproduction.skill import SkillTrajectory

DATA = Path(__file__).parent / 'data' / 'controller_law_states.npz'
KIN = kinematics.load()

#: the recorded combinations: (mode, trajectory, ControllerParams)
COMBOS = {
    'position': ('position', 'tension', {}),
    'tension': ('tension', 'tension', {}),
    'tension_per_finger': ('tension', 'tension', {'f_int': 'per-finger'}),
    'fingertip_forces': ('fingertip_forces', 'fingertip_forces', {}),
    'fingertip_forces_per_finger': ('fingertip_forces', 'fingertip_forces',
                                    {'f_int': 'per-finger'}),
    'tension_clamp_predict': ('tension', 'tension',
                              {'integral_limit': 0.02, 'predict': 0.002, 'ki': 30.0}),
    'fingertip_forces_clamp_predict': ('fingertip_forces', 'fingertip_forces',
                                       {'integral_limit': 0.02, 'predict': 0.002, 'ki': 30.0,
                                        'f_int': 'per-finger'}),
}
FIELDS = ('u', 'u_raw', 'tau_p', 'tau_f', 'palm_position', 'palm_orientation', 'a_desired',
          'force_desired', 'force_actual', 'integral_force', 'e12')


@pytest.fixture(scope='module')
def recorded():
    with np.load(DATA) as d:
        return {k: d[k] for k in d.files}


def _states(d, grasp):
    """The recorded HandStates (None where the runner gave None: NaN in the file)."""
    s = {k: d[f'{grasp}/state/{k}'] for k in ('q', 'qd', 'palm_position', 'palm_orientation',
                                             'touching', 'contact_forces', 'internal_forces',
                                             'sigma', 'e12')}
    pinch = s['e12'].shape[1] == 1
    out = []
    for k in range(len(s['q'])):
        f_int, e12 = s['internal_forces'][k], s['e12'][k]
        if pinch:
            e12 = None if np.isnan(e12).all() else e12[0]
        out.append(HandState(
            q=s['q'][k], qd=s['qd'][k], palm_position=s['palm_position'][k],
            palm_orientation=s['palm_orientation'][k], touching=tuple(s['touching'][k]),
            contact_forces=s['contact_forces'][k],
            internal_forces=None if np.isnan(f_int).all() else f_int,
            sigma=float(s['sigma'][k][0]) if pinch else s['sigma'][k], e12=e12))
    return out


@pytest.mark.parametrize('combo', list(COMBOS))
@pytest.mark.parametrize('grasp', ['pinch', 'tripod', 'five'])
def test_the_compiled_period_equals_the_interpreted_law_on_recorded_states(recorded, grasp,
                                                                           combo):
    d = recorded
    mode, which, kw = COMBOS[combo]
    assert str(d[f'{grasp}/out/{combo}_params']) == repr((mode, which, kw))
    base = f'{grasp}/traj/{which}'
    traj = SkillTrajectory(d[f'{base}/times'], d[f'{base}/means'],
                           [str(n) for n in d[f'{base}/names']])
    times = d[f'{base}/t'] - d[f'{base}/offset']
    ctl = GraspController(traj, KIN, mode, ControllerParams(**kw))
    if mode != 'position':         # the integral as the interpreted law had it then
        ctl.pi.state[:-1] = d[f'{grasp}/out/{combo}_integral_before'].ravel()
        ctl.pi.state[-1] = float(d[f'{grasp}/active_before'])
    expected = {f: d[f'{grasp}/out/{combo}_{f}'] for f in FIELDS + ('saturated', 'integral',
                                                                     'tips')
                if f'{grasp}/out/{combo}_{f}' in d}
    worst = 0.0
    for k, state in enumerate(_states(d, grasp)):
        cmd = ctl.step(times[k], 0.007, state)
        for f in FIELDS:
            if f in expected:
                got = np.asarray(getattr(cmd, f), float)
                np.testing.assert_allclose(got, expected[f][k], rtol=0, atol=1e-9,
                                           err_msg=f'{grasp} {combo} state {k}: {f}')
                worst = max(worst, float(np.abs(got - expected[f][k]).max()))
        assert cmd.saturated == expected['saturated'][k]
        if 'tips' in expected:
            np.testing.assert_allclose(ctl.tips(state), expected['tips'][k], rtol=0, atol=1e-9)
        if mode != 'position':
            np.testing.assert_allclose(ctl.pi.integral, expected['integral'][k], rtol=0,
                                       atol=1e-9)
    assert worst < 1e-9
    # the recorded states cover what the law distinguishes
    touching = d[f'{grasp}/state/touching']
    assert touching.any(axis=1).any() and not touching.any(axis=1).all()
    assert expected['saturated'].any()


def test_the_runner_and_the_node_session_run_the_one_compiled_period(monkeypatch, tmp_path):
    """Every period of an in-process reproduction and of the node's session is one call of
    ``control_period`` (``control_period_packed``, its entry on the controller's packed
    buffers; the runner's pinch periods through ``World.pair_period``, the state read and
    the period in one compiled call), and neither compiles it again (``make setup`` cached
    its types); each controller calls it once when it is built (the cache loaded before the
    first period, not in it)."""
    from graspil_ros.reproduction import pipeline, runner
    from graspil_ros.reproduction.compile import compile_all
    from graspil_ros.reproduction.metrics import MetricParams
    from graspil_ros.reproduction.session import ReproductionSession
    from graspil_ros.sim.world import ObjectParams, World

    compile_all()
    from graspil_ros.sim import kernels as sim_kernels
    signatures = list(kernels.control_period_packed.signatures)
    pair_signatures = list(sim_kernels.pair_period_packed.signatures)
    assert len(signatures) == 1 and len(pair_signatures) == 1
    calls = []
    compiled = kernels.control_period_packed
    pair_period = World.pair_period

    def counted(*args):
        calls.append(args[0])
        return compiled(*args)

    def counted_pair(self, *args):
        calls.append(args[2])
        return pair_period(self, *args)
    monkeypatch.setattr(kernels, 'control_period_packed', counted)
    monkeypatch.setattr(World, 'pair_period', counted_pair)
    demos = pipeline.demonstration_vectors('synthetic', n=2, seed=1)
    model = pipeline.learn(demos, 'tension', n_states=2)
    traj = pipeline.trajectory(model)
    with World(ObjectParams()) as world:
        res = runner.reproduce(traj, ObjectParams(), 'tension', world=world, hold=0.0)
        assert len(calls) == res.steps + 1 > 1000      # + its controller's warm-up call
        calls.clear()
        request = SimpleNamespace(object_radius=0.04, object_mass=0.4, smoothing=0.0)
        world.reset()
        session = ReproductionSession(
            model, model.save(tmp_path / 'm.npz'), request, 'tension', GraspController,
            world.kin, ControllerParams(), MetricParams(), approach_time=0.05, hold_time=0.0,
            start_state=runner.hand_state(world))
        for _ in range(200):
            session.tick(runner.hand_state(world), world.time, world.object_pose()[0])
            world.step([0.0] * 9)
    assert len(calls) == 2 + 200      # the warm-up calls of the skill's and the approach's
    assert list(compiled.signatures) == signatures       # nothing compiled at run time
    assert list(sim_kernels.pair_period_packed.signatures) == pair_signatures


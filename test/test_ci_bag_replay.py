"""CI replays the shipped demonstration bags: learn over DDS, reproduce over DDS.

The learner, the simulator and the controller run as separate processes. The learner
learns the tension skill from ``bags/paper`` (the four demonstrations recorded through the
device -> driver -> mapper -> simulator -> recorder pipeline); the controller reproduces
it against ``hand_sim`` (both in lock-step: one physics step per command, one command per
state, so OS scheduling cannot destabilise the loop); the sphere must be lifted and held at
the learned tension. The skill has 5 states, a departure from the paper's 3 (with 3 the
regression carries the palm below the grasp at the end of the reach and the fingertips
close under the sphere: README, "How close to the paper"); `graspil experiment` runs the
paper's 3.
"""

from pathlib import Path

import pytest

from graspil_interfaces.srv import Learn, Reproduce
from graspil_ros.ros.params import HAND_SIM_LOCKSTEP as LOCKSTEP_PARAMS

pytestmark = pytest.mark.ros

BAGS = Path(__file__).resolve().parents[1] / 'bags' / 'paper'
SIM = LOCKSTEP_PARAMS
N_STATES = 5


def test_shipped_bags_are_learned_and_reproduced_over_dds(ros_graph, tmp_path):
    assert len(list(BAGS.glob('demo_*'))) >= 4, f'{BAGS} must hold the 4 demonstrations'
    models = tmp_path / 'models'
    ros_graph.start('learner', params={'model_directory': str(models)},
                    wait_services=['/learner/learn'])
    ros_graph.start('hand_sim', params=SIM, wait_services=['/hand_sim/reset'])
    ros_graph.start('controller', params={'model_directory': str(models),
                                          'bag_directory': str(tmp_path / 'reproductions'),
                                          'lockstep': True},
                    wait_services=['/controller/reproduce'])

    learned = ros_graph.call(Learn, '/learner/learn', Learn.Request(
        bags=[str(BAGS)], mode='tension', n_states=N_STATES, smoothing=1.0, model_name='ci',
        allow_gaps=True),   # the emulated glove's stream has gaps of a few periods
        timeout=120)
    assert learned.success, learned.message
    assert learned.n_demonstrations >= 4 and learned.n_states == N_STATES

    from graspil_ros.learning import SkillModel
    model = SkillModel.load(learned.model_path)
    sigma_learned = float(model.predict([model.duration_])[0][
        model.dimension_names_.index('sigma')])
    assert sigma_learned > 1.0   # the demonstrations squeezed the sphere

    res = ros_graph.call(Reproduce, '/controller/reproduce', Reproduce.Request(
        model='ci', object_radius=0.04, object_mass=0.40, force_control=True,
        smoothing=0.0), timeout=180)
    assert res.success, res.message                       # lifted and held
    assert res.mean_sigma == pytest.approx(sigma_learned, rel=0.15), res.message
    assert res.max_sigma >= res.mean_sigma
    assert Path(res.bag_path).exists()

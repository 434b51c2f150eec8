"""In-process reproductions per CPU second, beside PyBullet's bare step of the same scene.

Learns the paper's skills from the demonstrations (``bags/paper`` by default, as
``graspil experiment table2``: the tension skill and the motion-only skill, 3 states), then
reproduces each on the demonstrated sphere (0.40 kg, 4.0 cm, mu 1) with
``reproduction.runner.reproduce``: tension ON (the tension skill, equation (5) with the PD
of equation (4)) and OFF (the motion-only skill, PD only), each ``--repeats`` times, best
of N by process CPU time. ``rtf_cpu`` = simulated seconds per CPU second of a whole
reproduction (the controller's period, the state reads, the logging and the world's step).
Beside it, in the same run, sim_bench's floor: PyBullet's bare ``stepSimulation`` of the
same scene for the same number of steps, replaying the reproduction's sleep and wake
events (``floor_rtf_cpu``; ``ratio`` = rtf_cpu / floor_rtf_cpu). Wall-clock figures are
printed too; on a shared machine rely on CPU time and same-run ratios (the load average is
in the JSON). ``--profile``: one more reproduction of each with every stage of the
controller's period and of the world's step timed (``bench/step_profile.py``).

Usage: ``.venv/bin/python bench/reproduce_bench.py [--repeats 3] [--json PATH] [--profile]
[--bags DIR] [--n-states 3]``
"""

import argparse
import json
import os
from pathlib import Path
import sys
import time

# measure this checkout, not whatever copy of the package is installed in the venv
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(Path(__file__).resolve().parent))      # sim_bench, step_profile

from sim_bench import bare_steps  # noqa: E402

from graspil_ros.experiments import _common as common  # noqa: E402
from graspil_ros.reproduction import runner  # noqa: E402
from graspil_ros.sim import World  # noqa: E402

#: the demonstrated sphere (bags/paper)
RADIUS, MASS = 0.040, 0.40
MODES = (('tension ON', 'tension', 'tension'), ('tension OFF', 'position', 'kinematic'))


class _Plan:
    """What :func:`sim_bench.bare_steps` needs: the reproduction's start pose."""

    def __init__(self, palm_position, q_act):
        self.palm_position = tuple(float(v) for v in palm_position)
        self.q_inside = q_act


def one(world, traj, mode, args):
    """Run one reproduction; return (steps, sim s, wall s, cpu s, held, sleep events)."""
    obj = common.sphere(RADIUS, MASS, args.friction)
    c0, t0 = time.process_time(), time.perf_counter()
    res = runner.reproduce(traj, obj, mode=mode, hold=args.hold, world=world,
                           params=common.controller_params(args))
    cpu, wall = time.process_time() - c0, time.perf_counter() - t0
    return (res.steps, res.steps * res.period, wall, cpu, bool(res.metrics.success),
            list(world.sleep_events))


def profile_reproduction(world, traj, mode, args):
    """Profile one reproduction's periods, stage by stage; return the StageProfile."""
    from step_profile import patch_world_step, StageProfile

    from graspil_ros.control import kernels
    from graspil_ros.control.servo import HandServo
    from graspil_ros.control.tension import TensionPI
    from graspil_ros.control.trajectory import TrajectorySampler
    from graspil_ros.reproduction.controller import GraspController
    from graspil_ros.reproduction.fingers import FingerKinematics
    # the controller's stages, of the compiled period (Dec 23 on) or of the interpreted law
    # before it: each timed where the code under test has it
    stages = ((kernels, 'control_period', 'controller: equations (4)-(6), compiled'),
              (TrajectorySampler, 'sample', 'controller: trajectory sample'),
              (HandServo, 'joint_torques', 'controller: PD, equation (4)'),
              (HandServo, 'within_limits', 'controller: q_d within the limits'),
              (FingerKinematics, 'tip_and_columns', 'controller: fingertips, J columns'),
              (TensionPI, 'finger_forces_flat', 'controller: equation (5) PI'),
              (GraspController, '_force_torques', 'controller: J^T F and C^T, rest'),
              (GraspController, 'prepare', 'controller: prepare, rest'),
              (GraspController, 'step', 'controller: state in, saturation, Command'),
              (GraspController, 'period', 'controller: saturation, Command'),
              (GraspController, 'command', 'controller: Command, saturation counts'))
    prof = StageProfile()
    first = [True]

    def period_start(read):          # a period starts with its state read
        def start(*a, **kw):
            if not first[0]:
                prof.end()
            first[0] = False
            prof.start()
            return read(*a, **kw)
        return start
    with prof.active():
        patch_world_step(prof)
        # the state read: the pinch's one compiled read into the controller's arrays with its
        # period (Dec 23 on), else (and for other grasps) runner.hand_state's records
        from graspil_ros.sim.world import World
        if 'pair_period' in World.__dict__:    # the state read and the compiled period
            prof.patch(World, 'pair_period', 'period: state read and compiled law (World.'
                                             'pair_period)')
            World.pair_period = period_start(World.pair_period)
        prof.patch(runner, 'hand_state', 'period: state read (runner.hand_state)')
        runner.hand_state = period_start(runner.hand_state)
        prof.patch(runner, 'thumb_index', 'period: contacts and linkage read')
        for owner, name, stage in stages:
            if name in vars(owner):
                prof.patch(owner, name, stage)
        one(world, traj, mode, args)
        prof.end()
    return prof


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    common.add_learning_arguments(parser)
    parser.add_argument('--repeats', type=int, default=3)
    parser.add_argument('--json', metavar='PATH')
    parser.add_argument('--profile', action='store_true',
                        help="also time every stage of the controller's period and the step")
    args = parser.parse_args(argv)
    demos, trajs = common.learn_trajectories(args, ('tension', 'kinematic'))
    world = World(common.sphere(RADIUS, MASS, args.friction))
    result = {'sphere': {'radius_m': RADIUS, 'mass_kg': MASS, 'friction': args.friction},
              'demonstrations': demos.describe(), 'n_states': args.n_states,
              'repeats': args.repeats, 'modes': {}}
    for label, mode, skill in MODES:
        traj = trajs[skill]
        runs, floors = [], []
        for rep in range(args.repeats):
            steps, sim, wall, cpu, held, events = one(world, traj, mode, args)
            runs.append((wall, cpu))
            ctl = runner.GraspController(traj, world.kin, mode, common.controller_params(args))
            a0, palm_p, _ = ctl.start_posture()
            fw, fc = bare_steps(world, _Plan(palm_p, a0), steps, events)
            floors.append((fw, fc))
            common.say(f'[{label} {rep + 1}/{args.repeats}] {steps} steps ({sim:.2f} s): '
                       f'cpu {cpu:.2f} s (rtf_cpu {sim / cpu:.2f}), wall {wall:.2f} s, '
                       f'held={held}; bare stepSimulation: cpu {fc:.2f} s '
                       f'(rtf_cpu {sim / fc:.1f})')
        best_cpu, best_wall = min(c for _, c in runs), min(w for w, _ in runs)
        floor_cpu, floor_wall = min(c for _, c in floors), min(w for w, _ in floors)
        result['modes'][label] = {
            'steps': steps, 'sim_s': round(sim, 3), 'held': held,
            'rtf_cpu': round(sim / best_cpu, 2), 'rtf': round(sim / best_wall, 2),
            'rtf_cpu_range': [round(sim / max(c for _, c in runs), 2),
                              round(sim / best_cpu, 2)],
            'floor_rtf_cpu': round(sim / floor_cpu, 2), 'floor_rtf': round(sim / floor_wall, 2),
            'ratio': round(floor_cpu / best_cpu, 3),
            'cpu_us_per_step': round(1e6 * best_cpu / steps, 1),
            'floor_cpu_us_per_step': round(1e6 * floor_cpu / steps, 1)}
        if args.profile:
            prof = profile_reproduction(world, traj, mode, args)
            print(prof.text(f"profile: {label}, the controller's period and the step"),
                  flush=True)
            result['modes'][label]['profile'] = prof.as_dict()
    modes = result['modes'].values()
    result['rtf_cpu'] = min(m['rtf_cpu'] for m in modes)        # the slower of the two
    result['ratio'] = min(m['ratio'] for m in modes)
    result['load_average'] = round(os.getloadavg()[0], 2)
    print(json.dumps({k: v for k, v in result.items() if k != 'modes'}
                     | {label: {k: v for k, v in m.items() if k != 'profile'}
                        for label, m in result['modes'].items()}))
    if args.json:
        with open(args.json, 'w') as fh:
            json.dump(result, fh, indent=2)
    world.close()
    return 0


if __name__ == '__main__':
    sys.exit(main())

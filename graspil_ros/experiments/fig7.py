"""Fig. 7: learning per-finger interaction forces vs learning the internal tension.

From the same demonstrations two skills are learned: one on the 14-D vector with each
finger's normal force, one on the paper's 13-D vector with the internal tension sigma.
Each is reproduced on the demonstrated sphere (0.40 kg, 4.0 cm) with its own force
control: per finger, each tracks its own learned force along the line between the fingers
(the forces need not balance); with tension, the virtual-linkage tension is tracked. The
paper finds the first unstable (the object is pushed away and the grasp fails) and the
second stable.
"""

import numpy as np

from graspil_ros.experiments import _common as common
from graspil_ros.reproduction.runner import reproduce

NAME = 'fig7'
HELP = 'Fig. 7: reproduce learned per-finger forces vs learned internal tension'

RADIUS = 0.04
MASS = 0.40


def add_arguments(parser):
    """Register fig7's options."""
    common.add_learning_arguments(parser)


def _entry(result, traj, demos):
    m = result.metrics
    a = result.log.arrays()
    pos = a['object_position']
    shift = np.linalg.norm(pos[:, :2] - pos[0, :2], axis=1)
    learned = traj.means[-1]
    if traj.force_columns is not None:
        learned_force = {'thumb': float(learned[traj.force_columns[0]]),
                         'index': float(learned[traj.force_columns[1]])}
    else:
        learned_force = {'sigma': float(learned[traj.sigma_column])}
    return {
        'success': bool(m.success), 'max_sigma': m.max_sigma, 'mean_sigma': m.mean_sigma,
        'contact_dt': m.contact_dt, 'lifted_m': m.lifted, 'held': bool(m.held),
        'max_object_shift_m': float(shift.max()), 'final_object_shift_m': float(shift[-1]),
        'learned_final': learned_force, 'saturated_steps': m.saturated_steps,
        'reason': m.reason, 'demonstrations': demos.describe(),
    }


def run(args):
    """Learn both skills, reproduce both, print, and write JSON / PNG if asked."""
    common.say('fig7: learning per-finger forces and internal tension from the same '
               'demonstrations')
    demos, trajs = common.learn_trajectories(args, ('fingertip_forces', 'tension'))
    obj = common.sphere(RADIUS, MASS, args.friction)
    results, out = {}, {}
    for mode in ('fingertip_forces', 'tension'):
        common.say(f'reproducing the {mode} skill on r = {RADIUS * 100:.1f} cm, '
                   f'm = {MASS:.2f} kg ...')
        res = reproduce(trajs[mode], obj, mode=mode, hold=args.hold)
        results[mode] = res
        out[mode] = _entry(res, trajs[mode], demos)
    common.say('')
    common.say(f'demonstrations: {demos.describe()}')
    common.say(f'{"learned":<18}{"success":>8}{"max sigma":>11}{"mean sigma":>12}'
               f'{"dT ms":>8}{"lifted cm":>11}{"shift cm":>10}  paper')
    paper = {'fingertip_forces': 'unstable, fails', 'tension': 'stable'}
    for mode, e in out.items():
        common.say(f'{mode:<18}{str(e["success"]):>8}{common.fmt(e["max_sigma"]):>11}'
                   f'{common.fmt(e["mean_sigma"]):>12}'
                   f'{common.fmt(e["contact_dt"], 0, 1e3):>8}'
                   f'{common.fmt(e["lifted_m"], 1, 100):>11}'
                   f'{common.fmt(e["max_object_shift_m"], 1, 100):>10}  {paper[mode]}')
        if e['reason']:
            common.say(f'  {mode}: {e["reason"]}')
    if args.json:
        common.write_json(args.json, out)
    if args.plot:
        plot(results, trajs, args.plot)
    return 0


def plot(results, trajs, path):
    """Write the Fig. 7 figure: sphere path and tension over time, both skills."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 2, figsize=(10, 7))
    for col, mode in enumerate(('fingertip_forces', 'tension')):
        res = results[mode]
        a = res.log.arrays()
        t = a['t']
        pos = a['object_position']
        ax = axes[0, col]
        ax.plot(pos[:, 0] * 100, pos[:, 2] * 100, color='tab:blue')
        ax.plot(pos[0, 0] * 100, pos[0, 2] * 100, 'o', color='tab:blue')
        tips = a['tips']
        for k, (finger, colour) in enumerate((('thumb', 'tab:red'), ('index', 'tab:green'))):
            ax.plot(tips[:, k, 0] * 100, tips[:, k, 2] * 100, color=colour, lw=0.8,
                    label=finger)
            ax.plot(tips[0, k, 0] * 100, tips[0, k, 2] * 100, 'o', color=colour)
        ax.set_title(f'learned {mode}: {"success" if res.metrics.success else "failed"}')
        ax.set_xlabel('x [cm]')
        ax.set_ylabel('z [cm]')
        ax.axis('equal')
        ax.legend(loc='best', fontsize=8)
        ax = axes[1, col]
        ax.plot(t, a['sigma'], label='sigma (measured)')
        nf = a['normal_force']
        ax.plot(t, nf[:, 0], lw=0.8, label='thumb normal force')
        ax.plot(t, nf[:, 1], lw=0.8, label='index normal force')
        sd = a['sigma_desired']
        if mode == 'tension':
            ax.plot(t, sd[:, 0], '--', color='k', label='sigma_d (learned)')
        else:
            ax.plot(t, sd[:, 0], '--', color='tab:orange', label='thumb force (learned)')
            ax.plot(t, sd[:, 1], ':', color='tab:green', label='index force (learned)')
        ax.set_xlabel('t [s]')
        ax.set_ylabel('force [N]')
        ax.legend(loc='best', fontsize=7)
    fig.suptitle('Fig. 7: grasp attempts after learning per-finger forces vs tension')
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    common.say(f'wrote {path}')

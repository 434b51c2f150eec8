"""Fig. 7: learning per-finger interaction forces vs learning the internal tension.

From the same demonstrations two skills are learned: one on the 14-D vector with each
finger's normal force, one on the paper's 13-D vector with the internal tension sigma.
Each is reproduced on the demonstrated sphere (0.40 kg, 4.0 cm) with its own force
control: per finger, each tracks its own learned force along the line between the fingers
(the forces need not balance); with tension, the virtual-linkage tension is tracked. The
paper finds the first unstable (the object is pushed away and the grasp fails) and the
second stable.
"""

import math
from typing import TYPE_CHECKING

import numpy as np

from graspil_ros.experiments import _claims as claims
from graspil_ros.experiments import _common as common
from graspil_ros.hand.layout import ACTUATORS, FINGER_ACTUATORS
from graspil_ros.reproduction.metrics import held_mask
from graspil_ros.reproduction.runner import reproduce

if TYPE_CHECKING:     # for the hints only
    from graspil_ros.reproduction.runner import Reproduction
    from graspil_ros.reproduction.skill import SkillTrajectory

NAME = 'fig7'
HELP = 'Fig. 7: reproduce learned per-finger forces vs learned internal tension'

#: The demonstrated sphere, on which both skills are reproduced.
RADIUS = claims.MASS_RADIUS
MASS = claims.RADIUS_MASS
_COLOURS = ('tab:red', 'tab:green', 'tab:purple', 'tab:brown', 'tab:olive')   # per finger


def add_arguments(parser):
    """Register fig7's options."""
    common.add_learning_arguments(parser)
    common.add_f_int_argument(parser)
    parser.add_argument('--imbalance', type=float, nargs='*', default=[], metavar='N',
                        help='a departure, labelled as such: also reproduce the per-finger '
                             'skill with the learned index force raised by N newton at the '
                             'hold (the paper: "the index finger has a higher desired '
                             'internal force than the thumb"); default none')


def with_imbalance(traj, delta):
    """Return a copy of a per-finger trajectory whose index force is scaled up by delta N.

    The whole index force profile is scaled so that its final (hold) value rises by
    ``delta``; everything else is the learned skill.
    """
    from graspil_ros.reproduction.skill import SkillTrajectory

    means = traj.means.copy()
    col = traj.force_columns[1]
    final = max(float(means[-1, col]), 1e-6)
    means[:, col] *= (final + delta) / final
    return SkillTrajectory(traj.times, means, traj.names, traj.smoothing, traj.model_id)


def _finger_actuators(fingers):
    """Per finger of ``fingers``: the indices of its actuators in ACTUATORS."""
    return [[ACTUATORS.index(a) for a in FINGER_ACTUATORS[f]] for f in fingers]


def _rate(t, y, t0, t1):
    """(y(t1) - y(t0)) / (t1 - t0) on the recorded rows nearest to t0 and t1; NaN if empty."""
    i0, i1 = (min(int(np.searchsorted(t, v)), len(t) - 1) for v in (t0, t1))
    if i1 <= i0:
        return math.nan
    return float((y[i1] - y[i0]) / (t[i1] - t[i0]))


def summary(result: 'Reproduction', traj: 'SkillTrajectory', window: float = 1.0) -> dict:
    """Return the Fig. 7 entry of one reproduction (plain data, JSON-ready).

    ``result``: :func:`graspil_ros.reproduction.runner.reproduce`'s; ``traj`` its
    trajectory (the hold starts at its end, ``traj.duration`` s). Besides the metrics: the
    integral terms of equation (5) per finger (k_i times the integral along the finger's
    push, N) at the start of the hold and at the end, and their index-minus-thumb gap with
    its rate over the hold's first and last halves (N/s; :func:`_claims.winds_apart`);
    when the sphere stopped being held (both fingers on it and it between them, the
    metrics' test per recorded row; None if held at the end); and over the last
    ``window`` s per finger what bounds the force law: the share of recorded rows with one
    of its motors saturated, the mean magnitudes of its force-law and servo torques (N m,
    over its actuators) and its normal force (N), with the sphere's height above its rest
    and its sideways shift (m).
    """
    m = result.metrics
    a = result.log.arrays()
    pos = a['object_position']
    shift = np.linalg.norm(pos[:, :2] - pos[0, :2], axis=1)
    learned = traj.means[-1]
    fingers = traj.grasp.fingers
    if traj.force_columns is not None:
        learned_force = {f: float(learned[c]) for f, c in zip(fingers, traj.force_columns)}
    elif len(traj.sigma_columns) == 1:
        learned_force = {'sigma': float(learned[traj.sigma_columns[0]])}
    else:
        learned_force = {f'sigma {name}': float(learned[c])
                         for name, c in zip(traj.grasp.link_names, traj.sigma_columns)}
    ts, t = a['ts'], a['t']           # the recorded rows (every 5th control period); all
    end = float(ts[-1])
    hold0 = min(float(ts[0]) + float(traj.duration), end)
    last = ts >= end - window
    err = a['sigma_desired'] - a['force_actual']
    integral = a['integral_force']
    i_hold = min(int(np.searchsorted(ts, hold0)), len(ts) - 1)
    gap = integral[:, 1] - integral[:, 0]             # the second finger's minus the thumb's
    middle = 0.5 * (hold0 + end)
    rows = np.minimum(np.searchsorted(t, ts), len(t) - 1)
    held = held_mask(pos, a['tips'], result.obj.radius,
                     np.asarray(a['touching'], bool)[rows])
    lost_at = None
    if held.any() and not held[-1]:
        lost_at = float(ts[int(np.flatnonzero(held)[-1]) + 1])
    tau_p, tau_f, u = a['tau_p'], a['tau_f'], a['u']
    saturated = np.abs(tau_p + tau_f) > np.abs(u) + 1e-9
    bound = {}
    for k, (finger, idx) in enumerate(zip(fingers, _finger_actuators(fingers))):
        bound[finger] = {
            'saturated_share': float(np.mean(np.any(saturated[last][:, idx], axis=1))),
            'force_torque_Nm': float(np.mean(np.linalg.norm(tau_f[last][:, idx], axis=1))),
            'servo_torque_Nm': float(np.mean(np.linalg.norm(tau_p[last][:, idx], axis=1))),
            'normal_force_N': float(np.mean(a['normal_force'][last, k]))}
    out = {
        'success': bool(m.success), 'max_sigma': m.max_sigma, 'mean_sigma': m.mean_sigma,
        'contact_dt': m.contact_dt, 'lifted_m': m.lifted, 'held': bool(m.held),
        'max_object_shift_m': float(shift.max()), 'final_object_shift_m': float(shift[-1]),
        'learned_final': learned_force, 'saturated_steps': m.saturated_steps,
        'hold_start_s': hold0, 'end_s': end,
        'hold_tracking_error_N': {f: float(np.mean(err[last, k]))
                                  for k, f in enumerate(fingers)},
        'final_integral_force_N': {f: float(integral[-1, k]) for k, f in enumerate(fingers)},
        'integral_force_N': {finger: {'start': float(integral[i_hold, k]),
                                      'end': float(integral[-1, k]),
                                      'max_abs': float(np.max(np.abs(integral[:, k])))}
                             for k, finger in enumerate(fingers)},
        'integral_gap': {'hold_start': float(gap[i_hold]), 'end': float(gap[-1]),
                         'rate_first': _rate(ts, gap, hold0, middle),
                         'rate_last': _rate(ts, gap, middle, end)},
        'lost_at_s': lost_at, 'held_at_end': bool(held[-1]),
        'last_window_s': window, 'bound': bound,
        'sphere_height_m': float(pos[-1, 2] - result.log.object_rest[2]),
        'reason': m.reason,
    }
    if m.max_sigma_links is not None:         # a grasp of more than one link: each link's
        out.update(grasp=traj.grasp.name, links=list(traj.grasp.link_names),
                   max_sigma_links=list(m.max_sigma_links),
                   mean_sigma_links=list(m.mean_sigma_links))
    return out


def demonstrated_imbalance(demos, names):
    """Per demonstration: mean (index - thumb) normal force over its last second, N.

    ``names``: the dimensions of the per-finger vector (the fingertip_forces skill's).
    """
    thumb, index = 1 + names.index('force_thumb'), 1 + names.index('force_index')
    out = []
    for d in demos.vectors('fingertip_forces'):
        hold = d[:, 0] >= d[-1, 0] - 1.0
        out.append(float(np.mean(d[hold, index] - d[hold, thumb])))
    return out


def run_law(args, trajs, demos, obj, law):
    """Reproduce both skills (and any imbalance) under one law; return (out, results).

    ``law``: a :class:`graspil_ros.experiments._common.Law`.
    """
    label, integral_limit = law.label, law.integral_limit
    gains = common.controller_params(args, law)
    results, out = {}, {}
    for mode in ('fingertip_forces', 'tension'):
        common.say(f'[{label}] reproducing the {mode} skill on r = {RADIUS * 100:.1f} cm, '
                   f'm = {MASS:.2f} kg ...')
        res = reproduce(trajs[mode], obj, mode=mode, hold=args.hold, params=gains)
        results[mode] = res
        out[mode] = dict(summary(res, trajs[mode]), demonstrations=demos.describe())
    sweep = []
    for delta in args.imbalance or ():
        common.say(f'[{label}, departure] the fingertip_forces skill with the index force '
                   f'raised by {delta:g} N ...')
        res = reproduce(with_imbalance(trajs['fingertip_forces'], delta), obj,
                        mode='fingertip_forces', hold=args.hold, params=gains)
        e = summary(res, with_imbalance(trajs['fingertip_forces'], delta))
        sweep.append({'index_extra_N': delta, **{k: e[k] for k in (
            'success', 'max_sigma', 'mean_sigma', 'max_object_shift_m', 'lifted_m',
            'hold_tracking_error_N', 'final_integral_force_N', 'reason')}})
    out['fingertip_forces']['imbalance_sweep'] = sweep
    common.say('')
    clamp = ('none (equation (5) as written)' if integral_limit is None
             else f'+-{integral_limit:g} N s')
    common.say(f'{label}: integral clamp {clamp}; f_int,a: {law.f_int}')
    common.say(f'{"learned":<18}{"success":>8}{"max sigma":>11}{"mean sigma":>12}'
               f'{"dT ms":>8}{"lifted cm":>11}{"shift cm":>10}  paper')
    paper = {'fingertip_forces': 'unstable, fails', 'tension': 'stable'}
    for mode in ('fingertip_forces', 'tension'):
        e = out[mode]
        common.say(f'{mode:<18}{str(e["success"]):>8}{common.fmt(e["max_sigma"]):>11}'
                   f'{common.fmt(e["mean_sigma"]):>12}'
                   f'{common.fmt(e["contact_dt"], 0, 1e3):>8}'
                   f'{common.fmt(e["lifted_m"], 1, 100):>11}'
                   f'{common.fmt(e["max_object_shift_m"], 1, 100):>10}  {paper[mode]}')
        for line in describe(e, mode):
            common.say(f'  {line}')
    for row in sweep:
        common.say(f'  departure: index force +{row["index_extra_N"]:g} N: '
                   f'{"success" if row["success"] else "failed"}, max sigma '
                   f'{common.fmt(row["max_sigma"])} N, shift '
                   f'{common.fmt(row["max_object_shift_m"], 1, 100)} cm, integral force at '
                   'the end ' + ', '.join(f'{f} {v:+.2f} N' for f, v in
                                          row['final_integral_force_N'].items())
                   + (f'; {row["reason"]}' if row['reason'] else ''))
    for c in claims.fig7_claims(out):
        common.say(f'  [{"yes" if c["holds"] else " no"}] {c["claim"]}: {c["detail"]}')
    return out, results


def describe(e: dict, mode: str) -> list:
    """Lines saying what one :func:`summary` entry measured: forces, integrals, bounds."""
    err, integ, gap = e['hold_tracking_error_N'], e['integral_force_N'], e['integral_gap']
    w = e['last_window_s']
    fingers = list(err)
    lines = [f'{mode}: force error over the last {w:g} s '
             + ', '.join(f'{f} {v:+.3f} N' for f, v in err.items()),
             f"{mode}: integral term (k_i * integral) from the hold's start "
             f'(t = {e["hold_start_s"]:.2f} s) to the end (t = {e["end_s"]:.2f} s): '
             + ', '.join(f'{f} {i["start"]:+.2f} -> {i["end"]:+.2f} N' for f, i in integ.items())
             + f'; {fingers[1]} - {fingers[0]} gap {gap["rate_first"]:+.3f} N/s over the '
             f'hold\'s first half, {gap["rate_last"]:+.3f} N/s over its last',
             f'{mode}: sphere ' + ('held at the end' if e['held_at_end'] else
                                   f'lost at t = {e["lost_at_s"]:.2f} s'
                                   if e['lost_at_s'] is not None else 'never held')
             + f', {e["sphere_height_m"] * 100:.1f} cm above its rest, shifted '
             f'{e["final_object_shift_m"] * 100:.1f} cm sideways']
    for finger, b in e['bound'].items():
        lines.append(f'{mode}: {finger} over the last {w:g} s: motors saturated '
                     f'{b["saturated_share"] * 100:.0f} % of the time, force-law torque '
                     f'{b["force_torque_Nm"]:.3f} N m against the servo\'s '
                     f'{b["servo_torque_Nm"]:.3f} N m, normal force {b["normal_force_N"]:.2f} N')
    if 'links' in e:
        lines.append(f'{mode}: per link, max / mean sigma: ' + ', '.join(
            f'{n} {common.fmt(a)} / {common.fmt(b)} N' for n, a, b in zip(
                e['links'], e['max_sigma_links'], e['mean_sigma_links'])))
    if e['reason']:
        lines.append(f'{mode}: {e["reason"]}')
    return lines


def run(args):
    """Learn both skills, reproduce both under each law, print, write JSON / PNG if asked."""
    common.say('fig7: learning per-finger forces and internal tension from the same '
               'demonstrations')
    demos, trajs = common.learn_trajectories(args, ('fingertip_forces', 'tension'))
    obj = common.sphere(RADIUS, MASS, args.friction)
    ff = trajs['fingertip_forces']
    imbalance = demonstrated_imbalance(demos, ff.names)
    learned = ff.means[:, ff.force_columns[1]] - ff.means[:, ff.force_columns[0]]
    common.say(f'demonstrations: {demos.describe()}')
    common.say('demonstrated index - thumb normal force over the last 1 s, per '
               'demonstration: ' + ', '.join(f'{v:+.3f} N' for v in imbalance))
    common.say(f'learned index - thumb force: at the end {learned[-1]:+.3f} N, range '
               f'{learned.min():+.3f} .. {learned.max():+.3f} N')
    data = {'demonstrated_index_minus_thumb_N': imbalance,
            'learned_index_minus_thumb_final_N': float(learned[-1]), 'runs': []}
    first = None
    for law in common.runs(args):
        label = law.label
        out, results = run_law(args, trajs, demos, obj, law)
        data['runs'].append({'label': label, 'params': common.params_block(args, demos, law),
                             **out})
        if first is None:
            first = results, label
        if args.plot and law.integral_limit is not None:
            root, dot, ext = args.plot.rpartition('.')
            plot(results, trajs, f'{root}_clamped.{ext}' if dot else f'{args.plot}_clamped',
                 label)
        if args.plot and law.f_int != common.PAPER_F_INT:
            root, dot, ext = args.plot.rpartition('.')
            tag = law.f_int.replace(' ', '_')
            plot(results, trajs, f'{root}_{tag}.{ext}' if dot else f'{args.plot}_{tag}', label)
    if args.json:
        common.write_json(args.json, data)
    if args.plot:
        plot(first[0], trajs, args.plot, f'{first[1]}: equation (5) as written, no clamp')
    return 0


def plot(results, trajs, path, label=''):
    """Write the Fig. 7 figure: both skills side by side, over time per finger.

    Rows: the paths of the sphere and fingertips (x-z); per finger the desired force,
    equation (5)'s f_int,a and the measured normal force; the integral terms; each
    finger's force-law and servo torques (magnitude over its actuators, motor saturation
    marked); the sphere's displacement (sideways and height above its rest). A dotted line
    marks the hold's start, a red one when the sphere stopped being held.
    """
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(5, 2, figsize=(11, 17))
    for col, mode in enumerate(('fingertip_forces', 'tension')):
        res = results[mode]
        e = summary(res, trajs[mode])
        a = res.log.arrays()
        pos, ts = a['object_position'], a['ts']
        ax = axes[0, col]
        ax.plot(pos[:, 0] * 100, pos[:, 2] * 100, color='tab:blue', label='sphere')
        ax.plot(pos[0, 0] * 100, pos[0, 2] * 100, 'o', color='tab:blue')
        tips = a['tips']
        fingers = trajs[mode].grasp.fingers
        for k, (finger, colour) in enumerate(zip(fingers, _COLOURS)):
            ax.plot(tips[:, k, 0] * 100, tips[:, k, 2] * 100, color=colour, lw=0.8,
                    label=finger)
            ax.plot(tips[0, k, 0] * 100, tips[0, k, 2] * 100, 'o', color=colour)
        ax.set_title(f'learned {mode}: {"success" if res.metrics.success else "failed"}')
        ax.set_xlabel('x [cm]')
        ax.set_ylabel('z [cm]')
        ax.axis('equal')
        ax.legend(loc='best', fontsize=8)
        ax = axes[1, col]
        for k, (finger, c) in enumerate(zip(fingers, _COLOURS)):
            ax.plot(ts, a['sigma_desired'][:, k], '--', color=c, label=f'{finger}: desired')
            ax.plot(ts, a['force_actual'][:, k], color=c, label=f'{finger}: f_int,a')
            ax.plot(ts, a['normal_force'][:, k], ':', color=c, lw=0.8,
                    label=f'{finger}: normal force')
        ax.set_ylabel('force [N]')
        ax = axes[2, col]
        for k, (finger, c) in enumerate(zip(fingers, _COLOURS)):
            ax.plot(ts, a['integral_force'][:, k], color=c, label=f'{finger}: k_i * integral')
        ax.set_ylabel('integral term [N]')
        ax = axes[3, col]
        saturated = np.abs(a['tau_p'] + a['tau_f']) > np.abs(a['u']) + 1e-9
        for finger, idx, c in zip(fingers, _finger_actuators(fingers), _COLOURS):
            ax.plot(ts, np.linalg.norm(a['tau_f'][:, idx], axis=1), color=c,
                    label=f'{finger}: force law |tau_f|')
            ax.plot(ts, np.linalg.norm(a['tau_p'][:, idx], axis=1), '--', color=c,
                    label=f'{finger}: servo |tau_p|')
            sat = np.any(saturated[:, idx], axis=1)
            if sat.any():
                ax.plot(ts[sat], np.zeros(int(sat.sum())), '|', color=c, ms=8,
                        label=f'{finger}: a motor saturated')
        ax.set_ylabel('torque [N m]')
        ax = axes[4, col]
        ax.plot(ts, np.linalg.norm(pos[:, :2] - pos[0, :2], axis=1) * 100, color='tab:blue',
                label='sideways shift')
        ax.plot(ts, (pos[:, 2] - res.log.object_rest[2]) * 100, color='tab:purple',
                label='height above rest')
        ax.set_ylabel('sphere displacement [cm]')
        for ax in axes[1:, col]:
            ax.axvline(e['hold_start_s'], color='k', ls=':', lw=0.8)
            if e['lost_at_s'] is not None:
                ax.axvline(e['lost_at_s'], color='r', lw=0.8)
            ax.set_xlabel('t [s]')
            ax.legend(loc='best', fontsize=7)
            ax.grid(alpha=0.3)
    # the label on a line of its own: a long one clipped the title's single line
    fig.suptitle('Fig. 7: grasp attempts after learning per-finger forces vs tension'
                 + (f'\n{label}' if label else '') + '\n(dotted: the hold starts; red: the '
                 'sphere is no longer held)')
    fig.tight_layout(rect=(0.0, 0.0, 1.0, 0.97 if label else 0.98))
    fig.savefig(path, dpi=100)
    plt.close(fig)
    common.say(f'wrote {path}')

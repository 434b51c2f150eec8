"""The paper's claims as a replication: Table II and Fig. 7 over N independent sets.

Each set is four demonstrations: fresh seeded draws of the one operator model recorded
in-process as ``--demos simulated`` does (set i: seed SEED + i, so set i is what
``graspil experiment table2 --demos simulated --seed SEED+i`` learns from), or one
directory of recorded bags per set (``--bags DIR...``). From each set the three skills
(tension, motion only, per-finger forces) are learned for every state count; Table II (18
attempts) and Fig. 7 (the per-finger skill; the tension skill's run is Table II's ON
attempt on the demonstrated sphere) are reproduced with the paper's law: equation (5) with
f_int,a from the virtual linkage, no clamp. Every claim of ``_claims`` is judged on every
set and state count, and reported as "held in k of N sets" with its 95 % Wilson interval;
every Table II cell as its median and quartiles over the sets beside the paper's value.

``--start-heights`` adds the reach study (issue 23 item 3): the sets are drawn again with
the operator's palm starting that high above the sphere (the same seeds: the same people
at every height), and every claim is reported per height and state count. The operator's
own reach (the default) is unchanged by it.

The recordings and reproductions are independent tasks (``_engine``): every local core by
default, ``--cluster ADDRESS`` on a Dask cluster, ``--jobs 1`` in this process; the
result does not depend on where they ran (tested).
"""

import argparse
import math
import time
from typing import Callable, Sequence

import numpy as np

from graspil_ros.experiments import _claims as claims
from graspil_ros.experiments import _common as common
from graspil_ros.experiments import _engine as engine
from graspil_ros.experiments import fig7, table2
from graspil_ros.hand.layout import grasp_type, GRASPS, PINCH

NAME = 'replicate'
HELP = "the paper's claims over N independent demonstration sets (k of N, Wilson intervals)"

#: The skills learned from every set: ON, OFF and Fig. 7's per-finger skill.
MODES = ('tension', 'kinematic', 'fingertip_forces')


def add_arguments(parser):
    """Register replicate's options."""
    parser.add_argument('--sets', type=int, default=10,
                        help='independent demonstration sets (default: 10)')
    parser.add_argument('--states', type=int, nargs='+', default=[3, 5], metavar='N',
                        help="HMM state counts to learn each set with (default: 3 5; the "
                             "paper's is 3)")
    parser.add_argument('--seed', type=int, default=0,
                        help='set i is drawn with seed SEED + i (default: 0)')
    parser.add_argument('--bags', nargs='+', metavar='DIR', default=None,
                        help='recorded sets instead of simulated draws: one directory of '
                             'demonstration bags per set (--sets is then their number)')
    parser.add_argument('--strict-bags', action='store_true',
                        help='refuse a bag with a gap (default: bridge it, recorded in params)')
    parser.add_argument('--n-demos', type=int, default=4,
                        help='demonstrations per simulated set (default: 4, as the paper)')
    parser.add_argument('--start-heights', type=float, nargs='+', metavar='M', default=None,
                        help="the reach study: draw the sets with the operator's palm "
                             'starting M m above the sphere (e.g. 0.10 0.15 0.20 0.25 0.30); '
                             "default: the operator's own reach")
    parser.add_argument('--masses', type=float, nargs='+', default=list(claims.MASSES),
                        metavar='KG', help="masses of the mass sweep (default: the paper's)")
    parser.add_argument('--radii', type=float, nargs='+', default=list(claims.RADII),
                        metavar='M', help="radii of the radius sweep (default: the paper's)")
    parser.add_argument('--slip-force', type=float, default=None, metavar='N',
                        help='the slip force the simulated operators know, N (default: '
                             'measured once, by bisection, in this process and given to '
                             'every set; the operator model measures it so)')
    parser.add_argument('--grasp', choices=list(GRASPS), default=PINCH.name,
                        help="grasp demonstrated and reproduced (default: pinch, the paper's; "
                             'another grasp is judged per virtual link)')
    common.add_setting_arguments(parser)
    common.add_engine_arguments(parser)


class Study:
    """What one replication runs (plain settings; see the module docstring).

    ``start_heights``: ``(None,)`` for the operator's own reach, else heights in m.
    ``scale`` < 1 shortens the simulated demonstrations (quick tests; a departure).
    """

    def __init__(self, sets: int = 10, states: Sequence[int] = (3, 5), seed: int = 0,
                 bags: Sequence[str] | None = None, n_demos: int = 4,
                 start_heights: Sequence[float | None] = (None,),
                 masses: Sequence[float] = claims.MASSES, radii: Sequence[float] = claims.RADII,
                 smoothing: float = 1.0, friction: float = common.FRICTION, hold: float = 1.5,
                 gains: dict | None = None, scale: float = 1.0, strict_bags: bool = False,
                 grasp: str = PINCH.name, slip_n: float | None = None) -> None:
        self.bags = list(bags) if bags else None
        self.sets = len(self.bags) if self.bags else int(sets)
        self.states = [int(n) for n in states]
        self.seed, self.n_demos = int(seed), int(n_demos)
        self.start_heights = list(start_heights) if start_heights else [None]
        self.masses, self.radii = list(masses), list(radii)
        self.smoothing, self.friction, self.hold = float(smoothing), float(friction), float(hold)
        self.gains = gains or {}
        self.scale, self.strict_bags = float(scale), bool(strict_bags)
        self.grasp = grasp_type(grasp).name
        self.slip_n = None if slip_n is None else float(slip_n)
        if self.slip_n is not None and not self.slip_n > 0:
            raise ValueError(f'the slip force is a force > 0 N, got {slip_n}')
        if self.sets < 1 or not self.states or min(self.states) < 1:
            raise ValueError('a study needs at least 1 set and state counts >= 1')
        if self.bags and self.start_heights != [None]:
            raise ValueError('--start-heights draws simulated sets; it cannot go with --bags')
        if any(h is not None and not 0.0 < h <= 1.0 for h in self.start_heights):
            raise ValueError('start heights are m above the sphere, in (0, 1]')

    @classmethod
    def from_args(cls, args: argparse.Namespace) -> 'Study':
        """Build a study from replicate's options."""
        d = common.controller_params(args)
        return cls(sets=args.sets, states=args.states, seed=args.seed, bags=args.bags,
                   n_demos=args.n_demos, start_heights=args.start_heights or [None],
                   masses=args.masses, radii=args.radii, smoothing=args.smoothing,
                   friction=args.friction, hold=args.hold, strict_bags=args.strict_bags,
                   gains=common.params_payload(d), grasp=getattr(args, 'grasp', PINCH.name),
                   slip_n=getattr(args, 'slip_force', None))

    @property
    def grid(self) -> list:
        """Table II's attempts of this study."""
        return claims.attempts(self.masses, self.radii)

    @property
    def grouping(self) -> tuple:
        """The keys a claim is counted per: the state count, and the start height if swept."""
        return ('n_states',) if self.start_heights == [None] else ('start_height_m',
                                                                    'n_states')

    def describe(self) -> dict:
        """JSON-ready settings of the study."""
        return {'sets': self.sets, 'states': self.states, 'seed': self.seed,
                'source': 'bags' if self.bags else 'simulated', 'bags': self.bags,
                'n_demos': self.n_demos, 'start_heights_m': self.start_heights,
                'masses_kg': self.masses, 'radii_m': self.radii, 'hold_s': self.hold,
                'grasp': self.grasp,
                'demo_scale': self.scale, 'attempts_per_run': len(self.grid) + 1}


# -- the tasks (module-level: they run in worker processes) ----------------------------------
def _learn_set(spec):
    """Task: record (or load) one set, learn every skill per state count; plain data."""
    from graspil_ros.reproduction import pipeline

    cpu, wall = time.process_time(), time.monotonic()
    lines = []
    grasp = grasp_type(spec['grasp'])
    if spec['bags']:
        demos = pipeline.demonstration_vectors('bags', spec['bags'], progress=lines.append,
                                               allow_gaps=not spec['strict_bags'], grasp=grasp)
    else:
        demos = pipeline.demonstration_vectors('simulated', n=spec['n_demos'],
                                               seed=spec['seed'], progress=lines.append,
                                               scale=spec['scale'], grasp=grasp,
                                               start_height=spec['start_height'],
                                               slip_n=spec['slip_n'])
    trajectories, palm = {}, {}
    for n in spec['states']:
        trajectories[str(n)] = {}
        for mode in MODES:
            model = pipeline.learn(demos, mode, n_states=n, smoothing=spec['smoothing'])
            traj = pipeline.trajectory(model, model_id=f'{mode}-set{spec["set"]}-{n}')
            trajectories[str(n)][mode] = common.trajectory_payload(traj)
            if mode == 'tension':
                palm[str(n)] = palm_descent(model, traj, demos.vectors(mode),
                                            spec['smoothing'])
    return {'demonstrations': demos.describe(), 'count': demos.count,
            'bridged': [x for x in lines if 'bridged by interpolation' in x],
            'imbalance_N': fig7.demonstrated_imbalance(
                demos, trajectories[str(spec['states'][0])]['fingertip_forces']['names']),
            'palm': palm,
            'trajectories': trajectories,
            'cpu_s': time.process_time() - cpu, 'wall_s': time.monotonic() - wall}


def palm_descent(model: 'object', traj: 'object', demos: Sequence[np.ndarray],
                 smoothing: float = 1.0) -> dict:
    """Where the learned palm goes lowest against the demonstrations, and why (plain data).

    ``model``: a fitted SkillModel, ``traj`` its trajectory, ``demos`` the ``(T, 1 + D)``
    arrays it learned from (same columns). Returns the learned palm's lowest height and
    its time, each demonstration's lowest palm height and start height (m), the
    ``overshoot_m`` (the demonstrations' lowest minus the learned lowest: > 0 when the
    regression goes below every demonstration), and the Gaussian with the largest GMR
    weight h at the learned lowest point: its temporal mean and standard deviation (s),
    its weight, and its linear regression's slope of the palm height (m/s; x_ik of
    section III-B).
    """
    from graspil_ros.learning import gmr

    col = traj.names.index('palm_z')
    z = traj.means[:, col]
    k = int(np.argmin(z))
    t_min = float(traj.times[k])
    means, covars = np.asarray(model.gmm_means_), np.asarray(model.gmm_covars_)
    h = gmr.weights(np.array([t_min]), means, covars, smoothing)[0]
    g = int(np.argmax(h))
    zi = 1 + col                       # the model's columns: time, then the dimensions
    demo_min = [float(np.min(d[:, zi])) for d in demos]
    return {'learned_min_z_m': float(z[k]), 'learned_min_t_s': t_min,
            'demo_min_z_m': demo_min, 'demo_start_z_m': [float(d[0, zi]) for d in demos],
            'overshoot_m': float(min(demo_min) - z[k]),
            'gaussian': {'index': g, 'weight': float(h[g]), 't_mean_s': float(means[g, 0]),
                         't_sd_s': float(np.sqrt(covars[g, 0, 0])),
                         'slope_z_m_per_s': float(covars[g, zi, 0] / covars[g, 0, 0])}}


def _reproduce(job):
    """Task: one reproduction; its Table II row and, if asked, its Fig. 7 entry."""
    cpu, wall = time.process_time(), time.monotonic()
    traj = common.trajectory_from_payload(job['trajectory'])
    res = table2.reproduce_attempt(traj, job['mass'], job['radius'], job['force_control'],
                                   job['friction'], job['hold'],
                                   common.params_from_payload(job['gains']), mode=job['mode'])
    row = table2.row(res, job['force_control'], traj.grasp)
    out = {'row': {**{k: v for k, v in row.items() if not k.startswith('_')},
                   'reason': row['_reason']}}
    if job['fig7']:
        out['fig7'] = fig7.summary(res, traj)
    out.update(cpu_s=time.process_time() - cpu, wall_s=time.monotonic() - wall)
    return out


# -- the study -------------------------------------------------------------------------------
class _Progress:
    """Sets done, reproductions done and the time left, from the measured throughput."""

    def __init__(self, sets, learn_tasks, reproductions, say):
        self.sets, self.learn_tasks, self.reproductions = sets, learn_tasks, reproductions
        self.say = say
        self.start = time.monotonic()
        self.last = -math.inf
        self.sets_done = self.learned = self.reproduced = 0
        self.learn_cpu, self.rep_cpu = [], []

    def left(self):
        elapsed = time.monotonic() - self.start
        done = sum(self.learn_cpu) + sum(self.rep_cpu)
        if not done or not self.rep_cpu:
            return math.nan
        per_learn = np.mean(self.learn_cpu) if self.learn_cpu else 0.0
        todo = ((self.learn_tasks - self.learned) * per_learn
                + (self.reproductions - self.reproduced) * np.mean(self.rep_cpu))
        return todo / (done / elapsed)

    def update(self, set_finished=False):
        now = time.monotonic()
        if not set_finished and now - self.last < 10.0 and self.reproduced < self.reproductions:
            return
        self.last = now
        left = self.left()
        self.say(f'  sets done {self.sets_done}/{self.sets}, reproductions '
                 f'{self.reproduced}/{self.reproductions}, elapsed {now - self.start:.0f} s, '
                 'time left ' + ('?' if not math.isfinite(left) else f'~{left:.0f} s'))


def _jobs(study, trajectories):
    """Return one set and state count's reproduction jobs: Table II's grid, then Fig. 7's."""
    demonstrated = (claims.RADIUS_MASS, claims.MASS_RADIUS)
    out = []
    for m, r, fc in study.grid:
        out.append({'mass': m, 'radius': r, 'force_control': fc, 'table2': True,
                    'mode': 'tension' if fc else 'position',
                    'skill': 'tension' if fc else 'kinematic',
                    'fig7': fc and (m, r) == demonstrated})
    out.append({'mass': demonstrated[0], 'radius': demonstrated[1], 'force_control': True,
                'table2': False, 'mode': 'fingertip_forces', 'skill': 'fingertip_forces',
                'fig7': True})
    if not any(j['fig7'] and j['mode'] == 'tension' for j in out):
        out.append({'mass': demonstrated[0], 'radius': demonstrated[1],
                    'force_control': True, 'table2': False, 'mode': 'tension',
                    'skill': 'tension', 'fig7': True})
    for j in out:
        j.update(trajectory=trajectories[j.pop('skill')], friction=study.friction,
                 hold=study.hold, gains=study.gains)
    return out


def _run_params(study, n_states, seed, start_height, learned):
    """Return the JSON ``params`` of one set's run at ``n_states`` (``params_block``'s)."""
    args = argparse.Namespace(
        n_states=n_states, n_demos=study.n_demos, demos='bags' if study.bags else 'simulated',
        friction=study.friction, smoothing=study.smoothing, hold=study.hold, seed=seed,
        grasp=study.grasp,
        **{k: study.gains.get(k, getattr(common.ControllerParams(), k))
           for k in ('kp', 'kd', 'force_gain', 'ki')})
    demos = argparse.Namespace(count=learned['count'], bridged=learned['bridged'],
                               describe=lambda: learned['demonstrations'])
    params = common.params_block(args, demos, common.Law('paper'))
    params['start_height_m'] = start_height
    if start_height is not None:
        params['departures'].append(f'palm start {start_height * 100:g} cm above the sphere '
                                    "(the reach study; the operator's own: 22 +- 2 cm)")
    if study.scale != 1.0:
        params['departures'].append(f'demonstrations {study.scale:g} x as long (quick test)')
    params['demo_scale'] = study.scale
    return params


def operator_slip_force(config: Study, say: Callable[[str], None] = common.say) -> tuple:
    """Return the slip force the simulated operators know, and how it was got.

    The operator model measures it (:func:`~graspil_ros.reproduction.demonstrate.slip_force`:
    a bisection of practised lifts, about fifty seconds); a study measures it once, here,
    and gives that value to every set's recording task instead of each worker measuring
    it again. ``(None, ...)`` for recorded sets. The second item is the JSON's
    ``study.slip_force``: ``{'slip_n', 'source', 'wall_s'}``.
    """
    start, cpu = time.monotonic(), time.process_time()
    if config.bags:
        return None, {'slip_n': None, 'source': 'recorded sets (their operators)',
                      'wall_s': 0.0, 'cpu_s': 0.0}
    if config.slip_n is not None:
        return config.slip_n, {'slip_n': config.slip_n, 'source': 'given (--slip-force)',
                               'wall_s': 0.0, 'cpu_s': 0.0}
    from graspil_ros.reproduction.demonstrate import DEMO_OBJECT, slip_force

    say("  measuring the operator's slip force once (bisection of practised lifts), for "
        'every set')
    value = slip_force(DEMO_OBJECT, grasp=grasp_type(config.grasp))
    wall = time.monotonic() - start
    say(f'  slip force {value:.3f} N ({wall:.0f} s)')
    return value, {'slip_n': value, 'source': "measured once in the study's process "
                   '(demonstrate.slip_force, bisection) and given to every set',
                   'wall_s': wall, 'cpu_s': time.process_time() - cpu}


def study(config: Study, run: 'engine.Engine', say: Callable[[str], None] = common.say,
          checkpoint: Callable[[dict], None] | None = None) -> dict:
    """Run ``config`` on the open engine ``run``; return the result (JSON-ready).

    Keys: ``study`` (settings), ``claims`` (:func:`_claims.tally` per state count, and
    start height if swept), ``cells`` (:func:`_claims.cell_stats`), ``sets`` (every set's
    demonstrations and, per state count, params, Table II rows, Fig. 7 entries and
    claims), ``timing`` (wall and CPU time per kind of task). Everything but ``timing``
    is the same wherever the tasks ran. ``checkpoint(result)``, if given, is called each
    time a set is done (all but the last) with the result over the sets done so far
    (``study.partial`` True, ``study.sets`` and ``sets_done`` their number).
    """
    wall0, cpu0 = time.monotonic(), time.process_time()
    slip_n, slip = operator_slip_force(config, say)
    heights = config.start_heights
    keys = [(h, i) for h in heights for i in range(config.sets)]
    per_run = len(_jobs(config, dict.fromkeys(MODES)))
    progress = _Progress(len(keys), len(keys), len(keys) * len(config.states) * per_run, say)
    learned, results, left = {}, {}, {}
    for h, i in keys:
        run.submit(_learn_set, {
            'set': i, 'seed': config.seed + i, 'start_height': h, 'n_demos': config.n_demos,
            'bags': config.bags[i] if config.bags else None, 'strict_bags': config.strict_bags,
            'scale': config.scale, 'states': config.states, 'smoothing': config.smoothing,
            'grasp': config.grasp, 'slip_n': slip_n},
            ('learn', h, i))
    done = []

    def result(keys_done):
        return _assemble(config, keys_done, learned, results, dict(slip), run, wall0, cpu0,
                         partial=len(keys_done) < len(keys))
    for tag, out in run.results():
        if tag[0] == 'learn':
            _, h, i = tag
            learned[h, i] = {k: v for k, v in out.items() if k != 'trajectories'}
            progress.learned += 1
            progress.learn_cpu.append(out['cpu_s'])
            say(f'  set {i}{"" if h is None else f" (start {h * 100:g} cm)"}: '
                f'{out["demonstrations"]}; learned {len(config.states) * len(MODES)} skills '
                f'in {out["wall_s"]:.0f} s')
            left[h, i] = len(config.states) * per_run
            for n in config.states:
                for j, job in enumerate(_jobs(config, out['trajectories'][str(n)])):
                    # a learned set's reproductions before the next set's learning: the
                    # sets finish one after another (each checkpoint has whole sets)
                    run.submit(_reproduce, job, ('rep', h, i, n, j), priority=1)
            continue
        _, h, i, n, j = tag
        results[h, i, n, j] = out
        progress.reproduced += 1
        progress.rep_cpu.append(out['cpu_s'])
        left[h, i] -= 1
        if not left[h, i]:
            progress.sets_done += 1
            done.append((h, i))
            if checkpoint is not None and len(done) < len(keys):
                checkpoint(result([k for k in keys if k in done]))
        progress.update(set_finished=not left[h, i])
    return result(keys)


def _assemble(config, keys, learned, results, slip, run, wall0, cpu0, partial=False):
    """Return the study's result (see :func:`study`) over the sets ``keys`` that are done."""
    sets, outcomes, tables = [], [], []
    for h, i in keys:
        entry = {'set': i, 'seed': config.seed + i, 'start_height_m': h, **{
            k: learned[h, i][k] for k in ('demonstrations', 'count', 'imbalance_N')},
            'runs': []}
        palm = learned[h, i]['palm']
        for n in config.states:
            jobs = _jobs(config, dict.fromkeys(MODES))
            outs = [results[h, i, n, j] for j in range(len(jobs))]
            rows = [o['row'] for job, o in zip(jobs, outs) if job['table2']]
            f7 = {job['mode']: o['fig7'] for job, o in zip(jobs, outs) if job['fig7']}
            judged = claims.table2_claims_of_grasp(rows) + claims.fig7_claims(f7)
            group = {'n_states': n, 'start_height_m': h}
            entry['runs'].append({'n_states': n, 'params': _run_params(
                config, n, config.seed + i, h, learned[h, i]), 'palm': palm[str(n)],
                'rows': rows, 'fig7': f7, 'claims': judged})
            outcomes.append({**group, 'claims': judged})
            tables.append({**group, 'rows': rows})
        sets.append(entry)
    rep_cpu = [o['cpu_s'] for o in results.values()]
    learn_cpu = [v['cpu_s'] for v in learned.values()]
    wall = time.monotonic() - wall0
    cpu_total = float(sum(rep_cpu) + sum(learn_cpu))
    driver = time.process_time() - cpu0
    serial = slip.pop('cpu_s')                 # the slip force: one process, before the rest
    timing = {'wall_s': wall, 'where': run.where, 'workers': run.workers,
              'driver_cpu_s': driver,
              'slip_force': {'wall_s': slip.pop('wall_s'), 'cpu_s': serial},
              'learn': {'tasks': len(learn_cpu), 'cpu_s': float(sum(learn_cpu)),
                        'cpu_s_median': float(np.median(learn_cpu))},
              'reproductions': {'tasks': len(rep_cpu), 'cpu_s': float(sum(rep_cpu)),
                                'cpu_s_median': float(np.median(rep_cpu)),
                                'cpu_s_range': [float(min(rep_cpu)), float(max(rep_cpu))]},
              'task_cpu_s': cpu_total,
              'cpu_s_on_2_cores': serial + (cpu_total + (
                  driver - serial if run.workers > 1 else 0.0)) / 2.0}
    study = {**config.describe(), 'slip_force': slip}
    if partial:                     # a checkpoint: the sets done so far, said so
        study.update(partial=True, sets_done=len(keys))
        study['sets'] = len(keys)
    return {'study': study,
            'claims': claims.tally(outcomes, config.grouping),
            'cells': claims.cell_stats(tables, config.grouping),
            'palm': palm_summary(sets), 'sets': sets, 'timing': timing}


def palm_summary(sets: list) -> list:
    """Per start height and state count: the learned palm's descent over the sets.

    Medians and quartiles over the sets of :func:`palm_descent`'s overshoot, the learned
    lowest palm height, the demonstrations' lowest, and the dominant Gaussian's temporal
    standard deviation and palm-height slope there.
    """
    groups = {}
    for s in sets:
        for r in s['runs']:
            groups.setdefault((s['start_height_m'], r['n_states']), []).append(r['palm'])
    out = []
    quartiles = claims.quartiles
    for (h, n), palms in groups.items():
        out.append({'start_height_m': h, 'n_states': n, 'sets': len(palms),
                    'below_every_demonstration': sum(p['overshoot_m'] > 0 for p in palms),
                    'overshoot_m': quartiles([p['overshoot_m'] for p in palms]),
                    'learned_min_z_m': quartiles([p['learned_min_z_m'] for p in palms]),
                    'demo_min_z_m': quartiles([min(p['demo_min_z_m']) for p in palms]),
                    'demo_start_z_m': quartiles([float(np.mean(p['demo_start_z_m']))
                                                 for p in palms]),
                    'gaussian_t_sd_s': quartiles([p['gaussian']['t_sd_s'] for p in palms]),
                    'gaussian_slope_z_m_per_s': quartiles(
                        [p['gaussian']['slope_z_m_per_s'] for p in palms])})
    return out


def print_palm(result: dict, say: Callable[[str], None] = common.say) -> None:
    """Print the learned palm's descent against the demonstrations, per group."""
    say('')
    say('The learned palm (tension skill) against the demonstrations: median over the sets '
        '(quartiles), cm')
    for p in result['palm']:
        o, g = p['overshoot_m'], p['gaussian_slope_z_m_per_s']
        say(('' if p['start_height_m'] is None else
             f'  start {p["start_height_m"] * 100:g} cm above the sphere,')
            + f'  {p["n_states"]} states: lowest learned palm '
            f'{p["learned_min_z_m"]["median"] * 100:.1f} cm, demonstrations\' lowest '
            f'{p["demo_min_z_m"]["median"] * 100:.1f} cm: below every demonstration by '
            f'{o["median"] * 100:+.1f} ({o["q1"] * 100:+.1f} to {o["q3"] * 100:+.1f}) in '
            f'{p["below_every_demonstration"]}/{p["sets"]} sets; the Gaussian there spans '
            f'sd {p["gaussian_t_sd_s"]["median"]:.2f} s, palm slope '
            f'{g["median"] * 100:+.1f} cm/s')


# -- reporting -------------------------------------------------------------------------------
def _interval(c):
    if not c['n']:
        return 'not run'
    lo, hi = c['interval']
    return f'{c["k"]}/{c["n"]} [{lo:.2f}-{hi:.2f}]'


def print_claims(result: dict, say: Callable[[str], None] = common.say) -> None:
    """Print the claims x (start height,) state count table of k/N with Wilson intervals."""
    by = {}
    for c in result['claims']:
        by.setdefault(c.get('start_height_m'), {}).setdefault(c['claim'], {})[
            c['n_states']] = c
    states = result['study']['states']
    n = result['study']['sets']
    for h, table in by.items():
        say('')
        say(f"The paper's claims, held in k of N = {n} sets [95 % Wilson interval]"
            + ('' if h is None else f'; palm starting {h * 100:g} cm above the sphere'))
        width = max(len(c) for c in table)
        say(f'{"claim":<{width}} | ' + ' | '.join(f'{f"{s} states":>17}' for s in states))
        for claim, per in table.items():
            say(f'{claim:<{width}} | ' + ' | '.join(
                f'{_interval(per[s]) if s in per else "-":>17}' for s in states))


def print_cells(result: dict, say: Callable[[str], None] = common.say) -> None:
    """Print every Table II cell: median [q1, q3] over the sets beside the paper's value."""
    rows = {}
    for c in result['cells']:
        if c.get('start_height_m') is not None:
            continue
        rows.setdefault((c['n_states'], c['mass_kg'], c['radius_m']), {})[
            (c['force_control'], c['column'])] = c

    def cell(c):
        if c is None:
            return '-'
        paper = '-*' if c['paper'] is None else f'{c["paper"]:g}'
        if c['median'] is None:
            return f'-* ({c["held"]}/{c["n"]} held) [{paper}]'
        return (f'{c["median"]:.2f} ({c["q1"]:.2f}-{c["q3"]:.2f}; {c["held"]}/{c["n"]} '
                f'held) [{paper}]')
    last = None
    for (n, m, r), per in sorted(rows.items()):
        if n != last:
            say('')
            say(f'Table II over the sets, {n} states: median (quartiles; attempts held) '
                '[paper]; sigma over the held attempts, Delta T where both touched')
            last = n
        for fc in (True, False):
            say(f'  {m:.2f} kg, {r * 100:.1f} cm, {"ON " if fc else "OFF"}: ' + ' | '.join(
                f'{col} {cell(per.get((fc, col)))}' for col in claims.COLUMNS))


def print_timing(result: dict, say: Callable[[str], None] = common.say) -> None:
    """Print where the study ran and what it cost."""
    t = result['timing']
    rep = t['reproductions']
    say('')
    say(f'ran on {t["where"]}: {t["wall_s"]:.0f} s wall; task CPU {t["task_cpu_s"]:.0f} s '
        f'({t["learn"]["tasks"]} recordings + learning {t["learn"]["cpu_s"]:.0f} s, '
        f'{rep["tasks"]} reproductions {rep["cpu_s"]:.0f} s, median {rep["cpu_s_median"]:.2f} '
        f's each, range {rep["cpu_s_range"][0]:.2f}-{rep["cpu_s_range"][1]:.2f} s), this '
        f'process (the scheduler) {t["driver_cpu_s"]:.0f} s; on 2 unloaded cores the tasks '
        f'and the scheduler take about {t["cpu_s_on_2_cores"]:.0f} s')


def plot(result: dict, path: str) -> list:
    """Write the claims x state-count table of k/N and the cells' distributions.

    The table of k/N goes to ``path``; per start height, the Table II cells' distributions
    over the sets against the paper to ``<path>_cells[_<height>].png``. Returns the paths
    written.
    """
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    written = []
    states = result['study']['states']
    heights = result['study']['start_heights_m']
    names = list(dict.fromkeys(c['claim'] for c in result['claims']))
    by = {(c.get('start_height_m'), c['claim'], c['n_states']): c for c in result['claims']}
    cols = [(h, s) for h in heights for s in states]
    share = np.full((len(names), len(cols)), np.nan)
    fig, ax = plt.subplots(figsize=(3.2 + 1.35 * len(cols), 0.9 + 0.48 * len(names)))
    for i, claim in enumerate(names):
        for j, (h, s) in enumerate(cols):
            c = by.get((h, claim, s))
            if c is None or not c['n']:
                ax.text(j, i, 'not run', ha='center', va='center', fontsize=7, color='grey')
                continue
            share[i, j] = c['k'] / c['n']
            lo, hi = c['interval']
            ax.text(j, i, f'{c["k"]}/{c["n"]}\n[{lo:.2f}, {hi:.2f}]', ha='center',
                    va='center', fontsize=7)
    ax.imshow(share, cmap='RdYlGn', vmin=0, vmax=1, aspect='auto')
    ax.set_yticks(range(len(names)), names, fontsize=8)
    ax.set_xticks(range(len(cols)), [f'{s} states' if h is None else
                                     f'{h * 100:g} cm\n{s} states' for h, s in cols],
                  fontsize=8)
    fig.suptitle(f"The paper's claims: held in k of N = {result['study']['sets']} "
                 f'{result["study"]["source"]} sets [95 % Wilson interval]', fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    written.append(path)
    root, dot, ext = path.rpartition('.')
    root, ext = (root, ext) if dot else (path, 'png')
    for h in heights:
        cells = [c for c in result['cells'] if c.get('start_height_m') == h]
        out = f'{root}_cells.{ext}' if h is None else f'{root}_cells_{h * 100:g}cm.{ext}'
        _plot_cells(cells, states, out, result, h)
        written.append(out)
    for p in written:
        common.say(f'wrote {p}')
    return written


def _plot_cells(cells, states, path, result, height):
    """Box plots of every Table II cell over the sets, the paper's value as a star."""
    import matplotlib.pyplot as plt

    sets = {}
    for s in result['sets']:
        if s['start_height_m'] != height:
            continue
        for r in s['runs']:
            for row in r['rows']:
                sets.setdefault((r['n_states'], row['force_control'], row['mass_kg'],
                                 row['radius_m']), []).append(row)
    fig, axes = plt.subplots(3, 2, figsize=(13, 11))
    sweeps = (('mass_kg', [(m, claims.MASS_RADIUS) for m in result['study']['masses_kg']],
               'mass [kg] (r = 4.0 cm)'),
              ('radius_m', [(claims.RADIUS_MASS, r) for r in result['study']['radii_m']],
               'radius [cm] (m = 0.40 kg)'))
    groups = [(n, fc) for n in states for fc in (True, False)]
    width = 0.8 / len(groups)
    colours = plt.get_cmap('tab10')
    for col, (key, spheres, xlabel) in enumerate(sweeps):
        for row_i, column in enumerate(claims.COLUMNS):
            ax = axes[row_i, col]
            for g, (n, fc) in enumerate(groups):
                for x, (m, r) in enumerate(spheres):
                    values = claims.cell_values(sets.get((n, fc, m, r), []), column)
                    pos = x - 0.4 + width * (g + 0.5)
                    colour = colours(g)
                    if values:
                        ax.boxplot([values], positions=[pos], widths=width * 0.8,
                                   patch_artist=True, showfliers=True,
                                   boxprops={'facecolor': colour, 'alpha': 0.5},
                                   medianprops={'color': 'k'})
                    held = sum(bool(x['success']) for x in sets.get((n, fc, m, r), []))
                    ax.text(pos, 0.01, f'{held}', transform=ax.get_xaxis_transform(),
                            ha='center', fontsize=6, color=colour)
                    if x == 0:
                        ax.plot([], [], 's', color=colour, alpha=0.5,
                                label=f'{n} states, {"ON" if fc else "OFF"}')
            for x, (m, r) in enumerate(spheres):
                for fc, marker in ((True, '*'), (False, 'X')):
                    p = claims.paper_value(m, r, fc, column)
                    if p is not None:
                        ax.plot(x, p, marker, color='k', ms=9, mfc='gold' if fc else 'w',
                                label=(f'paper {"ON" if fc else "OFF"}' if x == 0 else None))
            ax.set_xticks(range(len(spheres)), [f'{m:.2f}' if key == 'mass_kg'
                                                else f'{r * 100:.1f}' for m, r in spheres])
            ax.set_xlabel(xlabel)
            ax.set_ylabel({'max_sigma': 'max sigma [N]', 'mean_sigma': 'mean sigma [N]',
                           'dt_ms': 'Delta T [ms]'}[column])
            ax.grid(alpha=0.3)
            if row_i == 0 and col == 0:
                ax.legend(fontsize=7, ncol=2)
    n = result['study']['sets']
    fig.suptitle(f'Table II over {n} sets' + ('' if height is None else
                                             f', palm starting {height * 100:g} cm above')
                 + ': boxes = quartiles (sigma of held attempts, Delta T where both touched;'
                 '\nnumbers at the bottom = attempts held); the paper as stars (ON) and '
                 'crosses (OFF)', fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def _write_partial(path, result):
    """Write a checkpoint of the study (the sets done so far) to ``path``."""
    common.say(f'  checkpoint: the {result["study"]["sets_done"]} sets done so far')
    common.write_json(path, result)


def run(args):
    """Run the study the options describe; print the claims and cells; write JSON / PNG."""
    try:
        config = Study.from_args(args)
    except ValueError as error:
        return common.fail(str(error))
    last = config.seed + config.sets - 1
    source = (f'{config.sets} recorded sets ({", ".join(config.bags)})' if config.bags else
              f'{config.sets} simulated sets (seeds {config.seed}-{last})')
    heights = ('' if config.start_heights == [None] else
               ', palm start heights ' + ', '.join(f'{h * 100:g}' for h in config.start_heights)
               + ' cm above the sphere')
    with engine.Engine(args.jobs, args.cluster) as run_on:
        common.say(f'replicate: {source}{heights}, {", ".join(map(str, config.states))} '
                   f'states, {len(config.grid)} Table II attempts + Fig. 7 per set and state '
                   f'count, on {run_on.where}')
        result = study(config, run_on, checkpoint=(
            None if not args.json else lambda part: _write_partial(args.json, part)))
    print_claims(result)
    print_cells(result)
    print_palm(result)
    print_timing(result)
    if args.json:
        common.write_json(args.json, result)
    if args.plot:
        plot(result, args.plot)
    return 0

"""Shared parts of the reproduction experiments (fig7, table2): learning and reporting."""

import dataclasses
import json
import math
from pathlib import Path
import sys
import time
from typing import NamedTuple

from graspil_ros.hand.layout import grasp_type, GRASPS, PINCH
from graspil_ros.reproduction import pipeline
from graspil_ros.reproduction.controller import ControllerParams, F_INT_CHOICES
from graspil_ros.reproduction.skill import SkillTrajectory
from graspil_ros.sim.bounds import ObjectParams

#: Fingertip-sphere static friction of every sphere (demonstrations and reproductions): the
#: paper's sphere's, ``ObjectParams().friction`` (sim/bounds.py says why that value),
#: the simulator's default too. Chosen once, for every cell; never adjusted to an outcome.
FRICTION = ObjectParams().friction

#: The paper's grasp skill (section VI-A): three states/Gaussians.
N_STATES = 3

#: Equation (5)'s actual force f_int,a: "the actual static internal force" (section IV).
PAPER_F_INT = ControllerParams().f_int


def add_learning_arguments(parser):
    """Register the options every reproduction experiment shares."""
    parser.add_argument('--demos', choices=pipeline.SOURCES, default='auto',
                        help='demonstration source: auto = bags/ if it holds bags, else '
                             'scripted demonstrations in the simulator')
    parser.add_argument('--grasp', choices=list(GRASPS), default=PINCH.name,
                        help="grasp type demonstrated and reproduced (default: pinch, the "
                             "paper's; tripod and five learn and control every virtual link's "
                             'tension, equation (5) over n contacts)')
    parser.add_argument('--bags', default=None, metavar='DIR',
                        help='directory of demonstration bags (default: bags/paper, the '
                             "paper's four demonstrations; bags/<grasp> for another grasp)")
    parser.add_argument('--strict-bags', action='store_true',
                        help='refuse a bag with a gap longer than a few periods of a topic '
                             '(default: bridge it by interpolation and print every bridged '
                             "span; the shipped bags' operator stream has some)")
    parser.add_argument('--n-demos', type=int, default=4,
                        help='simulated demonstrations to record (default: 4, as the paper)')
    parser.add_argument('--n-states', type=int, default=N_STATES,
                        help=f"HMM states (default: {N_STATES}, the paper's)")
    parser.add_argument('--seed', type=int, default=0, help='seed of the demonstrations')
    add_setting_arguments(parser)
    parser.add_argument('--integral-limit', type=float, default=None, metavar='NS',
                        help='clamp each integral of equation (5) at +-NS N s (anti-windup; '
                             'default: none, as the paper). Given, the experiment runs the '
                             "paper's law first and the clamped law as a second, labelled run")


def add_setting_arguments(parser):
    """Register the learning and reproduction settings: smoothing, friction, hold, gains."""
    parser.add_argument('--smoothing', type=float, default=1.0,
                        help='GMR smoothing factor epsilon (default: 1.0)')
    parser.add_argument('--friction', type=float, default=FRICTION,
                        help=f'fingertip-sphere static friction (default: {FRICTION}, the '
                             "paper's sphere's; ObjectParams in sim/bounds.py says why)")
    parser.add_argument('--hold', type=float, default=1.5,
                        help='s of hold after the learned trajectory (default: 1.5)')
    d = ControllerParams()
    for name, help_text in (('kp', "PD K_p of the grasp's fingers (the others: half), N m/rad"),
                            ('kd', 'PD K_d of every finger, N m s/rad'),
                            ('force_gain', 'P gain on the internal-force error (eq. 5: 1)'),
                            ('ki', 'integral gain of equation (5), 1/s')):
        parser.add_argument(f'--{name.replace("_", "-")}', type=float,
                            default=getattr(d, name),
                            help=f'{help_text} (default: {getattr(d, name)}, as the node)')


def add_engine_arguments(parser):
    """Register ``--jobs`` and ``--cluster``: where independent tasks run (``_engine``)."""
    parser.add_argument('--jobs', type=int, default=None, metavar='N',
                        help='local worker processes (default: every core of this machine; '
                             '1 = everything in this process)')
    parser.add_argument('--cluster', metavar='ADDRESS', default=None,
                        help='run the tasks on the existing Dask scheduler at ADDRESS '
                             '(e.g. tcp://host:8786; its workers need this graspil_ros '
                             'installed) instead of local processes')


class Law(NamedTuple):
    """One labelled control law of an experiment: equation (5) as written, or a departure.

    ``integral_limit``: None = no clamp (equation (5)); ``f_int``: what equation (5)
    compares the desired forces with (``ControllerParams.f_int``; the paper's is the
    virtual linkage).
    """

    label: str
    integral_limit: float | None = None
    f_int: str = PAPER_F_INT


def add_f_int_argument(parser):
    """Register ``--f-int`` (fig7): a departure from f_int,a, run beside the paper's law."""
    parser.add_argument('--f-int', choices=[c.replace(' ', '-') for c in F_INT_CHOICES
                                            if c != PAPER_F_INT], default=None,
                        help="also run equation (5) with this actual force in place of the "
                             "paper's f_int,a (the virtual linkage's internal forces, "
                             "section IV): per-finger = each finger's own measured force "
                             "along e12; a second, labelled run beside the paper's")


def controller_params(args, law=None):
    """Return the ControllerParams the options and ``law`` (a :class:`Law`) ask for.

    The rest as the node defaults; no ``law``: equation (5) as written (no clamp, f_int,a
    from the virtual linkage).
    """
    law = law or Law('paper')
    return ControllerParams(kp=args.kp, kd=args.kd, kp_rest=args.kp / 2, kd_rest=args.kd,
                            force_gain=args.force_gain, ki=args.ki,
                            integral_limit=law.integral_limit, f_int=law.f_int)


def departures(args):
    """Return the settings of ``args`` that differ from the paper's (a list of text)."""
    d = ControllerParams()
    out = []
    if args.n_states != N_STATES:
        out.append(f'{args.n_states} states (paper: {N_STATES})')
    if getattr(args, 'n_demos', 4) != 4 and args.demos != 'bags':
        out.append(f'{args.n_demos} demonstrations (paper: 4)')
    if args.friction != FRICTION:
        out.append(f'friction {args.friction:g} (chosen: {FRICTION:g})')
    if args.force_gain != 1.0:
        out.append(f'force gain {args.force_gain:g} (equation (5): 1)')
    for name in ('kp', 'kd', 'ki'):
        if getattr(args, name) != getattr(d, name):
            out.append(f'{name} {getattr(args, name):g} (default {getattr(d, name):g})')
    return out


def runs(args):
    """Return the labelled control laws (:class:`Law`) to run, the paper's first.

    The configuration asked for, then each departure of equation (5) asked for (a clamp,
    another f_int), one each. The first run is labelled ``paper`` when every setting is the
    paper's (or the chosen value where the paper gives none), else ``departure: ...``
    naming what differs.
    """
    moved = departures(args)
    base = 'paper' if not moved else 'departure: ' + ', '.join(moved)
    prefix = 'departure' if not moved else base
    out = [Law(base)]
    if args.integral_limit is not None:
        out.append(Law(f'{prefix}: anti-windup {args.integral_limit:g} N s',
                       integral_limit=args.integral_limit))
    f_int = getattr(args, 'f_int', None)
    if f_int is not None:
        out.append(Law(f'{prefix}: f_int {f_int} (equation (5): {PAPER_F_INT})', f_int=f_int))
    return out


def params_block(args, demos, law=None):
    """Return the settings of one run (``law``: a :class:`Law`), for the JSON ``"params"``."""
    law = law or Law('paper')
    g = controller_params(args, law)
    moved = departures(args)
    if law.integral_limit is not None:
        moved.append(f'integral clamp {law.integral_limit:g} N s (equation (5): none)')
    if law.f_int != PAPER_F_INT:
        moved.append(f'f_int {law.f_int} (equation (5): {PAPER_F_INT})')
    grasp = grasp_of(args)
    extra = {} if grasp == PINCH else {'grasp': grasp.name, 'links': list(grasp.link_names)}
    return {**extra, 'departures': moved,
            'n_states': args.n_states, 'n_demos_used': demos.count, 'demonstrations':
            demos.describe(), 'smoothing': args.smoothing, 'friction': args.friction,
            'hold_s': args.hold, 'kp': g.kp, 'kd': g.kd, 'kp_rest': g.kp_rest,
            'kd_rest': g.kd_rest, 'force_gain': g.force_gain, 'ki': g.ki,
            'integral_limit': law.integral_limit, 'f_int': law.f_int, 'seed': args.seed,
            'bridged': list(getattr(demos, 'bridged', [])),
            'angles': "operator's (/hand_sim/joint_targets)"}


def grasp_of(args):
    """Return the :class:`~graspil_ros.hand.layout.GraspType` ``--grasp`` names."""
    return grasp_type(getattr(args, 'grasp', PINCH.name))


def bags_dir(args):
    """Return the bag directory: ``--bags``, else bags/paper (pinch) or bags/<grasp>."""
    if args.bags:
        return args.bags
    grasp = grasp_of(args)
    return 'bags/paper' if grasp == PINCH else f'bags/{grasp.name}'


def say(text):
    """Print a progress line at once."""
    print(text, flush=True)


def learn_trajectories(args, modes):
    """Record/load the demonstrations once, learn one model per mode; return both."""
    start = time.monotonic()
    bridged = []

    def progress(text):
        if 'bridged by interpolation' in text:
            bridged.append(text)
        say(f'  {text}')
    demos = pipeline.demonstration_vectors(args.demos, bags_dir(args), args.n_demos,
                                           args.seed, progress=progress,
                                           allow_gaps=not args.strict_bags,
                                           grasp=grasp_of(args))
    say(f'demonstrations: {demos.describe()}')
    out = {}
    demos.bridged = bridged          # filled while each mode's bags load
    for mode in modes:
        model = pipeline.learn(demos, mode, n_states=args.n_states, smoothing=args.smoothing)
        out[mode] = pipeline.trajectory(model, model_id=f'{mode}-{args.seed}')
        say(f'learned {mode}: {model.n_states_} states, log-likelihood '
            f'{model.log_likelihood_:.1f}, duration {model.duration_:.2f} s')
    say(f'learning took {time.monotonic() - start:.1f} s')
    return demos, out


def params_payload(params: ControllerParams | None) -> dict | None:
    """Plain data of controller parameters, to send to a task (None stays None)."""
    return None if params is None else dataclasses.asdict(params)


def params_from_payload(payload: dict | None) -> ControllerParams | None:
    """Inverse of :func:`params_payload`."""
    if payload is None:
        return None
    data = dict(payload)
    if data.get('torque_limits') is not None:
        data['torque_limits'] = tuple(data['torque_limits'])
    return ControllerParams(**data)


def trajectory_payload(traj):
    """Plain arrays of a trajectory, to send to a worker process."""
    return {'times': traj.times.tolist(), 'means': traj.means.tolist(),
            'names': traj.names, 'smoothing': traj.smoothing, 'model_id': traj.model_id}


def trajectory_from_payload(payload):
    """Inverse of :func:`trajectory_payload`."""
    return SkillTrajectory(**payload)


def sphere(radius, mass, friction):
    """Return the ObjectParams of an experiment's sphere."""
    return ObjectParams(radius=radius, mass=mass, friction=friction)


def clean(value):
    """JSON-ready value: NaN and inf become null."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: clean(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [clean(v) for v in value]
    return value


def write_json(path, data):
    """Write ``data`` as JSON (NaN as null) to ``path``."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(clean(data), indent=2) + '\n')
    say(f'wrote {path}')


def fmt(value, digits=2, scale=1.0):
    """Format a number for a table ('-' for NaN/None)."""
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return '-'
    return f'{value * scale:.{digits}f}'


def fail(text):
    """Print an error to stderr; return exit code 2."""
    print(f'error: {text}', file=sys.stderr)
    return 2

"""Table II: internal tension and fingertip synchrony with and without force control.

One skill is learned from the demonstrations with the internal tension (13-D) and one
from motion only (12-D, the same demonstrations without sigma). Each is reproduced on
spheres of mass 0.24 ... 0.56 kg at radius 4.0 cm and radius 3.6 ... 6.0 cm at 0.40 kg:
force control ON = the tension skill with PD + PI tension control, OFF = the motion-only
skill with PD position control. The paper's table lists the demonstrated sphere (0.40 kg,
4.0 cm) in both sweeps; it is one attempt per force control here (18 attempts). The
attempts run as independent tasks (``_engine``: every local core by default, or a Dask
cluster), one simulator per worker; the paper's values and the claims the table is judged
by are ``_claims``.
"""

import os
import time
from typing import Callable, Sequence, TYPE_CHECKING

from graspil_ros.experiments import _claims as claims
from graspil_ros.experiments import _common as common
from graspil_ros.experiments import _engine as engine

if TYPE_CHECKING:     # for the hints only
    from graspil_ros.hand.layout import GraspType
    from graspil_ros.reproduction.controller import ControllerParams
    from graspil_ros.reproduction.runner import Reproduction

NAME = 'table2'
HELP = 'Table II: tension and Delta T with force control ON/OFF over masses and radii'

MASSES, RADII = claims.MASSES, claims.RADII
MASS_RADIUS, RADIUS_MASS = claims.MASS_RADIUS, claims.RADIUS_MASS
PAPER_MASS, PAPER_RADIUS = claims.PAPER_MASS, claims.PAPER_RADIUS


def add_arguments(parser):
    """Register table2's options."""
    common.add_learning_arguments(parser)
    common.add_engine_arguments(parser)


def attempts(masses: Sequence[float] = MASSES, radii: Sequence[float] = RADII) -> list:
    """Return Table II's ``(mass, radius, force_control)`` attempts (:func:`_claims.attempts`)."""
    return claims.attempts(masses, radii)


def row(result: 'Reproduction', force_control: bool, grasp: 'GraspType | None' = None) -> dict:
    """Return the Table II row of one reproduction (plain data; ``_reason``: why it failed).

    A grasp of more than one link (``grasp``, the trajectory's) adds ``grasp``, ``links``,
    ``max_sigma_links`` and ``mean_sigma_links`` (N per link); the pinch's row is as it was.
    """
    m = result.metrics
    out = {'mass_kg': result.obj.mass, 'radius_m': result.obj.radius,
           'force_control': bool(force_control), 'max_sigma': m.max_sigma,
           'mean_sigma': m.mean_sigma, 'dt_ms': m.contact_dt * 1e3,
           'success': bool(m.success), '_reason': m.reason, '_wall': result.wall_time,
           '_saturated': m.saturated_steps}
    if m.max_sigma_links is not None and grasp is not None:
        out.update(grasp=grasp.name, links=list(grasp.link_names),
                   max_sigma_links=list(m.max_sigma_links),
                   mean_sigma_links=list(m.mean_sigma_links))
    return out


def reproduce_attempt(trajectory: 'object', mass: float, radius: float, force_control: bool,
                      friction: float, hold: float, gains: 'ControllerParams | None' = None,
                      mode: str | None = None) -> 'Reproduction':
    """Reproduce one attempt on this worker's World (made on first use, then reused).

    ``mode``: the control mode (default ``tension`` with force control, else
    ``position``). A reused World gives the same outcomes as a fresh one, not always
    the same last digits (~1e-6 relative in late torques, measured: docs/control.md).
    """
    from graspil_ros.reproduction.runner import reproduce
    from graspil_ros.sim.world import World

    obj = common.sphere(radius, mass, friction)
    world = engine.worker_cache('world', lambda: World(obj))
    mode = mode or ('tension' if force_control else 'position')
    return reproduce(trajectory, obj, mode=mode, hold=hold, world=world, params=gains)


def _attempt(job):
    """Task: one attempt from plain data; return its row."""
    mass, radius, fc, payload, friction, hold, gains = (
        job['mass'], job['radius'], job['force_control'], job['trajectory'],
        job['friction'], job['hold'], job['gains'])
    traj = common.trajectory_from_payload(payload)
    cpu = time.process_time()
    res = reproduce_attempt(traj, mass, radius, fc, friction, hold,
                            common.params_from_payload(gains))
    cpu = time.process_time() - cpu
    return dict(row(res, fc, traj.grasp), _cpu=cpu, _sim=res.steps * res.period)


def run_attempts(trajs: dict, friction: float, hold: float, run: 'engine.Engine',
                 progress: Callable[[str], None] = common.say,
                 gains: 'ControllerParams | None' = None, grid: Sequence | None = None) -> list:
    """Run every attempt of ``grid`` (default :func:`attempts`); return the rows in its order.

    ``trajs``: ``{'tension': ..., 'kinematic': ...}`` trajectories (ON, OFF). The attempts
    run where the open :class:`_engine.Engine` ``run`` runs tasks.
    """
    payload = {True: common.trajectory_payload(trajs['tension']),
               False: common.trajectory_payload(trajs['kinematic'])}
    grid = list(grid or attempts())
    rows = [None] * len(grid)
    start = time.monotonic()
    for i, (m, r, fc) in enumerate(grid):
        run.submit(_attempt, {'mass': m, 'radius': r, 'force_control': fc,
                              'trajectory': payload[fc], 'friction': friction, 'hold': hold,
                              'gains': common.params_payload(gains)}, i)
    for done, (i, out) in enumerate(run.results(), 1):
        rows[i] = out
        progress(f'  [{done:2d}/{len(grid)}] m = {out["mass_kg"]:.2f} kg, '
                 f'r = {out["radius_m"] * 100:.1f} cm, force control '
                 f'{"ON " if out["force_control"] else "OFF"}: '
                 f'{"success" if out["success"] else "failed"}, max sigma '
                 f'{common.fmt(out["max_sigma"])} N ({out["_wall"]:.1f} s; '
                 f'{time.monotonic() - start:.0f} s elapsed)')
    return rows


def throughput(rows, jobs, wall):
    """Return the run's throughput: reproductions per CPU minute of the workers, and more.

    CPU time is each reproduction's own (``time.process_time`` around it in its worker);
    ``wall`` (s) is the whole pool's, on ``jobs`` processes.
    """
    cpu = sum(r['_cpu'] for r in rows)
    sim = sum(r['_sim'] for r in rows)
    return {'reproductions': len(rows), 'cpu_s': round(cpu, 2),
            'per_cpu_minute': round(60.0 * len(rows) / cpu, 2) if cpu > 0 else None,
            'sim_s_per_cpu_s': round(sim / cpu, 2) if cpu > 0 else None,
            'wall_s': round(wall, 2), 'processes': jobs,
            'load_average': round(os.getloadavg()[0], 2)}


def print_throughput(t):
    """Print :func:`throughput`'s figures on one line."""
    common.say(f"throughput: {t['reproductions']} reproductions in {t['cpu_s']:.1f} s of CPU "
               f"({t['per_cpu_minute']} per CPU minute, {t['sim_s_per_cpu_s']} simulated s "
               f"per CPU s), {t['wall_s']:.1f} s wall on {t['processes']} processes "
               f"(load average {t['load_average']})")


def _cell(row, key, digits=2, scale=1.0):
    if row is None:
        return '-'
    if not row['success']:
        return '-*'
    return common.fmt(row[key], digits, scale)


def _paper(entry, k, digits):
    if entry is None:
        return '-*'
    return f'{entry[k]:.{digits}f}'


def link_rows(rows, k):
    """Rows whose max and mean sigma are link ``k``'s (:func:`_claims.link_rows`)."""
    return claims.link_rows(rows, k)


def print_table(rows, demos, link='', failures=True):
    """Print both halves of Table II beside the paper's values (the pinch's).

    ``link``: what the rows' sigma is for another grasp than the pinch (one link's,
    :func:`link_rows`, or all links'), in the title; the paper's values (the pinch's) are
    not shown beside them. ``failures``: list why each failed attempt failed.
    """
    by = {(r['mass_kg'], r['radius_m'], r['force_control']): r for r in rows}
    say = common.say
    say('')
    if link:
        say(f'Table II, {link} (this run: {demos}; -* = unsuccessful; the paper has the '
            'pinch only)')
    else:
        say(f'Table II (this run: {demos}; paper values in brackets; -* = unsuccessful)')
    head = (f'{"":>8} | {"max sigma ON":>15} {"OFF":>15} | {"mean sigma ON":>15} '
            f'{"OFF":>15} | {"dT ms ON":>11} {"OFF":>11} | success ON/OFF')
    for title, keys, paper, label in (
            ('Varying object mass (r = 4.0 cm)', [(m, MASS_RADIUS) for m in MASSES],
             PAPER_MASS, lambda m, r: f'{m:.2f} kg'),
            ('Varying object radius (m = 0.40 kg)', [(RADIUS_MASS, r) for r in RADII],
             PAPER_RADIUS, lambda m, r: f'{r * 100:.1f} cm')):
        say('')
        say(title)
        say(head)
        for m, r in keys:
            on, off = by.get((m, r, True)), by.get((m, r, False))
            p_on, p_off = paper[m if paper is PAPER_MASS else r]
            cells = []
            for key, k, digits, scale in (('max_sigma', 0, 2, 1.0), ('mean_sigma', 1, 2, 1.0),
                                          ('dt_ms', 2, 0, 1.0)):
                w = 11 if key == 'dt_ms' else 15
                a = _cell(on, key, digits, scale)
                b = _cell(off, key, digits, scale)
                if not link:
                    a, b = f'{a} [{_paper(p_on, k, digits)}]', f'{b} [{_paper(p_off, k, digits)}]'
                cells.append(f'{a:>{w}} {b:>{w}}')
            ok = f'{on["success"] if on else "-"}/{off["success"] if off else "-"}'
            say(f'{label(m, r):>8} | ' + ' | '.join(cells) + f' | {ok}')
    for r in rows if failures else ():
        if not r['success']:
            say(f'  failed: m = {r["mass_kg"]:.2f} kg, r = {r["radius_m"] * 100:.1f} cm, '
                f'force control {"ON" if r["force_control"] else "OFF"}: {r["_reason"]}')


def print_claims(rows: list, label: str) -> list:
    """Print and return the paper's Table II claims judged on ``rows`` (``_claims``).

    A grasp of more links is judged per link (:func:`_claims.table2_claims_of_grasp`).
    """
    common.say('')
    common.say(f"The paper's claims ({label}):")
    out = claims.table2_claims_of_grasp(rows)
    for c in out:
        mark = '  -' if c['holds'] is None else ('yes' if c['holds'] else ' no')
        common.say(f'  [{mark}] {c["claim"]}: {c["detail"]}')
    return out


def run(args):
    """Learn, run the 18 attempts per control law, print beside the paper, write JSON/PNG."""
    common.say('table2: learning with tension (ON) and motion only (OFF)')
    demos, trajs = common.learn_trajectories(args, ('tension', 'kinematic'))
    data = {'runs': []}
    with engine.Engine(args.jobs, args.cluster) as run_on:
        for law in common.runs(args):
            label, limit = law.label, law.integral_limit
            common.say(f'[{label}] running {len(attempts())} attempts on {run_on.where}')
            start = time.monotonic()
            rows = run_attempts(trajs, args.friction, args.hold, run_on,
                                gains=common.controller_params(args, law))
            wall = time.monotonic() - start
            if 'links' not in rows[0]:            # the pinch
                print_table(rows, f'{label}; {demos.describe()}')
            else:
                print_table(rows, f'{label}; {demos.describe()}', 'all links (max sigma: the '
                            "largest link's; mean sigma: the links' mean)")
                for k, name in enumerate(rows[0]['links']):
                    print_table(link_rows(rows, k), f'{label}; {demos.describe()}',
                                f'link {name}', False)
            judged = print_claims(rows, label)
            speed = throughput(rows, run_on.workers, wall)
            common.say('')
            print_throughput(speed)
            public = [{k: v for k, v in r.items() if not k.startswith('_')} for r in rows]
            for r, full in zip(public, rows):
                r['reason'] = full['_reason']
            data['runs'].append({'label': label,
                                 'params': common.params_block(args, demos, law),
                                 'rows': public, 'throughput': speed, 'claims': judged})
            if args.plot:
                path = args.plot
                if limit is not None:
                    root, dot, ext = args.plot.rpartition('.')
                    path = f'{root}_clamped.{ext}' if dot else f'{args.plot}_clamped'
                if 'links' not in public[0]:
                    plot(public, path, label)
                else:                           # one figure per link: <path>_<link>.png
                    root, dot, ext = path.rpartition('.')
                    for k, name in enumerate(public[0]['links']):
                        plot(link_rows(public, k), f'{root}_{name}.{ext}' if dot
                             else f'{path}_{name}', f'{label}; link {name}')
    if args.json:
        common.write_json(args.json, data)
    return 0


def plot(rows, path, label=''):
    """Write Table II as a figure: sigma and Delta T over mass and radius, ON vs OFF."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 2, figsize=(10, 7))
    for col, (key, xlabel, scale) in enumerate((
            ('mass_kg', 'mass [kg]', 1.0), ('radius_m', 'radius [cm]', 100.0))):
        for fc, style in ((True, '-o'), (False, '--s')):
            sel = [r for r in rows if r['force_control'] == fc and (
                (key == 'mass_kg' and r['radius_m'] == MASS_RADIUS)
                or (key == 'radius_m' and r['mass_kg'] == RADIUS_MASS))]
            sel.sort(key=lambda r: r[key])
            x = [r[key] * scale for r in sel]
            which = 'force control ON' if fc else 'OFF'    # (the title's label is kept)
            ms = [r['max_sigma'] if r['success'] else float('nan') for r in sel]
            mean = [r['mean_sigma'] if r['success'] else float('nan') for r in sel]
            axes[0, col].plot(x, ms, style, label=f'max sigma, {which}')
            axes[0, col].plot(x, mean, style, alpha=0.5, label=f'mean sigma, {which}')
            axes[1, col].plot(x, [r['dt_ms'] for r in sel], style, label=which)
            for xi, r in zip(x, sel):
                if not r['success']:
                    axes[0, col].plot(xi, 0, 'rx')
        axes[0, col].set_ylabel('sigma [N] (x = failed)')
        axes[1, col].set_ylabel('Delta T [ms]')
        for ax in axes[:, col]:
            ax.set_xlabel(xlabel)
            ax.legend(fontsize=7)
            ax.grid(alpha=0.3)
    fig.suptitle('Table II: internal tension and synchronisation, force control ON vs OFF'
                 + (f' ({label})' if label else ''))
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    common.say(f'wrote {path}')

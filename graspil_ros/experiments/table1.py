"""Table I and Fig. 4 of the paper: the smoothing factor epsilon of GMR (section III-C).

The paper's method and settings: three artificial demonstrations of equation (2) on
t in [0, 4] s, a left-right HMM with 11 states and one Gaussian per state (k-means
initialisation, Baum-Welch on the spatial values, temporal statistics from the
responsibilities gamma, section III-A), GMR with h_ik = N(t; t_mu, eps tt_Sigma) at
eps = 0.5, 1, 2, 3 (section III-B). Each cell is printed as paper / ours / relative
difference.

What the paper does not state, and what is used here (all in the JSON's ``"params"``):

* sample rate: an assumption, 100 Hz (401 samples per demonstration; 25 Hz and 1 kHz
  change max x-dot by < 0.1 and max x-ddot by a few %); alignment ``time_scale`` (the
  demonstrations have equal lengths, so it is the identity; DTW is printed as well);
* derivatives: the exact time derivatives of the regression formula x(t) (the paper
  gives x(t) in closed form; :func:`graspil_ros.learning.gmr.derivatives`), maxima over
  the sample grid on [0, 4] s;
* RMS error: the plain root mean square over all samples of all three demonstrations of
  (x - g_i), the natural reading of "RMS error ... deviation from the demonstrations".
  No trajectory can score below the demonstrations' own spread about their pointwise
  mean (0.274 here), so the paper's 0.50 is not reachable this way; the earlier
  definition, sqrt of the *sum* over the three demonstrations of each one's mean squared
  error (sqrt(3) times the plain one), is printed second, labelled, because it was chosen
  for landing on the paper;
* max x-dot and max x-ddot: Table I writes max(x-dot) and max(x-ddot), without the bars
  the paper uses for magnitudes elsewhere (|o| in eq. (1)); both readings are printed,
  the signed maximum as written and the maximum magnitude. They differ only where the
  largest magnitude is negative: for x-dot at eps >= 1 that is the first (descending)
  zero crossing, the mechanism printed below the table and described in
  docs/learning.md.
"""

import json

import numpy as np

from graspil_ros.learning import SkillModel

NAME = 'table1'
HELP = 'Table I / Fig. 4: GMR smoothing factor on the three demonstrations of eq. (2)'

OMEGA = 0.6 * 2.0 * np.pi
N_STATES = 11
SMOOTHING = (0.5, 1.0, 2.0, 3.0)
#: Table I of the paper: smoothing -> (RMS error, max x-dot, max x-ddot).
PAPER = {0.5: (0.50, 6.32, 128.43), 1.0: (0.50, 3.73, 44.78), 2.0: (0.56, 2.67, 19.91),
         3.0: (0.62, 2.28, 15.52)}
#: Columns of the printed table: (row key, paper index, label).
COLUMNS = (('rms', 0, 'RMS error (plain: all samples of all demos)'),
           ('rms_sum', 0, "RMS error (alt.: sqrt of the sum of the 3 demos' MSE)"),
           ('max_xdot', 1, 'max(x-dot) as written (signed maximum)'),
           ('max_abs_xdot', 1, 'max|x-dot| (magnitude)'),
           ('max_xddot', 2, 'max(x-ddot) as written (signed maximum)'),
           ('max_abs_xddot', 2, 'max|x-ddot| (magnitude)'))
PAPER_KEY = {0: 'rms', 1: 'max_xdot', 2: 'max_xddot'}


def demonstrations(rate=100.0):
    """Return the three demonstrations of equation (2) as (T, 2) arrays [t, g_i(t)]."""
    t = np.linspace(0.0, 4.0, int(round(4.0 * rate)) + 1)
    g = [np.cos(OMEGA * t),
         1.01 * np.cos(1.05 * OMEGA * (t + 0.05)) + 0.05,
         0.97 * np.cos(0.97 * OMEGA * (t - 0.03)) - 0.03]
    return [np.column_stack([t, x]) for x in g]


def fit(demos, align='time_scale'):
    """Fit the paper's model of Table I: left-right HMM, 11 states, one Gaussian each."""
    return SkillModel(n_states=N_STATES, align=align).fit(demos)


def evaluate(model, demos, smoothing):
    """Characteristics of the generalised trajectory at ``smoothing`` (dict)."""
    t = demos[0][:, 0]
    x, xd, xdd = model.derivatives(t, smoothing)
    x, xd, xdd = x[:, 0], xd[:, 0], xdd[:, 0]
    errors = np.array([np.mean((x - d[:, 1]) ** 2) for d in demos])
    mean = np.mean([d[:, 1] for d in demos], axis=0)
    i_abs = int(np.abs(xd).argmax())
    return {'smoothing': smoothing,
            'rms': float(np.sqrt(errors.mean())),
            'rms_sum': float(np.sqrt(errors.sum())),
            'rms_to_mean_demo': float(np.sqrt(np.mean((x - mean) ** 2))),
            'max_xdot': float(xd.max()), 't_max_xdot': float(t[xd.argmax()]),
            'max_abs_xdot': float(np.abs(xd).max()), 't_max_abs_xdot': float(t[i_abs]),
            'max_xddot': float(xdd.max()), 't_max_xddot': float(t[xdd.argmax()]),
            'max_abs_xddot': float(np.abs(xdd).max())}


def rms_floor(demos):
    """Return the plain RMS of the demonstrations about their pointwise mean.

    No trajectory on the same time grid has a lower plain RMS error.
    """
    x = np.array([d[:, 1] for d in demos])
    return float(np.sqrt(np.mean((x - x.mean(axis=0)) ** 2)))


def relative(ours, paper):
    """Relative difference (ours - paper) / paper."""
    return (ours - paper) / paper


def crossings(demos):
    """Zero-crossing times (linear interpolation), one array per demonstration."""
    out = []
    for d in demos:
        t, x = d[:, 0], d[:, 1]
        i = np.flatnonzero(np.sign(x[:-1]) != np.sign(x[1:]))
        out.append(t[i] - x[i] * (t[i + 1] - t[i]) / (x[i + 1] - x[i]))
    return out


def crossing_analysis(model, demos, smoothing=SMOOTHING):
    """Describe each zero crossing of eq. (2); return a list of dicts, one per crossing.

    Per crossing: how far apart the demonstrations cross, the state the HMM puts there
    (temporal std, slope st/tt) and the regression's largest |x-dot| within a quarter
    period of it.
    """
    times = crossings(demos)
    n = min(len(c) for c in times)
    t = np.linspace(0.0, 4.0, 4001)
    quarter = 0.5 * np.pi / OMEGA
    t_mu = model.gmm_means_[:, 0]
    tt = model.gmm_covars_[:, 0, 0]
    slope = model.gmm_covars_[:, 1, 0] / tt
    derivs = {eps: model.derivatives(t, eps)[1][:, 0] for eps in smoothing}
    rows = []
    for j in range(n):
        c = np.array([ct[j] for ct in times])
        k = int(np.abs(t_mu - c.mean()).argmin())
        window = np.abs(t - c.mean()) <= quarter
        falling = model.derivatives(c.mean(), 1.0)[1][0, 0] < 0
        rows.append({'crossing_times': c.tolist(), 'spread_s': float(np.ptp(c)),
                     'direction': 'down' if falling else 'up', 'state': k,
                     'state_t_mu': float(t_mu[k]), 'state_t_std': float(np.sqrt(tt[k])),
                     'state_slope': float(slope[k]),
                     'max_abs_xdot': {str(e): float(np.abs(d[window]).max())
                                      for e, d in derivs.items()}})
    return rows


def add_arguments(parser):
    """Options beyond --json and --plot."""
    parser.add_argument('--rate', type=float, default=100.0,
                        help='sample rate of the demonstrations, Hz (default 100; the paper '
                             'gives none)')
    parser.add_argument('--align', default='time_scale',
                        choices=('none', 'time_scale', 'dtw'),
                        help='alignment before learning (default time_scale)')


def params(args, model):
    """Return the settings of the run, for the JSON's ``"params"`` block."""
    return {'demonstrations': 'eq. (2): g1, g2, g3', 'n_demos': 3, 't_range_s': [0.0, 4.0],
            'omega_rad_s': OMEGA, 'rate_hz': args.rate, 'align': args.align,
            'topology': 'left-right (upper bidiagonal), start in state 0',
            'n_states': N_STATES, 'gaussians_per_state': 1,
            'initialisation': 'k-means on (time scaled to 10x the spatial range, space)',
            'em': {'n_iter': model.n_iter, 'tol_per_sample': model.tol,
                   'reg_covar': model.reg_covar, 'iterations_run': int(model.n_iter_),
                   'converged': bool(model.converged_),
                   'log_likelihood': model.log_likelihood_},
            'temporal_statistics': 't_mu, tt, ts from the responsibilities gamma after EM',
            'smoothing': list(SMOOTHING),
            'regression': 'h_k = N(t; t_mu_k, eps tt_k) / sum_j N(t; t_mu_j, eps tt_j)',
            'derivatives': 'exact derivatives of the GMR mean, maxima on the sample grid',
            'rms': 'sqrt(mean over all samples of all 3 demos of (x - g_i)^2), raw time',
            'rms_sum': 'sqrt(sum over the 3 demos of mean_t (x - g_i)^2) (alternative)',
            'max_xdot': 'max over t of x-dot (signed, as Table I writes it)',
            'max_abs_xdot': 'max over t of |x-dot|'}


def run(args):
    """Fit, print the table beside the paper's, write JSON and the plot."""
    demos = demonstrations(args.rate)
    model = fit(demos, args.align)
    rows = [evaluate(model, demos, eps) for eps in SMOOTHING]
    alt_align = 'dtw' if args.align != 'dtw' else 'time_scale'
    alt_rows = [evaluate(fit(demos, alt_align), demos, eps) for eps in SMOOTHING]
    analysis = crossing_analysis(model, demos)
    print('Table I: characteristics of generalised trajectories for different values of '
          'the smoothing factor')
    print(f'  demonstrations: eq. (2), t in [0, 4] s at {args.rate:g} Hz; alignment '
          f'{args.align}; left-right HMM, {N_STATES} states, one Gaussian per state '
          f'({model.n_iter_} EM iterations, log-likelihood {model.log_likelihood_:.2f})')
    print('  cells: paper / ours / relative difference (ours - paper) / paper')
    for key, p_index, label in COLUMNS:
        print(f'  {label}')
        for r in rows:
            p = PAPER[r['smoothing']][p_index]
            print(f'    eps {r["smoothing"]:>3.1f}: {p:>7.2f} / {r[key]:>7.2f} / '
                  f'{100 * relative(r[key], p):>+6.1f} %')
    floor = rms_floor(demos)
    print(f'  plain RMS of the demonstrations about their own pointwise mean: {floor:.3f} '
          '(no trajectory scores lower)')
    print('  the largest |x-dot| sits at t = ' + ', '.join(
        f'{r["t_max_abs_xdot"]:.2f} s (eps {r["smoothing"]:g})' for r in rows)
        + '; per zero crossing of eq. (2):')
    for j, a in enumerate(analysis):
        xd = ', '.join(f'{v:.2f}' for v in a['max_abs_xdot'].values())
        print(f'    crossing {j + 1} ({a["direction"]:>4}, t {min(a["crossing_times"]):.2f}-'
              f'{max(a["crossing_times"]):.2f} s, demos {a["spread_s"]:.2f} s apart): '
              f'state {a["state"]} t_std {a["state_t_std"]:.3f} s, slope '
              f'{a["state_slope"]:+.2f} /s; max |x-dot| at eps {"/".join(map(str, SMOOTHING))}'
              f': {xd}')
    print(f'  alignment {alt_align} instead: ' + ', '.join(
        f'eps {r["smoothing"]:g}: RMS {r["rms"]:.3f} max xd {r["max_xdot"]:.2f} '
        f'|xd| {r["max_abs_xdot"]:.2f} xdd {r["max_xddot"]:.1f}' for r in alt_rows))
    if args.json:
        with open(args.json, 'w') as f:
            json.dump({
                'params': params(args, model),
                'rows': rows,
                'paper': [{'smoothing': e, 'rms': p[0], 'max_xdot': p[1], 'max_xddot': p[2]}
                          for e, p in PAPER.items()],
                'relative_difference': [
                    {'smoothing': r['smoothing'],
                     **{key: relative(r[key], PAPER[r['smoothing']][i])
                        for key, i, _ in COLUMNS}} for r in rows],
                'rms_floor': floor,
                'crossings': analysis,
                'states': {'t_mu': model.gmm_means_[:, 0].tolist(),
                           't_std': np.sqrt(model.gmm_covars_[:, 0, 0]).tolist(),
                           's_mu': model.gmm_means_[:, 1].tolist(),
                           'slope': (model.gmm_covars_[:, 1, 0]
                                     / model.gmm_covars_[:, 0, 0]).tolist()},
                'alternative': {'align': alt_align, 'rows': alt_rows}}, f, indent=2)
        print(f'wrote {args.json}')
    if args.plot:
        plot(model, demos, args.plot)
        print(f'wrote {args.plot}')
    return 0


def plot(model, demos, path):
    """Fig. 4 analogue: demonstrations and generalised trajectories, x-dot, state widths."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    t = np.linspace(0.0, 4.0, 801)
    fig, (ax, ax_d) = plt.subplots(2, 1, figsize=(9.0, 6.5), sharex=True)
    for i, d in enumerate(demos):
        ax.plot(d[:, 0], d[:, 1], color='0.55', lw=1, ls='--',
                label='demonstrations (eq. 2)' if i == 0 else None)
    for eps in SMOOTHING:
        x, xd, _ = model.derivatives(t, eps)
        ax.plot(t, x[:, 0], lw=1.6, label=f'GMR, eps = {eps:g}')
        ax_d.plot(t, xd[:, 0], lw=1.2, label=f'eps = {eps:g}')
    t_mu = model.gmm_means_[:, 0]
    t_std = np.sqrt(model.gmm_covars_[:, 0, 0])
    for mu, sd in zip(t_mu, t_std):
        ax.axvspan(mu - sd, mu + sd, color='0.92', zorder=0)
    ax.set_ylabel('x')
    ax.set_title('Generalised trajectories for different smoothing factors (cf. Fig. 4)\n'
                 "grey bands: each state's t_mu +- temporal std", fontsize=10)
    ax.legend(fontsize=7, loc='upper left', bbox_to_anchor=(1.01, 1.0))
    for paper_xd in (PAPER[2.0][1], PAPER[3.0][1]):
        ax_d.axhline(paper_xd, color='0.5', lw=0.6, ls=':')
    ax_d.set_xlabel('t [s]')
    ax_d.set_ylabel('dx/dt [1/s]')
    ax_d.set_title("dotted: the paper's max x-dot at eps 2 and 3", fontsize=9)
    ax_d.legend(fontsize=7, loc='upper left', bbox_to_anchor=(1.01, 1.0))
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)

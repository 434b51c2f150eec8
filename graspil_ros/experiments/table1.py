"""Table I and Fig. 4 of the paper: the smoothing factor epsilon of GMR (section III-C).

Three artificial demonstrations (equation (2)) over t in [0, 4] s, a left-right HMM with 11
states and one Gaussian per state, GMR at epsilon 0.5, 1, 2, 3. For each epsilon the RMS
error, max |x-dot| and max |x-ddot| are printed beside the paper's values.

The paper states neither its sample rate nor how it computes the RMS error and the maxima;
the choices here (printed with the table) are the ones that match it best:

* demonstrations sampled at 100 Hz (401 samples each; 25 Hz and 1 kHz give the same
  figures within 0.1 for x-dot and a few % for x-ddot), time-scaled (equal lengths here,
  so the alignment changes nothing; DTW is reported as an alternative);
* RMS error: sqrt of the sum over the three demonstrations of the mean squared
  difference between the generalised trajectory and that demonstration, in raw time
  (``rms``); the plain RMS over all demonstrations and samples (``rms_mean``, smaller by
  sqrt(3)) and the RMS against the mean of the demonstrations are in the JSON too;
* maxima of the exact derivatives of the GMR mean (:func:`graspil_ros.learning.gmr.
  derivatives`) over the 100 Hz grid on [0, 4] s.
"""

import json

import numpy as np

from graspil_ros.learning import SkillModel

NAME = 'table1'
HELP = 'Table I / Fig. 4: GMR smoothing factor on the three demonstrations of eq. (2)'

OMEGA = 0.6 * 2.0 * np.pi
SMOOTHING = (0.5, 1.0, 2.0, 3.0)
#: Table I of the paper: smoothing -> (RMS error, max x-dot, max x-ddot).
PAPER = {0.5: (0.50, 6.32, 128.43), 1.0: (0.50, 3.73, 44.78), 2.0: (0.56, 2.67, 19.91),
         3.0: (0.62, 2.28, 15.52)}


def demonstrations(rate=100.0):
    """Return the three demonstrations of equation (2) as (T, 2) arrays [t, g_i(t)]."""
    t = np.linspace(0.0, 4.0, int(round(4.0 * rate)) + 1)
    g = [np.cos(OMEGA * t),
         1.01 * np.cos(1.05 * OMEGA * (t + 0.05)) + 0.05,
         0.97 * np.cos(0.97 * OMEGA * (t - 0.03)) - 0.03]
    return [np.column_stack([t, x]) for x in g]


def evaluate(model, demos, smoothing):
    """Characteristics of the generalised trajectory at ``smoothing`` (dict)."""
    t = demos[0][:, 0]
    x, xd, xdd = model.derivatives(t, smoothing)
    x = x[:, 0]
    errors = [np.mean((x - d[:, 1]) ** 2) for d in demos]
    mean = np.mean([d[:, 1] for d in demos], axis=0)
    return {'smoothing': smoothing,
            'rms': float(np.sqrt(np.sum(errors))),
            'max_xdot': float(np.abs(xd).max()),
            'max_xddot': float(np.abs(xdd).max()),
            'rms_mean': float(np.sqrt(np.mean(errors))),
            'rms_to_mean_demo': float(np.sqrt(np.mean((x - mean) ** 2)))}


def add_arguments(parser):
    """Options beyond --json and --plot."""
    parser.add_argument('--rate', type=float, default=100.0,
                        help='sample rate of the demonstrations, Hz (default 100)')
    parser.add_argument('--align', default='time_scale',
                        choices=('none', 'time_scale', 'dtw'),
                        help='alignment before learning (default time_scale)')


def run(args):
    """Fit, print the table beside the paper's, write JSON and the plot."""
    demos = demonstrations(args.rate)
    model = SkillModel(n_states=11, align=args.align).fit(demos)
    rows = [evaluate(model, demos, eps) for eps in SMOOTHING]
    alt_align = 'dtw' if args.align != 'dtw' else 'time_scale'
    alt = SkillModel(n_states=11, align=alt_align).fit(demos)
    alt_rows = [evaluate(alt, demos, eps) for eps in SMOOTHING]
    print('Table I: characteristics of generalised trajectories for different values of '
          'the smoothing factor')
    print(f'  demonstrations: eq. (2), t in [0, 4] s at {args.rate:g} Hz; alignment '
          f'{args.align}; left-right HMM, 11 states, one Gaussian per state '
          f'({model.n_iter_} EM iterations, log-likelihood {model.log_likelihood_:.2f})')
    print('  RMS error = sqrt(sum over the 3 demonstrations of mean((x - g_i)^2)), raw time;'
          ' maxima of |exact GMR derivatives| on the sample grid')
    print(f'  {"eps":>4} | {"RMS":>6} {"paper":>6} | {"max xd":>7} {"paper":>6} | '
          f'{"max xdd":>8} {"paper":>7} | {"plain RMS":>9}')
    for r in rows:
        p = PAPER[r['smoothing']]
        print(f'  {r["smoothing"]:>4.1f} | {r["rms"]:>6.2f} {p[0]:>6.2f} | '
              f'{r["max_xdot"]:>7.2f} {p[1]:>6.2f} | {r["max_xddot"]:>8.2f} {p[2]:>7.2f} | '
              f'{r["rms_mean"]:>9.3f}')
    print(f'  with alignment {alt_align}: ' + ', '.join(
        f'eps {r["smoothing"]:g}: RMS {r["rms"]:.2f} xd {r["max_xdot"]:.2f} '
        f'xdd {r["max_xddot"]:.1f}' for r in alt_rows))
    if args.json:
        with open(args.json, 'w') as f:
            json.dump({'rows': rows, 'paper': [
                {'smoothing': e, 'rms': p[0], 'max_xdot': p[1], 'max_xddot': p[2]}
                for e, p in PAPER.items()],
                'choices': {'rate_hz': args.rate, 'align': args.align, 'n_states': 11,
                            'rms': 'sqrt(sum_i mean_t (x - g_i)^2), raw time',
                            'derivatives': 'exact GMR derivatives on the sample grid'},
                'alternative': {'align': alt_align, 'rows': alt_rows},
                'state_time_means': model.gmm_means_[:, 0].tolist()}, f, indent=2)
        print(f'wrote {args.json}')
    if args.plot:
        plot(model, demos, args.plot)
        print(f'wrote {args.plot}')
    return 0


def plot(model, demos, path):
    """Fig. 4 analogue: demonstrations and generalised trajectories, plus x-dot."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    t = np.linspace(0.0, 4.0, 801)
    fig, (ax, ax_d) = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    for i, d in enumerate(demos):
        ax.plot(d[:, 0], d[:, 1], color='0.6', lw=1, ls='--',
                label='demonstrations' if i == 0 else None)
    for eps in SMOOTHING:
        x, xd, _ = model.derivatives(t, eps)
        ax.plot(t, x[:, 0], lw=1.6, label=f'GMR, eps = {eps:g}')
        ax_d.plot(t, xd[:, 0], lw=1.2, label=f'eps = {eps:g}')
    for mu in model.gmm_means_[:, 0]:
        ax.axvline(mu, color='0.9', lw=0.8, zorder=0)
    ax.set_ylabel('x')
    ax.set_title('Generalised trajectories for different smoothing factors (cf. Fig. 4)')
    ax.legend(fontsize=8, loc='lower left')
    ax_d.set_xlabel('t [s]')
    ax_d.set_ylabel('dx/dt [1/s]')
    ax_d.legend(fontsize=8, loc='lower left')
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)

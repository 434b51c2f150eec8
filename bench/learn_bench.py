#!/usr/bin/env python3
"""Benchmark the learning core against hmmlearn, and time GMR and a learn call.

    .venv/bin/python bench/learn_bench.py [--json PATH] [--threads 1]

EM cases, ours (graspil_ros.learning.hmm.baum_welch) against hmmlearn's GaussianHMM
(``make bench-deps`` installs it) in the same run, with identical initial parameters
(our k-means initialisation: start in state 0, a left-right transition matrix whose zeros
EM keeps), full covariances, ``covars_prior=0`` and no floor on our side, the same number
of iterations (convergence test disabled on both sides). Each side's time covers its EM
iterations plus the log-likelihood of the final parameters (our last E-step,
``GaussianHMM.score``). Cases:

(a) the table1 case: 3 demonstrations x 401 samples x 1 dimension, 11 states;
(b) 20 demonstrations x 2000 samples x 13 dimensions, 11 states (synthetic grasps).

Printed per case: both times, the ratio peer/ours and both final log-likelihoods. Also:
GMR over a 4000-sample trajectory (11 states, 13 dimensions) and one learn call on 4
synthetic demonstration bags through the learner's pipeline (load, align, fit, save,
sample the trajectory), in-process and as a ``~/learn`` call to a learner node over DDS.
BLAS threads are set for both peers alike (``--threads``, default
1: multi-threaded OpenBLAS is many times slower for these small matrices on a busy
machine).
"""

import argparse
import os
import sys
import tempfile
import time


def parse():
    p = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    p.add_argument('--json', help='write the results as JSON')
    p.add_argument('--threads', type=int, default=1, help='BLAS threads for both peers')
    p.add_argument('--iters-a', type=int, default=50, help='EM iterations, case (a)')
    p.add_argument('--iters-b', type=int, default=10, help='EM iterations, case (b)')
    p.add_argument('--repeat', type=int, default=3, help='best of N for case (a) and GMR')
    return p.parse_args()


ARGS = parse()
for var in ('OPENBLAS_NUM_THREADS', 'OMP_NUM_THREADS', 'MKL_NUM_THREADS'):
    os.environ[var] = str(ARGS.threads)

import json  # noqa: E402

import numpy as np  # noqa: E402

from graspil_ros.demos import synthetic  # noqa: E402
from graspil_ros.experiments.table1 import demonstrations  # noqa: E402
from graspil_ros.learning import hmm, initialisation, SkillModel  # noqa: E402
from graspil_ros.learning.alignment import time_scale  # noqa: E402
from graspil_ros.learning.pipeline import learn, Settings  # noqa: E402


def case_b_demos(n=20, T=2000, seed=0):
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        v = synthetic.Variation.random(rng, noise=0.0)
        t = np.linspace(0.0, v.duration, T)
        d = synthetic.learned_vector(t, v, 'tension')
        d[:, 1:] += rng.normal(0.0, 2e-3, d[:, 1:].shape)
        out.append(d)
    return time_scale(out, T)


def run_case(name, demos, n_states, n_iter, repeat):
    from hmmlearn.hmm import GaussianHMM

    init = initialisation.initial_parameters(demos, n_states)
    seqs = [d[:, 1:] for d in demos]
    X = np.concatenate(seqs)
    lengths = [len(s) for s in seqs]
    print(f'{name}: {len(demos)} demos x {lengths[0]} samples x {X.shape[1]} dims, '
          f'{n_states} states, {n_iter} iterations', flush=True)
    ours, peer = [], []
    for rep in range(repeat):
        t0 = time.perf_counter()
        res = hmm.baum_welch(seqs, *init, n_iter=n_iter, tol=0, reg_covar=0.0)
        ours.append(time.perf_counter() - t0)
        ll_ours = res.final.log_likelihood
        model = GaussianHMM(n_components=n_states, covariance_type='full', covars_prior=0.0,
                            n_iter=n_iter, tol=-np.inf, init_params='', params='stmc')
        model.startprob_, model.transmat_, model.means_, model.covars_ = (
            a.copy() for a in init)
        t0 = time.perf_counter()
        model.fit(X, lengths)
        ll_peer = model.score(X, lengths)
        peer.append(time.perf_counter() - t0)
        print(f'  run {rep + 1}: ours {ours[-1]:.3f} s, hmmlearn {peer[-1]:.3f} s', flush=True)
    zeros_kept = bool(np.all(model.transmat_[~(np.eye(n_states, dtype=bool)
                                               | np.eye(n_states, k=1, dtype=bool))] == 0))
    row = {'name': name, 'ours_s': min(ours), 'peer_s': min(peer),
           'ratio': min(peer) / min(ours), 'll_ours': float(ll_ours), 'll_peer': float(ll_peer),
           'll_rel_diff': abs(ll_ours - ll_peer) / abs(ll_peer), 'iterations': n_iter,
           'peer_left_right_kept': zeros_kept}
    print(f'  best: ours {row["ours_s"]:.3f} s, hmmlearn {row["peer_s"]:.3f} s, ratio '
          f'peer/ours {row["ratio"]:.2f}; log-likelihood ours {ll_ours:.6f}, hmmlearn '
          f'{ll_peer:.6f} (relative difference {row["ll_rel_diff"]:.1e})', flush=True)
    return row


def time_gmr(repeat):
    demos = case_b_demos(n=4, T=400, seed=1)
    model = SkillModel(n_states=11, align='none').fit(demos)
    t = np.linspace(0.0, model.duration_, 4000)
    best, best_cov = np.inf, np.inf
    for _ in range(max(repeat, 10)):
        t0 = time.perf_counter()
        model.predict(t, 1.0)
        best = min(best, time.perf_counter() - t0)
        t0 = time.perf_counter()
        model.predict(t, 1.0, return_cov=True)
        best_cov = min(best_cov, time.perf_counter() - t0)
    print(f'GMR over 4000 samples, 11 states, 13 dims: mean {best * 1e3:.2f} ms, '
          f'mean + covariance {best_cov * 1e3:.2f} ms', flush=True)
    return best * 1e3, best_cov * 1e3


def time_learn():
    with tempfile.TemporaryDirectory(prefix='learn_bench_') as tmp:
        bags = synthetic.write_bags(os.path.join(tmp, 'bags'), n=4, seed=5)
        settings = Settings(model_directory=os.path.join(tmp, 'models'))
        times = []
        for k in range(3):
            t0 = time.perf_counter()
            res = learn(bags, 'tension', n_states=4, name=f'bench{k}', settings=settings)
            times.append(time.perf_counter() - t0)
        print(f'learn call, 4 bags ({res.model.n_demonstrations_} demos, '
              f'{len(res.times)} trajectory samples, 4 states): first {times[0]:.2f} s '
              f'(includes typestore set-up), then {min(times[1:]):.2f} s', flush=True)
        t0 = time.perf_counter()
        res = learn(bags, 'tension', n_states=0, name='bench_auto', settings=settings)
        auto = time.perf_counter() - t0
        print(f'learn call, 4 bags, n_states=0 (BIC over 2..12 -> {res.model.n_states_}): '
              f'{auto:.2f} s', flush=True)
        dds = time_learn_dds(bags, os.path.join(tmp, 'models_dds'))
        return times[0], min(times[1:]), auto, dds


def time_learn_dds(bags, model_dir):
    """Round trip of ~/learn on a learner node in its own process, over DDS."""
    from graspil_interfaces.srv import Learn
    from graspil_ros.ros.launch import Graph

    with Graph() as graph:
        graph.start('learner', params={'model_directory': model_dir},
                    wait_services=['/learner/learn'], timeout=60)
        times = []
        for k in range(3):
            req = Learn.Request(bags=[str(b) for b in bags], mode='tension', n_states=4,
                                smoothing=1.0, model_name=f'dds{k}')
            t0 = time.perf_counter()
            res = graph.call(Learn, '/learner/learn', req, timeout=60)
            times.append(time.perf_counter() - t0)
            if not res.success:
                raise RuntimeError(res.message)
    print(f'learn service over DDS, 4 bags, 4 states: first {times[0]:.2f} s, then '
          f'{min(times[1:]):.2f} s', flush=True)
    return {'first_s': times[0], 'warm_s': min(times[1:])}


def main():
    try:
        import hmmlearn
    except ImportError:
        print('hmmlearn is not installed: run `make bench-deps`', file=sys.stderr)
        return 2
    print(f'hmmlearn {hmmlearn.__version__}, numpy {np.__version__}, BLAS threads '
          f'{ARGS.threads}', flush=True)
    cases = [run_case('a_table1', demonstrations(100.0), 11, ARGS.iters_a, ARGS.repeat),
             run_case('b_20x2000x13', case_b_demos(), 11, ARGS.iters_b, 1)]
    gmr_ms, gmr_cov_ms = time_gmr(ARGS.repeat)
    learn_first, learn_warm, learn_auto, dds = time_learn()
    out = {'cases': cases, 'gmr_4000_ms': gmr_ms, 'gmr_4000_cov_ms': gmr_cov_ms,
           'learn_4_bags_first_s': learn_first, 'learn_4_bags_s': learn_warm,
           'learn_4_bags_auto_s': learn_auto, 'learn_service_dds': dds,
           'blas_threads': ARGS.threads}
    if ARGS.json:
        with open(ARGS.json, 'w') as f:
            json.dump(out, f, indent=2)
        print(f'wrote {ARGS.json}')
    return 0


if __name__ == '__main__':
    sys.exit(main())

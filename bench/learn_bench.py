#!/usr/bin/env python3
"""Benchmark the learning core against hmmlearn at its fastest; time GMR, DTW, bags, ~/learn.

    make bench-deps && .venv/bin/python bench/learn_bench.py --json out.json [--threads 1]

EM cases, ours (``graspil_ros.learning.hmm.baum_welch``, the compiled backend) against
hmmlearn's ``GaussianHMM`` in the same run, with both of hmmlearn's implementations
(``implementation='log'``, its default, and ``'scaling'``); the ratio is taken against
the faster one (``peer_impl``). Same model on both sides: identical initial parameters (our
k-means initialisation: start in state 0, a left-right transition matrix whose zeros EM
keeps on both sides, checked), full covariances, no covariance floor or prior
(``reg_covar=0``; ``covars_prior=0``), the same number of iterations (convergence tests
disabled on both sides). Each side's time covers its EM iterations plus the
log-likelihood of the final parameters (our last E-step; ``GaussianHMM.score``). Per
case and side, one warm-up run first (one iteration; for ours it loads or compiles the
numba code for the case's types), reported as ``warmup_*_s`` and excluded; then
``--repeat`` timed runs, interleaved ours / log / scaling, best of them reported, every
run kept in ``runs``. BLAS threads: ``--threads`` (default 1) for both peers, set twice:
``OPENBLAS_NUM_THREADS``/``OMP_NUM_THREADS``/``MKL_NUM_THREADS`` before numpy loads and
``threadpoolctl.threadpool_limits`` around every timed call (its report is in the JSON).
Our kernels are single-threaded numba (no ``parallel``). Cases:

(a) ``a_table1``: 3 demonstrations x 401 samples x 1 dimension, 11 states, 50 iterations;
(b) ``b_20x2000x13``: 20 x 2000 x 13 (synthetic grasps), 11 states, 10 iterations;
(c) ``c_4x10000x13_1kHz``: the paper's data rate, 4 x 10 s at 1 kHz x 13, 3 states;
(d) ``d_50x2000x13``: many demonstrations, 50 x 2000 x 13, 11 states.

Also, each against the numpy reference in the same run: GMR over a 4000-sample trajectory
(11 states, 13 dimensions; mean, and mean + covariance); DTW alignment of the 14 shipped
bags; reading the 14 shipped bags (where the time goes: rosbags' open, message iteration,
deserialisation; ``AnyReader`` beside the ``Reader`` the loader uses); one in-process learn
call on them; and the learner node's ``~/learn`` over DDS on the 14 bags (bag reading
included), first call and ``--dds-runs`` more. ``os.getloadavg()`` is recorded with every
figure (the machine is shared). ``--allow-gaps`` bridges gaps the loader's integrity
check would refuse (the shipped bags re-recorded in c1035b1 have them in
``/hand_sim/joint_targets``).
"""

import argparse
import os
from pathlib import Path
import sys
import tempfile
import time

ROOT = Path(__file__).resolve().parents[1]
SHIPPED_BAGS = [ROOT / 'bags' / 'paper', ROOT / 'bags' / 'set10']


def parse():
    p = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    p.add_argument('--json', help='write the results as JSON')
    p.add_argument('--threads', type=int, default=1, help='BLAS threads for both peers')
    p.add_argument('--repeat', type=int, default=3, help='timed runs per side and case')
    p.add_argument('--iters-a', type=int, default=50, help='EM iterations, case (a)')
    p.add_argument('--iters', type=int, default=10, help='EM iterations, cases (b)-(d)')
    p.add_argument('--cases', default='a,b,c,d', help='comma-separated subset of a,b,c,d')
    p.add_argument('--dds-runs', type=int, default=5, help='~/learn calls after the first')
    p.add_argument('--n-states', type=int, default=3,
                   help='states of the learn calls on the shipped bags (the paper: 3)')
    p.add_argument('--skip-dds', action='store_true', help='no learner node over DDS')
    p.add_argument('--allow-gaps', action='store_true',
                   help='bridge gaps in the shipped bags (the loader refuses them otherwise)')
    return p.parse_args()


ARGS = parse()
for var in ('OPENBLAS_NUM_THREADS', 'OMP_NUM_THREADS', 'MKL_NUM_THREADS'):
    os.environ[var] = str(ARGS.threads)

import json  # noqa: E402

import numpy as np  # noqa: E402

from graspil_ros.demos import loading, synthetic  # noqa: E402
from graspil_ros.demos.learn import learn, Settings  # noqa: E402
from graspil_ros.experiments.table1 import demonstrations  # noqa: E402
from graspil_ros.learning import alignment, gmr, hmm, initialisation, SkillModel  # noqa: E402
from graspil_ros.learning.alignment import time_scale  # noqa: E402


def load():
    """Return the 1-minute load average."""
    return round(os.getloadavg()[0], 2)


def blas_limit():
    from threadpoolctl import threadpool_limits
    return threadpool_limits(limits=ARGS.threads, user_api='blas')


def group_cpu_s(pgid):
    """CPU seconds (user + system) of the live processes of process group ``pgid``."""
    total = 0
    for stat in Path('/proc').glob('[0-9]*/stat'):
        try:
            fields = stat.read_text().rsplit(')', 1)[1].split()
        except OSError:
            continue
        if int(fields[2]) == pgid:
            total += int(fields[11]) + int(fields[12])
    return total / os.sysconf('SC_CLK_TCK')


def best_of(fn, repeat, clock=time.perf_counter):
    times = []
    for _ in range(repeat):
        t0 = clock()
        fn()
        times.append(clock() - t0)
    return min(times), times


def grasp_demos(n=20, T=2000, seed=0, duration=None):
    """``n`` synthetic grasps (tension vector, 13 dimensions) of ``T`` samples each."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        v = synthetic.Variation.random(rng, noise=0.0)
        t = np.linspace(0.0, v.duration if duration is None else duration, T)
        d = synthetic.learned_vector(t, v, 'tension')
        d[:, 1:] += rng.normal(0.0, 2e-3, d[:, 1:].shape)
        out.append(d)
    return time_scale(out, T)


def case_list():
    wanted = set(ARGS.cases.split(','))
    cases = [('a', 'a_table1', lambda: demonstrations(100.0), 11, ARGS.iters_a),
             ('b', 'b_20x2000x13', lambda: grasp_demos(20, 2000), 11, ARGS.iters),
             ('c', 'c_4x10000x13_1kHz', lambda: grasp_demos(4, 10000, seed=2, duration=10.0),
              3, ARGS.iters),
             ('d', 'd_50x2000x13', lambda: grasp_demos(50, 2000, seed=3), 11, ARGS.iters)]
    return [c[1:] for c in cases if c[0] in wanted]


def run_case(name, demos, n_states, n_iter):
    from hmmlearn.hmm import GaussianHMM

    init = initialisation.initial_parameters(demos, n_states)
    seqs = [d[:, 1:] for d in demos]
    X = np.concatenate(seqs)
    lengths = [len(s) for s in seqs]
    print(f'{name}: {len(demos)} demos x {lengths[0]} samples x {X.shape[1]} dims, '
          f'{n_states} states, {n_iter} iterations (load {load()})', flush=True)
    result = {}

    def ours(iters):
        res = hmm.baum_welch(seqs, *init, n_iter=iters, tol=0, reg_covar=0.0)
        result['ours'] = res

    def peer(impl, iters):
        model = GaussianHMM(n_components=n_states, covariance_type='full', covars_prior=0.0,
                            n_iter=iters, tol=-np.inf, init_params='', params='stmc',
                            implementation=impl)
        model.startprob_, model.transmat_, model.means_, model.covars_ = (
            a.copy() for a in init)
        model.fit(X, lengths)
        result[impl] = (model, model.score(X, lengths))

    sides = {'ours': lambda: ours(n_iter), 'log': lambda: peer('log', n_iter),
             'scaling': lambda: peer('scaling', n_iter)}
    warm = {'ours': lambda: ours(1), 'log': lambda: peer('log', 1),
            'scaling': lambda: peer('scaling', 1)}
    warmup, runs = {}, {k: [] for k in sides}
    load_before = load()
    with blas_limit():
        for side, fn in warm.items():
            warmup[side], _ = best_of(fn, 1)
        for rep in range(ARGS.repeat):
            for side, fn in sides.items():
                t0 = time.perf_counter()
                fn()
                runs[side].append(time.perf_counter() - t0)
            print(f'  run {rep + 1}: ours {runs["ours"][-1]:.3f} s, hmmlearn log '
                  f'{runs["log"][-1]:.3f} s, scaling {runs["scaling"][-1]:.3f} s '
                  f'(load {load()})', flush=True)
    ll_ours = float(result['ours'].final.log_likelihood)
    best = {k: min(v) for k, v in runs.items()}
    impl = 'scaling' if best['scaling'] < best['log'] else 'log'
    model, ll_peer = result[impl]
    band = np.eye(n_states, dtype=bool) | np.eye(n_states, k=1, dtype=bool)
    ll_other = result['log' if impl == 'scaling' else 'scaling'][1]
    params_diff = max(float(np.max(np.abs(a - b) / max(np.abs(b).max(), 1e-300))) for a, b in (
        (result['ours'].means, model.means_), (result['ours'].covars, model.covars_),
        (result['ours'].transmat, model.transmat_)))
    row = {'name': name, 'ours_s': best['ours'], 'peer_s': best[impl], 'peer_impl': impl,
           'peer_s_log': best['log'], 'peer_s_scaling': best['scaling'],
           'ratio': best[impl] / best['ours'], 'll_ours': ll_ours, 'll_peer': float(ll_peer),
           'll_abs_diff': abs(ll_ours - ll_peer),
           'll_rel_diff': abs(ll_ours - ll_peer) / abs(ll_peer),
           'll_peer_other_impl': float(ll_other),
           'params_max_rel_diff': params_diff,
           'n_demos': len(demos), 'n_samples': int(X.shape[0]), 'n_dims': int(X.shape[1]),
           'n_states': n_states, 'iterations': n_iter,
           'warmup_ours_s': warmup['ours'], 'warmup_peer_log_s': warmup['log'],
           'warmup_peer_scaling_s': warmup['scaling'],
           'runs': runs, 'peer_left_right_kept': bool(np.all(model.transmat_[~band] == 0)),
           'load_before': load_before, 'load_after': load()}
    print(f'  best of {ARGS.repeat}: ours {row["ours_s"]:.3f} s, hmmlearn {impl} '
          f'{row["peer_s"]:.3f} s (log {best["log"]:.3f}, scaling {best["scaling"]:.3f}), '
          f'ratio {row["ratio"]:.2f}; log-likelihood ours {ll_ours:.6f}, hmmlearn '
          f'{ll_peer:.6f} (|diff| {row["ll_abs_diff"]:.1e}, relative '
          f'{row["ll_rel_diff"]:.1e}); parameters differ by {params_diff:.1e} relative; '
          f'warm-up ours {warmup["ours"]:.3f} s, hmmlearn log {warmup["log"]:.3f} s, '
          f'scaling {warmup["scaling"]:.3f} s', flush=True)
    return row


def time_gmr():
    demos = grasp_demos(n=4, T=400, seed=1)
    model = SkillModel(n_states=11, align='none').fit(demos)
    t = np.linspace(0.0, model.duration_, 4000)
    m, c = model.gmm_means_, model.gmm_covars_
    out = {'load': load()}
    with blas_limit():
        for label, backend in (('', 'compiled'), ('_numpy', 'numpy')):
            out[f'mean_ms{label}'] = 1e3 * best_of(
                lambda b=backend: gmr.regress(t, m, c, 1.0, backend=b), 20)[0]
            out[f'cov_ms{label}'] = 1e3 * best_of(
                lambda b=backend: gmr.regress(t, m, c, 1.0, True, backend=b), 20)[0]
        out['cov_cpu_ms'] = 1e3 * best_of(lambda: gmr.regress(t, m, c, 1.0, True), 20,
                                          time.process_time)[0]
    print(f'GMR over 4000 samples, 11 states, 13 dims, best of 20: mean {out["mean_ms"]:.2f} '
          f'ms, mean + covariance {out["cov_ms"]:.2f} ms (numpy reference: '
          f'{out["mean_ms_numpy"]:.2f} / {out["cov_ms_numpy"]:.2f} ms; CPU time of the '
          f'compiled one with covariance {out["cov_cpu_ms"]:.2f} ms; load {out["load"]})',
          flush=True)
    return out


def shipped_demos():
    return loading.load_demonstrations(SHIPPED_BAGS, 'tension', allow_gaps=ARGS.allow_gaps)


def time_dtw(demos):
    types = demos.types
    scaled = time_scale(demos.arrays)
    ref = alignment.reference_index(scaled, types)
    z = [alignment.projection(d[:, 1:], types) for d in scaled]
    out = {'load': load(), 'pairs': len(z) - 1, 'samples': len(z[0])}
    for backend in ('compiled', 'numpy'):
        out[f'{backend}_s'] = best_of(lambda b=backend: [alignment.dtw(z[ref], z[e], backend=b)
                                                         for e in range(len(z)) if e != ref],
                                      3)[0]
    out['align_s'] = best_of(lambda: alignment.dtw_align(demos.arrays, types), 3)[0]
    print(f'DTW of the 14 shipped demonstrations ({out["pairs"]} warps of ~{out["samples"]} '
          f'samples): compiled {out["compiled_s"] * 1e3:.1f} ms, numpy reference '
          f'{out["numpy_s"] * 1e3:.1f} ms; whole alignment {out["align_s"] * 1e3:.1f} ms '
          f'(load {out["load"]})', flush=True)
    return out


def time_bags():
    """Where reading the shipped bags goes: rosbags' open, iteration, deserialisation."""
    from rosbags.highlevel import AnyReader
    from rosbags.rosbag2 import Reader
    import ruamel.yaml.main

    from graspil_ros.bags import cdr as fields
    from graspil_ros.bags.typestore import typestore

    loading.warm_up()
    store = typestore()
    bags = loading.find_bags(SHIPPED_BAGS)
    topics = loading.NEEDED['tension']
    raws = []

    def open_reader():
        for b in bags:
            with Reader(b):
                pass

    def open_any():
        for b in bags:
            with AnyReader([b], default_typestore=store):
                pass

    def iterate():
        raws.clear()
        for b in bags:
            with Reader(b) as r:
                conns = [c for c in r.connections if c.topic in topics]
                raws.extend((c.msgtype, bytes(raw)) for c, _, raw in r.messages(conns))

    def deserialise():
        for msgtype, raw in raws:
            store.deserialize_cdr(raw, msgtype)

    def read_fields():
        for msgtype, raw in raws:
            fields.READERS[msgtype](raw)

    def load_all():
        for b in bags:
            loading.load_demonstration(b, 'tension', allow_gaps=ARGS.allow_gaps)

    def load_all_rosbags():
        loading.FIELD_READERS = False
        try:
            load_all()
        finally:
            loading.FIELD_READERS = True

    out = {'load': load(), 'bags': len(bags),
           'yaml_c_parser': ruamel.yaml.main.CParser is not None}
    for key, fn in (('open_reader', open_reader), ('open_anyreader', open_any),
                    ('open_and_iterate', iterate), ('deserialise', deserialise),
                    ('fields', read_fields), ('load_demonstration', load_all),
                    ('load_demonstration_rosbags_deserialise', load_all_rosbags)):
        out[f'{key}_ms_per_bag'] = 1e3 * best_of(fn, 3)[0] / len(bags)
    out['messages_per_bag'] = len(raws) / len(bags)
    print(f'bags: {len(bags)} shipped bags, {out["messages_per_bag"]:.0f} needed messages '
          f'each; per bag: rosbags Reader open {out["open_reader_ms_per_bag"]:.1f} ms '
          f'(AnyReader {out["open_anyreader_ms_per_bag"]:.1f} ms), open + iterate '
          f'{out["open_and_iterate_ms_per_bag"]:.1f} ms, deserialise with rosbags '
          f'{out["deserialise_ms_per_bag"]:.1f} ms or read the needed fields '
          f'{out["fields_ms_per_bag"]:.1f} ms; load_demonstration '
          f'{out["load_demonstration_ms_per_bag"]:.1f} ms ('
          f'{out["load_demonstration_rosbags_deserialise_ms_per_bag"]:.1f} ms deserialising '
          f'with rosbags) (C YAML parser '
          f'{"on" if out["yaml_c_parser"] else "OFF"}; load {out["load"]})', flush=True)
    return out


def time_learn(model_dir):
    settings = Settings(model_directory=model_dir)
    times, parts, cpu = [], [], []
    for k in range(3):
        t0, c0 = time.perf_counter(), time.process_time()
        res = learn(SHIPPED_BAGS, 'tension', n_states=ARGS.n_states, name=f'bench{k}',
                    settings=settings, allow_gaps=ARGS.allow_gaps)
        times.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
    t0 = time.perf_counter()
    demos = shipped_demos()
    parts.append(time.perf_counter() - t0)
    out = {'load': load(), 'n_states': ARGS.n_states, 'runs_s': times, 'best_s': min(times),
           'cpu_s': cpu, 'best_cpu_s': min(cpu),
           'load_bags_s': parts[0], 'n_iter': int(res.model.n_iter_),
           'n_demonstrations': int(res.model.n_demonstrations_),
           'samples': int(sum(len(a) for a in demos.arrays))}
    print(f'learn call in-process, 14 shipped bags ({out["samples"]} samples at 100 Hz, '
          f'{ARGS.n_states} states, {out["n_iter"]} EM iterations): best '
          f'{out["best_s"]:.3f} s of {", ".join(f"{x:.3f}" for x in times)}, CPU time '
          f'{out["best_cpu_s"]:.3f} s (loading the '
          f'bags alone {out["load_bags_s"]:.3f} s; load {out["load"]})', flush=True)
    return out


def time_learn_dds(model_dir):
    """Round trips of ~/learn on a learner node in its own process, over DDS."""
    from graspil_interfaces.srv import Learn
    from graspil_ros.ros.launch import Graph

    with Graph() as graph:
        t0 = time.perf_counter()
        proc = graph.start('learner', params={'model_directory': model_dir},
                           wait_services=['/learner/learn'], timeout=120)
        start_s = time.perf_counter() - t0
        client = graph.node.create_client(Learn, '/learner/learn')
        if not graph.spin_until(client.service_is_ready, 60):
            raise TimeoutError('/learner/learn is not available')
        times, loads, messages, cpu = [], [], [], []
        for k in range(1 + ARGS.dds_runs):
            req = Learn.Request(bags=[str(b) for b in SHIPPED_BAGS], mode='tension',
                                n_states=ARGS.n_states, smoothing=1.0, model_name=f'dds{k}',
                                allow_gaps=ARGS.allow_gaps)
            c0 = group_cpu_s(proc.pid)
            t0 = time.perf_counter()
            future = client.call_async(req)
            if not graph.spin_until(future.done, 120):
                raise TimeoutError('~/learn did not answer')
            times.append(time.perf_counter() - t0)
            cpu.append(group_cpu_s(proc.pid) - c0)
            loads.append(load())
            res = future.result()
            if not res.success:
                raise RuntimeError(res.message)
            messages.append(res.message)
    out = {'node_start_s': start_s, 'first_s': times[0], 'runs_s': times[1:],
           'best_s': min(times[1:]), 'worst_s': max(times[1:]), 'loads': loads,
           'n_states': ARGS.n_states, 'last_message': messages[-1],
           'learner_cpu_s': cpu[1:], 'learner_cpu_first_s': cpu[0]}
    print(f'learn service over DDS, 14 shipped bags, {ARGS.n_states} states: first '
          f'{times[0]:.3f} s, then {", ".join(f"{x:.3f}" for x in times[1:])} s (best '
          f'{out["best_s"]:.3f}; learner CPU per call {", ".join(f"{x:.2f}" for x in cpu)} s; '
          f'loads {loads}; node said: {messages[-1]})', flush=True)
    return out


def main():
    try:
        import hmmlearn
        from threadpoolctl import threadpool_info
    except ImportError:
        print('hmmlearn is not installed: run `make bench-deps`', file=sys.stderr)
        return 2
    t0 = time.perf_counter()
    from graspil_ros.learning.compile import compile_all
    compile_all()
    numba_s = time.perf_counter() - t0
    with blas_limit():
        pools = [{k: p[k] for k in ('internal_api', 'num_threads', 'filepath')}
                 for p in threadpool_info()]
    pool_text = ', '.join(f'{p["internal_api"]}={p["num_threads"]}' for p in pools)
    print(f'hmmlearn {hmmlearn.__version__}, numpy {np.__version__}, BLAS threads '
          f'{ARGS.threads} ({pool_text}); numba code loaded/compiled in {numba_s:.2f} s '
          f'(excluded); load {load()}',
          flush=True)
    cases = [run_case(name, make(), K, n_iter) for name, make, K, n_iter in case_list()]
    out = {'cases': cases, 'blas_threads': ARGS.threads, 'threadpools': pools,
           'numba_warmup_s': numba_s, 'repeat': ARGS.repeat}
    out['gmr_4000'] = time_gmr()
    out['bags'] = time_bags()
    out['dtw_14_bags'] = time_dtw(shipped_demos())
    with tempfile.TemporaryDirectory(prefix='learn_bench_') as tmp:
        out['learn_14_bags'] = time_learn(os.path.join(tmp, 'models'))
        if not ARGS.skip_dds:
            out['learn_service_dds'] = time_learn_dds(os.path.join(tmp, 'models_dds'))
    if ARGS.json:
        with open(ARGS.json, 'w') as f:
            json.dump(out, f, indent=2)
        print(f'wrote {ARGS.json}')
    return 0


if __name__ == '__main__':
    sys.exit(main())

"""Learning core: alignment, left-right Baum-Welch, GMR, SkillModel and its files."""

import itertools
import json
import zipfile

import numpy as np
import pytest

from graspil_ros.learning import (
    alignment,
    gmr,
    hmm,
    initialisation,
    ModelFormatError,
    NotFittedError,
    SkillModel,
    topology,
)

OMEGA = 0.6 * 2 * np.pi


def table1_demos(rate=100.0, unit=1.0):
    t = np.linspace(0.0, 4.0, int(4 * rate) + 1)
    g = [np.cos(OMEGA * t),
         1.01 * np.cos(1.05 * OMEGA * (t + 0.05)) + 0.05,
         0.97 * np.cos(0.97 * OMEGA * (t - 0.03)) - 0.03]
    return [np.column_stack([t * unit, x]) for x in g]


def smooth_demos(n=4, T=150, D=3, seed=0):
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        t = np.linspace(0.0, 2.0 * rng.uniform(0.9, 1.1), T + int(rng.integers(-10, 10)))
        s = t / t[-1]
        x = np.column_stack([np.sin(np.pi * s * (j + 1) / 2) * (1 + 0.05 * rng.normal())
                             + 0.01 * rng.normal(size=len(s)) for j in range(D)])
        out.append(np.column_stack([t, x]))
    return out


@pytest.fixture(scope='module')
def table1_models():
    demos = table1_demos()
    return {a: SkillModel(n_states=11, align=a).fit(demos) for a in ('none', 'dtw')}


# -- alignment ------------------------------------------------------------------------
def brute_force_dtw(a, b):
    n, m = len(a), len(b)
    best = np.inf

    def walk(i, j, acc):
        nonlocal best
        acc += abs(a[i] - b[j])
        if acc >= best:
            return
        if i == n - 1 and j == m - 1:
            best = acc
            return
        for di, dj in ((1, 0), (0, 1), (1, 1)):
            if i + di < n and j + dj < m:
                walk(i + di, j + dj, acc)

    walk(0, 0, 0.0)
    return best


def test_dtw_equals_brute_force_on_small_random_inputs():
    rng = np.random.default_rng(1)
    for n, m in itertools.product(range(1, 6), range(1, 6)):
        for _ in range(3):
            a, b = rng.normal(size=n), rng.normal(size=m)
            cost, path = alignment.dtw(a, b)
            assert cost == pytest.approx(brute_force_dtw(a, b), rel=1e-12, abs=1e-12)
            # the path is monotone, continuous, end to end, and has that cost
            assert tuple(path[0]) == (0, 0) and tuple(path[-1]) == (n - 1, m - 1)
            steps = np.diff(path, axis=0)
            assert np.all((steps >= 0) & (steps <= 1)) and np.all(steps.sum(axis=1) >= 1)
            assert np.abs(a[path[:, 0]] - b[path[:, 1]]).sum() == pytest.approx(cost)


def test_dtw_window_restricts_and_rejects_impossible_band():
    a = np.sin(np.linspace(0, 3, 40))
    b = np.sin(np.linspace(0, 3, 40) ** 1.3)
    free, _ = alignment.dtw(a, b)
    banded, path = alignment.dtw(a, b, window=3)
    assert banded >= free - 1e-12
    assert np.all(np.abs(path[:, 0] - path[:, 1]) <= 3)
    with pytest.raises(ValueError, match='window'):
        alignment.dtw(np.zeros(40), np.zeros(4), window=1)


def test_projection_is_equation_1():
    values = np.array([[1.0, -2.0, 10.0], [0.5, 1.0, -20.0], [0.0, 0.0, 5.0]])
    z = alignment.projection(values, ['joint', 'joint', 'tension'])
    # joints: k = 1/2, N = 2; tension: k = 1/20, N = 1
    expected = (np.abs(values[:, :2]).sum(axis=1) / 2 / 2 + np.abs(values[:, 2]) / 20)
    assert np.allclose(z, expected)
    assert np.all(z <= 2.0 + 1e-12)  # every weighted summand is at most 1
    # a type that is identically zero contributes nothing
    assert np.allclose(alignment.projection(np.zeros((4, 2)), ['a', 'b']), 0.0)


def test_time_scaling_gives_the_mean_duration_and_length():
    demos = [np.column_stack([np.linspace(0, 2, 21), np.arange(21.0)]),
             np.column_stack([np.linspace(1, 5, 41), np.arange(41.0)])]
    out = alignment.time_scale(demos)
    assert all(len(d) == 31 for d in out)
    assert all(d[0, 0] == 0.0 and d[-1, 0] == pytest.approx(3.0) for d in out)
    assert out[0][-1, 1] == pytest.approx(20.0) and out[1][-1, 1] == pytest.approx(40.0)


def test_dtw_alignment_undoes_a_time_warp():
    t = np.linspace(0, 1, 200)
    ref = np.column_stack([t, np.sin(2 * np.pi * t) * 2.0])
    warped = np.column_stack([t, np.sin(2 * np.pi * t ** 1.4) * 1.0])
    aligned, ref_index = alignment.dtw_align([warped, ref])
    assert ref_index == 1  # the larger max-min range of z
    before = np.abs(warped[:, 1] / 1.0 - ref[:, 1] / 2.0).max()
    after = np.abs(aligned[0][:, 1] / 1.0 - ref[:, 1] / 2.0).max()
    assert after < 0.1 * before


# -- HMM --------------------------------------------------------------------------------
def test_em_log_likelihood_never_decreases_and_structure_is_kept():
    demos = smooth_demos()
    model = SkillModel(n_states=6, align='time_scale', n_iter=60, tol=0).fit(demos)
    h = model.history_
    assert len(h) == 61
    assert np.all(np.diff(h) >= -1e-9 * np.abs(h[:-1]))
    A = model.transmat_
    band = np.eye(6, dtype=bool) | np.eye(6, k=1, dtype=bool)
    assert np.all(A[~band] == 0.0)
    assert np.allclose(A.sum(axis=1), 1.0)
    assert np.all(A >= 0)
    assert model.startprob_[0] == pytest.approx(1.0)
    assert np.all(np.diff(model.gmm_means_[:, 0]) > 0), 'temporal means must increase'


def test_table1_state_temporal_means_strictly_increase(table1_models):
    for model in table1_models.values():
        assert np.all(np.diff(model.gmm_means_[:, 0]) > 0)
        hmm.check_left_right(model.transmat_)


def test_scaled_pass_falls_back_to_log_space_on_underflow():
    rng = np.random.default_rng(3)
    T, E, K = 60, 2, 4
    logb = rng.normal(size=(T, E, K))
    # demonstration 1 is explained only by the last state from the start: the reachable
    # states are 1e-400 less likely than the best one, so the scaled sums underflow
    logb[:, 1, :] = -1000.0
    logb[:, 1, -1] = 0.0
    stay = np.array([0.9, 0.9, 0.9, 1.0])
    start = np.array([1.0, 0, 0, 0])
    est = hmm.forward_backward(logb, np.array([T, T]), start, stay)
    g, s, m, ll = hmm._forward_backward_log(logb[:, 1], start, stay)
    assert np.isfinite(est.log_likelihood)
    assert est.per_demo[1] == pytest.approx(ll, rel=1e-12)
    assert np.allclose(est.gamma[:, 1], g)
    # and the normal demonstration agrees with the log-space pass too
    g0, s0, m0, ll0 = hmm._forward_backward_log(logb[:, 0], start, stay)
    assert est.per_demo[0] == pytest.approx(ll0, rel=1e-10)
    assert np.allclose(est.gamma[:, 0], g0, atol=1e-10)


def test_padding_of_unequal_lengths_matches_separate_passes():
    rng = np.random.default_rng(4)
    seqs = [rng.normal(size=(40, 2)), rng.normal(size=(25, 2))]
    start, A, means, covars = initialisation.initial_parameters(
        [np.column_stack([np.arange(len(s)), s]) for s in seqs], 3)
    stay = np.diag(A)
    both = hmm.e_step(hmm.Batch.from_list(seqs), start, stay, means, covars)
    for e, s in enumerate(seqs):
        one = hmm.e_step(hmm.Batch.from_list([s]), start, stay, means, covars)
        assert both.per_demo[e] == pytest.approx(one.log_likelihood, rel=1e-12)
        assert np.allclose(both.gamma[:len(s), e], one.gamma[:, 0])
        assert np.all(both.gamma[len(s):, e] == 0)


def test_degenerate_data_fits_thanks_to_the_covariance_floor():
    t = np.linspace(0, 1, 80)
    demo = np.column_stack([t, np.sin(3 * t), np.full_like(t, 0.7), t ** 2])
    model = SkillModel(n_states=4, align='dtw').fit([demo, demo.copy(), demo.copy()])
    assert np.all(np.isfinite(model.covars_))
    for c in model.covars_:
        np.linalg.cholesky(c)
    x = model.predict(t)
    assert np.allclose(x[:, 1], 0.7, atol=1e-6)  # the constant dimension is reproduced


# -- GMR --------------------------------------------------------------------------------
def test_gmr_reproduces_a_linear_demonstration_exactly():
    demos = []
    for n in (50, 61, 73):
        t = np.linspace(0.0, 3.0, n)
        demos.append(np.column_stack([t, 0.5 * t - 1.0, -2.0 * t + 0.25]))
    model = SkillModel(n_states=4, align='none').fit(demos)
    t = np.linspace(0.0, 3.0, 301)
    for eps in (0.5, 1.0, 3.0):
        x = model.predict(t, smoothing=eps)
        assert np.allclose(x[:, 0], 0.5 * t - 1.0, atol=1e-9)
        assert np.allclose(x[:, 1], -2.0 * t + 0.25, atol=1e-9)
        h = gmr.weights(t, model.gmm_means_, model.gmm_covars_, eps)
        assert h.shape == (len(t), 4)
        assert np.allclose(h.sum(axis=1), 1.0) and np.all(h >= 0)


def test_gmr_covariance_and_exact_derivatives(table1_models):
    model = table1_models['none']
    t = np.linspace(0.0, 4.0, 801)
    x, cov = model.predict(t, smoothing=1.0, return_cov=True)
    assert x.shape == (801, 1) and cov.shape == (801, 1, 1)
    assert np.all(cov[:, 0, 0] > 0)
    x0, x1, x2 = model.derivatives(t, smoothing=1.0)
    assert np.allclose(x0, x)
    h = 1e-5
    fd1 = (model.predict(t + h) - model.predict(t - h)) / (2 * h)
    fd2 = (model.predict(t + h) - 2 * model.predict(t) + model.predict(t - h)) / h ** 2
    assert np.allclose(x1, fd1, atol=1e-5 * np.abs(x1).max())
    assert np.allclose(x2, fd2, atol=1e-3 * np.abs(x2).max())


def test_regression_at_epsilon_1_stays_close_to_the_mean_of_aligned_demos(table1_models):
    model = table1_models['dtw']
    aligned = alignment.align(table1_demos(), 'dtw', None, model.dtw_window)   # as fit() does
    t = aligned[0][:, 0]
    mean = np.mean([d[:, 1] for d in aligned], axis=0)
    x = model.predict(t, smoothing=1.0)[:, 0]
    rms = np.sqrt(np.mean((x - mean) ** 2))
    assert rms < 0.1  # the demonstrations' amplitude is 1
    assert np.abs(x - mean).max() < 0.3


def test_max_acceleration_decreases_as_smoothing_grows(table1_models):
    t = np.linspace(0.0, 4.0, 4001)
    for model in table1_models.values():
        peaks = [np.abs(model.derivatives(t, eps)[2]).max() for eps in (0.5, 1.0, 2.0, 3.0)]
        assert all(a > b for a, b in zip(peaks, peaks[1:])), peaks


def test_results_do_not_change_with_time_in_milliseconds():
    s = SkillModel(n_states=11, align='dtw').fit(table1_demos())
    ms = SkillModel(n_states=11, align='dtw').fit(table1_demos(unit=1000.0))
    t = np.linspace(0.0, 4.0, 201)
    assert np.allclose(s.predict(t), ms.predict(t * 1000.0), rtol=1e-9, atol=1e-9)
    assert s.log_likelihood_ == pytest.approx(ms.log_likelihood_, rel=1e-10)
    assert np.allclose(ms.gmm_means_[:, 0], 1000.0 * s.gmm_means_[:, 0], rtol=1e-9)
    assert ms.duration_ == pytest.approx(1000.0 * s.duration_)


# -- topology -------------------------------------------------------------------------------
def test_automatic_topology_by_bic_and_cross_validation():
    demos = smooth_demos(n=3, T=120, D=2)
    bic = SkillModel(n_states=0, selection='bic', max_states=6, grow_to=6).fit(demos)
    cv = SkillModel(n_states=0, selection='cv', max_states=6, grow_to=6).fit(demos)
    for model in (bic, cv):
        assert 2 <= model.n_states_ <= 6
        assert set(model.selection_scores_) == set(range(2, 7))
        assert model.n_states_ == min(model.selection_scores_, key=model.selection_scores_.get)
    assert topology.n_parameters(3, 2) == 2 + 6 + 9
    with pytest.raises(ValueError, match='at least 3'):
        SkillModel(n_states=0, selection='cv').fit(demos[:2])


def _scores(best):
    """A select() whose score falls to its minimum at ``best`` states (None: never)."""
    def select(demos, states):
        scores = {k: float(abs(k - best)) if best else -float(k) for k in states}
        return min(scores, key=scores.get), scores
    return select


def test_a_choice_at_the_top_of_the_range_grows_it_until_it_is_inside():
    demos = smooth_demos(n=2, T=200, D=1)            # the data allows 100 states
    said = []
    best, scores = topology.select_growing(_scores(15), demos, 2, 12, 24, said.append)
    assert best == 15 and sorted(scores) == list(range(2, 17))     # 12 -> 16
    assert len(said) == 1 and 'trying 13..16' in said[0]
    assert topology.describe_choice(best, scores) == \
        '15 states chosen by BIC among 2..16 (inside the range: a minimum)'
    best, scores = topology.select_growing(_scores(16), demos, 2, 12, 24, said.append)
    assert best == 16 and max(scores) == 20 and 'trying 17..20' in said[-1]
    # better and better: the range stops at the cap, and the answer says it is at the edge
    best, scores = topology.select_growing(_scores(None), demos, 2, 12, 24)
    assert best == 24 and max(scores) == 24
    assert 'at the top of the range tried' in topology.describe_choice(best, scores)
    # no growth past what the data allows, nor when the cap is the top already
    short = smooth_demos(n=2, T=30, D=1)
    limit = topology.max_states(short)                # half the shortest: 10-19
    assert max(topology.select_growing(_scores(None), short, 2, 8, 24)[1]) == limit
    assert max(topology.select_growing(_scores(None), demos, 2, 12, 12)[1]) == 12
    assert 'at the bottom' in topology.describe_choice(2, {2: 0.0, 3: 1.0})


def test_a_best_choice_below_skipped_counts_ends_the_growth():
    # the first hour's short recordings on a busy machine: 5 states and more received no
    # samples (select_bic skips them), 4 scored best; the range used to grow 5..8 again
    # and again, forever
    demos = smooth_demos(n=2, T=200, D=1)
    asked, said = [], []

    def select(demos, states):
        asked.extend(states)
        assert len(asked) < 100, f'the same states asked again and again: {asked[-8:]}'
        scores = {k: -float(k) for k in states if k <= 4}
        return min(scores, key=scores.get), scores

    best, scores = topology.select_growing(select, demos, 2, 12, 24, said.append)
    assert best == 4 and sorted(scores) == [2, 3, 4]
    assert sorted(asked) == list(range(2, 13)) and said == []


def test_the_model_grows_its_bic_range_from_an_edge_choice(monkeypatch):
    demos = smooth_demos(n=2, T=200, D=1)
    monkeypatch.setattr(topology, 'select_bic',
                        lambda d, states, fit, progress=None: _scores(9)(d, states))
    model = SkillModel(n_states=0, max_states=6, grow_to=24, n_iter=2).fit(demos)
    assert model.n_states_ == 9 and sorted(model.selection_scores_) == list(range(2, 11))
    assert SkillModel(grow_to=30).get_params()['grow_to'] == 30
    with pytest.raises(ValueError, match='grow_to must be a positive integer'):
        SkillModel(grow_to=0).fit(demos)


# -- bad input -------------------------------------------------------------------------------
@pytest.mark.parametrize('demos, match', [
    ([], 'no demonstrations'),
    ([np.column_stack([np.arange(10.0), np.arange(10.0)])], 'at least 2'),
    ([np.ones((10, 3)), np.ones((10, 3))], 'strictly increase'),
    ([np.column_stack([np.arange(10.0), np.r_[np.arange(9.0), np.nan]])] * 2, 'NaN'),
    ([np.column_stack([np.arange(10.0), np.r_[np.arange(9.0), np.inf]])] * 2, 'NaN or inf'),
    ([np.column_stack([np.arange(10.0)] * 3), np.column_stack([np.arange(10.0)] * 2)],
     'dimensions'),
    ([np.arange(10.0)] * 2, 'shape'),
])
def test_bad_demonstrations_are_rejected_with_a_message(demos, match):
    with pytest.raises(ValueError, match=match):
        SkillModel(n_states=2).fit(demos)


def test_too_many_states_and_bad_hyper_parameters():
    demos = smooth_demos(n=2, T=30, D=1)
    with pytest.raises(ValueError, match='larger than the data allows'):
        SkillModel(n_states=50).fit(demos)
    with pytest.raises(ValueError, match='unknown align'):
        SkillModel(align='warp').fit(demos)
    with pytest.raises(ValueError, match='smoothing'):
        SkillModel(smoothing=0).fit(demos)
    with pytest.raises(ValueError, match='not fitted'):
        SkillModel().predict([0.0])


# -- the estimator contract (scikit-learn's) -------------------------------------------------
def test_constructor_only_stores_hyper_parameters_and_get_params_reads_them():
    model = SkillModel(n_states=3, smoothing=2.0)
    assert vars(model) == model.get_params() == model.get_params(deep=False)
    assert model.get_params(deep=True)['n_states'] == 3
    copy = SkillModel(**model.get_params())
    assert copy.get_params() == model.get_params()
    assert repr(model) == 'SkillModel(n_states=3, smoothing=2.0)'


def test_set_params_validates_all_or_nothing():
    model = SkillModel()
    assert model.set_params(n_states=4, align='none') is model
    assert (model.n_states, model.align) == (4, 'none')
    with pytest.raises(ValueError, match=r"invalid parameter\(s\) \['states'\]"):
        model.set_params(states=3)
    with pytest.raises(ValueError, match='unknown align'):
        model.set_params(n_states=5, align='warp')
    assert (model.n_states, model.align) == (4, 'none')      # nothing changed
    for bad, match in (({'smoothing': -1.0}, 'smoothing'), ({'min_states': 0}, 'min_states'),
                       ({'min_states': 9, 'max_states': 3}, 'larger than max_states'),
                       ({'tol': float('nan')}, 'tol'), ({'dtw_window': 0}, 'dtw_window')):
        with pytest.raises(ValueError, match=match):
            SkillModel().set_params(**bad)


@pytest.mark.parametrize('call', [
    lambda m: m.predict([0.0]), lambda m: m.derivatives([0.0]), lambda m: m.trajectory(),
    lambda m: m.score([np.ones((3, 2))]), lambda m: m.bic([np.ones((3, 2))]),
    lambda m: m.save('never.npz'), lambda m: m.n_states_,
])
def test_every_public_method_of_an_unfitted_model_raises_not_fitted(call, tmp_path):
    with pytest.raises(NotFittedError, match='not fitted yet; call fit'):
        call(SkillModel())
    assert issubclass(NotFittedError, ValueError) and issubclass(NotFittedError, AttributeError)
    assert not (tmp_path / 'never.npz').exists()


def test_fit_and_load_give_the_same_fitted_attributes(tmp_path):
    from graspil_ros.learning.model import FITTED_ATTRIBUTES
    fitted = SkillModel(n_states=3).fit(smooth_demos(n=3, T=60, D=2), names=['a', 'b'])
    loaded = SkillModel.load(fitted.save(tmp_path / 'm.npz'))

    def learned(m):
        return {k for k in vars(m) if k.endswith('_') and not k.startswith('_')}
    assert learned(fitted) == learned(loaded) == set(FITTED_ATTRIBUTES)
    for name in FITTED_ATTRIBUTES:
        a, b = getattr(fitted, name), getattr(loaded, name)
        assert type(a) is type(b), name
        if isinstance(a, np.ndarray):
            assert np.array_equal(a, b), name
        else:
            assert a == b, name
    assert loaded.get_params() == fitted.get_params()


def test_every_public_method_checks_its_arguments(tmp_path):
    model = SkillModel(n_states=3).fit(smooth_demos(n=3, T=60, D=2))
    for bad in (0.0, -1.0, float('nan'), float('inf'), 'x'):
        with pytest.raises(ValueError, match='smoothing must be a finite number > 0'):
            model.predict([0.5], smoothing=bad)
        with pytest.raises(ValueError, match='smoothing must be a finite number > 0'):
            model.derivatives([0.5], smoothing=bad)
    with pytest.raises(ValueError, match='finite times'):
        model.derivatives([[0.1, float('nan')]])
    for bad in (0, -5.0, float('nan'), True):
        with pytest.raises(ValueError, match='rate must be'):
            model.trajectory(rate=bad)
    with pytest.raises(ValueError, match='dimensions'):
        model.bic([np.column_stack([np.arange(5.0)] * 4)])
    with pytest.raises(ValueError, match='metadata must be a dict'):
        model.save(tmp_path / 'a.npz', metadata=['x'])
    with pytest.raises(ValueError, match='JSON-serialisable'):
        model.save(tmp_path / 'b.npz', metadata={'x': object()})
    assert not list(tmp_path.iterdir())
    model.save(tmp_path / 'c.npz', metadata={'mode': 'test'})
    assert model.metadata_ == {'mode': 'test'}        # as load gives it back


# -- files -------------------------------------------------------------------------------------
def test_save_load_round_trips_exactly(tmp_path, table1_models):
    model = table1_models['dtw']
    model.dimension_names_ = ['x']
    path = model.save(tmp_path / 'm.npz', metadata={'mode': 'test'})
    back = SkillModel.load(path)
    t = np.linspace(0, 4, 333)
    for eps in (0.5, 2.0):
        a, ca = model.predict(t, eps, return_cov=True)
        b, cb = back.predict(t, eps, return_cov=True)
        assert np.array_equal(a, b) and np.array_equal(ca, cb)
    for name in ('startprob_', 'transmat_', 'means_', 'covars_', 'gmm_means_', 'gmm_covars_',
                 'history_'):
        assert np.array_equal(getattr(model, name), getattr(back, name)), name
    assert back.dimension_names_ == ['x'] and back.get_params() == model.get_params()
    assert back.log_likelihood_ == model.log_likelihood_ and back.metadata_ == {'mode': 'test'}


def _rewrite(src, dst, change):
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(dst, 'w') as zout:
        for item in zin.infolist():
            zout.writestr(item, change(item.filename, zin.read(item.filename)))


def test_tampered_and_foreign_model_files_fail_clearly(tmp_path, table1_models):
    good = table1_models['none'].save(tmp_path / 'good.npz')

    def flip(name, data):
        if name == 'gmm_means.npy':
            data = bytearray(data)
            data[-3] ^= 0x40
            data = bytes(data)
        return data
    _rewrite(good, tmp_path / 'tampered.npz', flip)
    with pytest.raises(ModelFormatError, match='checksum'):
        SkillModel.load(tmp_path / 'tampered.npz')

    def other_version(name, data):
        if name == 'header.npy':
            arr = np.load(__import__('io').BytesIO(data))
            header = json.loads(bytes(arr).decode())
            header['format_version'] = 99
            buf = __import__('io').BytesIO()
            np.save(buf, np.frombuffer(json.dumps(header).encode(), dtype=np.uint8))
            data = buf.getvalue()
        return data
    _rewrite(good, tmp_path / 'v99.npz', other_version)
    with pytest.raises(ModelFormatError, match='version 99'):
        SkillModel.load(tmp_path / 'v99.npz')

    (tmp_path / 'garbage.npz').write_bytes(b'not a zip at all')
    with pytest.raises(ModelFormatError, match='not a readable model'):
        SkillModel.load(tmp_path / 'garbage.npz')


def test_a_pickle_in_a_model_file_is_never_executed(tmp_path):
    marker = tmp_path / 'executed'

    class Exploit:
        def __reduce__(self):
            return (marker.write_text, ('pwned',))

    bad = np.empty(1, dtype=object)
    bad[0] = Exploit()
    np.savez(tmp_path / 'evil.npz', header=np.frombuffer(b'{}', dtype=np.uint8), gmm_means=bad)
    with pytest.raises(ModelFormatError):
        SkillModel.load(tmp_path / 'evil.npz')
    assert not marker.exists()


def test_long_sequences_stay_finite():
    # 3 x 4001 samples: Rabiner's c-scaled beta overflows here for ruled-out states
    model = SkillModel(n_states=11, align='none', n_iter=8, tol=0).fit(table1_demos(1000.0))
    assert np.all(np.isfinite(model.history_))
    assert np.all(np.diff(model.history_) >= -1e-9 * np.abs(model.history_[:-1]))


def test_blas_threads_are_restored():
    from graspil_ros.learning.threads import blas_threads, get_blas_threads
    before = get_blas_threads()
    with blas_threads(1):
        assert all(n == 1 for n in get_blas_threads())
    assert get_blas_threads() == before


def test_score_bic_and_trajectory(table1_models):
    model = table1_models['none']
    demos = table1_demos()
    assert model.score(demos) == pytest.approx(model.log_likelihood_, rel=1e-9)
    assert model.bic(demos) > -2 * model.log_likelihood_
    t, x, var = model.trajectory(rate=50.0, smoothing=2.0)
    assert t[0] == 0.0 and t[-1] == pytest.approx(model.duration_) and len(t) == 201
    assert np.allclose(x, model.predict(t, 2.0)) and np.all(var >= 0)
    with pytest.raises(ValueError, match='dimensions'):
        model.score([np.column_stack([t, t, t])])


def test_expanded_emission_densities_equal_the_direct_ones():
    rng = np.random.default_rng(5)
    X = rng.normal(size=(500, 4)) * [1.0, 10.0, 0.1, 3.0] + 5.0
    batch = hmm.Batch.from_list([X[:300], X[300:]])
    moments = hmm.Moments(batch)
    means = rng.normal(size=(3, 4)) + 5.0
    A = rng.normal(size=(3, 4, 4))
    covars = np.einsum('kij,klj->kil', A, A) + 0.1 * np.eye(4)
    direct = hmm.log_gaussian(batch.flat, means, covars)
    assert np.allclose(hmm.log_gaussian_moments(moments, means, covars), direct,
                       rtol=1e-10, atol=1e-9)
    tiny = covars * 1e-12   # the expansion would cancel: the direct form is used
    assert np.allclose(hmm.log_gaussian_moments(moments, means, tiny),
                       hmm.log_gaussian(batch.flat, means, tiny), rtol=1e-12)

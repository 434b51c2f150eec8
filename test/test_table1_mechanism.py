"""Table I (section III-C): where the early narrow states come from, and the cells' bounds.

Stage by stage on the three demonstrations of eq. (2) with the paper's settings (11 states,
left-right, one Gaussian per state): k-means gives equal time segments; Baum-Welch on the
spatial values then gives the first descending zero crossing a state that is narrow in
time *within each demonstration*, and the three demonstrations cross there within 0.1 s
of each other (later crossings 0.2-0.35 s), so that state keeps the steepest slope and
carries the largest |x-dot| of the regression at eps >= 1. See docs/learning.md.
"""

import numpy as np
import pytest

from graspil_ros.experiments import table1
from graspil_ros.learning import alignment, initialisation


@pytest.fixture(scope='module')
def demos():
    return table1.demonstrations(100.0)


@pytest.fixture(scope='module')
def model(demos):
    return table1.fit(demos)


@pytest.fixture(scope='module')
def rows(model, demos):
    return {r['smoothing']: r for r in (table1.evaluate(model, demos, e)
                                        for e in table1.SMOOTHING)}


def test_kmeans_initialisation_gives_equal_time_segments(demos):
    points = np.concatenate(demos)
    _, labels = initialisation.kmeans(initialisation.scale_for_kmeans(points), 11)
    stds = [points[labels == k, 0].std() for k in range(11)]
    # a 4 s / 11 segment has std 0.105 s: no state is narrow after initialisation
    assert min(stds) > 0.095 and max(stds) < 0.12


def test_em_makes_the_first_crossing_state_narrow_and_steep(model, demos):
    analysis = table1.crossing_analysis(model, demos, smoothing=(2.0,))
    first, later = analysis[0], analysis[1:]
    assert first['direction'] == 'down'
    # the demonstrations agree in time at the first crossing, not later
    assert first['spread_s'] < 0.1
    assert all(a['spread_s'] > 0.19 for a in later)
    # the state there is narrow and keeps most of the cosine's slope (omega = 3.77 /s)
    assert first['state_t_std'] < 0.105
    assert abs(first['state_slope']) > 0.8 * table1.OMEGA
    assert all(a['state_t_std'] > 0.115 for a in later)
    assert all(abs(a['state_slope']) < 0.66 * abs(first['state_slope']) for a in later)
    # narrow within each demonstration: not an artefact of pooling the three
    aligned = alignment.align(demos, model.align, None, model.dtw_window)   # as fit() does
    fitted = model._fit_fixed(aligned, model.n_states_)
    gamma = fitted.hmm.final.gamma[:, :, first['state']]
    t = aligned[0][:, 0]
    for e in range(3):
        g = gamma[:, e] / gamma[:, e].sum()
        assert np.sqrt(g @ (t - g @ t) ** 2) < 0.1
    # and the regression's steepest point sits there at eps 2
    assert first['max_abs_xdot']['2.0'] == pytest.approx(
        max(a['max_abs_xdot']['2.0'] for a in analysis))


def test_table1_cells_stay_within_the_reported_bounds(rows, demos):
    for eps, (rms, xd, xdd) in table1.PAPER.items():
        r = rows[eps]
        # as written (signed maxima): within 25 % of the paper on every cell
        assert table1.relative(r['max_xdot'], xd) == pytest.approx(0.0, abs=0.25)
        assert table1.relative(r['max_xddot'], xdd) == pytest.approx(0.0, abs=0.25)
        # plain RMS: far below the paper's, bounded below by the demonstrations' spread
        assert table1.rms_floor(demos) <= r['rms'] < 0.34
        assert -0.52 < table1.relative(r['rms'], rms) < -0.40
        # the alternative RMS definition (sqrt of the sum over the three demos)
        assert r['rms_sum'] == pytest.approx(np.sqrt(3.0) * r['rms'])
        assert table1.relative(r['rms_sum'], rms) == pytest.approx(0.0, abs=0.12)
    # magnitude of x-dot: the first (descending) crossing keeps it high at eps 2 and 3
    for eps, low, high in ((2.0, 0.40, 0.60), (3.0, 0.60, 0.80)):
        r = rows[eps]
        assert low < table1.relative(r['max_abs_xdot'], table1.PAPER[eps][1]) < high
        assert r['t_max_abs_xdot'] < 0.5 and r['max_abs_xdot'] > r['max_xdot']
    # the paper's trend: smoother and slower with epsilon, at the price of precision
    ordered = [rows[e] for e in table1.SMOOTHING]
    assert all(a['max_xdot'] > b['max_xdot'] for a, b in zip(ordered, ordered[1:]))
    assert all(a['max_xddot'] > b['max_xddot'] for a, b in zip(ordered, ordered[1:]))
    assert ordered[-1]['rms'] > ordered[0]['rms']


def test_an_independent_hmmlearn_pipeline_finds_the_same_states(model, demos):
    """The same section III pipeline on hmmlearn + scipy (``make bench-deps``)."""
    hmm_mod = pytest.importorskip('hmmlearn.hmm')
    from scipy.cluster.vq import kmeans2
    K = 11
    T = np.concatenate([d[:, 0] for d in demos])
    X = np.concatenate([d[:, 1] for d in demos])
    P = np.column_stack([T * 10.0 * np.ptp(X) / np.ptp(T), X])
    edges = np.linspace(0.0, 4.0, K + 1)
    seeds = np.array([P[(T >= a) & (T <= b)].mean(axis=0) for a, b in zip(edges, edges[1:])])
    centers, labels = kmeans2(P, seeds, minit='matrix', iter=100)
    rank = np.empty(K, int)
    rank[np.argsort(centers[:, 0])] = np.arange(K)
    labels = rank[labels]
    stay = 1.0 - 1.0 / (np.bincount(labels, minlength=K) / 3.0)
    A = np.diag(stay)
    A[np.arange(K - 1), np.arange(1, K)] = 1.0 - stay[:-1]
    A[-1, -1] = 1.0
    ref = hmm_mod.GaussianHMM(K, covariance_type='full', init_params='', params='stmc',
                              n_iter=100, tol=1e-4)
    ref.startprob_ = np.eye(K)[0]
    ref.transmat_ = A
    ref.means_ = np.array([[X[labels == k].mean()] for k in range(K)])
    ref.covars_ = np.array([[[X[labels == k].var()]] for k in range(K)])
    lengths = [len(d) for d in demos]
    ref.fit(X[:, None], lengths)
    G = ref.predict_proba(X[:, None], lengths)
    w = G.sum(axis=0)
    t_mu = G.T @ T / w
    t_std = np.sqrt(np.einsum('nk,nk->k', G, (T[:, None] - t_mu) ** 2) / w)
    np.testing.assert_allclose(t_mu, model.gmm_means_[:, 0], atol=0.02)
    np.testing.assert_allclose(t_std, np.sqrt(model.gmm_covars_[:, 0, 0]), atol=0.01)

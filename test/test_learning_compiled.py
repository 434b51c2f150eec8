"""The compiled learning kernels equal their numpy references (graspil_ros.learning.kernels)."""

import numpy as np
import pytest
from test_learning_core import smooth_demos, table1_demos

from graspil_ros.demos import synthetic
from graspil_ros.learning import alignment, gmr, hmm, initialisation, kernels, SkillModel
from graspil_ros.learning.alignment import time_scale


def grasp_demos(n=3, T=300, seed=0):
    """Synthetic 13-dimensional grasps (the learner's tension vector), time in column 0."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        v = synthetic.Variation.random(rng, noise=0.0)
        t = np.linspace(0.0, v.duration, T + int(rng.integers(-20, 20)))
        d = synthetic.learned_vector(t, v, 'tension')
        d[:, 1:] += rng.normal(0.0, 2e-3, d[:, 1:].shape)
        out.append(d)
    return out


CASES = {
    'table1_11_states': (table1_demos(), 11, 30),
    'smooth_unequal_lengths': (smooth_demos(), 5, 30),
    'grasp_13d': (time_scale(grasp_demos()), 6, 10),
    'grasp_13d_unequal': (grasp_demos(seed=1), 3, 10),
}


def close(a, b, rel=1e-9):
    """|a - b| <= rel * max|b| elementwise (relative to the array's scale)."""
    a, b = np.asarray(a), np.asarray(b)
    return np.all(np.abs(a - b) <= rel * max(np.abs(b).max(), 1e-300))


@pytest.mark.parametrize('name', CASES)
def test_compiled_baum_welch_equals_the_numpy_reference(name):
    demos, K, n_iter = CASES[name]
    init = initialisation.initial_parameters(demos, K)
    seqs = [d[:, 1:] for d in demos]
    fast = hmm.baum_welch(seqs, *init, n_iter=n_iter, tol=0, backend='compiled')
    ref = hmm.baum_welch(seqs, *init, n_iter=n_iter, tol=0, backend='numpy')
    assert fast.n_iter == ref.n_iter == n_iter
    for key in ('startprob', 'transmat', 'means', 'covars'):
        assert close(getattr(fast, key), getattr(ref, key)), key
    assert np.allclose(fast.history, ref.history, rtol=1e-9, atol=0)
    assert fast.final.log_likelihood == pytest.approx(ref.final.log_likelihood, rel=1e-9)
    assert fast.final.gamma.shape == ref.final.gamma.shape
    assert close(fast.final.gamma, ref.final.gamma)
    assert close(fast.final.per_demo, ref.final.per_demo)


def test_compiled_emission_densities_equal_the_reference():
    rng = np.random.default_rng(5)
    X = np.ascontiguousarray(rng.normal(size=(300, 4)) * [1.0, 10.0, 0.1, 3.0])
    means = rng.normal(size=(3, 4))
    A = rng.normal(size=(3, 4, 4))
    covars = np.einsum('kij,klj->kil', A, A) + 0.1 * np.eye(4)
    out = np.empty((300, 3))
    kernels.log_densities(X, means, covars, out)
    assert np.allclose(out, hmm.log_gaussian(X, means, covars), rtol=1e-12, atol=1e-10)
    with pytest.raises(np.linalg.LinAlgError):
        kernels.log_densities(X, means, -covars, out)


def test_compiled_pass_falls_back_to_log_space_on_underflow():
    # the second demonstration is explained only by the last state: the scaled forward
    # underflows and the demonstration is redone in log space, as in the reference
    t = np.linspace(0.0, 1.0, 60)
    good = np.column_stack([np.sin(3 * t), np.cos(2 * t)])
    far = np.column_stack([np.full_like(t, 40.0), np.full_like(t, -40.0)])
    means = np.array([[0.0, 1.0], [0.5, 0.5], [1.0, 0.0], [40.0, -40.0]])
    covars = np.array([np.eye(2) * 0.05] * 4)
    start, stay = np.eye(4)[0], np.array([0.9, 0.9, 0.9, 1.0])
    engine = hmm.CompiledEStep([good, far])
    ll, stats = engine.run(start, stay, means, covars)
    ref = hmm.e_step(hmm.Batch.from_list([good, far]), start, stay, means, covars)
    assert np.isfinite(ll) and ll == pytest.approx(ref.log_likelihood, rel=1e-10)
    est = engine.estep()
    assert np.allclose(est.gamma, ref.gamma, atol=1e-10)
    assert np.allclose(stats.stay, ref.stay, rtol=1e-9)
    assert np.allclose(stats.move, ref.move, rtol=1e-9, atol=1e-12)


def test_long_demonstrations_stay_finite_compiled():
    # 3 x 4001 samples, where Rabiner's c-scaled beta overflows for ruled-out states
    demos = table1_demos(1000.0)
    init = initialisation.initial_parameters(demos, 11)
    res = hmm.baum_welch([d[:, 1:] for d in demos], *init, n_iter=5, tol=0)
    assert np.all(np.isfinite(res.history)) and np.isfinite(res.final.log_likelihood)
    assert np.all(np.diff(res.history) >= -1e-9 * np.abs(res.history[:-1]))


def test_unknown_backend_is_rejected():
    demos = table1_demos()
    init = initialisation.initial_parameters(demos, 3)
    with pytest.raises(ValueError, match='backend'):
        hmm.baum_welch([d[:, 1:] for d in demos], *init, backend='fortran')


@pytest.mark.parametrize('window', [None, 5, 2.5])
def test_compiled_dtw_equals_the_reference(window):
    rng = np.random.default_rng(2)
    for n, m in ((1, 1), (1, 7), (9, 1), (40, 40), (57, 43), (120, 150)):
        a, b = rng.normal(size=n), rng.normal(size=m)
        if window is not None and abs(n - m) > 3:
            continue
        cost, path = alignment.dtw(a, b, window)
        ref_cost, ref_path = alignment.dtw(a, b, window, backend='numpy')
        assert cost == pytest.approx(ref_cost, rel=1e-12, abs=1e-12)
        assert np.array_equal(path, ref_path)
    with pytest.raises(ValueError, match='window'):
        alignment.dtw(np.zeros(40), np.zeros(4), window=1)


def test_compiled_gmr_equals_the_reference():
    model = SkillModel(n_states=6, align='none').fit(time_scale(grasp_demos(T=200)))
    t = np.linspace(-0.5, model.duration_ + 0.5, 777)
    for eps in (0.5, 1.0, 3.0):
        x, cov = gmr.regress(t, model.gmm_means_, model.gmm_covars_, eps, return_cov=True)
        rx, rcov = gmr.regress(t, model.gmm_means_, model.gmm_covars_, eps, return_cov=True,
                               backend='numpy')
        assert close(x, rx, 1e-10)
        assert close(cov, rcov, 1e-7)       # the reference's expanded form loses digits
        assert np.array_equal(cov, np.swapaxes(cov, 1, 2))
        assert close(gmr.regress(t, model.gmm_means_, model.gmm_covars_, eps), rx, 1e-10)

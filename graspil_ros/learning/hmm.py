"""Left-right Gaussian HMM: Baum-Welch over several demonstrations (paper section III-A-3).

The model has K states, one full-covariance Gaussian per state over the D spatial
dimensions, a start distribution and an upper bidiagonal transition matrix (state i stays
with ``a_ii`` or moves on to i+1 with ``1 - a_ii``; the last state is absorbing). EM keeps
that structure: transitions that start at zero stay zero.

Numerics (scaled forward-backward, Rabiner's scaling):

* Emission log-densities are computed once per iteration for every sample and state, from
  one Cholesky factor per state (:func:`log_gaussian`).
* Per sample, the largest log-density over the states is taken out before exponentiation
  and added back into the log-likelihood, and every forward step is normalised by its sum
  ``c_t``; ``log L = sum_t (log c_t + max_i log b_t(i))``.
* All demonstrations advance together: arrays are time-major ``(T, E, K)``, shorter
  demonstrations padded and masked, so the Python loop runs ``max T_e`` times per pass
  and each step is a handful of numpy calls on an ``(E, K)`` block (the bidiagonal
  transition matrix costs one small matrix product).
* Emission log-densities of all K states come from one matrix product of the samples
  with the stacked inverse Cholesky factors; the M-step's second moments from one
  product of the responsibilities with the precomputed sample outer products (of the
  centred data, against cancellation).
* If a demonstration's forward sum underflows to zero (no reachable state explains a
  sample within 1e-308 of the best one), that demonstration is redone in log space
  (:func:`_forward_backward_log`), so the result stays finite.

Covariance floor (documented, ``reg_covar``): after each M-step every covariance is
expressed in units of the data's per-dimension standard deviation (a constant dimension
uses a small fraction of the largest one) and eigenvalues below ``reg_covar`` are raised
to it. Well-conditioned covariances are untouched (EM stays exact and monotone); a
constant dimension or an exactly repeated demonstration fits instead of failing. A state
that receives (almost) no responsibility keeps its previous parameters.
"""

from dataclasses import dataclass, field
from typing import Callable, Sequence

import numpy as np
from scipy.linalg import solve_triangular

LOG_2PI = np.log(2.0 * np.pi)
#: Forward/backward vectors are renormalised every RENORM steps (see forward_backward).
RENORM = 8


def log_gaussian(X: np.ndarray, means: np.ndarray, covars: np.ndarray) -> np.ndarray:
    """Log-densities ``(N, K)`` of the rows of ``X`` (N, D) under K full Gaussians."""
    X = np.asarray(X, dtype=float)
    n, d = X.shape
    K = len(means)
    W = np.empty((d, K * d))
    offset = np.empty(K * d)
    const = np.empty(K)
    for k, (mu, cov) in enumerate(zip(means, covars)):
        L = np.linalg.cholesky(cov)
        Linv = solve_triangular(L, np.eye(d), lower=True, check_finite=False)
        W[:, k * d:(k + 1) * d] = Linv.T
        offset[k * d:(k + 1) * d] = Linv @ mu
        const[k] = -0.5 * d * LOG_2PI - np.log(np.diag(L)).sum()
    y = X @ W                       # (N, K*D): L_k^-1 x for every state at once
    y -= offset
    y *= y
    return const - 0.5 * y.reshape(n, K, d).sum(axis=2)


def log_gaussian_moments(moments: 'Moments', means: np.ndarray, covars: np.ndarray) -> np.ndarray:
    """:func:`log_gaussian` of the batch behind ``moments`` by the expanded quadratic form.

    ``(x-mu)' P (x-mu) = <xx', P> - 2 x' P mu + mu' P mu`` in the centred coordinates of
    :class:`Moments`: one product of the precomputed outer products with the K precision
    matrices (about twice as fast as :func:`log_gaussian`). The expansion cancels when a
    covariance is tiny against the spread of the data; then (a relative rounding error
    above about 1e-6 nats) the direct form is used.
    """
    Xc, outer = moments.Xc, moments.outer
    K, d = len(means), Xc.shape[1]
    P = np.empty((K, d, d))
    const = np.empty(K)
    for k, cov in enumerate(covars):
        L = np.linalg.cholesky(cov)
        Linv = solve_triangular(L, np.eye(d), lower=True, check_finite=False)
        P[k] = Linv.T @ Linv
        const[k] = -0.5 * d * LOG_2PI - np.log(np.diag(L)).sum()
    if np.trace(P, axis1=1, axis2=2).max() * moments.spread > 1e10:
        return log_gaussian(Xc, np.asarray(means) - moments.center, covars)
    mc = np.asarray(means) - moments.center
    Pm = np.einsum('kij,kj->ik', P, mc)             # (d, K)
    const -= 0.5 * np.einsum('ki,ik->k', mc, Pm)
    out = outer @ (P.reshape(K, d * d).T * -0.5)
    out += Xc @ Pm
    out += const
    return out


def bidiagonal(stay: np.ndarray) -> np.ndarray:
    """Return the K x K transition matrix with ``stay`` on the diagonal, ``1 - stay`` above."""
    stay = np.asarray(stay, dtype=float)
    A = np.diag(stay)
    A[np.arange(len(stay) - 1), np.arange(1, len(stay))] = 1.0 - stay[:-1]
    return A


def check_left_right(transmat: np.ndarray, atol: float = 1e-12) -> None:
    """Raise ValueError unless ``transmat`` is upper bidiagonal with rows summing to 1."""
    A = np.asarray(transmat, dtype=float)
    K = A.shape[0]
    if A.shape != (K, K):
        raise ValueError(f'transition matrix must be square, got {A.shape}')
    band = np.eye(K, dtype=bool) | np.eye(K, k=1, dtype=bool)
    if np.any(np.abs(A[~band]) > atol) or np.any(A < -atol):
        raise ValueError('transition matrix is not left-right (upper bidiagonal, >= 0)')
    if not np.allclose(A.sum(axis=1), 1.0, atol=1e-9):
        raise ValueError('transition matrix rows must sum to one')


@dataclass
class Batch:
    """Demonstrations stacked time-major: ``X`` (Tmax, E, D), ``mask`` (Tmax, E)."""

    X: np.ndarray
    lengths: np.ndarray
    mask: np.ndarray = field(init=False)

    def __post_init__(self):
        self.mask = np.arange(self.X.shape[0])[:, None] < self.lengths[None, :]

    @classmethod
    def from_list(cls, sequences: Sequence[np.ndarray]) -> 'Batch':
        """Pad a list of (T_e, D) arrays with each one's last sample."""
        seqs = [np.asarray(s, dtype=float) for s in sequences]
        lengths = np.array([len(s) for s in seqs])
        tmax = int(lengths.max())
        X = np.empty((tmax, len(seqs), seqs[0].shape[1]))
        for e, s in enumerate(seqs):
            X[:len(s), e] = s
            X[len(s):, e] = s[-1]
        return cls(X, lengths)

    @property
    def flat(self) -> np.ndarray:
        """All samples (padding included) as one (Tmax * E, D) array, time-major."""
        return self.X.reshape(-1, self.X.shape[2])


@dataclass
class EStep:
    """Posteriors of one E-step."""

    gamma: np.ndarray        # (Tmax, E, K), zero on padding
    stay: np.ndarray         # (K,) expected i -> i transitions
    move: np.ndarray         # (K-1,) expected i -> i+1 transitions
    log_likelihood: float
    per_demo: np.ndarray     # (E,) log-likelihood of each demonstration


def forward_backward(logb: np.ndarray, lengths: np.ndarray, startprob: np.ndarray,
                     stay: np.ndarray) -> 'EStep':
    """Scaled forward-backward on a bidiagonal chain for all demonstrations at once.

    ``logb`` (Tmax, E, K) emission log-densities, ``lengths`` (E,), ``startprob`` (K,),
    ``stay`` (K,) the diagonal of the transition matrix. Returns an :class:`EStep`.
    """
    T, E, K = logb.shape
    mask = np.arange(T)[:, None] < lengths[None, :]
    logb = np.where(mask[:, :, None], logb, 0.0)
    peak = logb.max(axis=2)
    b = np.exp(logb - peak[:, :, None])
    A = bidiagonal(stay)
    AT = np.ascontiguousarray(A.T)
    ones = np.ones(K)
    alpha = np.empty((T, E, K))
    beta = np.empty((T, E, K))
    tmp = np.empty((E, K))
    renorm = np.ones((T, E))
    av, bv, betav, rv = list(alpha), list(b), list(beta), list(renorm)
    # The vectors are renormalised only every RENORM steps (b <= 1 and A is stochastic,
    # so they can only shrink, by the per-step likelihoods c_t); in between a step is one
    # small matrix product and one product with b. The scales c_t follow afterwards from
    # the ratios of the sums. A sum that underflows anyway flags its demonstration, which
    # is redone in log space below (demonstrations are independent rows).
    with np.errstate(invalid='ignore', divide='ignore', over='ignore'):
        np.multiply(startprob[None, :], b[0], out=av[0])
        c0 = np.matmul(av[0], ones)
        av[0] /= c0[:, None]
        for t in range(1, T):
            np.matmul(av[t - 1], A, out=av[t])
            av[t] *= bv[t]
            if t % RENORM == 0:
                s = np.matmul(av[t], ones)
                av[t] /= s[:, None]
                rv[t][:] = s
        norms = alpha.sum(axis=2)
        alpha /= norms[:, :, None]
        log_scale = np.log(renorm)
        log_scale[0] = np.log(c0)
        last = lengths - 1
        cum = np.cumsum(log_scale, axis=0)
        per_demo = (cum[last, np.arange(E)] + np.log(norms[last, np.arange(E)])
                    + np.where(mask, peak, 0.0).sum(axis=0))
        bad = ~np.all(((norms > 0) & np.isfinite(norms)) | ~mask, axis=0)
        bad |= ~np.isfinite(per_demo)
        beta[T - 1] = 1.0 / K
        tail = int(last.min())
        for t in range(T - 2, -1, -1):
            np.multiply(bv[t + 1], betav[t + 1], out=tmp)
            np.matmul(tmp, AT, out=betav[t])
            if t % RENORM == 0:
                betav[t] /= np.matmul(betav[t], ones)[:, None]
            if t >= tail:
                betav[t][t >= last] = 1.0 / K
        beta /= beta.sum(axis=2, keepdims=True)
        gamma = alpha * beta
        gamma *= mask[:, :, None]
        gamma[:, bad] = 0.0
        norm = gamma.sum(axis=2, keepdims=True)
        bad |= np.any((norm[:, :, 0] <= 0) & mask, axis=0)
        norm[norm == 0] = 1.0
        gamma /= norm
        pred = alpha[:-1] * stay                 # alpha_t A: one-step prediction
        pred[:, :, 1:] += alpha[:-1, :, :-1] * (1.0 - stay[:-1])
        nxt = b[1:] * beta[1:]
        Z = np.einsum('tek,tek->te', pred, nxt)
        bad |= np.any((Z <= 0) & mask[1:], axis=0)
        nxt /= np.where(Z > 0, Z, 1.0)[:, :, None]
        nxt *= mask[1:, :, None]
        stay_e = np.einsum('tek,tek->ek', alpha[:-1], nxt) * stay
        move_e = np.einsum('tek,tek->ek', alpha[:-1, :, :-1], nxt[:, :, 1:]) * (1.0 - stay[:-1])
        bad |= ~(np.isfinite(gamma).all(axis=(0, 2)) & np.isfinite(stay_e).all(axis=1)
                 & np.isfinite(move_e).all(axis=1))
    for e in np.flatnonzero(bad):
        g, stay_e[e], move_e[e], per_demo[e] = _forward_backward_log(
            logb[:lengths[e], e], startprob, stay)
        gamma[:, e] = 0.0
        gamma[:lengths[e], e] = g
    return EStep(gamma, stay_e.sum(axis=0), move_e.sum(axis=0), float(per_demo.sum()),
                 per_demo)


def _logsumexp2(x, y):
    m = np.maximum(x, y)
    with np.errstate(invalid='ignore'):
        out = m + np.log(np.exp(x - m) + np.exp(y - m))
    return np.where(np.isneginf(m), -np.inf, out)


def _forward_backward_log(logb, startprob, stay):
    """Log-space pass for one demonstration: ``(gamma, stay counts, move counts, ll)``."""
    T, K = logb.shape
    with np.errstate(divide='ignore'):
        ls, lm, lpi = np.log(stay), np.log(1.0 - stay[:-1]), np.log(startprob)
    la = np.empty((T, K))
    la[0] = lpi + logb[0]
    for t in range(1, T):
        moved = np.full(K, -np.inf)
        moved[1:] = la[t - 1, :-1] + lm
        la[t] = _logsumexp2(la[t - 1] + ls, moved) + logb[t]
    lb = np.zeros((T, K))
    for t in range(T - 2, -1, -1):
        nb = lb[t + 1] + logb[t + 1]
        moved = np.full(K, -np.inf)
        moved[:-1] = nb[1:] + lm
        lb[t] = _logsumexp2(nb + ls, moved)
    top = la[-1].max()
    ll = top + np.log(np.exp(la[-1] - top).sum())
    g = np.exp(la + lb - ll)
    g /= g.sum(axis=1, keepdims=True)
    nb = lb[1:] + logb[1:]
    s_new = np.exp(la[:-1] + ls + nb - ll).sum(axis=0)
    m_new = np.exp(la[:-1, :-1] + lm + nb[:, 1:] - ll).sum(axis=0)
    return g, s_new, m_new, ll


def covariance_scale(X: np.ndarray) -> np.ndarray:
    """Per-dimension scale used by the covariance floor: std, constant dims get a floor."""
    std = np.asarray(X, dtype=float).std(axis=0)
    top = std.max() if std.size and std.max() > 0 else 1.0
    return np.maximum(std, 1e-3 * top)


def floor_covariance(cov: np.ndarray, scale: np.ndarray, reg_covar: float) -> np.ndarray:
    """Raise the eigenvalues of ``cov`` below ``reg_covar`` (in units of ``scale``)."""
    if reg_covar <= 0:
        return cov
    s = np.outer(scale, scale)
    w, V = np.linalg.eigh(cov / s)
    if w.min() >= reg_covar:
        return cov
    w = np.maximum(w, reg_covar)
    out = (V * w) @ V.T * s
    return 0.5 * (out + out.T)


@dataclass
class FitResult:
    """Parameters and diagnostics of :func:`baum_welch`."""

    startprob: np.ndarray
    transmat: np.ndarray
    means: np.ndarray
    covars: np.ndarray
    history: list
    n_iter: int
    converged: bool
    final: EStep


def e_step(batch: 'Batch', startprob: np.ndarray, stay: np.ndarray, means: np.ndarray,
           covars: np.ndarray, moments: 'Moments | None' = None) -> 'EStep':
    """Emission log-densities then forward-backward; return an :class:`EStep`."""
    T, E, _ = batch.X.shape
    if moments is None:
        logb = log_gaussian(batch.flat, means, covars)
    else:
        logb = log_gaussian_moments(moments, means, covars)
    logb = logb.reshape(T, E, len(means))
    return forward_backward(logb, batch.lengths, startprob, stay)


class Moments:
    """Centred samples and their outer products, computed once per fit for the M-step."""

    def __init__(self, batch: 'Batch') -> None:
        X = batch.flat
        self.center = X[batch.mask.ravel()].mean(axis=0)
        self.Xc = X - self.center
        D = X.shape[1]
        self.outer = (self.Xc[:, :, None] * self.Xc[:, None, :]).reshape(len(X), D * D)
        self.spread = float(np.einsum('ij,ij->i', self.Xc, self.Xc).max())


@dataclass
class Statistics:
    """Sufficient statistics of one E-step for the M-step (moments of centred samples)."""

    start: np.ndarray        # (K,) responsibilities of the first samples
    stay: np.ndarray         # (K,) expected i -> i transitions
    move: np.ndarray         # (K-1,) expected i -> i+1 transitions
    weight: np.ndarray       # (K,) sum of responsibilities
    first: np.ndarray        # (K, D) sum of gamma (x - center)
    second: np.ndarray       # (K, D, D) sum of gamma (x - center)(x - center)'


def statistics(batch: 'Batch', est: 'EStep', moments: 'Moments') -> 'Statistics':
    """:class:`Statistics` of ``est`` over ``batch`` (numpy reference)."""
    T, E, K = est.gamma.shape
    D = moments.Xc.shape[1]
    G = est.gamma.reshape(T * E, K)
    return Statistics(est.gamma[0].sum(axis=0), est.stay, est.move, G.sum(axis=0),
                      G.T @ moments.Xc, (G.T @ moments.outer).reshape(K, D, D))


def maximise(stats: 'Statistics', means: np.ndarray, covars: np.ndarray, center: np.ndarray,
             scale: np.ndarray, reg_covar: float,
             min_weight: float = 1e-8) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """M-step from :class:`Statistics`: return ``(startprob, stay, means, covars)``.

    ``center`` (D,) is the point the moments are taken about; a state whose weight is at
    most ``min_weight`` keeps its ``means``/``covars``.
    """
    K = len(stats.weight)
    startprob = stats.start / stats.start.sum()
    total = stats.stay + np.append(stats.move, 0.0)
    stay = np.ones(K)
    ok = total[:-1] > 0
    stay[:-1][ok] = stats.stay[:-1][ok] / total[:-1][ok]
    new_means = means.copy()
    new_covars = covars.copy()
    for k in range(K):
        if stats.weight[k] <= min_weight:
            continue
        mu_c = stats.first[k] / stats.weight[k]
        cov = stats.second[k] / stats.weight[k] - np.outer(mu_c, mu_c)
        cov = 0.5 * (cov + cov.T)
        new_means[k] = mu_c + center
        new_covars[k] = floor_covariance(cov, scale, reg_covar)
    return startprob, stay, new_means, new_covars


def m_step(batch: 'Batch', est: 'EStep', means: np.ndarray, covars: np.ndarray, scale: np.ndarray,
           reg_covar: float, moments: 'Moments | None' = None,
           min_weight: float = 1e-8) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Maximise the expected log-likelihood; return ``(startprob, stay, means, covars)``."""
    moments = moments or Moments(batch)
    return maximise(statistics(batch, est, moments), means, covars, moments.center, scale,
                    reg_covar, min_weight)


class CompiledEStep:
    """The compiled E-step (:mod:`.kernels`) over fixed demonstrations, work arrays kept.

    ``sequences`` is a list of (T_e, D) arrays. :meth:`run` returns ``(log-likelihood,
    Statistics)``; :meth:`estep` the :class:`EStep` (time-major, padded like
    :func:`forward_backward`'s) of the last run. A demonstration whose scaled pass
    underflows is redone by :func:`_forward_backward_log`, as in the reference.
    """

    def __init__(self, sequences: Sequence[np.ndarray]) -> None:
        seqs = [np.asarray(s, dtype=float) for s in sequences]
        self.lengths = np.array([len(s) for s in seqs])
        self.starts = np.concatenate([[0], np.cumsum(self.lengths)]).astype(np.int64)
        X = np.concatenate(seqs)
        self.center = X.mean(axis=0)
        self.Xc = np.ascontiguousarray(X - self.center)
        self.scale = covariance_scale(X)
        self.n_samples = len(X)

    def run(self, startprob: np.ndarray, stay: np.ndarray, means: np.ndarray,
            covars: np.ndarray) -> 'tuple[float, Statistics]':
        """E-step at these parameters: ``(log-likelihood, Statistics)``."""
        from graspil_ros.learning import kernels

        N, D = self.Xc.shape
        K, E = len(stay), len(self.lengths)
        if getattr(self, 'gamma', None) is None or self.gamma.shape[1] != K:
            self.logb = np.empty((N, K))
            self.gamma = np.empty((N, K))
        stay_n, move_n = np.empty((E, K)), np.empty((E, K - 1))
        per_demo, bad = np.empty(E), np.zeros(E, dtype=np.bool_)
        weight, first, second = np.empty(K), np.empty((K, D)), np.empty((K, D, D))
        startprob = np.ascontiguousarray(startprob, dtype=float)
        stay = np.ascontiguousarray(stay, dtype=float)
        mc = np.ascontiguousarray(np.asarray(means, dtype=float) - self.center)
        covars = np.ascontiguousarray(covars, dtype=float)
        with np.errstate(divide='ignore', invalid='ignore', over='ignore'):
            kernels.e_step_stats(self.Xc, self.starts, startprob, stay, mc, covars, self.logb,
                                 self.gamma, stay_n, move_n, per_demo, bad, weight, first,
                                 second)
            for e in np.flatnonzero(bad):
                a, b = self.starts[e], self.starts[e + 1]
                g, stay_n[e], move_n[e], per_demo[e] = _forward_backward_log(
                    self.logb[a:b], startprob, stay)
                self.gamma[a:b] = g
                xe = self.Xc[a:b]
                weight += g.sum(axis=0)
                first += g.T @ xe
                second += np.einsum('tk,ti,tj->kij', g, xe, xe)
        self.per_demo = per_demo
        self.stay_n, self.move_n = stay_n.sum(axis=0), move_n.sum(axis=0)
        stats = Statistics(self.gamma[self.starts[:-1]].sum(axis=0), self.stay_n,
                           self.move_n, weight, first, second)
        return float(per_demo.sum()), stats

    def estep(self) -> 'EStep':
        """Return the last run as an :class:`EStep` (gamma (Tmax, E, K), zero on padding)."""
        E, K = len(self.lengths), self.gamma.shape[1]
        gamma = np.zeros((int(self.lengths.max()), E, K))
        for e in range(E):
            gamma[:self.lengths[e], e] = self.gamma[self.starts[e]:self.starts[e + 1]]
        return EStep(gamma, self.stay_n.copy(), self.move_n.copy(),
                     float(self.per_demo.sum()), self.per_demo.copy())


BACKENDS = ('compiled', 'numpy')


def baum_welch(sequences: Sequence[np.ndarray], startprob: np.ndarray, transmat: np.ndarray,
               means: np.ndarray, covars: np.ndarray, n_iter: int = 100, tol: float = 1e-4,
               reg_covar: float = 1e-6, callback: Callable[[int, float], None] | None = None,
               backend: str = 'compiled') -> 'FitResult':
    """Fit a left-right HMM to ``sequences`` (list of (T_e, D)) from the given start.

    Runs at most ``n_iter`` EM iterations; stops early when the log-likelihood improves by
    less than ``tol`` nats per sample (``tol <= 0`` runs all iterations).
    ``callback(iteration, log_likelihood)`` is called after every E-step. A last E-step
    with the final parameters gives ``final`` (its log-likelihood is that of the returned
    parameters). ``history[i]`` is the log-likelihood of the parameters before M-step i.
    ``backend``: ``'compiled'`` (:mod:`.kernels`, the default) or ``'numpy'`` (the
    reference the compiled one is tested against).
    """
    if backend not in BACKENDS:
        raise ValueError(f'unknown backend {backend!r}; use one of {list(BACKENDS)}')
    batch = sequences if isinstance(sequences, Batch) else None
    if batch is not None and backend == 'compiled':
        sequences = [batch.X[:n, e] for e, n in enumerate(batch.lengths)]
    check_left_right(transmat)
    startprob = np.asarray(startprob, dtype=float).copy()
    stay = np.diag(np.asarray(transmat, dtype=float)).copy()
    means = np.asarray(means, dtype=float).copy()
    covars = np.asarray(covars, dtype=float).copy()
    if backend == 'compiled':
        engine = CompiledEStep(sequences)
        scale, center, n_samples = engine.scale, engine.center, engine.n_samples

        def estep():
            return engine.run(startprob, stay, means, covars)
    else:
        batch = batch or Batch.from_list(sequences)
        scale = covariance_scale(batch.X[batch.mask])
        moments = Moments(batch)
        center, n_samples = moments.center, int(batch.lengths.sum())

        def estep():
            est = e_step(batch, startprob, stay, means, covars, moments)
            estep.last = est
            return est.log_likelihood, statistics(batch, est, moments)
    history = []
    converged = False
    it = 0
    ll = None
    for it in range(1, n_iter + 1):
        ll, stats = estep()
        history.append(ll)
        if callback is not None:
            callback(it, ll)
        if (tol > 0 and len(history) >= 2
                and history[-1] - history[-2] < tol * n_samples):
            converged = True
            break
        startprob, stay, means, covars = maximise(stats, means, covars, center, scale,
                                                  reg_covar)
        ll = None
    if ll is None:
        ll, _ = estep()
    if not np.isfinite(ll):
        raise ValueError('the HMM log-likelihood is not finite; check the data for outliers')
    est = engine.estep() if backend == 'compiled' else estep.last
    return FitResult(startprob, bidiagonal(stay), means, covars, history, it, converged,
                     est)

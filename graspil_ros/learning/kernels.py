"""The learning core's hot loops, compiled with numba: the left-right E-step, DTW, GMR.

Plain Python compiled by ``@njit(cache=True)`` (``make setup`` fills the cache through
:mod:`graspil_ros.learning.compile`). The numpy implementations in :mod:`.hmm`,
:mod:`.alignment` and :mod:`.gmr` stay the reference; the tests compare the two.

Left-right E-step (:func:`e_step_stats`), on the concatenation ``X`` (N, D) of all
demonstrations (``starts`` (E + 1,) their offsets), centred by the caller:

1. emission log-densities of every sample under the K full-covariance Gaussians, from one
   inverse Cholesky factor per state (``log N = c_k - |L_k^-1 x - L_k^-1 mu_k|^2 / 2``),
   computed over blocks of :data:`BLOCK` samples with the samples in the inner loop, so
   that loop is elementwise and vectorises;
2. per demonstration, a scaled forward-backward (Rabiner's scaling; per sample the largest
   log-density taken out before exponentiation) on the upper bidiagonal transition matrix:
   each step touches only the diagonal (``stay``) and the first superdiagonal
   (``1 - stay``), O(K) per sample instead of O(K^2);
3. the sufficient statistics of the M-step: start counts, expected i -> i and i -> i+1
   transitions, and per state the responsibility, first and second moments (the second
   moments' lower triangle, mirrored at the end).

A demonstration whose forward sum underflows is flagged (``bad``) and left to the caller
(the log-space pass of :mod:`.hmm`); its statistics are then not included.
"""

import math

from numba import njit
import numpy as np

LOG_2PI = math.log(2.0 * math.pi)
#: Samples per block in the emission and statistics loops (fits the L1 cache with D = 13).
BLOCK = 64
#: Forward/backward values below this are set to 0 (they are normalised to sum 1 per
#: sample, so this changes them by less than 1e-300 relative; the products of such values
#: would be subnormal floats, each operation on which costs ~100 normal ones).
TINY = 1e-300
#: Times per block in the GMR kernel (its 91 x GMR_BLOCK accumulators stay in L1).
GMR_BLOCK = 32
#: A GMR weight below exp(-GMR_NEGLIGIBLE) times the largest at that time is taken as 0:
#: its share of the mixture is below 4.3e-18, so the mean and the covariance change by
#: less than that times the state's |x_k - x| and |cond_k + d_k d_k'|. It skips the exp
#: and, over a block where the state is negligible throughout, its covariance terms
#: (42 % of the state-blocks of the 11-state model of ``bench/learn_bench.py``).
GMR_NEGLIGIBLE = 40.0


@njit(cache=True)
def inverse_cholesky(cov: np.ndarray) -> tuple[np.ndarray, float]:
    """``(L^-1, sum log diag L)`` of the Cholesky factor ``L`` of ``cov`` (D, D)."""
    D = cov.shape[0]
    L = np.linalg.cholesky(cov)
    inv = np.zeros((D, D))
    logdet = 0.0
    for i in range(D):
        logdet += math.log(L[i, i])
        inv[i, i] = 1.0 / L[i, i]
        for j in range(i):
            s = 0.0
            for m in range(j, i):
                s += L[i, m] * inv[m, j]
            inv[i, j] = -s / L[i, i]
    return inv, logdet


@njit(cache=True)
def log_densities(X: np.ndarray, means: np.ndarray, covars: np.ndarray, out: np.ndarray) -> None:
    """Write the log-densities of the rows of ``X`` (N, D) under K Gaussians into ``out``.

    ``means`` (K, D), ``covars`` (K, D, D) full, ``out`` (N, K). Raises if a covariance is
    not positive definite.
    """
    N, D = X.shape
    K = means.shape[0]
    inv = np.empty((K, D, D))
    off = np.empty((K, D))
    const = np.empty(K)
    for k in range(K):
        Li, logdet = inverse_cholesky(covars[k])
        inv[k] = Li
        for i in range(D):
            s = 0.0
            for j in range(i + 1):
                s += Li[i, j] * means[k, j]
            off[k, i] = s
        const[k] = -0.5 * D * LOG_2PI - logdet
    xt = np.empty((D, BLOCK))
    y = np.empty(BLOCK)
    q = np.empty(BLOCK)
    for s0 in range(0, N, BLOCK):
        b = min(BLOCK, N - s0)
        for n in range(b):
            for j in range(D):
                xt[j, n] = X[s0 + n, j]
        for k in range(K):
            for n in range(b):
                q[n] = 0.0
            for i in range(D):
                o = off[k, i]
                for n in range(b):
                    y[n] = -o
                for j in range(i + 1):
                    c = inv[k, i, j]
                    for n in range(b):
                        y[n] += c * xt[j, n]
                for n in range(b):
                    q[n] += y[n] * y[n]
            for n in range(b):
                out[s0 + n, k] = const[k] - 0.5 * q[n]


@njit(cache=True)
def _flush(v):
    """``v``, or 0 below :data:`TINY` (keeps subnormal floats, ~100x slower, out)."""
    return v if v >= TINY else 0.0


@njit(cache=True)
def forward_backward(logb: np.ndarray, starts: np.ndarray, startprob: np.ndarray, stay: np.ndarray,
                     gamma: np.ndarray, stay_n: np.ndarray, move_n: np.ndarray,
                     per_demo: np.ndarray, bad: np.ndarray) -> None:
    """Scaled forward-backward on the bidiagonal chain, every demonstration in turn.

    ``logb`` (N, K) emission log-densities; ``starts`` (E + 1,); ``startprob`` (K,);
    ``stay`` (K,) the transition matrix's diagonal. Writes ``gamma`` (N, K), the expected
    transitions of each demonstration ``stay_n`` (E, K) and ``move_n`` (E, K - 1), its
    log-likelihood ``per_demo`` (E,) and ``bad`` (E,) where the scaled pass underflowed
    (then that demonstration's outputs are zero).
    """
    N, K = logb.shape
    E = len(starts) - 1
    b = np.empty((N, K))
    alpha = np.empty((N, K))
    beta = np.empty((N, K))
    scale = np.empty(N)
    move = np.empty(K)
    nb = np.empty(K)
    for k in range(K - 1):
        move[k] = 1.0 - stay[k]
    move[K - 1] = 0.0
    for e in range(E):
        a0, a1 = starts[e], starts[e + 1]
        bad[e] = False
        ll = 0.0
        for t in range(a0, a1):
            peak = logb[t, 0]
            for k in range(1, K):
                if logb[t, k] > peak:
                    peak = logb[t, k]
            for k in range(K):
                d = logb[t, k] - peak
                b[t, k] = _flush(math.exp(d)) if d > -700.0 else 0.0
            ll += peak
        # forward
        c = 0.0
        for k in range(K):
            alpha[a0, k] = startprob[k] * b[a0, k]
            c += alpha[a0, k]
        ok = c > 0.0 and c < math.inf
        if ok:
            scale[a0] = c
            ll += math.log(c)
            for k in range(K):
                alpha[a0, k] = _flush(alpha[a0, k] / c)
        t = a0 + 1
        while ok and t < a1:
            c = 0.0
            prev = 0.0
            for k in range(K):
                cur = alpha[t - 1, k]
                v = (cur * stay[k] + prev) * b[t, k]
                prev = cur * move[k]
                alpha[t, k] = v
                c += v
            if not (c > 0.0 and c < math.inf):
                ok = False
                break
            scale[t] = c
            ll += math.log(c)
            inv_c = 1.0 / c
            for k in range(K):
                alpha[t, k] = _flush(alpha[t, k] * inv_c)
            t += 1
        for k in range(K):
            stay_n[e, k] = 0.0
        for k in range(K - 1):
            move_n[e, k] = 0.0
        if not ok or not math.isfinite(ll):
            bad[e] = True
            per_demo[e] = 0.0
            for t in range(a0, a1):
                for k in range(K):
                    gamma[t, k] = 0.0
            continue
        per_demo[e] = ll
        # backward, each step normalised to sum 1 (scaling by the forward's c_{t+1},
        # Rabiner's way, overflows for states the data rules out on long demonstrations;
        # gamma and the transitions are normalised per sample, so the scale is free)
        for k in range(K):
            beta[a1 - 1, k] = 1.0 / K
        for t in range(a1 - 2, a0 - 1, -1):
            nxt = beta[t + 1, 0] * b[t + 1, 0]
            tot = 0.0
            for k in range(K):
                cur = nxt
                if k + 1 < K:
                    nxt = beta[t + 1, k + 1] * b[t + 1, k + 1]
                    v = stay[k] * cur + move[k] * nxt
                else:
                    v = stay[k] * cur
                beta[t, k] = v
                tot += v
            if not tot > 0.0:
                ok = False
                break
            inv_c = 1.0 / tot
            for k in range(K):
                beta[t, k] = _flush(beta[t, k] * inv_c)
        if not ok:
            bad[e] = True
        # posteriors and expected transitions, each normalised per sample
        for t in range(a0, a1 if ok else a0):
            g = 0.0
            for k in range(K):
                v = alpha[t, k] * beta[t, k]
                gamma[t, k] = v
                g += v
            if not g > 0.0:
                bad[e] = True
                break
            for k in range(K):
                gamma[t, k] /= g
            if t + 1 < a1:
                z = 0.0
                for k in range(K):
                    v = b[t + 1, k] * beta[t + 1, k]
                    nb[k] = v
                    z += alpha[t, k] * stay[k] * v
                    if k > 0:
                        z += alpha[t, k - 1] * move[k - 1] * v
                if not z > 0.0:
                    bad[e] = True
                    break
                inv_z = 1.0 / z
                for k in range(K):
                    stay_n[e, k] += alpha[t, k] * stay[k] * nb[k] * inv_z
                for k in range(K - 1):
                    move_n[e, k] += alpha[t, k] * move[k] * nb[k + 1] * inv_z
        if bad[e]:
            per_demo[e] = 0.0
            for t in range(a0, a1):
                for k in range(K):
                    gamma[t, k] = 0.0
            for k in range(K):
                stay_n[e, k] = 0.0
            for k in range(K - 1):
                move_n[e, k] = 0.0


@njit(cache=True, fastmath={'reassoc', 'contract', 'nsz'})
def moments(X: np.ndarray, gamma: np.ndarray, weight: np.ndarray, first: np.ndarray,
            second: np.ndarray) -> None:
    """Accumulate per state ``sum g``, ``sum g x`` and ``sum g x x'`` of ``X`` (N, D).

    ``gamma`` (N, K); outputs ``weight`` (K,), ``first`` (K, D), ``second`` (K, D, D),
    overwritten. The sums over samples are reassociated (vectorised), which changes them
    by rounding only.
    """
    N, D = X.shape
    K = gamma.shape[1]
    weight[:] = 0.0
    first[:] = 0.0
    second[:] = 0.0
    xt = np.empty((D, BLOCK))
    wx = np.empty(BLOCK)
    w = np.empty(BLOCK)
    for s0 in range(0, N, BLOCK):
        nb = min(BLOCK, N - s0)
        for n in range(nb):
            for j in range(D):
                xt[j, n] = X[s0 + n, j]
        for k in range(K):
            tot = 0.0
            for n in range(nb):
                w[n] = gamma[s0 + n, k]
                tot += w[n]
            if tot == 0.0:
                continue
            weight[k] += tot
            for i in range(D):
                acc = 0.0
                for n in range(nb):
                    v = w[n] * xt[i, n]
                    wx[n] = v
                    acc += v
                first[k, i] += acc
                for j in range(i + 1):
                    acc = 0.0
                    for n in range(nb):
                        acc += wx[n] * xt[j, n]
                    second[k, i, j] += acc
    for k in range(K):
        for i in range(D):
            for j in range(i):
                second[k, j, i] = second[k, i, j]


@njit(cache=True)
def e_step_stats(X: np.ndarray, starts: np.ndarray, startprob: np.ndarray, stay: np.ndarray,
                 means: np.ndarray, covars: np.ndarray, logb: np.ndarray, gamma: np.ndarray,
                 stay_n: np.ndarray, move_n: np.ndarray, per_demo: np.ndarray, bad: np.ndarray,
                 weight: np.ndarray, first: np.ndarray, second: np.ndarray) -> None:
    """One E-step with its sufficient statistics (module docstring); returns nothing.

    Work arrays ``logb`` and outputs ``gamma`` (N, K); ``stay_n`` (E, K), ``move_n``
    (E, K - 1), ``per_demo``, ``bad`` (E,); ``weight`` (K,), ``first`` (K, D), ``second``
    (K, D, D) the moments over the demonstrations not flagged ``bad``.
    """
    log_densities(X, means, covars, logb)
    forward_backward(logb, starts, startprob, stay, gamma, stay_n, move_n, per_demo, bad)
    moments(X, gamma, weight, first, second)


# -- dynamic time warping ------------------------------------------------------------------
@njit(cache=True)
def dtw_accumulate(a: np.ndarray, b: np.ndarray, window: int, acc: np.ndarray) -> None:
    """Fill ``acc`` (n, m) with the cumulative DTW cost of ``a`` (n,) and ``b`` (m,).

    Steps (1, 0), (0, 1), (1, 1), cost ``|a_i - b_j|``; ``window`` (float) < 0 means no band,
    else cells with ``|i - j (n-1)/(m-1)| > max(window, 1)`` cost the returned ``big``
    (0 without a band), as in :func:`graspil_ros.learning.alignment.dtw`.
    """
    n, m = len(a), len(b)
    big = 0.0
    if window >= 0:
        amax, amin, bmax, bmin = a.max(), a.min(), b.max(), b.min()
        big = (max(abs(amax - bmin), abs(bmax - amin)) + 1.0) * (n + m) * 4.0
    w = max(window, 1.0)
    ratio = (n - 1) / max(m - 1, 1)
    for i in range(n):
        for j in range(m):
            c = abs(a[i] - b[j])
            if window >= 0 and abs(i - j * ratio) > w:
                c = big
            if i == 0:
                acc[i, j] = c if j == 0 else c + acc[i, j - 1]
            elif j == 0:
                acc[i, j] = c + acc[i - 1, j]
            else:
                best = acc[i - 1, j - 1]
                if acc[i - 1, j] < best:
                    best = acc[i - 1, j]
                if acc[i, j - 1] < best:
                    best = acc[i, j - 1]
                acc[i, j] = c + best
    return big


@njit(cache=True)
def dtw_backtrack(acc: np.ndarray) -> np.ndarray:
    """Return the warping path (L, 2) to the last cell of ``acc``; ties: diagonal, up, left."""
    n, m = acc.shape
    path = np.empty((n + m, 2), dtype=np.int64)
    i, j = n - 1, m - 1
    L = 0
    path[L, 0], path[L, 1] = i, j
    L += 1
    while i > 0 or j > 0:
        if i == 0:
            j -= 1
        elif j == 0:
            i -= 1
        else:
            d, u, left = acc[i - 1, j - 1], acc[i - 1, j], acc[i, j - 1]
            if d <= u and d <= left:
                i, j = i - 1, j - 1
            elif u <= left:
                i -= 1
            else:
                j -= 1
        path[L, 0], path[L, 1] = i, j
        L += 1
    return path[:L][::-1].copy()


# -- Gaussian mixture regression -----------------------------------------------------------
@njit(cache=True)
def gmr_regress(t: np.ndarray, t_mu: np.ndarray, var: np.ndarray, a: np.ndarray, slope: np.ndarray,
                cond: np.ndarray, x: np.ndarray, cov: np.ndarray, want_cov: bool) -> None:
    """GMR at times ``t`` (n,): writes the mean ``x`` (n, D) and, if ``want_cov``, ``cov``.

    Per state k: temporal mean ``t_mu[k]``, weight variance ``var[k]`` (epsilon tt), the
    line ``a[k] + slope[k] t`` (K, D) and the conditional covariance ``cond[k]`` (D, D).
    ``cov[n] = sum_k h_k (cond_k + d_k d_k')`` with ``d_k = x_k(t) - x(t)`` (the mixture's
    covariance), the lower triangle summed over blocks of :data:`GMR_BLOCK` times (the times
    in the inner loop; a state whose weights are 0 over a block is skipped), then mirrored.
    Weights below ``exp(-GMR_NEGLIGIBLE)`` of the largest are 0 (:data:`GMR_NEGLIGIBLE`).
    """
    n = len(t)
    K, D = a.shape
    h = np.empty((K, GMR_BLOCK))
    top = np.empty(GMR_BLOCK)
    tot = np.empty(GMR_BLOCK)
    tb = np.empty(GMR_BLOCK)
    xb = np.empty((D, GMR_BLOCK))
    d = np.empty((D, GMR_BLOCK))
    hd = np.empty((D, GMR_BLOCK))
    acc = np.empty((D * (D + 1) // 2, GMR_BLOCK))
    lognorm = np.empty(K)
    half_inv = np.empty(K)
    for k in range(K):
        lognorm[k] = -0.5 * math.log(2.0 * math.pi * var[k])
        half_inv[k] = 0.5 / var[k]
    for s0 in range(0, n, GMR_BLOCK):
        nb = min(GMR_BLOCK, n - s0)
        # the weights h[k, m], normalised over k per time (state-major: the inner loops
        # run over the block's times)
        for m in range(nb):
            tb[m] = t[s0 + m]
            top[m] = -math.inf
            tot[m] = 0.0
        for k in range(K):
            mu, c0, c1 = t_mu[k], lognorm[k], half_inv[k]
            for m in range(nb):
                dt = tb[m] - mu
                v = c0 - dt * dt * c1
                h[k, m] = v
                top[m] = max(top[m], v)
        for k in range(K):
            for m in range(nb):
                v = h[k, m] - top[m]
                v = math.exp(v) if v > -GMR_NEGLIGIBLE else 0.0
                h[k, m] = v
                tot[m] += v
        for m in range(nb):
            tot[m] = 1.0 / tot[m]
        for k in range(K):
            for m in range(nb):
                h[k, m] *= tot[m]
        for i in range(D):
            for m in range(nb):
                xb[i, m] = 0.0
            for k in range(K):
                ak, sk = a[k, i], slope[k, i]
                for m in range(nb):
                    xb[i, m] += h[k, m] * (ak + sk * tb[m])
            for m in range(nb):
                x[s0 + m, i] = xb[i, m]
        if not want_cov:
            continue
        for p in range(D * (D + 1) // 2):
            for m in range(nb):
                acc[p, m] = 0.0
        for k in range(K):
            peak = 0.0
            for m in range(nb):
                peak = max(peak, h[k, m])
            if peak == 0.0:          # the state's weight underflowed for the whole block
                continue
            for i in range(D):
                ak, sk = a[k, i], slope[k, i]
                for m in range(nb):
                    d[i, m] = ak + sk * tb[m] - xb[i, m]
                    hd[i, m] = h[k, m] * d[i, m]
            p = 0
            for i in range(D):
                for j in range(i + 1):
                    c = cond[k, i, j]
                    for m in range(nb):
                        acc[p, m] += h[k, m] * c + hd[i, m] * d[j, m]
                    p += 1
        for m in range(nb):
            p = 0
            for i in range(D):
                for j in range(i + 1):
                    cov[s0 + m, i, j] = acc[p, m]
                    cov[s0 + m, j, i] = acc[p, m]
                    p += 1

"""Choice of the number of HMM states (the paper's topology, its stated future work).

* :func:`select_bic`: the Bayesian Information Criterion ``-2 log L + p log N`` over the
  aligned demonstrations (N samples, p free parameters of a left-right HMM with one
  full-covariance Gaussian per state: K - 1 transition probabilities, K D means,
  K D (D + 1) / 2 covariances). Trades likelihood against model size, blind to the
  quality of the reproduction.
* :func:`select_cv`: leave-one-demonstration-out reproduction error. For each candidate K
  and each demonstration e, fit on the others, regress with GMR at the demonstration's
  times and measure the RMS error, every dimension divided by its standard deviation over
  all demonstrations (so radians and newtons weigh alike). The K with the smallest mean
  error wins. Needs at least 3 demonstrations. The alignment is done once on all of
  them (the held-out one is aligned together with the rest), which favours nothing but
  is not a fully independent test.

Both take ``fit(demos, n_states) -> fitted`` where ``fitted`` has ``log_likelihood``
and ``predict(t, smoothing)``; both return ``(best, scores)`` with ``scores`` a dict
``{K: score}`` (lower is better).

A choice at an end of the range tried is no minimum: :func:`select_growing` grows the
range past its top, :data:`GROW_STEP` states at a time, while the choice is the top (up to
a cap and what the data allows), and :func:`describe_choice` says whether the final
choice is inside the range or at an edge (the cap, or the range's bottom).
"""

from typing import Callable, Sequence

import numpy as np


def n_parameters(n_states: int, n_dims: int) -> int:
    """Free parameters of a left-right HMM, one full Gaussian per state."""
    K, D = int(n_states), int(n_dims)
    return (K - 1) + K * D + K * D * (D + 1) // 2


def bic(log_likelihood: float, n_states: int, n_dims: int, n_samples: int) -> float:
    """``-2 log L + p log N``."""
    return -2.0 * log_likelihood + n_parameters(n_states, n_dims) * np.log(n_samples)


def max_states(demos: Sequence[np.ndarray]) -> int:
    """Largest K the data allows: half the samples of the shortest demonstration."""
    return min(len(d) for d in demos) // 2


def candidates(demos: Sequence[np.ndarray], low: int = 2, high: int = 12) -> list[int]:
    """Candidate state counts ``low..min(high, max_states)``; ValueError if empty."""
    top = min(high, max_states(demos))
    if top < low:
        raise ValueError(f'the shortest demonstration has {min(len(d) for d in demos)} '
                         f'samples: too few for {low} states; record longer demonstrations '
                         'or raise the sample rate')
    return list(range(low, top + 1))


def select_bic(demos: Sequence[np.ndarray], states: Sequence[float], fit: Callable,
               progress: Callable | None = None) -> tuple[int, dict[int, float]]:
    """Return ``(best K, {K: BIC})`` over ``states`` for the aligned ``demos``."""
    n = sum(len(d) for d in demos)
    D = demos[0].shape[1] - 1
    scores = {}
    for K in states:
        try:
            fitted = fit(demos, K)
        except ValueError as error:
            if progress:
                progress(f'BIC: {K} states skipped ({error})')
            continue
        scores[K] = float(bic(fitted.log_likelihood, K, D, n))
        if progress:
            progress(f'BIC: {K} states -> {scores[K]:.1f}')
    if not scores:
        raise ValueError(f'no candidate number of states in {list(states)} fits the data')
    return min(scores, key=scores.get), scores


def select_cv(demos: Sequence[np.ndarray], states: Sequence[float], fit: Callable,
              smoothing: float = 1.0,
              progress: Callable | None = None) -> tuple[int, dict[int, float]]:
    """Return ``(best K, {K: mean held-out RMS})`` by leave-one-demonstration-out."""
    if len(demos) < 3:
        raise ValueError('cross-validated topology selection needs at least 3 '
                         f'demonstrations, got {len(demos)}; use BIC or give n_states')
    scale = np.concatenate([d[:, 1:] for d in demos]).std(axis=0)
    scale[scale <= 0] = 1.0
    scores = {}
    for K in states:
        errors = []
        for e, held in enumerate(demos):
            rest = [d for i, d in enumerate(demos) if i != e]
            if K > max_states(rest):
                errors = None
                break
            try:
                fitted = fit(rest, K)
            except ValueError:
                errors = None
                break
            x = fitted.predict(held[:, 0], smoothing)
            errors.append(np.sqrt(np.mean(((x - held[:, 1:]) / scale) ** 2)))
        if errors is None:
            continue
        scores[K] = float(np.mean(errors))
        if progress:
            progress(f'cross-validation: {K} states -> RMS {scores[K]:.4f}')
    if not scores:
        raise ValueError('no candidate state count fits the held-out folds; record longer '
                         'demonstrations')
    return min(scores, key=scores.get), scores


#: States added to the top of the range at a time while the choice is its top.
GROW_STEP = 4


def select_growing(select: Callable, demos: Sequence[np.ndarray], low: int, high: int,
                   cap: int, progress: Callable | None = None) -> tuple[int, dict[int, float]]:
    """Run ``select(demos, states)`` over ``low..high``, growing the range at its top.

    ``select`` is :func:`select_bic` or :func:`select_cv` with its other arguments bound.
    While the best K is the largest one tried and below ``min(cap, max_states(demos))``,
    the next :data:`GROW_STEP` states are tried too; a K that ``select`` skipped (more
    states than the data supports) counts as tried, so a best K below it ends the growth.
    Each K is tried once. Returns ``(best K, {K: score})`` over every K that scored.
    """
    limit = min(max(int(cap), int(high)), max_states(demos))
    states = candidates(demos, low, high)
    scores: dict[int, float] = {}
    tried: set[int] = set()
    while True:
        new = [k for k in states if k not in tried]
        tried.update(new)
        if new:
            try:
                scores.update(select(demos, new)[1])
            except ValueError:
                if not scores:
                    raise
        best = min(scores, key=scores.get)
        top = max(tried)
        if best < top or top >= limit or not new:
            return best, scores
        states = list(range(top + 1, min(limit, top + GROW_STEP) + 1))
        if progress:
            progress(f'the best, {best} states, is the top of the range tried: trying '
                     f'{states[0]}..{states[-1]} too (up to {limit})')


def describe_choice(best: int, scores: dict, how: str = 'BIC') -> str:
    """Say how ``best`` was chosen among ``scores``' K and whether it is at an edge."""
    low, high = min(scores), max(scores)
    text = f'{best} states chosen by {how} among {low}..{high}'
    if low == high:
        return text + ' (the only candidate the data allows)'
    if best == high:
        return (text + ': at the top of the range tried, where its growth stopped (the '
                "cap, auto_grow_states, or the data's limit); more states may score better")
    if best == low:
        return (text + ': at the bottom of the range; fewer states may score better '
                '(lower auto_min_states, or give n_states)')
    return text + ' (inside the range: a minimum)'

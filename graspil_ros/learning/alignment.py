"""Transformations of demonstrations before learning (paper section III-A-1).

A demonstration is an array of shape ``(T_i, 1 + D)``: time (any unit) in column 0, the D
learned dimensions after it.

* :func:`time_scale` resamples every demonstration to the mean duration and the mean
  number of samples (III-A-1-a), so all of them share one time axis starting at 0.
* :func:`projection` is equation (1): the N spatial dimensions of one demonstration folded
  into one representative sequence ``z``, each *type* g of dimension (joint angles,
  tension, palm position, palm orientation, ...) normalised by ``k_g`` (the inverse of
  the largest absolute value of that type in the demonstration) and divided by its
  dimensionality ``N_g``, so each type contributes at most 1.
* :func:`dtw` is classical dynamic time warping of two 1-D sequences (steps (1, 0),
  (0, 1), (1, 1), absolute difference cost), vectorised row by row.
* :func:`dtw_align` chooses the reference (the demonstration with the largest max - min
  range, :func:`reference_index`), warps every other demonstration onto it with the path
  built on the projections, and applies the same path to every dimension (III-A-1-b).
* :func:`align` dispatches on the alignment name: ``none``, ``time_scale``, ``dtw``.
"""

from typing import Sequence

import numpy as np

ALIGNMENTS = ('none', 'time_scale', 'dtw')


def time_scale(demos: Sequence[np.ndarray], n_samples: int | None = None) -> list[np.ndarray]:
    """Resample every demonstration to the mean duration and the mean sample count.

    Each demonstration is linearly interpolated on its own normalised time ``[0, 1]`` and
    given the common time axis ``linspace(0, T_mean, n_samples)``. Returns a new list.
    """
    demos = [np.asarray(d, dtype=float) for d in demos]
    durations = [d[-1, 0] - d[0, 0] for d in demos]
    duration = float(np.mean(durations))
    if n_samples is None:
        n_samples = int(round(np.mean([len(d) for d in demos])))
    n_samples = max(int(n_samples), 2)
    times = np.linspace(0.0, duration, n_samples)
    out = []
    for d, span in zip(demos, durations):
        s_own = (d[:, 0] - d[0, 0]) / span
        s_new = np.linspace(0.0, 1.0, n_samples)
        cols = [np.interp(s_new, s_own, d[:, j]) for j in range(1, d.shape[1])]
        out.append(np.column_stack([times] + cols))
    return out


def projection(values: np.ndarray, types: Sequence[str] | None = None) -> np.ndarray:
    """Equation (1): fold ``values`` (T, D) into one sequence ``z`` of length T.

    ``types`` names the type of each of the D columns (default: all of one type).
    ``k_g`` is the inverse of the largest absolute value of type g over the
    demonstration and all its dimensions j (a type that is identically zero contributes
    nothing); the sum over j is divided by ``N_g``.
    """
    values = np.asarray(values, dtype=float)
    if values.ndim == 1:
        values = values[:, None]
    if types is None:
        types = ['value'] * values.shape[1]
    if len(types) != values.shape[1]:
        raise ValueError(f'{len(types)} dimension types for {values.shape[1]} dimensions')
    z = np.zeros(len(values))
    types = np.asarray(types)
    for g in dict.fromkeys(types.tolist()):
        block = np.abs(values[:, types == g])
        peak = block.max() if block.size else 0.0
        if peak > 0:
            z += block.sum(axis=1) / (peak * block.shape[1])
    return z


def dtw(a: np.ndarray, b: np.ndarray, window: int | None = None,
        backend: str = 'compiled') -> tuple[float, np.ndarray]:
    """Dynamic time warping of the 1-D sequences ``a`` (n) and ``b`` (m).

    Returns ``(cost, path)``: the smallest cumulative absolute difference over monotone
    continuous paths from (0, 0) to (n-1, m-1), and that path as an (L, 2) integer array of
    index pairs. ``window`` (samples) optionally restricts ``|i - j (n-1)/(m-1)|`` (a
    Sakoe-Chiba band). One row at a time: with ``u_j = c_ij + min(D_i-1,j-1, D_i-1,j)``
    the in-row recurrence ``D_ij = min(u_j, c_ij + D_i,j-1)`` is
    ``D_i = S + cummin(u - S)`` with ``S`` the running sum of the row's costs, so the
    Python loop has n iterations of a few vector operations. That is the numpy reference
    (``backend='numpy'``); the default runs the plain recurrence compiled
    (:func:`graspil_ros.learning.kernels.dtw_accumulate`, about 10x faster here).
    """
    a = np.asarray(a, dtype=float).ravel()
    b = np.asarray(b, dtype=float).ravel()
    n, m = len(a), len(b)
    if n == 0 or m == 0:
        raise ValueError('dtw needs two non-empty sequences')
    if backend == 'compiled':
        from graspil_ros.learning import kernels

        acc = np.empty((n, m))
        big = kernels.dtw_accumulate(a, b, -1.0 if window is None else float(window), acc)
        if window is not None and acc[-1, -1] >= big:
            raise ValueError('dtw window too narrow: no warping path fits in the band')
        return float(acc[-1, -1]), kernels.dtw_backtrack(acc)
    if backend != 'numpy':
        raise ValueError(f"unknown backend {backend!r}; use 'compiled' or 'numpy'")
    cost = np.abs(a[:, None] - b[None, :])
    big = None
    if window is not None:
        i = np.arange(n)[:, None]
        j = np.arange(m)[None, :]
        outside = np.abs(i - j * (n - 1) / max(m - 1, 1)) > max(window, 1)
        big = (cost.max() + 1.0) * (n + m) * 4.0
        cost = np.where(outside, big, cost)
    acc = np.empty((n, m))
    acc[0] = np.cumsum(cost[0])
    for i in range(1, n):
        prev = acc[i - 1]
        u = cost[i].copy()
        u[0] += prev[0]
        u[1:] += np.minimum(prev[:-1], prev[1:])
        S = np.cumsum(cost[i])
        acc[i] = S + np.minimum.accumulate(u - S)
    if big is not None and acc[-1, -1] >= big:
        raise ValueError('dtw window too narrow: no warping path fits in the band')
    return float(acc[-1, -1]), _backtrack(acc)


def _backtrack(acc):
    i, j = acc.shape[0] - 1, acc.shape[1] - 1
    path = [(i, j)]
    while i > 0 or j > 0:
        if i == 0:
            j -= 1
        elif j == 0:
            i -= 1
        else:
            k = int(np.argmin([acc[i - 1, j - 1], acc[i - 1, j], acc[i, j - 1]]))
            i, j = (i - 1, j - 1) if k == 0 else (i - 1, j) if k == 1 else (i, j - 1)
        path.append((i, j))
    return np.array(path[::-1], dtype=int)


def reference_index(demos: Sequence[np.ndarray], types: Sequence[str] | None = None) -> int:
    """Index of the demonstration with the largest max - min range (its reference).

    With several dimensions the range is summed over the dimensions of each type g,
    divided by ``N_g`` and by the largest absolute value of that type over all
    demonstrations (so units do not matter), then summed over the types.
    """
    values = [np.asarray(d, dtype=float)[:, 1:] for d in demos]
    D = values[0].shape[1]
    types = np.asarray(types if types is not None else ['value'] * D)
    score = np.zeros(len(values))
    for g in dict.fromkeys(types.tolist()):
        cols = types == g
        peak = max(np.abs(v[:, cols]).max() for v in values)
        if peak > 0:
            score += [np.ptp(v[:, cols], axis=0).sum() / (peak * cols.sum()) for v in values]
    return int(np.argmax(score))


def warp_to(reference: np.ndarray, demo: np.ndarray, types: Sequence[str] | None = None,
            window: int | None = None) -> np.ndarray:
    """Warp ``demo`` onto the time axis of ``reference`` by DTW on their projections.

    The path built on the projections is applied to every dimension: reference sample i
    receives the mean of the demonstration samples the path matches to it. The result has
    the reference's length and time column.
    """
    reference = np.asarray(reference, dtype=float)
    demo = np.asarray(demo, dtype=float)
    _, path = dtw(projection(reference[:, 1:], types), projection(demo[:, 1:], types),
                  window=window)
    sums = np.zeros((len(reference), demo.shape[1] - 1))
    counts = np.zeros(len(reference))
    np.add.at(sums, path[:, 0], demo[path[:, 1], 1:])
    np.add.at(counts, path[:, 0], 1.0)
    return np.column_stack([reference[:, 0], sums / counts[:, None]])


def dtw_align(demos: Sequence[np.ndarray], types: Sequence[str] | None = None,
              window: int | None = None) -> tuple[list[np.ndarray], int]:
    """Time-scale, choose the reference and warp every demonstration onto it.

    Returns ``(aligned, reference_index)``; the reference itself is returned unchanged
    (after time scaling).
    """
    scaled = time_scale(demos)
    ref = reference_index(scaled, types)
    out = [scaled[ref] if e == ref else warp_to(scaled[ref], d, types, window)
           for e, d in enumerate(scaled)]
    return out, ref


def align(demos: Sequence[np.ndarray], method: str = 'dtw', types: Sequence[str] | None = None,
          window: int | None = None) -> list[np.ndarray]:
    """Apply the alignment ``method`` (one of :data:`ALIGNMENTS`); return a new list."""
    if method == 'none':
        out = [np.asarray(d, dtype=float).copy() for d in demos]
        for d in out:
            d[:, 0] -= d[0, 0]
        return out
    if method == 'time_scale':
        return time_scale(demos)
    if method == 'dtw':
        return dtw_align(demos, types, window)[0]
    raise ValueError(f'unknown alignment {method!r}; use one of {list(ALIGNMENTS)}')

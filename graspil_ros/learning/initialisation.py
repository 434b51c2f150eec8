"""Initial HMM parameters by k-means on time and space (paper section III-A-2).

a) *Scaling*: each spatial dimension is divided by its standard deviation (so joint
   angles in rad and tensions in N weigh alike), then time is scaled so that its range is
   one order of magnitude (10x) larger than the largest range of the spatial values. The
   clusters therefore follow time, which is what a left-right model needs.
b) *k-means*: Lloyd iterations started from K equal time segments (deterministic). The
   clusters are ordered by their mean time; each gives a state's spatial mean and the
   covariance ``sum (o - mu)(o - mu)^T / N`` of its points, floored like EM does. The
   expected stay in a state gives its self-transition probability.
"""

from typing import Sequence

import numpy as np

from graspil_ros.learning.hmm import bidiagonal, covariance_scale, floor_covariance

TIME_FACTOR = 10.0


def scale_for_kmeans(points: np.ndarray) -> np.ndarray:
    """Return ``points`` (N, 1 + D) scaled as in step a) (time in column 0)."""
    points = np.asarray(points, dtype=float)
    space = points[:, 1:] / covariance_scale(points[:, 1:])
    space_range = np.ptp(space, axis=0).max() if space.shape[1] else 1.0
    space_range = space_range if space_range > 0 else 1.0
    t_range = np.ptp(points[:, 0])
    t = (points[:, 0] - points[:, 0].min()) * (
        TIME_FACTOR * space_range / t_range if t_range > 0 else 1.0)
    return np.column_stack([t, space])


def kmeans(points: np.ndarray, n_clusters: int,
           n_iter: int = 100) -> tuple[np.ndarray, np.ndarray]:
    """Lloyd's k-means from equal time segments; return ``(centers, labels)``.

    ``points`` (N, 1 + D) are already scaled, time in column 0. Empty clusters are
    re-seeded with the points of their initial time segment.
    """
    order = np.argsort(points[:, 0], kind='stable')
    segments = np.array_split(order, n_clusters)
    centers = np.array([points[s].mean(axis=0) for s in segments])
    labels = None
    for _ in range(n_iter):
        d2 = ((points[:, None, :] - centers[None, :, :]) ** 2).sum(axis=2)
        new = d2.argmin(axis=1)
        if labels is not None and np.array_equal(new, labels):
            break
        labels = new
        for k in range(n_clusters):
            members = labels == k
            if members.any():
                centers[k] = points[members].mean(axis=0)
            else:
                centers[k] = points[segments[k]].mean(axis=0)
    return centers, labels


def initial_parameters(
        sequences: Sequence[np.ndarray],
        n_states: int,
        reg_covar: float = 1e-6,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Return initial ``(startprob, transmat, means, covars)`` for ``sequences`` (T_e, 1 + D).

    ``means`` (K, D) and ``covars`` (K, D, D) are spatial; states are ordered in time.
    """
    points = np.concatenate([np.asarray(s, dtype=float) for s in sequences])
    _, labels = kmeans(scale_for_kmeans(points), n_states)
    t_mean = np.array([points[labels == k, 0].mean() if np.any(labels == k) else np.inf
                       for k in range(n_states)])
    rank = np.argsort(t_mean, kind='stable')
    relabel = np.empty(n_states, dtype=int)
    relabel[rank] = np.arange(n_states)
    labels = relabel[labels]
    space = points[:, 1:]
    scale = covariance_scale(space)
    D = space.shape[1]
    means = np.empty((n_states, D))
    covars = np.empty((n_states, D, D))
    counts = np.bincount(labels, minlength=n_states).astype(float)
    overall = np.cov(space.T, bias=True).reshape(D, D)
    for k in range(n_states):
        members = space[labels == k]
        if len(members) == 0:
            means[k] = space.mean(axis=0)
            cov = overall
        else:
            means[k] = members.mean(axis=0)
            diff = members - means[k]
            cov = diff.T @ diff / len(members)
        covars[k] = floor_covariance(cov, scale, max(reg_covar, 1e-6))
    per_demo = np.maximum(counts / len(sequences), 1.0)
    stay = np.clip(1.0 - 1.0 / per_demo, 0.0, 0.999)
    stay[-1] = 1.0
    startprob = np.zeros(n_states)
    startprob[0] = 1.0
    return startprob, bidiagonal(stay), means, covars

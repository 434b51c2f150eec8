"""Compile the learning core's numba code: ``python -m graspil_ros.learning.compile``.

The kernels of :mod:`graspil_ros.learning.kernels` are compiled on their first call (tens
of seconds on a busy machine) and cached next to their source in ``__pycache__``; later
processes load them in well under a second. ``make setup`` runs this module, like
:mod:`graspil_ros.sim.compile`, for the installed package and for the checkout, so no node,
test or benchmark pays the first compilation.
"""

import sys
import time


def compile_all() -> None:
    """Call every compiled function once with the types the learning core uses."""
    import numpy as np

    from graspil_ros.learning import alignment, gmr, hmm

    rng = np.random.default_rng(0)
    t = np.linspace(0.0, 1.0, 40)
    seqs = [np.column_stack([np.sin(3 * t + p), np.cos(2 * t + p)])
            + 0.01 * rng.normal(size=(40, 2)) for p in (0.0, 0.1)]
    K = 3
    covars = np.array([np.eye(2) * 0.1] * K)
    means = np.array([s.mean(axis=0) for s in [seqs[0][i::K] for i in range(K)]])
    start = np.eye(K)[0]
    hmm.baum_welch(seqs, start, hmm.bidiagonal(np.array([0.9, 0.9, 1.0])), means, covars,
                   n_iter=2, tol=0)
    alignment.dtw(seqs[0][:, 0], seqs[1][:, 0])
    joint = np.concatenate([np.column_stack([t, s]) for s in seqs])
    gm = np.array([joint[i::K].mean(axis=0) for i in range(K)])
    gc = np.array([np.cov(joint[i::K].T) + 1e-3 * np.eye(3) for i in range(K)])
    gmr.regress(t, gm, gc, 1.0, return_cov=True)


def main() -> int:
    """Compile, and say where to and how long it took."""
    import graspil_ros
    t0 = time.perf_counter()
    compile_all()
    print(f'graspil_ros.learning: compiled code ready in {time.perf_counter() - t0:.1f} s '
          f'({graspil_ros.__path__[0]})')
    return 0


if __name__ == '__main__':
    sys.exit(main())

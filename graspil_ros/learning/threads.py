"""Limit BLAS threads while fitting: small matrices, many calls, shared cores.

Learning calls BLAS thousands of times on small matrices (13 x 13 factors, 11-state
blocks). Multi-threaded OpenBLAS makes each such call wait for its worker threads, and on
a machine whose cores are busy with other nodes that costs milliseconds per call: measured
here, a 1500 x 13 by 13 x 78 product took 9.4 ms with the default threads and 0.2 ms with
one. :func:`blas_threads` sets the thread count of every OpenBLAS that numpy and scipy
loaded (as threadpoolctl does, through the libraries' own ``*_set_num_threads``) and
restores it afterwards. Where no OpenBLAS is found it does nothing.
"""

from contextlib import contextmanager
import ctypes
from functools import lru_cache
from pathlib import Path
from typing import Iterator

_PAIRS = (('scipy_openblas_get_num_threads64_', 'scipy_openblas_set_num_threads64_'),
          ('scipy_openblas_get_num_threads', 'scipy_openblas_set_num_threads'),
          ('openblas_get_num_threads64_', 'openblas_set_num_threads64_'),
          ('openblas_get_num_threads', 'openblas_set_num_threads'))


@lru_cache(maxsize=1)
def _controls():
    import numpy
    import scipy

    found = []
    for package in (numpy, scipy):
        libs = Path(package.__file__).resolve().parent.parent / f'{package.__name__}.libs'
        for lib in sorted(libs.glob('lib*openblas*.so*')) if libs.is_dir() else []:
            try:
                handle = ctypes.CDLL(str(lib))
            except OSError:
                continue
            for get_name, set_name in _PAIRS:
                if hasattr(handle, get_name) and hasattr(handle, set_name):
                    getter, setter = getattr(handle, get_name), getattr(handle, set_name)
                    getter.restype = ctypes.c_int
                    setter.argtypes = [ctypes.c_int]
                    found.append((getter, setter))
                    break
    return tuple(found)


def get_blas_threads() -> list[int]:
    """Thread counts of the OpenBLAS libraries found (empty if none)."""
    return [getter() for getter, _ in _controls()]


@contextmanager
def blas_threads(n: int = 1) -> Iterator[None]:
    """Run the block with ``n`` BLAS threads, then restore the previous counts."""
    controls = _controls()
    before = [getter() for getter, _ in controls]
    try:
        for _, setter in controls:
            setter(int(n))
        yield
    finally:
        for (_, setter), count in zip(controls, before):
            setter(count)

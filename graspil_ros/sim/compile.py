"""Compile the simulator's numba code into its cache: ``python -m graspil_ros.sim.compile``.

The per-step code of :mod:`~graspil_ros.hand.chain`, :mod:`~graspil_ros.sim.haptics`,
:mod:`~graspil_ros.sim.sphere` and :mod:`~graspil_ros.sim.kernels` is compiled on its
first call (about 5 s in all) and cached next to its source in ``__pycache__``; later
processes load it in well under a second. ``make setup`` runs this module for the installed
package and for the checkout, so no node, test or demo pays the first compilation.
"""

import sys
import time


def compile_all() -> None:
    """Call every compiled function once with the types the simulator uses."""
    import numpy as np

    from graspil_ros.hand.chain import FingerChain, palm_columns
    from graspil_ros.sim.haptics import ContactParams, ground_contact, Proxy
    from graspil_ros.sim.sphere import SphereBody
    from graspil_ros.sim.world import ObjectParams, World

    with World(ObjectParams()) as world:
        for _ in range(3):
            world.step([0.0] * 9)
        world.sigma()
        world.jacobian_transpose('thumb', (0.0, 0.0, 1.0))
        world.jacobians_transpose(('thumb', 'index'), [0.0] * 6)
        world.pair_state_into(0, 1, np.zeros(20), np.zeros(20), np.zeros(7), np.zeros((2, 3)),
                              np.zeros((2, 3)), np.zeros((1, 3)))
        chain = FingerChain(world.kin, 'index')
    chain.evaluate([0.1] * 4, [0.0] * 4, chain.base((0.0, 0.0, 0.0),
                                                    palm_columns((0.0, 0.0, 0.0, 1.0))))
    p = ContactParams()
    Proxy('index').update((0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0),
                          (0.0, 0.0, 0.0, 1.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), 0.04, 0.01,
                          1.0, p)
    ground_contact((0.0, 0.0, 0.03), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), 0.04, 1e4, 30.0, p)
    SphereBody(0.4, 0.04).step((0.0, 0.0, 0.0), (0.0, 0.0, 0.0), 1e-3)


def main() -> int:
    """Compile, and say where to and how long it took."""
    import graspil_ros
    t0 = time.perf_counter()
    compile_all()
    print(f'graspil_ros.sim: compiled code ready in {time.perf_counter() - t0:.1f} s '
          f'({graspil_ros.__path__[0]})')
    return 0


if __name__ == '__main__':
    sys.exit(main())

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
    from graspil_ros.sim.kernels import R_WIDTH
    from graspil_ros.sim.session import SimSession
    from graspil_ros.sim.sphere import SphereBody
    from graspil_ros.sim.world import ObjectParams, World

    with World(ObjectParams()) as world:
        for _ in range(3):
            world.step([0.0] * 9)
        # hand_sim's and the scripted grasp's servo (position mode: HandServo, the compiled
        # servo_torques) and the fingertips' kinematics (kinematics_packed): until Dec 24
        # absent here, so the first process that ran them compiled them, in the installed
        # copy the first hand_sim of a teleop graph (test/test_numba_coverage.py)
        session = SimSession(world)
        session.command_targets(['index_mcp'], [0.3], [])
        for k in range(3):
            session.step(k * world.dt)
        world.fingertip_positions()
        world.sigma()
        world.jacobian_transpose('thumb', (0.0, 0.0, 1.0))
        world.jacobians_transpose(('thumb', 'index'), [0.0] * 6)
        world.pair_report(('thumb', 'index'), np.zeros(R_WIDTH))     # hand_sim's pinch tension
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

"""Compile the controller's numba code: ``python -m graspil_ros.reproduction.compile``.

The per-period law of :mod:`graspil_ros.control.kernels` (``control_period``, with the
sampler and equation (5) it calls, and their direct callers ``TrajectorySampler.sample`` and
``TensionPI.finger_forces_flat``) is compiled on its first call (10-30 s on a busy machine)
and cached next to its source in ``__pycache__``; later processes load it in well under a
second. ``make setup`` runs this module, like :mod:`graspil_ros.sim.compile`, for the
installed package and for the checkout, so no controller node, reproduction, test or
benchmark pays the first compilation. It calls them through the classes that run them, so
the cached types are the ones they pass.
"""

import sys
import time
from typing import TYPE_CHECKING

if TYPE_CHECKING:     # for the hints only
    from graspil_ros.hand.layout import GraspType
    from graspil_ros.reproduction.skill import SkillTrajectory


def still_trajectory(mode: str, grasp: 'GraspType | None' = None,
                     duration: float = 1.0) -> 'SkillTrajectory':
    """Return a SkillTrajectory of ``mode`` (``grasp``: default the pinch) that stays still.

    Every learned value 0 but the palm's orientation (the identity quaternion), from 0 to
    ``duration`` s: the controller's code runs on it without a demonstration.
    """
    import numpy as np

    from graspil_ros.demos.vector import dimensions
    from graspil_ros.hand.layout import PINCH
    from graspil_ros.reproduction.skill import SkillTrajectory

    names, _ = dimensions(mode, grasp or PINCH)
    row = np.zeros(len(names))
    row[names.index('palm_qw')] = 1.0
    return SkillTrajectory([0.0, duration], [row, row], names)


def compile_all() -> None:
    """Run one period of each mode and grasp through the controller, and the PI alone."""
    import numpy as np

    from graspil_ros.control.tension import TensionPI
    from graspil_ros.hand import kinematics
    from graspil_ros.hand.layout import GRASPS, PINCH
    from graspil_ros.reproduction.controller import ControllerParams, GraspController, HandState
    from graspil_ros.sim.world import ObjectParams, World

    kin = kinematics.load()
    world = World(ObjectParams())
    for grasp in GRASPS.values():
        n, n_links = len(grasp.fingers), len(grasp.links)
        for mode in ('tension', 'fingertip_forces'):
            traj = still_trajectory(mode, grasp)
            traj.sampler.sample(0.5)
            state = HandState(q=np.zeros(20), qd=np.zeros(20), palm_position=np.zeros(3),
                              palm_orientation=np.array([0.0, 0.0, 0.0, 1.0]),
                              touching=(True,) * n, contact_forces=np.zeros((n, 3)),
                              internal_forces=np.zeros((n, 3)), sigma=np.zeros(n_links),
                              e12=np.zeros((n_links, 3)))
            for m in ('position', mode):
                ctl = GraspController(traj, kin, m, ControllerParams())
                ctl.step(0.5, 0.001, state)
                if grasp == PINCH:     # the runner's period: the World's state read and it
                    ctl.command(world.pair_period(0, 1, 0.5, 0.001, ctl.lead, ctl.packed)[0])
    world.close()
    TensionPI(ki=10.0).finger_forces_flat([0.0] * 6, [0.0] * 6, True, 0.001)


def main() -> int:
    """Compile, and say where to and how long it took."""
    import graspil_ros
    t0 = time.perf_counter()
    compile_all()
    print(f'graspil_ros.reproduction: compiled controller ready in '
          f'{time.perf_counter() - t0:.1f} s ({graspil_ros.__path__[0]})')
    return 0


if __name__ == '__main__':
    sys.exit(main())

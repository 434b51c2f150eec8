"""The vector a skill is learned on (paper section V), per learning mode.

``tension`` (the paper's choice) is 13-dimensional: the 5 actuated joint angles of thumb
and index (rad), the internal tension sigma between them (N), the palm position (m) and
the palm orientation as a unit quaternion x, y, z, w. ``kinematic`` drops sigma (12
dimensions); ``fingertip_forces`` replaces sigma by each finger's normal force (14), for
the paper's comparison of Fig. 7. Types group dimensions for the DTW projection of
equation (1).
"""

from graspil_ros.hand.layout import GRASP_ACTUATORS, GRASP_FINGERS

MODES = ('kinematic', 'tension', 'fingertip_forces')

_JOINTS = [(name, 'joint') for name in GRASP_ACTUATORS]
_PALM = [('palm_x', 'position'), ('palm_y', 'position'), ('palm_z', 'position'),
         ('palm_qx', 'orientation'), ('palm_qy', 'orientation'),
         ('palm_qz', 'orientation'), ('palm_qw', 'orientation')]
_FORCE = {
    'kinematic': [],
    'tension': [('sigma', 'tension')],
    'fingertip_forces': [(f'force_{f}', 'force') for f in GRASP_FINGERS],
}


def dimensions(mode: str) -> tuple[list, list]:
    """``(names, types)`` of the learned vector for ``mode``; ValueError if unknown."""
    if mode not in MODES:
        raise ValueError(f'unknown mode {mode!r}; use one of {list(MODES)}')
    dims = _JOINTS + _FORCE[mode] + _PALM
    return [n for n, _ in dims], [t for _, t in dims]

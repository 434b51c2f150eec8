"""The hand-and-sphere simulator core (PyBullet + haptic rendering), usable without ROS."""

from graspil_ros.sim.haptics import ContactParams
from graspil_ros.sim.world import (
    ContactInfo,
    ObjectParams,
    PALM_DOWN,
    SimulationDivergedError,
    World,
    WorldParams,
)

__all__ = ['ContactInfo', 'ContactParams', 'ObjectParams', 'PALM_DOWN',
           'SimulationDivergedError', 'World', 'WorldParams']

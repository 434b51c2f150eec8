"""Learning core (paper section III): alignment, left-right HMM, GMR, topology selection.

Plain numpy/scipy, no ROS: ``from graspil_ros.learning import SkillModel``.
"""

from graspil_ros.learning.model import ModelFormatError, SkillModel

__all__ = ['ModelFormatError', 'SkillModel']

"""Learning core (paper section III): alignment, left-right HMM, GMR, topology selection.

Plain numpy/scipy, no ROS: ``from graspil_ros.learning import SkillModel``.
"""

from graspil_ros.learning.model import ModelFormatError, NotFittedError, SkillModel

__all__ = ['ModelFormatError', 'NotFittedError', 'SkillModel']

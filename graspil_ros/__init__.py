"""graspil_ros: imitation learning of human grasping skills from motion and force data.

Layers (see ARCHITECTURE.md): the algorithm packages (learning, grasp, sim, devices,
control, demos) are plain numpy/scipy and never import rclpy; ``graspil_ros.ros`` holds the
few shared ROS helpers and ``graspil_ros.nodes`` one thin rclpy node per executable;
``graspil_ros.cli`` and ``graspil_ros.commands`` are the ``graspil`` command line.
"""

__version__ = '0.1.0'

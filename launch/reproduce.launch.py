"""ros2 launch graspil_ros reproduce.launch.py [models:=DIR] [reproductions:=DIR].

The graph of config/launch/reproduce.yaml (``graspil launch reproduce`` in the venv; a test
keeps the two equal): learner, hand_sim in lock-step with the controller.
"""

from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.substitutions import LaunchConfiguration, PathJoinSubstitution
from launch_ros.actions import Node
from launch_ros.parameter_descriptions import ParameterValue
from launch_ros.substitutions import FindPackageShare


def config(node):
    """Return the node's parameter file, config/<node>.yaml of the installed package."""
    return PathJoinSubstitution([FindPackageShare('graspil_ros'), 'config', f'{node}.yaml'])


def generate_launch_description():
    """Learner, hand_sim (lock-step) and controller (lock-step)."""
    return LaunchDescription([
        DeclareLaunchArgument('models', default_value='models', description=(
            'directory the learner saves models in and the controller loads them from')),
        DeclareLaunchArgument('reproductions', default_value='reproductions', description=(
            'directory of the bag the controller writes of every reproduction')),
        Node(package='graspil_ros', executable='learner', output='screen',
             parameters=[config('learner'),
                         {'model_directory': ParameterValue(LaunchConfiguration('models'),
                                                            value_type=str)}]),
        Node(package='graspil_ros', executable='hand_sim', output='screen',
             parameters=[config('hand_sim'),
                         {'lockstep': True, 'command_timeout': 0.005, 'marker_rate': 0.0}]),
        Node(package='graspil_ros', executable='controller', output='screen',
             parameters=[config('controller'),
                         {'model_directory': ParameterValue(LaunchConfiguration('models'),
                                                            value_type=str),
                          'bag_directory': ParameterValue(
                              LaunchConfiguration('reproductions'), value_type=str),
                          'lockstep': True, 'diagnostics_period': 0.5}]),
    ])

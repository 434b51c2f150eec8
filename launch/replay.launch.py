"""ros2 launch graspil_ros replay.launch.py bag:=BAG [rate:=1.0] [loop:=false].

The graph of config/launch/replay.yaml (``graspil launch replay bag:=BAG`` in the venv; a
test keeps the two equal): bag_player with /clock from the bag.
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
    """bag_player playing ``bag``."""
    return LaunchDescription([
        DeclareLaunchArgument('bag', description='the bag directory to play'),
        DeclareLaunchArgument('rate', default_value='1.0',
                              description='playback speed factor'),
        DeclareLaunchArgument('loop', default_value='false',
                              description='start over at the end of the bag'),
        Node(package='graspil_ros', executable='bag_player', output='screen',
             parameters=[config('bag_player'),
                         {'bag': ParameterValue(LaunchConfiguration('bag'), value_type=str),
                          'rate': ParameterValue(LaunchConfiguration('rate'),
                                                 value_type=float),
                          'loop': ParameterValue(LaunchConfiguration('loop'),
                                                 value_type=bool),
                          'clock': True}]),
    ])

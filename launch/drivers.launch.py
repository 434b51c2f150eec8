"""ros2 launch graspil_ros drivers.launch.py [devices:=emulated|real].

The graph of config/launch/drivers.yaml (``graspil launch drivers`` in the venv; a test keeps
the two equal): CyberGlove and Flock of Birds (emulated or real) -> drivers -> hand_mapper,
to check the devices and calibrate the glove.
"""

import os
import tempfile

from ament_index_python.packages import get_package_prefix
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, ExecuteProcess
from launch.conditions import LaunchConfigurationEquals
from launch.substitutions import PathJoinSubstitution
from launch_ros.actions import Node
from launch_ros.substitutions import FindPackageShare

#: scratch directory of this launch: the emulators' pseudo-terminal links
RUN_DIR = os.path.join(tempfile.gettempdir(), f'graspil_drivers_{os.getpid()}')
EMULATED = LaunchConfigurationEquals('devices', 'emulated')
REAL = LaunchConfigurationEquals('devices', 'real')


def config(node):
    """Return the node's parameter file, config/<node>.yaml of the installed package."""
    return PathJoinSubstitution([FindPackageShare('graspil_ros'), 'config', f'{node}.yaml'])


def graspil():
    """Return the ``graspil`` command line of the installed package."""
    return os.path.join(get_package_prefix('graspil_ros'), 'lib', 'graspil_ros', 'graspil')


def generate_launch_description():
    """Glove and tracker (emulated or real), their drivers, hand_mapper."""
    os.makedirs(RUN_DIR, exist_ok=True)
    return LaunchDescription([
        DeclareLaunchArgument('devices', default_value='emulated',
                              choices=['emulated', 'real'], description=(
                                  'emulated (pseudo-terminals) or the ports of the '
                                  "drivers' configs")),
        ExecuteProcess(name='cyberglove_emulator', output='screen', condition=EMULATED,
                       cmd=[graspil(), 'emulate', 'cyberglove', '--pty',
                            os.path.join(RUN_DIR, 'glove.tty')]),
        ExecuteProcess(name='fob_emulator', output='screen', condition=EMULATED,
                       cmd=[graspil(), 'emulate', 'fob', '--pty',
                            os.path.join(RUN_DIR, 'fob.tty')]),
        Node(package='graspil_ros', executable='cyberglove_driver', output='screen',
             condition=EMULATED,
             parameters=[config('cyberglove_driver'),
                         {'port': os.path.join(RUN_DIR, 'glove.tty')}]),
        Node(package='graspil_ros', executable='cyberglove_driver', output='screen',
             condition=REAL, parameters=[config('cyberglove_driver')]),
        Node(package='graspil_ros', executable='fob_driver', output='screen',
             condition=EMULATED,
             parameters=[config('fob_driver'), {'port': os.path.join(RUN_DIR, 'fob.tty')}]),
        Node(package='graspil_ros', executable='fob_driver', output='screen',
             condition=REAL, parameters=[config('fob_driver')]),
        Node(package='graspil_ros', executable='hand_mapper', output='screen',
             parameters=[config('hand_mapper')]),
    ])

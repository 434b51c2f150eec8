"""ros2 launch graspil_ros teleop.launch.py [devices:=emulated|real] [output_dir:=DIR].

The graph of config/launch/teleop.yaml (``graspil launch teleop`` in the venv; a test keeps
the two equal): CyberGlove, Flock of Birds and CyberGrasp (emulated on pseudo-terminals, or
the real devices of the drivers' configs) -> drivers -> hand_mapper -> hand_sim -> recorder.
"""

import os
import tempfile

from ament_index_python.packages import get_package_prefix
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, ExecuteProcess
from launch.conditions import LaunchConfigurationEquals
from launch.substitutions import LaunchConfiguration, PathJoinSubstitution
from launch_ros.actions import Node
from launch_ros.parameter_descriptions import ParameterValue
from launch_ros.substitutions import FindPackageShare

#: scratch directory of this launch: the emulators' pseudo-terminal links
RUN_DIR = os.path.join(tempfile.gettempdir(), f'graspil_teleop_{os.getpid()}')
EMULATED = LaunchConfigurationEquals('devices', 'emulated')
REAL = LaunchConfigurationEquals('devices', 'real')


def config(node):
    """Return the node's parameter file, config/<node>.yaml of the installed package."""
    return PathJoinSubstitution([FindPackageShare('graspil_ros'), 'config', f'{node}.yaml'])


def graspil():
    """Return the ``graspil`` command line of the installed package."""
    return os.path.join(get_package_prefix('graspil_ros'), 'lib', 'graspil_ros', 'graspil')


def generate_launch_description():
    """Devices (emulated or real), drivers, hand_mapper, hand_sim, recorder."""
    os.makedirs(RUN_DIR, exist_ok=True)
    return LaunchDescription([
        DeclareLaunchArgument('devices', default_value='emulated',
                              choices=['emulated', 'real'], description=(
                                  'emulated: device emulators on pseudo-terminals; real: the '
                                  "ports of the drivers' configs")),
        DeclareLaunchArgument('output_dir', default_value='recordings', description=(
            'directory the recorder writes one bag per demonstration into')),
        # the devices, emulated: each speaks its protocol on a pseudo-terminal
        ExecuteProcess(name='cyberglove_emulator', output='screen', condition=EMULATED,
                       cmd=[graspil(), 'emulate', 'cyberglove', '--pty',
                            os.path.join(RUN_DIR, 'glove.tty')]),
        ExecuteProcess(name='fob_emulator', output='screen', condition=EMULATED,
                       cmd=[graspil(), 'emulate', 'fob', '--pty',
                            os.path.join(RUN_DIR, 'fob.tty')]),
        ExecuteProcess(name='cybergrasp_emulator', output='screen', condition=EMULATED,
                       cmd=[graspil(), 'emulate', 'cybergrasp', '--pty',
                            os.path.join(RUN_DIR, 'grasp.tty')]),
        # the drivers (they reconnect by themselves until the emulators' links exist)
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
        Node(package='graspil_ros', executable='cybergrasp_driver', output='screen',
             condition=EMULATED,
             parameters=[config('cybergrasp_driver'),
                         {'port': os.path.join(RUN_DIR, 'grasp.tty')}],
             remappings=[('/cybergrasp/command', '/hand_sim/fingertip_forces')]),
        Node(package='graspil_ros', executable='cybergrasp_driver', output='screen',
             condition=REAL, parameters=[config('cybergrasp_driver')],
             remappings=[('/cybergrasp/command', '/hand_sim/fingertip_forces')]),
        # the human hand -> the simulated hand -> the bags
        Node(package='graspil_ros', executable='hand_mapper', output='screen',
             parameters=[config('hand_mapper')]),
        Node(package='graspil_ros', executable='hand_sim', output='screen',
             parameters=[config('hand_sim')]),
        Node(package='graspil_ros', executable='recorder', output='screen',
             parameters=[config('recorder'),
                         {'output_dir': ParameterValue(LaunchConfiguration('output_dir'),
                                                       value_type=str)}]),
    ])

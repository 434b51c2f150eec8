"""ros2 launch graspil_ros record_demos.launch.py [output_dir:=DIR].

The graph of config/launch/record_demos.yaml (``graspil launch record_demos`` in the venv,
and what ``graspil record-demos`` runs; a test keeps the two equal): operator_emulator (the
operator model wearing an emulated CyberGlove, Flock of Birds and CyberGrasp on
pseudo-terminals) -> drivers -> hand_mapper -> hand_sim -> recorder. Demonstrations are
performed by calling /operator_emulator/perform and recorded by /recorder/start and
/recorder/stop.
"""

import os
import tempfile

from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.substitutions import LaunchConfiguration, PathJoinSubstitution
from launch_ros.actions import Node
from launch_ros.parameter_descriptions import ParameterValue
from launch_ros.substitutions import FindPackageShare

#: scratch directory of this launch: the emulated devices' pseudo-terminal links
RUN_DIR = os.path.join(tempfile.gettempdir(), f'graspil_record_demos_{os.getpid()}')


def config(node):
    """Return the node's parameter file, config/<node>.yaml of the installed package."""
    return PathJoinSubstitution([FindPackageShare('graspil_ros'), 'config', f'{node}.yaml'])


def generate_launch_description():
    """Describe the graph: the emulated operator, drivers, hand_mapper, hand_sim, recorder."""
    os.makedirs(RUN_DIR, exist_ok=True)
    return LaunchDescription([
        DeclareLaunchArgument('output_dir', default_value='bags', description=(
            'directory the recorder writes one bag per demonstration into')),
        # the person and the devices it wears, nominal glove calibration (no user's)
        Node(package='graspil_ros', executable='operator_emulator', output='screen',
             parameters=[config('operator_emulator'),
                         {'glove_port': os.path.join(RUN_DIR, 'glove.tty'),
                          'fob_port': os.path.join(RUN_DIR, 'fob.tty'),
                          'grasp_port': os.path.join(RUN_DIR, 'grasp.tty')}]),
        # the drivers
        Node(package='graspil_ros', executable='cyberglove_driver', output='screen',
             parameters=[config('cyberglove_driver'),
                         {'port': os.path.join(RUN_DIR, 'glove.tty'),
                          'calibration_file': os.path.join(RUN_DIR,
                                                           'no_user_calibration.yaml')}]),
        Node(package='graspil_ros', executable='fob_driver', output='screen',
             parameters=[config('fob_driver'), {'port': os.path.join(RUN_DIR, 'fob.tty'),
                                                'format': 'position_quaternion'}]),
        Node(package='graspil_ros', executable='cybergrasp_driver', output='screen',
             parameters=[config('cybergrasp_driver'),
                         {'port': os.path.join(RUN_DIR, 'grasp.tty')}],
             remappings=[('/cybergrasp/command', '/hand_sim/fingertip_forces')]),
        # the human hand -> the simulated hand -> the bags
        Node(package='graspil_ros', executable='hand_mapper', output='screen',
             parameters=[config('hand_mapper'),
                         {'calibration.file': os.path.join(RUN_DIR,
                                                           'no_user_calibration.yaml'),
                          'mapping.thumb_rotation.low': -0.156,
                          'mapping.thumb_flexion.high': 1.475}]),
        Node(package='graspil_ros', executable='hand_sim', output='screen',
             parameters=[config('hand_sim'),
                         {'state_rate': 30.0, 'marker_rate': 0.0, 'max_catch_up': 5}]),
        Node(package='graspil_ros', executable='recorder', output='screen',
             parameters=[config('recorder'),
                         {'output_dir': ParameterValue(LaunchConfiguration('output_dir'),
                                                       value_type=str),
                          'compression': 'zstd', 'recover_on_start': False,
                          'flush_period': 1.0}]),
    ])

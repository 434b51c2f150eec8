# graspil launch drivers [devices:=emulated|real] [-p node.key:=value ...]
# ros2 launch graspil_ros drivers.launch.py [devices:=...]   (ROS install)
description: >-
  the operator's devices without the simulator: CyberGlove and Flock of Birds (emulated
  or real) -> drivers -> hand_mapper, to check the devices and calibrate the glove
  (graspil calibrate flat_hand|fist|thumb|save)
arguments:
  devices:
    default: emulated
    choices: [emulated, real]
    description: emulated (pseudo-terminals in $(run_dir)) or the ports of the drivers' configs
launch:
  - exec: graspil
    label: cyberglove_emulator
    args: [emulate, cyberglove, --pty, $(run_dir)/glove.tty]
    when: {devices: emulated}
    wait: {paths: [$(run_dir)/glove.tty]}
  - exec: graspil
    label: fob_emulator
    args: [emulate, fob, --pty, $(run_dir)/fob.tty]
    when: {devices: emulated}
    wait: {paths: [$(run_dir)/fob.tty]}
  - node: cyberglove_driver
    parameters: {port: $(run_dir)/glove.tty}
    when: {devices: emulated}
    wait: {topics: [/cyberglove/joint_states]}
  - node: cyberglove_driver
    when: {devices: real}
    wait: {topics: [/cyberglove/joint_states]}
  - node: fob_driver
    parameters: {port: $(run_dir)/fob.tty}
    when: {devices: emulated}
    wait: {topics: [/fob/pose]}
  - node: fob_driver
    when: {devices: real}
    wait: {topics: [/fob/pose]}
  - node: hand_mapper
    wait: {services: [/hand_mapper/calibrate]}

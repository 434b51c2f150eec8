# graspil launch teleop [devices:=emulated|real] [output_dir:=DIR] [-p node.key:=value ...]
# ros2 launch graspil_ros teleop.launch.py [devices:=...] [output_dir:=...]   (ROS install)
description: >-
  teleoperation and recording: CyberGlove, Flock of Birds, CyberGrasp (emulated on
  pseudo-terminals, or the real devices of the drivers' configs) -> drivers ->
  hand_mapper -> hand_sim (wall clock) -> recorder (graspil record start NAME)
arguments:
  devices:
    default: emulated
    choices: [emulated, real]
    description: >-
      emulated: device emulators on pseudo-terminals in $(run_dir); real: the ports of
      config/{cyberglove,fob,cybergrasp}_driver.yaml (or -p cyberglove_driver.port:=...)
  output_dir:
    default: recordings
    description: directory the recorder writes one bag per demonstration into
launch:
  # the devices, emulated: each speaks its protocol on a pseudo-terminal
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
  - exec: graspil
    label: cybergrasp_emulator
    args: [emulate, cybergrasp, --pty, $(run_dir)/grasp.tty]
    when: {devices: emulated}
    wait: {paths: [$(run_dir)/grasp.tty]}
  # the drivers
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
  - node: cybergrasp_driver
    parameters: {port: $(run_dir)/grasp.tty}
    remaps: {/cybergrasp/command: /hand_sim/fingertip_forces}
    when: {devices: emulated}
    wait: {topics: [/cybergrasp/applied_forces]}
  - node: cybergrasp_driver
    remaps: {/cybergrasp/command: /hand_sim/fingertip_forces}
    when: {devices: real}
    wait: {topics: [/cybergrasp/applied_forces]}
  # the human hand -> the simulated hand -> the bags
  - node: hand_mapper
    wait: {services: [/hand_mapper/calibrate]}
  - node: hand_sim
    wait: {services: [/hand_sim/reset, /hand_sim/set_object]}
  - node: recorder
    parameters: {output_dir: $(arg output_dir)}
    wait: {services: [/recorder/start, /recorder/stop, /recorder/split]}

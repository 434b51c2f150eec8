# graspil record-demos (records the demonstration set through this graph)
# graspil launch record_demos [output_dir:=DIR]; ros2 launch graspil_ros record_demos.launch.py
description: >-
  demonstrations by the emulated operator: operator_emulator (the operator model wearing an
  emulated CyberGlove, Flock of Birds and CyberGrasp on pseudo-terminals in $(run_dir)) ->
  drivers -> hand_mapper -> hand_sim (30 Hz state topics) -> recorder; call
  /operator_emulator/perform and /recorder/start, /recorder/stop (what graspil record-demos
  does)
arguments:
  output_dir:
    default: bags
    description: directory the recorder writes one bag per demonstration into
launch:
  # the person and the devices it wears, nominal glove calibration (no user's)
  - node: operator_emulator
    parameters:
      glove_port: $(run_dir)/glove.tty
      fob_port: $(run_dir)/fob.tty
      grasp_port: $(run_dir)/grasp.tty
    wait:
      services: [/operator_emulator/perform]
      paths: [$(run_dir)/glove.tty, $(run_dir)/fob.tty, $(run_dir)/grasp.tty]
  # the drivers
  - node: cyberglove_driver
    parameters:
      port: $(run_dir)/glove.tty
      calibration_file: $(run_dir)/no_user_calibration.yaml
    wait: {topics: [/cyberglove/joint_states]}
  - node: fob_driver
    parameters: {port: $(run_dir)/fob.tty, format: position_quaternion}
    wait: {topics: [/fob/pose]}
  - node: cybergrasp_driver
    parameters: {port: $(run_dir)/grasp.tty}
    remaps: {/cybergrasp/command: /hand_sim/fingertip_forces}
    wait: {topics: [/cybergrasp/applied_forces]}
  # the human hand -> the simulated hand -> the bags
  # limits widened so that the operator's planned postures for the 4 cm sphere are not
  # clipped (graspil_ros.operator.model.mapper_ranges; record-demos recomputes them)
  - node: hand_mapper
    parameters:
      calibration.file: $(run_dir)/no_user_calibration.yaml
      mapping.thumb_rotation.low: -0.156
      mapping.thumb_flexion.high: 1.475
    wait: {topics: [/hand_sim/joint_targets, /hand_sim/palm_target]}
  # 30 Hz state topics keep the 14 bags under 8 MB; at most 5 physics steps per timer tick:
  # on a loaded machine the simulator runs slower than real time (the operator follows its
  # /clock) instead of stepping 50 ms at a time against a stale palm target
  - node: hand_sim
    parameters: {state_rate: 30.0, marker_rate: 0.0, max_catch_up: 5}
    wait:
      topics: [/hand_sim/joint_states, /hand_sim/fingertip_forces]
      services: [/hand_sim/reset, /hand_sim/set_object]
  - node: recorder
    parameters:
      output_dir: $(arg output_dir)
      compression: zstd
      recover_on_start: false
      flush_period: 1.0
    wait: {services: [/recorder/start, /recorder/stop]}

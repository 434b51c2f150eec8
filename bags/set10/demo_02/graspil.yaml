name: demo_02
status: complete
graspil_ros_version: 0.1.0
started: '2026-12-17T03:55:35.615+00:00'
storage: mcap
compression: zstd
host: vm
software:
  graspil_ros: 0.1.0
  rosbags: 0.11.9
  python: 3.11.7
stopped: '2026-12-17T03:55:52.136+00:00'
message_count: 4162
duration: 16.220757
topics:
  /cyberglove/joint_states: 888
  /hand_sim/joint_targets: 888
  /hand_sim/palm_target: 814
  /hand_sim/palm_pose: 262
  /hand_sim/joint_states: 262
  /hand_sim/contacts: 262
  /hand_sim/tension: 262
  /hand_sim/fingertip_forces: 262
  /hand_sim/object_pose: 262
metadata:
  operator: scripted-operator-2026101
  object_radius: 0.04
  object_mass: 0.24
  synthetic: 'true'
  set: set10
  operator_model: graspil_ros.commands.record_demos.ScriptedOperator
  plan.seed: '2026101'
  plan.reach_s: '2.1163747816976155'
  plan.grasp_s: '1.5746320346056366'
  plan.lift_s: '2.6298595464453407'
  plan.hold_s: '1.8339843168892553'
  plan.start_position: '[-0.241658424866622, 0.00957643604945696, 0.3018424091960257]'
  plan.aim_offset: '[0.002503579797857044, -0.0016004207627991675, -0.004602736030921676]'
  plan.lift_height: '0.09256972247486603'
  plan.closure: '0.926952290324226'
  plan.finger_bias: '0.20331725300388054'
  plan.squeeze_n: '3.002833475529574'
  plan.reaction_s: '0.21958472439061677'
  plan.tremor_rad: '0.0005677143606205406'
  plan.tremor_hz: '10.427257524136813'
  plan.palm_tremor_m: '0.0002714157379973294'

name: demo_01
status: complete
graspil_ros_version: 0.1.0
started: '2026-12-17T03:53:43.413+00:00'
storage: mcap
compression: zstd
host: vm
software:
  graspil_ros: 0.1.0
  rosbags: 0.11.9
  python: 3.11.7
stopped: '2026-12-17T03:53:59.345+00:00'
message_count: 5138
duration: 15.73863
topics:
  /cyberglove/joint_states: 1206
  /hand_sim/joint_targets: 1207
  /hand_sim/palm_target: 1159
  /hand_sim/palm_pose: 261
  /hand_sim/joint_states: 261
  /hand_sim/contacts: 261
  /hand_sim/tension: 261
  /hand_sim/fingertip_forces: 261
  /hand_sim/object_pose: 261
metadata:
  operator: scripted-operator-2026000
  object_radius: 0.04
  object_mass: 0.24
  synthetic: 'true'
  set: paper
  operator_model: graspil_ros.commands.record_demos.ScriptedOperator
  plan.seed: '2026000'
  plan.reach_s: '1.8017193812105252'
  plan.grasp_s: '1.548114256707655'
  plan.lift_s: '2.43110209512028'
  plan.hold_s: '2.3489429275271734'
  plan.start_position: '[-0.25870495994142095, 0.0174310947511959, 0.31620575346708696]'
  plan.aim_offset: '[-0.0019358808490617082, 0.0009167088161107914, -0.005806788930577723]'
  plan.lift_height: '0.09867848800649562'
  plan.closure: '1.0839700321074557'
  plan.finger_bias: '-0.006412793563418305'
  plan.squeeze_n: '3.3527320970790866'
  plan.reaction_s: '0.18696998052190572'
  plan.tremor_rad: '0.00132589525837557'
  plan.tremor_hz: '9.793522181600412'
  plan.palm_tremor_m: '0.00016776249066275236'

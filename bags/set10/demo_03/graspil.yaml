name: demo_03
status: complete
graspil_ros_version: 0.1.0
started: '2026-12-17T03:55:54.748+00:00'
storage: mcap
compression: zstd
host: vm
software:
  graspil_ros: 0.1.0
  rosbags: 0.11.9
  python: 3.11.7
stopped: '2026-12-17T03:56:08.546+00:00'
message_count: 3904
duration: 13.508055
topics:
  /cyberglove/joint_states: 779
  /hand_sim/joint_targets: 779
  /hand_sim/palm_target: 660
  /hand_sim/palm_pose: 281
  /hand_sim/joint_states: 281
  /hand_sim/contacts: 281
  /hand_sim/tension: 281
  /hand_sim/fingertip_forces: 281
  /hand_sim/object_pose: 281
metadata:
  operator: scripted-operator-2026102
  object_radius: 0.04
  object_mass: 0.24
  synthetic: 'true'
  set: set10
  operator_model: graspil_ros.commands.record_demos.ScriptedOperator
  plan.seed: '2026102'
  plan.reach_s: '1.992913938068932'
  plan.grasp_s: '1.6894433365645327'
  plan.lift_s: '2.8929857038712634'
  plan.hold_s: '2.349113271661561'
  plan.start_position: '[-0.2398844326953946, -0.02229933591347679, 0.2911996697678357]'
  plan.aim_offset: '[-0.002803689730818508, -0.002496543666223855, -0.004780921520733974]'
  plan.lift_height: '0.06926792885569229'
  plan.closure: '1.0032165175275465'
  plan.finger_bias: '-0.06116751553220791'
  plan.squeeze_n: '3.481186179349524'
  plan.reaction_s: '0.16615793189651'
  plan.tremor_rad: '0.0008186789664387452'
  plan.tremor_hz: '9.254666966255233'
  plan.palm_tremor_m: '0.00012356992890487906'

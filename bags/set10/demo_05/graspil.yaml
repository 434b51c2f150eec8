name: demo_05
status: complete
graspil_ros_version: 0.1.0
started: '2026-12-17T03:56:32.776+00:00'
storage: mcap
compression: zstd
host: vm
software:
  graspil_ros: 0.1.0
  rosbags: 0.11.9
  python: 3.11.7
stopped: '2026-12-17T03:56:49.731+00:00'
message_count: 3874
duration: 16.635787
topics:
  /cyberglove/joint_states: 771
  /hand_sim/joint_targets: 771
  /hand_sim/palm_target: 732
  /hand_sim/palm_pose: 267
  /hand_sim/joint_states: 267
  /hand_sim/contacts: 266
  /hand_sim/tension: 266
  /hand_sim/fingertip_forces: 267
  /hand_sim/object_pose: 267
metadata:
  operator: scripted-operator-2026104
  object_radius: 0.04
  object_mass: 0.24
  synthetic: 'true'
  set: set10
  operator_model: graspil_ros.commands.record_demos.ScriptedOperator
  plan.seed: '2026104'
  plan.reach_s: '2.4477461392870534'
  plan.grasp_s: '1.30168756250744'
  plan.lift_s: '2.4'
  plan.hold_s: '2.379095234275388'
  plan.start_position: '[-0.2739411524736411, -0.013968064089823713, 0.31657824488411695]'
  plan.aim_offset: '[-0.001087307511326523, 0.0005153370872809549, -0.006045020881780194]'
  plan.lift_height: '0.08671919697594019'
  plan.closure: '0.9255312775329765'
  plan.finger_bias: '0.01914368329353934'
  plan.squeeze_n: '3.022946044771593'
  plan.reaction_s: '0.14387585032188607'
  plan.tremor_rad: '0.001258249565648491'
  plan.tremor_hz: '10.217130156108931'
  plan.palm_tremor_m: '0.00018762900206619382'

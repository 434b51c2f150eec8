name: demo_06
status: complete
graspil_ros_version: 0.1.0
started: '2026-12-17T03:56:52.980+00:00'
storage: mcap
compression: zstd
host: vm
software:
  graspil_ros: 0.1.0
  rosbags: 0.11.9
  python: 3.11.7
stopped: '2026-12-17T03:57:10.325+00:00'
message_count: 4221
duration: 16.961597
topics:
  /cyberglove/joint_states: 967
  /hand_sim/joint_targets: 967
  /hand_sim/palm_target: 865
  /hand_sim/palm_pose: 237
  /hand_sim/joint_states: 237
  /hand_sim/contacts: 237
  /hand_sim/tension: 237
  /hand_sim/fingertip_forces: 237
  /hand_sim/object_pose: 237
metadata:
  operator: scripted-operator-2026105
  object_radius: 0.04
  object_mass: 0.24
  synthetic: 'true'
  set: set10
  operator_model: graspil_ros.commands.record_demos.ScriptedOperator
  plan.seed: '2026105'
  plan.reach_s: '1.643379651345093'
  plan.grasp_s: '1.4093162047393943'
  plan.lift_s: '2.4'
  plan.hold_s: '2.1242046260629324'
  plan.start_position: '[-0.22207784380931922, -0.028172111512506297, 0.28481876310495496]'
  plan.aim_offset: '[-0.0002051248140277238, -0.0017528703505683976, -0.005659459849655619]'
  plan.lift_height: '0.08270260967733363'
  plan.closure: '1.0915683904517908'
  plan.finger_bias: '0.0743127624781519'
  plan.squeeze_n: '2.673895975845235'
  plan.reaction_s: '0.2309307753137999'
  plan.tremor_rad: '0.0006678236551322452'
  plan.tremor_hz: '11.245731490012934'
  plan.palm_tremor_m: '0.00015926944356963986'

name: demo_08
status: complete
graspil_ros_version: 0.1.0
started: '2026-12-17T03:57:37.436+00:00'
storage: mcap
compression: zstd
host: vm
software:
  graspil_ros: 0.1.0
  rosbags: 0.11.9
  python: 3.11.7
stopped: '2026-12-17T03:57:54.798+00:00'
message_count: 4427
duration: 17.09834
topics:
  /cyberglove/joint_states: 944
  /hand_sim/joint_targets: 945
  /hand_sim/palm_target: 840
  /hand_sim/palm_pose: 283
  /hand_sim/joint_states: 283
  /hand_sim/contacts: 283
  /hand_sim/tension: 283
  /hand_sim/fingertip_forces: 283
  /hand_sim/object_pose: 283
metadata:
  operator: scripted-operator-2026107
  object_radius: 0.04
  object_mass: 0.24
  synthetic: 'true'
  set: set10
  operator_model: graspil_ros.commands.record_demos.ScriptedOperator
  plan.seed: '2026107'
  plan.reach_s: '1.9082135941263427'
  plan.grasp_s: '1.7267361525284497'
  plan.lift_s: '3.1671907533688106'
  plan.hold_s: '2.0287191110777845'
  plan.start_position: '[-0.2676146391962313, 0.014666513435634965, 0.31086148151626974]'
  plan.aim_offset: '[0.001621448793434713, -0.002529762570466883, -0.00615144340469691]'
  plan.lift_height: '0.09581540108530484'
  plan.closure: '1.0758864119743423'
  plan.finger_bias: '0.013874089268518713'
  plan.squeeze_n: '2.862683258447681'
  plan.reaction_s: '0.17411702030359702'
  plan.tremor_rad: '0.0005209448441624061'
  plan.tremor_hz: '9.127040946947007'
  plan.palm_tremor_m: '0.00015413618028918205'

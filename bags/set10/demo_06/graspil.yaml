name: demo_06
status: complete
graspil_ros_version: 0.1.0
started: '2026-12-13T05:52:30.777+00:00'
storage: mcap
compression: zstd
host: vm
software:
  graspil_ros: 0.1.0
  rosbags: 0.11.9
  python: 3.11.7
stopped: '2026-12-13T05:52:40.621+00:00'
message_count: 2391
duration: 9.663209
topics:
  /cyberglove/joint_states: 962
  /hand_sim/palm_pose: 238
  /hand_sim/joint_states: 238
  /hand_sim/contacts: 238
  /hand_sim/tension: 238
  /hand_sim/fingertip_forces: 239
  /hand_sim/object_pose: 238
metadata:
  operator: scripted-operator-2034024
  object_radius: 0.04
  object_mass: 0.24
  synthetic: 'true'
  set: set10
  operator_model: graspil_ros.commands.record_demos.ScriptedOperator
  plan.seed: '2034024'
  plan.reach_s: '1.5'
  plan.grasp_s: '1.4462340604620891'
  plan.lift_s: '2.52168572528299'
  plan.hold_s: '1.9359080655051149'
  plan.start_position: '[-0.2354472686739248, 0.004405922179199058, 0.297406636265102]'
  plan.aim_offset: '[-0.0008104395174244753, -0.00240652162454602, -0.0045730338691382585]'
  plan.lift_height: '0.07557024727841272'
  plan.closure: '1.0817210390826137'
  plan.squeeze_n: '3.2874925738313645'
  plan.reaction_s: '0.24028341394133934'
  plan.tremor_rad: '0.0006982679352421676'
  plan.tremor_hz: '11.193297173491814'
  plan.palm_tremor_m: '0.00012735098339963855'

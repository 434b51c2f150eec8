name: demo_04
status: complete
graspil_ros_version: 0.1.0
started: '2026-12-13T05:51:38.217+00:00'
storage: mcap
compression: zstd
host: vm
software:
  graspil_ros: 0.1.0
  rosbags: 0.11.9
  python: 3.11.7
stopped: '2026-12-13T05:51:53.965+00:00'
message_count: 3268
duration: 15.298727
topics:
  /cyberglove/joint_states: 1510
  /hand_sim/palm_pose: 293
  /hand_sim/joint_states: 293
  /hand_sim/contacts: 293
  /hand_sim/tension: 293
  /hand_sim/fingertip_forces: 293
  /hand_sim/object_pose: 293
metadata:
  operator: scripted-operator-2026103
  object_radius: 0.04
  object_mass: 0.24
  synthetic: 'true'
  set: set10
  operator_model: graspil_ros.commands.record_demos.ScriptedOperator
  plan.seed: '2026103'
  plan.reach_s: '2.416075005509771'
  plan.grasp_s: '1.279431638981527'
  plan.lift_s: '3.2294392009964294'
  plan.hold_s: '2.23646688610213'
  plan.start_position: '[-0.24020899812056412, 0.019179274886232618, 0.29892019443451956]'
  plan.aim_offset: '[0.0003497843816912846, 0.0027508806821737106, -0.004204339313390046]'
  plan.lift_height: '0.08980139546590607'
  plan.closure: '1.0778996714609057'
  plan.squeeze_n: '2.815790576084119'
  plan.reaction_s: '0.20452158758168978'
  plan.tremor_rad: '0.0012173945053263937'
  plan.tremor_hz: '11.368911718894104'
  plan.palm_tremor_m: '0.00016875710920037887'

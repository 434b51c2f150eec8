name: demo_09
status: complete
graspil_ros_version: 0.1.0
started: '2026-12-13T05:53:13.420+00:00'
storage: mcap
compression: zstd
host: vm
software:
  graspil_ros: 0.1.0
  rosbags: 0.11.9
  python: 3.11.7
stopped: '2026-12-13T05:53:26.111+00:00'
message_count: 2836
duration: 12.451978
topics:
  /cyberglove/joint_states: 1240
  /hand_sim/palm_pose: 266
  /hand_sim/joint_states: 266
  /hand_sim/contacts: 266
  /hand_sim/tension: 266
  /hand_sim/fingertip_forces: 266
  /hand_sim/object_pose: 266
metadata:
  operator: scripted-operator-2026108
  object_radius: 0.04
  object_mass: 0.24
  synthetic: 'true'
  set: set10
  operator_model: graspil_ros.commands.record_demos.ScriptedOperator
  plan.seed: '2026108'
  plan.reach_s: '1.6351693615467118'
  plan.grasp_s: '1.574107205462524'
  plan.lift_s: '3.022817133830225'
  plan.hold_s: '2.0346852231712966'
  plan.start_position: '[-0.26423900449313914, -0.00502291370603215, 0.2808377937664962]'
  plan.aim_offset: '[-0.0013094385795794894, -0.001375914591324539, -0.0033234780361917036]'
  plan.lift_height: '0.08351880866531303'
  plan.closure: '0.9355032986863232'
  plan.squeeze_n: '3.0275645425413398'
  plan.reaction_s: '0.18408170108469402'
  plan.tremor_rad: '0.0011373601174260563'
  plan.tremor_hz: '10.129791399393435'
  plan.palm_tremor_m: '0.00018419854146886866'

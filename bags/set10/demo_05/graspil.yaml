name: demo_05
status: complete
graspil_ros_version: 0.1.0
started: '2026-12-13T05:51:57.632+00:00'
storage: mcap
compression: zstd
host: vm
software:
  graspil_ros: 0.1.0
  rosbags: 0.11.9
  python: 3.11.7
stopped: '2026-12-13T05:52:11.030+00:00'
message_count: 3017
duration: 13.133192
topics:
  /cyberglove/joint_states: 1311
  /hand_sim/palm_pose: 284
  /hand_sim/joint_states: 284
  /hand_sim/contacts: 284
  /hand_sim/tension: 285
  /hand_sim/fingertip_forces: 285
  /hand_sim/object_pose: 284
metadata:
  operator: scripted-operator-2026104
  object_radius: 0.04
  object_mass: 0.24
  synthetic: 'true'
  set: set10
  operator_model: graspil_ros.commands.record_demos.ScriptedOperator
  plan.seed: '2026104'
  plan.reach_s: '2.2046258765218667'
  plan.grasp_s: '1.2070142623936246'
  plan.lift_s: '2.8642907243416733'
  plan.hold_s: '2.5266459894604445'
  plan.start_position: '[-0.25881709397301156, 0.027809084887228726, 0.28866094006451193]'
  plan.aim_offset: '[-0.0023181720384709463, -0.0007939234515779536, -0.006596076831576072]'
  plan.lift_height: '0.07068795727345085'
  plan.closure: '1.082891224420585'
  plan.squeeze_n: '2.9187820814455794'
  plan.reaction_s: '0.19616563689108735'
  plan.tremor_rad: '0.0007387447795549516'
  plan.tremor_hz: '10.671919697594019'
  plan.palm_tremor_m: '0.00012553127753297651'

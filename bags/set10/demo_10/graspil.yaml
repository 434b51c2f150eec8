name: demo_10
status: complete
graspil_ros_version: 0.1.0
started: '2026-12-13T05:53:29.772+00:00'
storage: mcap
compression: zstd
host: vm
software:
  graspil_ros: 0.1.0
  rosbags: 0.11.9
  python: 3.11.7
stopped: '2026-12-13T05:53:43.049+00:00'
message_count: 2956
duration: 12.951928
topics:
  /cyberglove/joint_states: 1295
  /hand_sim/palm_pose: 277
  /hand_sim/joint_states: 277
  /hand_sim/contacts: 277
  /hand_sim/tension: 277
  /hand_sim/fingertip_forces: 276
  /hand_sim/object_pose: 277
metadata:
  operator: scripted-operator-2026109
  object_radius: 0.04
  object_mass: 0.24
  synthetic: 'true'
  set: set10
  operator_model: graspil_ros.commands.record_demos.ScriptedOperator
  plan.seed: '2026109'
  plan.reach_s: '2.2159932539896654'
  plan.grasp_s: '1.285004489694813'
  plan.lift_s: '3.018643689142819'
  plan.hold_s: '2.0161860237239786'
  plan.start_position: '[-0.2678141558306202, 0.021886078759382872, 0.3027789158797908]'
  plan.aim_offset: '[-7.465152817776825e-05, -0.0007871742679120284, -0.005818937148441998]'
  plan.lift_height: '0.08715319186214199'
  plan.closure: '0.9731470111160001'
  plan.squeeze_n: '3.035234707406615'
  plan.reaction_s: '0.22099027743058625'
  plan.tremor_rad: '0.001446182972520795'
  plan.tremor_hz: '11.974627413658581'
  plan.palm_tremor_m: '0.00019698304740142658'

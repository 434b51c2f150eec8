name: demo_04
status: complete
graspil_ros_version: 0.1.0
started: '2026-12-13T05:50:11.905+00:00'
storage: mcap
compression: zstd
host: vm
software:
  graspil_ros: 0.1.0
  rosbags: 0.11.9
  python: 3.11.7
stopped: '2026-12-13T05:50:27.710+00:00'
message_count: 3368
duration: 15.444501
topics:
  /cyberglove/joint_states: 1538
  /hand_sim/palm_pose: 305
  /hand_sim/joint_states: 305
  /hand_sim/contacts: 305
  /hand_sim/tension: 305
  /hand_sim/fingertip_forces: 305
  /hand_sim/object_pose: 305
metadata:
  operator: scripted-operator-2026003
  object_radius: 0.04
  object_mass: 0.24
  synthetic: 'true'
  set: paper
  operator_model: graspil_ros.commands.record_demos.ScriptedOperator
  plan.seed: '2026003'
  plan.reach_s: '2.6'
  plan.grasp_s: '1.8236826240520265'
  plan.lift_s: '3.248131959466574'
  plan.hold_s: '1.8340445112774193'
  plan.start_position: '[-0.24536934973022806, -0.005023761420452022, 0.28007209414427275]'
  plan.aim_offset: '[0.0017641863646530257, 0.00011630532686601356, -0.00569382134475492]'
  plan.lift_height: '0.07999820089644775'
  plan.closure: '0.9186891866989236'
  plan.squeeze_n: '3.504704072553353'
  plan.reaction_s: '0.24866570178598546'
  plan.tremor_rad: '0.000558735217515583'
  plan.tremor_hz: '9.432924874365526'
  plan.palm_tremor_m: '0.0002460129155638167'

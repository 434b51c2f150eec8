name: demo_02
status: complete
graspil_ros_version: 0.1.0
started: '2026-12-13T05:49:39.989+00:00'
storage: mcap
compression: zstd
host: vm
software:
  graspil_ros: 0.1.0
  rosbags: 0.11.9
  python: 3.11.7
stopped: '2026-12-13T05:49:53.889+00:00'
message_count: 3077
duration: 13.736772
topics:
  /cyberglove/joint_states: 1374
  /hand_sim/palm_pose: 284
  /hand_sim/joint_states: 284
  /hand_sim/contacts: 284
  /hand_sim/tension: 284
  /hand_sim/fingertip_forces: 283
  /hand_sim/object_pose: 284
metadata:
  operator: scripted-operator-2033920
  object_radius: 0.04
  object_mass: 0.24
  synthetic: 'true'
  set: paper
  operator_model: graspil_ros.commands.record_demos.ScriptedOperator
  plan.seed: '2033920'
  plan.reach_s: '2.2983834514169814'
  plan.grasp_s: '1.5699688433367127'
  plan.lift_s: '3.0637565003814515'
  plan.hold_s: '1.8233304315608565'
  plan.start_position: '[-0.26466656930853005, 0.014469357749956509, 0.2970843040828995]'
  plan.aim_offset: '[0.001124182178469161, 0.0019060019781234165, -0.006696207083017299]'
  plan.lift_height: '0.09454970902982411'
  plan.closure: '1.080900346834306'
  plan.squeeze_n: '3.284001984905541'
  plan.reaction_s: '0.19244168410496865'
  plan.tremor_rad: '0.0007013757196669999'
  plan.tremor_hz: '9.823899738988825'
  plan.palm_tremor_m: '0.00012524641932912104'

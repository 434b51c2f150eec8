name: demo_02
status: complete
graspil_ros_version: 0.1.0
started: '2026-12-13T05:50:53.576+00:00'
storage: mcap
compression: zstd
host: vm
software:
  graspil_ros: 0.1.0
  rosbags: 0.11.9
  python: 3.11.7
stopped: '2026-12-13T05:51:13.663+00:00'
message_count: 3569
duration: 19.605683
topics:
  /cyberglove/joint_states: 1925
  /hand_sim/palm_pose: 274
  /hand_sim/joint_states: 274
  /hand_sim/contacts: 274
  /hand_sim/tension: 274
  /hand_sim/fingertip_forces: 274
  /hand_sim/object_pose: 274
metadata:
  operator: scripted-operator-2026101
  object_radius: 0.04
  object_mass: 0.24
  synthetic: 'true'
  set: set10
  operator_model: graspil_ros.commands.record_demos.ScriptedOperator
  plan.seed: '2026101'
  plan.reach_s: '1.8202302425014074'
  plan.grasp_s: '1.511467797478241'
  plan.lift_s: '3.139649738037139'
  plan.hold_s: '2.093290043257046'
  plan.start_position: '[-0.22347274783176796, 0.01726359757936701, 0.30556105008891865]'
  plan.aim_offset: '[0.0009576436049456962, 0.00027636137940385526, -0.0033309468014286374]'
  plan.lift_height: '0.06933052824800555'
  plan.closure: '1.0198631984539162'
  plan.squeeze_n: '3.414243061871651'
  plan.reaction_s: '0.1375189887107469'
  plan.tremor_rad: '0.001115508274358867'
  plan.tremor_hz: '9.611333902118297'
  plan.palm_tremor_m: '0.00025320726829325657'

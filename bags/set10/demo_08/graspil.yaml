name: demo_08
status: complete
graspil_ros_version: 0.1.0
started: '2026-12-13T05:52:58.633+00:00'
storage: mcap
compression: zstd
host: vm
software:
  graspil_ros: 0.1.0
  rosbags: 0.11.9
  python: 3.11.7
stopped: '2026-12-13T05:53:10.179+00:00'
message_count: 2853
duration: 11.300163
topics:
  /cyberglove/joint_states: 1129
  /hand_sim/palm_pose: 288
  /hand_sim/joint_states: 288
  /hand_sim/contacts: 287
  /hand_sim/tension: 287
  /hand_sim/fingertip_forces: 287
  /hand_sim/object_pose: 287
metadata:
  operator: scripted-operator-2026107
  object_radius: 0.04
  object_mass: 0.24
  synthetic: 'true'
  set: set10
  operator_model: graspil_ros.commands.record_demos.ScriptedOperator
  plan.seed: '2026107'
  plan.reach_s: '1.818122827378525'
  plan.grasp_s: '1.650617717848232'
  plan.lift_s: '3.332981134412055'
  plan.hold_s: '2.1888555639196636'
  plan.start_position: '[-0.24148494457579858, -7.98683190898937e-05, 0.31620602829756544]'
  plan.aim_offset: '[-0.0019325148096539736, -0.0012672501059434473, -0.00557511343527966]'
  plan.lift_height: '0.09097528080314644'
  plan.closure: '1.030419623373191'
  plan.squeeze_n: '2.806422680062812'
  plan.reaction_s: '0.2167774457772091'
  plan.tremor_rad: '0.0012715370379067443'
  plan.tremor_hz: '11.080965862289808'
  plan.palm_tremor_m: '0.00011567458098443724'

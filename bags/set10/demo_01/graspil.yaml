name: demo_01
status: complete
graspil_ros_version: 0.1.0
started: '2026-12-13T05:50:32.003+00:00'
storage: mcap
compression: zstd
host: vm
software:
  graspil_ros: 0.1.0
  rosbags: 0.11.9
  python: 3.11.7
stopped: '2026-12-13T05:50:48.163+00:00'
message_count: 3198
duration: 15.785912
topics:
  /cyberglove/joint_states: 1578
  /hand_sim/palm_pose: 270
  /hand_sim/joint_states: 270
  /hand_sim/contacts: 270
  /hand_sim/tension: 270
  /hand_sim/fingertip_forces: 270
  /hand_sim/object_pose: 270
metadata:
  operator: scripted-operator-2026100
  object_radius: 0.04
  object_mass: 0.24
  synthetic: 'true'
  set: set10
  operator_model: graspil_ros.commands.record_demos.ScriptedOperator
  plan.seed: '2026100'
  plan.reach_s: '1.7717664812651717'
  plan.grasp_s: '1.7586531233028913'
  plan.lift_s: '2.8220064095283006'
  plan.hold_s: '2.0642769144715953'
  plan.start_position: '[-0.22249213594215797, 0.023303725579000602, 0.30483741860800195]'
  plan.aim_offset: '[-0.0020383541239915814, 0.0026823724998699767, -0.006905470285312896]'
  plan.lift_height: '0.07190837825683447'
  plan.closure: '0.9563226986201192'
  plan.squeeze_n: '3.2718259817227047'
  plan.reaction_s: '0.1833571985894265'
  plan.tremor_rad: '0.0005928885487574472'
  plan.tremor_hz: '8.051431550979721'
  plan.palm_tremor_m: '0.00022086314935472755'

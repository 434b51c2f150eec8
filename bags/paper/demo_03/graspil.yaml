name: demo_03
status: complete
graspil_ros_version: 0.1.0
started: '2026-12-13T05:49:57.061+00:00'
storage: mcap
compression: zstd
host: vm
software:
  graspil_ros: 0.1.0
  rosbags: 0.11.9
  python: 3.11.7
stopped: '2026-12-13T05:50:08.972+00:00'
message_count: 2870
duration: 11.73277
topics:
  /cyberglove/joint_states: 1172
  /hand_sim/palm_pose: 283
  /hand_sim/joint_states: 283
  /hand_sim/contacts: 283
  /hand_sim/tension: 283
  /hand_sim/fingertip_forces: 283
  /hand_sim/object_pose: 283
metadata:
  operator: scripted-operator-2026002
  object_radius: 0.04
  object_mass: 0.24
  synthetic: 'true'
  set: paper
  operator_model: graspil_ros.commands.record_demos.ScriptedOperator
  plan.seed: '2026002'
  plan.reach_s: '2.208480749179563'
  plan.grasp_s: '1.7275433569310137'
  plan.lift_s: '2.734340053633351'
  plan.hold_s: '2.171138756371184'
  plan.start_position: '[-0.22597302405974667, -0.010839491765888255, 0.30783979480535134]'
  plan.aim_offset: '[-0.0011170780364257796, -0.0014306817221292, -0.004196636441996578]'
  plan.lift_height: '0.06911567915629431'
  plan.closure: '0.9986220645969762'
  plan.squeeze_n: '3.1800284530205563'
  plan.reaction_s: '0.1445578274180796'
  plan.tremor_rad: '0.0012312406583584448'
  plan.tremor_hz: '10.19393225849852'
  plan.palm_tremor_m: '0.00022430065192518753'

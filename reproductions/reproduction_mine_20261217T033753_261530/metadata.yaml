rosbag2_bagfile_information:
  compression_format: ''
  compression_mode: ''
  custom_data:
    graspil.compression: none
    graspil.duration: '25.913775'
    graspil.graspil_ros_version: 0.1.0
    graspil.host: vm
    graspil.message_count: '42686'
    graspil.metadata.kind: reproduction
    graspil.metadata.mode: tension
    graspil.metadata.model: models/mine.npz
    graspil.metadata.object_friction: '1.5'
    graspil.metadata.object_mass: '0.4'
    graspil.metadata.object_radius: '0.04'
    graspil.name: reproduction_mine_20261217T033753_261530
    graspil.software.graspil_ros: 0.1.0
    graspil.software.python: 3.11.7
    graspil.software.rosbags: 0.11.9
    graspil.started: '2026-12-17T03:37:53.262+00:00'
    graspil.status: complete
    graspil.stopped: '2026-12-17T03:38:19.304+00:00'
    graspil.storage: mcap
    graspil.topics./hand_sim/commands: '11321'
    graspil.topics./hand_sim/contacts: '2934'
    graspil.topics./hand_sim/joint_states: '11329'
    graspil.topics./hand_sim/object_pose: '2839'
    graspil.topics./hand_sim/palm_pose: '2839'
    graspil.topics./hand_sim/tension: '11424'
  duration:
    nanoseconds: 25913775085
  files:
  - duration:
      nanoseconds: 25913775085
    message_count: 42686
    path: reproduction_mine_20261217T033753_261530.mcap
    starting_time:
      nanoseconds_since_epoch: 1797478673389793232
  message_count: 42686
  relative_file_paths:
  - reproduction_mine_20261217T033753_261530.mcap
  ros_distro: rosbags
  starting_time:
    nanoseconds_since_epoch: 1797478673389793232
  storage_identifier: mcap
  topics_with_message_count:
  - message_count: 11329
    topic_metadata:
      name: /hand_sim/joint_states
      offered_qos_profiles: []
      serialization_format: cdr
      type: sensor_msgs/msg/JointState
      type_description_hash: 
        RIHS01_a13ee3a330e346c9d87b5aa18d24e11690752bd33a0350f11c5882bc9179260e
  - message_count: 2839
    topic_metadata:
      name: /hand_sim/palm_pose
      offered_qos_profiles: []
      serialization_format: cdr
      type: geometry_msgs/msg/PoseStamped
      type_description_hash: 
        RIHS01_10f3786d7d40fd2b54367835614bff85d4ad3b5dab62bf8bca0cc232d73b4cd8
  - message_count: 2839
    topic_metadata:
      name: /hand_sim/object_pose
      offered_qos_profiles: []
      serialization_format: cdr
      type: geometry_msgs/msg/PoseStamped
      type_description_hash: 
        RIHS01_10f3786d7d40fd2b54367835614bff85d4ad3b5dab62bf8bca0cc232d73b4cd8
  - message_count: 2934
    topic_metadata:
      name: /hand_sim/contacts
      offered_qos_profiles: []
      serialization_format: cdr
      type: graspil_interfaces/msg/ContactState
      type_description_hash: 
        RIHS01_b27c302b434091f02a1364e44ea0b4f21db74ff6f10bb8e9e3eb4eca9733c1f1
  - message_count: 11424
    topic_metadata:
      name: /hand_sim/tension
      offered_qos_profiles: []
      serialization_format: cdr
      type: graspil_interfaces/msg/GraspTension
      type_description_hash: 
        RIHS01_eec8d40a6b4bf6f771134241f1b757040706c0356777883c8e38ab66c8de1450
  - message_count: 11321
    topic_metadata:
      name: /hand_sim/commands
      offered_qos_profiles: []
      serialization_format: cdr
      type: std_msgs/msg/Float64MultiArray
      type_description_hash: 
        RIHS01_1025ddc6b9552d191f89ef1a8d2f60f3d373e28b283d8891ddcc974e8c55397f
  version: 9

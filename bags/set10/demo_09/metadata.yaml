rosbag2_bagfile_information:
  compression_format: ''
  compression_mode: ''
  custom_data:
    graspil.compression: zstd
    graspil.duration: '12.451978'
    graspil.graspil_ros_version: 0.1.0
    graspil.host: vm
    graspil.message_count: '2836'
    graspil.metadata.object_mass: '0.24'
    graspil.metadata.object_radius: '0.04'
    graspil.metadata.operator: scripted-operator-2026108
    graspil.metadata.operator_model: 
      graspil_ros.commands.record_demos.ScriptedOperator
    graspil.metadata.plan.aim_offset: '[-0.0013094385795794894, -0.001375914591324539,
      -0.0033234780361917036]'
    graspil.metadata.plan.closure: '0.9355032986863232'
    graspil.metadata.plan.grasp_s: '1.574107205462524'
    graspil.metadata.plan.hold_s: '2.0346852231712966'
    graspil.metadata.plan.lift_height: '0.08351880866531303'
    graspil.metadata.plan.lift_s: '3.022817133830225'
    graspil.metadata.plan.palm_tremor_m: '0.00018419854146886866'
    graspil.metadata.plan.reach_s: '1.6351693615467118'
    graspil.metadata.plan.reaction_s: '0.18408170108469402'
    graspil.metadata.plan.seed: '2026108'
    graspil.metadata.plan.squeeze_n: '3.0275645425413398'
    graspil.metadata.plan.start_position: '[-0.26423900449313914, -0.00502291370603215,
      0.2808377937664962]'
    graspil.metadata.plan.tremor_hz: '10.129791399393435'
    graspil.metadata.plan.tremor_rad: '0.0011373601174260563'
    graspil.metadata.set: set10
    graspil.metadata.synthetic: 'true'
    graspil.name: demo_09
    graspil.software.graspil_ros: 0.1.0
    graspil.software.python: 3.11.7
    graspil.software.rosbags: 0.11.9
    graspil.started: '2026-12-13T05:53:13.420+00:00'
    graspil.status: complete
    graspil.stopped: '2026-12-13T05:53:25.880+00:00'
    graspil.storage: mcap
    graspil.topics./cyberglove/joint_states: '1240'
    graspil.topics./hand_sim/contacts: '266'
    graspil.topics./hand_sim/fingertip_forces: '266'
    graspil.topics./hand_sim/joint_states: '266'
    graspil.topics./hand_sim/object_pose: '266'
    graspil.topics./hand_sim/palm_pose: '266'
    graspil.topics./hand_sim/tension: '266'
  duration:
    nanoseconds: 12451977512
  files:
  - duration:
      nanoseconds: 12451977512
    message_count: 2836
    path: demo_09.mcap
    starting_time:
      nanoseconds_since_epoch: 1797141193425796331
  message_count: 2836
  relative_file_paths:
  - demo_09.mcap
  ros_distro: rosbags
  starting_time:
    nanoseconds_since_epoch: 1797141193425796331
  storage_identifier: mcap
  topics_with_message_count:
  - message_count: 1240
    topic_metadata:
      name: /cyberglove/joint_states
      offered_qos_profiles:
      - avoid_ros_namespace_conventions: false
        deadline:
          nsec: 4294967295
          sec: 2147483647
        depth: 0
        durability: volatile
        history: unknown
        lifespan:
          nsec: 4294967295
          sec: 2147483647
        liveliness: automatic
        liveliness_lease_duration:
          nsec: 4294967295
          sec: 2147483647
        reliability: best_effort
      serialization_format: cdr
      type: sensor_msgs/msg/JointState
      type_description_hash: 
        RIHS01_a13ee3a330e346c9d87b5aa18d24e11690752bd33a0350f11c5882bc9179260e
  - message_count: 266
    topic_metadata:
      name: /hand_sim/palm_pose
      offered_qos_profiles:
      - avoid_ros_namespace_conventions: false
        deadline:
          nsec: 4294967295
          sec: 2147483647
        depth: 0
        durability: volatile
        history: unknown
        lifespan:
          nsec: 4294967295
          sec: 2147483647
        liveliness: automatic
        liveliness_lease_duration:
          nsec: 4294967295
          sec: 2147483647
        reliability: best_effort
      serialization_format: cdr
      type: geometry_msgs/msg/PoseStamped
      type_description_hash: 
        RIHS01_10f3786d7d40fd2b54367835614bff85d4ad3b5dab62bf8bca0cc232d73b4cd8
  - message_count: 266
    topic_metadata:
      name: /hand_sim/joint_states
      offered_qos_profiles:
      - avoid_ros_namespace_conventions: false
        deadline:
          nsec: 4294967295
          sec: 2147483647
        depth: 0
        durability: volatile
        history: unknown
        lifespan:
          nsec: 4294967295
          sec: 2147483647
        liveliness: automatic
        liveliness_lease_duration:
          nsec: 4294967295
          sec: 2147483647
        reliability: best_effort
      serialization_format: cdr
      type: sensor_msgs/msg/JointState
      type_description_hash: 
        RIHS01_a13ee3a330e346c9d87b5aa18d24e11690752bd33a0350f11c5882bc9179260e
  - message_count: 266
    topic_metadata:
      name: /hand_sim/contacts
      offered_qos_profiles:
      - avoid_ros_namespace_conventions: false
        deadline:
          nsec: 4294967295
          sec: 2147483647
        depth: 0
        durability: volatile
        history: unknown
        lifespan:
          nsec: 4294967295
          sec: 2147483647
        liveliness: automatic
        liveliness_lease_duration:
          nsec: 4294967295
          sec: 2147483647
        reliability: reliable
      serialization_format: cdr
      type: graspil_interfaces/msg/ContactState
      type_description_hash: 
        RIHS01_b27c302b434091f02a1364e44ea0b4f21db74ff6f10bb8e9e3eb4eca9733c1f1
  - message_count: 266
    topic_metadata:
      name: /hand_sim/tension
      offered_qos_profiles:
      - avoid_ros_namespace_conventions: false
        deadline:
          nsec: 4294967295
          sec: 2147483647
        depth: 0
        durability: volatile
        history: unknown
        lifespan:
          nsec: 4294967295
          sec: 2147483647
        liveliness: automatic
        liveliness_lease_duration:
          nsec: 4294967295
          sec: 2147483647
        reliability: reliable
      serialization_format: cdr
      type: graspil_interfaces/msg/GraspTension
      type_description_hash: 
        RIHS01_eec8d40a6b4bf6f771134241f1b757040706c0356777883c8e38ab66c8de1450
  - message_count: 266
    topic_metadata:
      name: /hand_sim/fingertip_forces
      offered_qos_profiles:
      - avoid_ros_namespace_conventions: false
        deadline:
          nsec: 4294967295
          sec: 2147483647
        depth: 0
        durability: volatile
        history: unknown
        lifespan:
          nsec: 4294967295
          sec: 2147483647
        liveliness: automatic
        liveliness_lease_duration:
          nsec: 4294967295
          sec: 2147483647
        reliability: best_effort
      serialization_format: cdr
      type: graspil_interfaces/msg/FingertipForceCommand
      type_description_hash: 
        RIHS01_2d657ca8f3a5e9024cf39206472d075f525b93300f06cf47dd7769afdd0a9681
  - message_count: 266
    topic_metadata:
      name: /hand_sim/object_pose
      offered_qos_profiles:
      - avoid_ros_namespace_conventions: false
        deadline:
          nsec: 4294967295
          sec: 2147483647
        depth: 0
        durability: volatile
        history: unknown
        lifespan:
          nsec: 4294967295
          sec: 2147483647
        liveliness: automatic
        liveliness_lease_duration:
          nsec: 4294967295
          sec: 2147483647
        reliability: best_effort
      serialization_format: cdr
      type: geometry_msgs/msg/PoseStamped
      type_description_hash: 
        RIHS01_10f3786d7d40fd2b54367835614bff85d4ad3b5dab62bf8bca0cc232d73b4cd8
  version: 9

# hand_mapper: hand_mapper: the human hand (glove, tracker) -> joint and palm targets of the simulated hand.
# Every key is a declared parameter (see the node module for descriptions).
hand_mapper:
  ros__parameters:
    joint_prefix: ''
    calibration: {file: ~/.graspil/glove_calibration.yaml, nominal: '', window: 1.0, min_samples: 5}
    palm:
      frame_id: world
      scale: 1.0
      centre: [0.0, 0.0, 0.0]
      offset: [0.0, 0.0, 0.0]
      rotation: [0.0, 0.0, 0.0, 1.0]
    mapping:
      thumb_rotation:
        sensors: [thumb_rotation]
        weights: [1.0]
        offset: 0.0
        low: 0.0
        high: 1.5
      thumb_abduction:
        sensors: [thumb_abduction]
        weights: [1.0]
        offset: 0.0
        low: 0.0
        high: 1.3
      thumb_flexion:
        sensors: [thumb_mcp, thumb_ip]
        weights: [0.5, 0.5]
        offset: 0.0
        low: 0.0
        high: 1.2
      index_mcp:
        sensors: [index_mcp]
        weights: [1.0]
        offset: 0.0
        low: 0.0
        high: 1.6
      index_pip:
        sensors: [index_pip]
        weights: [1.0]
        offset: 0.0
        low: 0.0
        high: 1.7
      middle_mcp:
        sensors: [middle_mcp]
        weights: [1.0]
        offset: 0.0
        low: 0.0
        high: 1.6
      middle_pip:
        sensors: [middle_pip]
        weights: [1.0]
        offset: 0.0
        low: 0.0
        high: 1.7
      ring_flexion:
        sensors: [ring_mcp, ring_pip]
        weights: [0.5, 0.5]
        offset: 0.0
        low: 0.0
        high: 1.6
      little_flexion:
        sensors: [little_mcp, little_pip]
        weights: [0.5, 0.5]
        offset: 0.0
        low: 0.0
        high: 1.6

learner:
  ros__parameters:
    model_directory: models
    default_smoothing: 1.0
    alignment: dtw
    sample_rate: 100.0
    max_iterations: 100
    tolerance: 0.0001
    covariance_floor: 0.000001
    auto_selection: bic
    auto_min_states: 2
    auto_max_states: 12
    trajectory_rate: 100.0
    frame_id: world

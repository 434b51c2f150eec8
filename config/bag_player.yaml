bag_player:
  ros__parameters:
    bag: ''
    rate: 1.0
    loop: false
    remap: ['']
    topics: ['']
    clock: false
    clock_frequency: 100.0
    start_offset: 0.0
    start_paused: false
    exit_on_end: true

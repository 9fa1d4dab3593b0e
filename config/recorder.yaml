# Parameters of the recorder node (ros2 run mld_nav recorder --ros-args --params-file ...).
recorder:
  ros__parameters:
    out_dir: results/run      # metrics.json, metrics.csv (one row appended per run), bag/
    record_bag: true
    use_ground_truth: true    # false on a real robot: samples from /odom, clearance unknown
    xy_goal_tolerance: 0.2    # [m]
    goal_x: .nan              # [m] NaN: the first /goal_pose
    goal_y: .nan
    time_limit: 0.0           # [s] 0: no limit
    scenario: ''
    category: ''
    planner_name: mld
    seed: 0
    dynamic: true
    optimal_length: .nan      # [m]
    cmd_vel_stamped: false

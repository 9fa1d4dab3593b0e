# Parameters of the mld_nav planner node (ros2 run mld_nav planner --ros-args --params-file ...).
# Nav2 names; every parameter is declared with a description and range
# (ros2 param describe /planner <name>). The MLD parameters (MLDConfig fields, e.g.
# sensing_radius, n_headings) may be added here under their own names; unset ones keep the
# MLDConfig defaults (the paper profile). The bring-up replaces the robot keys, the goal
# tolerance and the scan rate with the scenario's.
planner:
  ros__parameters:
    planner: mld
    seed: 0
    # robot: the paper profile (0.3 m square, 2 m/s); robot profiles: mld_turtlebot3.yaml,
    # mld_jackal.yaml
    max_vel_x: 2.0            # [m/s]
    min_vel_x: 0.0            # [m/s] < 0 lets the evasive manoeuvre back away
    max_vel_theta: 3.0        # [rad/s]
    acc_lim_x: 3.0            # [m/s^2]
    acc_lim_theta: 6.0        # [rad/s^2]
    footprint_side: 0.3       # [m] (or robot_radius, or footprint: "[[x, y], ...]" in base_link)
    xy_goal_tolerance: 0.2    # [m]
    controller_frequency: 10.0  # [Hz] = the scan rate (one step per scan)
    control_delay: 0.0        # [s] the base applies each command this long after it is sent
    watchdog_timeout: 0.3     # [s] no fresh /scan or /odom -> zero Twist
    cmd_vel_stamped: false    # true (or Nav2's enable_stamped_cmd_vel): TwistStamped on /cmd_vel
    base_frame: ''            # '' adopts the odometry's child frame (base_footprint, base_link)
    odom_frame: odom
    scan_frame: ''            # '' accepts any LaserScan frame_id
    scan_mount: [0.0, 0.0, 0.0]  # [m, m, rad] scan frame in the base frame, without tf2
    goal_frames: odom         # without tf2, comma-separated; add map only if map == odom
    sync_odom: false          # true in lock-step simulation
    publish_markers: true

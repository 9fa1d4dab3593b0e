# MLD planner, a TurtleBot3 Burger (round, robot_radius 0.105 m, 0.22 m/s, 2.84 rad/s,
# LDS-01/02 360-beam lidar to 3.5 m at 5 Hz). Distances scaled down from the paper profile;
# the slow robot looks further ahead in time (prediction_horizon).
# The TB3 driver's topics as they are: /odom in odom with child frame base_footprint, /scan in
# base_scan (best effort), /cmd_vel Twist; goals on /goal_pose in odom (or, with tf2, in map).
# Load with MLDConfig.from_yaml(path) or as a ROS 2 parameter file for the planner node.
planner:
  ros__parameters:
    # robot (Nav2 names; they feed RobotLimits, MLDConfig skips them)
    footprint_side: 0.18
    robot_radius: 0.105
    max_vel_x: 0.22
    min_vel_x: 0.0
    max_vel_theta: 2.84
    acc_lim_x: 2.5
    acc_lim_theta: 3.2
    controller_frequency: 5.0  # the LDS's scan rate: one step per scan
    control_delay: 0.0  # [s] the base applies each command this long after it is sent
    watchdog_timeout: 0.5  # [s] 2.5 scan periods of the 5 Hz LDS
    xy_goal_tolerance: 0.15
    # frames (REP-105, the TB3 URDF): base_scan is 32 mm behind base_footprint's origin
    base_frame: base_footprint
    odom_frame: odom
    scan_frame: base_scan
    scan_mount: [-0.032, 0.0, 0.0]  # [m, m, rad] used when tf2 is not importable
    goal_frames: odom
    enable_stamped_cmd_vel: false
    sensing_radius: 1.0  # R4 [m]: outer sensing circle (paper: max range)
    circle_r1: 0.4  # R1 / R4 (paper 0.2 / 0.5): min safe threshold
    circle_r2: 0.6  # R2 / R4 (paper 0.3 / 0.5)
    circle_r3: 0.8  # R3 / R4 (paper 0.4 / 0.5)
    circle_samples: 72  # samples per sensing circle (eq. 12)
    circle_change_tolerance: 1  # count change per circle still called static
    segment_gap: 0.08  # [m] fixed part of the point gap that splits
    segment_gap_ratio: 3.0  # gap allowance in beam spacings (r * dtheta)
    min_cluster_points: 2  # clusters with fewer points are dropped as noise
    association_gate: 0.4  # [m] max centroid distance to join a track
    icp_iterations: 3  # point-to-line alignment iterations per scan
    icp_gate: 0.15  # [m] first-iteration gate for point matches
    range_noise: 0.01  # [m] lidar range noise sigma (measurement model)
    accel_noise: 0.3  # [m/s^2] obstacle acceleration sigma (filter)
    max_obstacle_speed: 1.0  # [m/s] estimates are clipped to this speed
    dynamic_speed: 0.08  # [m/s] speed above which a track is moving
    static_speed: 0.04  # [m/s] speed below which a moving track stops
    dynamic_confidence: 0.05  # [m/s] max velocity sigma to call moving
    young_speed: 0.16  # [m/s] a track seen twice this fast is predicted (0: off)
    max_dynamic_extent: 1.5  # [m] larger clusters are static (walls)
    still_scans: 5  # scans agreeing unmoved in a row that make a track static
    track_max_missed: 3  # scans a track coasts unseen before it is dropped
    track_max_coast: 15  # scans a moving track coasts merged into clutter
    max_pose_jump: 0.3  # [m] pose jump beyond max_v*dt that resets
    prediction_horizon: 3.0  # [s] how far ahead obstacles are predicted
    prediction_dt: 0.2  # [s] time step of the predicted positions
    n_headings: 36  # candidate headings phi_i around the robot
    step_time: 1.5  # [s] step = speed * step_time (eq. 14)
    speed_levels: 2  # speeds per heading: max_v * k / levels, k = 1..levels
    safety_margin: 0.06  # [m] clearance kept to static points
    min_margin: 0.02  # [m] reduced clearance allowed in narrow passages
    dynamic_margin: 0.1  # [m] clearance kept to predicted obstacles
    prediction_growth: 0.3  # predicted radius grows by this * speed * t
    obstacle_inflation: 1.2  # factor on a track radius (unseen back side)
    w_trajectory: 0.6  # priority 2 weight: off predicted trajectories
    trajectory_sigma: 0.3  # [m] length scale of the priority-2 penalty
    w_path: 0.01  # priority 3 weight: back to the original path
    w_turn: 0.03  # [1/rad] weight on heading change (commitment)
    w_narrow: 0.3  # penalty for using the reduced margin
    memory_cell: 0.1  # [m] cell of the local occupancy memory
    memory_padding: 6.0  # [m] memory square beyond the start-goal box
    memory_max_cells: 40000  # cap on memory cells (cell grows)
    memory_hits: 2  # hits before a cell counts as occupied
    memory_inflation: 0.09  # [m] wall inflation in the wavefront
    memory_soft: 0.2  # [m] distance over which walls add cost
    stall_time: 4.0  # [s] no progress this long marks the place
    stall_progress: 0.3  # [m] distance-to-goal gain that is progress
    stall_radius: 0.8  # [m] radius of the marked place
    stall_cost: 3.0  # extra cost per cell of a marked place
    replan_period: 1.0  # [s] min time between wavefront updates
    patience: 3.0  # [s] held this long by movers, once some were seen making way: take them
    # as they stand (0 = never)
    patience_hold: 100.0  # [s] how long an impatient spell lasts (in most runs the rest of the run)
    evade_horizon: 1.5  # [s] horizon of the evasive (v, omega) rollouts
    evade_trigger: 1.0  # [s] chosen move meets an obstacle this soon: evade
    evade_speeds: 5  # speeds in the evasive fan (0 .. max_vel_x)
    evade_turns: 13  # yaw rates in the evasive fan (-max .. max)
    shield_margin: 0.05  # [m] footprint clearance kept when stopping
    heading_gain: 3.0  # [1/s] omega = gain * heading error
    turn_in_place: 0.9  # [rad] heading error above which v = 0
    brake_fraction: 0.7  # share of acc_lim_x used to plan braking
    stop_distance: 0.03  # [m] free distance kept when braking
    slow_distance: 0.3  # [m] clearance under which speed falls
    min_slow_factor: 0.35  # speed factor at zero clearance margin
    goal_slowdown: 0.3  # [m] distance to goal over which v falls
    arrival_share: 0.25  # share of xy_goal_tolerance within which the goal is reached
    fail_after: 12.0  # [s] no admissible position this long: failed
    goal_blocked_after: 3.0  # [s] goal inside static points: failed
    reference_radius: 0.0  # [m] the lengths above are this robot's own: not scaled (0: off)
    reference_step: 0.0  # [m] the weights above are this robot's own: not scaled (0: off)

# MLD planner, the paper profile (Kamil et al. 2017): 0.3 m square robot, 2 m/s,
# 360-degree lidar to 6 m at 10 Hz, moving obstacles up to 1.5-2 m/s. The sensing circles keep
# the paper's ratios R1:R2:R3:R4 = 0.2:0.3:0.4:0.5 of sensing_radius (docs/mld.md).
# Load with MLDConfig.from_yaml(path) or as a ROS 2 parameter file for the planner node.
planner:
  ros__parameters:
    # robot (Nav2 names; they feed RobotLimits, MLDConfig skips them)
    footprint_side: 0.3
    max_vel_x: 2.0
    min_vel_x: 0.0
    max_vel_theta: 3.0
    acc_lim_x: 3.0
    acc_lim_theta: 6.0
    controller_frequency: 10.0
    control_delay: 0.0  # [s] the base applies each command this long after it is sent
    sensing_radius: 2.0  # R4 [m]: outer sensing circle (paper: max range)
    circle_r1: 0.4  # R1 / R4 (paper 0.2 / 0.5): min safe threshold
    circle_r2: 0.6  # R2 / R4 (paper 0.3 / 0.5)
    circle_r3: 0.8  # R3 / R4 (paper 0.4 / 0.5)
    circle_samples: 72  # samples per sensing circle (eq. 12)
    circle_change_tolerance: 1  # count change per circle still called static
    segment_gap: 0.12  # [m] fixed part of the point gap that splits
    segment_gap_ratio: 3.0  # gap allowance in beam spacings (r * dtheta)
    min_cluster_points: 2  # clusters with fewer points are dropped as noise
    association_gate: 0.6  # [m] max centroid distance to join a track
    icp_iterations: 3  # point-to-line alignment iterations per scan
    icp_gate: 0.3  # [m] first-iteration gate for point matches
    range_noise: 0.01  # [m] lidar range noise sigma (measurement model)
    accel_noise: 0.3  # [m/s^2] obstacle acceleration sigma (filter)
    max_obstacle_speed: 3.0  # [m/s] estimates are clipped to this speed
    dynamic_speed: 0.15  # [m/s] speed above which a track is moving
    static_speed: 0.08  # [m/s] speed below which a moving track stops
    dynamic_confidence: 0.1  # [m/s] max velocity sigma to call moving
    young_speed: 0.3  # [m/s] a track seen twice this fast is predicted (0: off)
    max_dynamic_extent: 2.5  # [m] larger clusters are static (walls)
    still_scans: 5  # scans agreeing unmoved in a row that make a track static
    track_max_missed: 3  # scans a track coasts unseen before it is dropped
    track_max_coast: 15  # scans a moving track coasts merged into clutter
    max_pose_jump: 0.5  # [m] pose jump beyond max_v*dt that resets
    prediction_horizon: 2.0  # [s] how far ahead obstacles are predicted
    prediction_dt: 0.1  # [s] time step of the predicted positions
    n_headings: 36  # candidate headings phi_i around the robot
    step_time: 0.6  # [s] step = speed * step_time (eq. 14)
    speed_levels: 2  # speeds per heading: max_v * k / levels, k = 1..levels
    safety_margin: 0.12  # [m] clearance kept to static points
    min_margin: 0.03  # [m] reduced clearance allowed in narrow passages
    dynamic_margin: 0.15  # [m] clearance kept to predicted obstacles
    prediction_growth: 0.3  # predicted radius grows by this * speed * t
    obstacle_inflation: 1.2  # factor on a track radius (unseen back side)
    w_trajectory: 0.6  # priority 2 weight: off predicted trajectories
    trajectory_sigma: 0.5  # [m] length scale of the priority-2 penalty
    w_path: 0.01  # priority 3 weight: back to the original path
    w_turn: 0.03  # [1/rad] weight on heading change (commitment)
    w_narrow: 0.3  # penalty for using the reduced margin
    memory_cell: 0.25  # [m] cell of the local occupancy memory
    memory_padding: 6.0  # [m] memory square beyond the start-goal box
    memory_max_cells: 40000  # cap on memory cells (cell grows)
    memory_hits: 2  # hits before a cell counts as occupied
    memory_inflation: 0.0  # [m] wall inflation in the wavefront
    memory_soft: 0.35  # [m] distance over which walls add cost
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
    stop_distance: 0.05  # [m] free distance kept when braking
    slow_distance: 0.6  # [m] clearance under which speed falls
    min_slow_factor: 0.35  # speed factor at zero clearance margin
    goal_slowdown: 1.0  # [m] distance to goal over which v falls
    arrival_share: 0.25  # share of xy_goal_tolerance within which the goal is reached
    fail_after: 12.0  # [s] no admissible position this long: failed
    goal_blocked_after: 3.0  # [s] goal inside static points: failed
    reference_radius: 0.21  # [m] circumradius the lengths are tuned for; a smaller robot scales them down (0: off)
    reference_step: 1.2  # [m] top step the score weights in metres are tuned for; a shorter one scales them down (0: off)

# MLD planner, a Clearpath Jackal-like base (0.508 x 0.430 m, base_link at its centre,
# 2.0 m/s, a 270-degree lidar such as a Hokuyo UST-10 at 40 Hz on the front mount).
# Topics: launch/robot.launch.py remaps them (Clearpath's are namespaced, e.g.
# /j100_0000/platform/odom/filtered, /j100_0000/sensors/lidar2d_0/scan, /j100_0000/cmd_vel).
# Clearpath's Jazzy stack takes TwistStamped commands: enable_stamped_cmd_vel true (set it
# false for a base that takes Twist).
planner:
  ros__parameters:
    footprint: '[[0.254, 0.215], [0.254, -0.215], [-0.254, -0.215], [-0.254, 0.215]]'
    max_vel_x: 2.0
    min_vel_x: 0.0
    max_vel_theta: 4.0
    acc_lim_x: 2.0
    acc_lim_theta: 6.0
    controller_frequency: 10.0  # the planner steps once per scan: set it to the scan rate
    control_delay: 0.0  # [s] command latency of the driver and controller (measure it on the base)
    watchdog_timeout: 0.3
    xy_goal_tolerance: 0.25
    base_frame: base_link
    odom_frame: odom
    scan_frame: ''  # any: the mount comes from /tf_static (tf2)
    scan_mount: [0.12, 0.0, 0.0]  # [m, m, rad] front mount, used when tf2 is not importable
    goal_frames: odom
    enable_stamped_cmd_vel: true
    sensing_radius: 2.0
    safety_margin: 0.1
    min_margin: 0.03

# Parameters of the simulated-world node (ros2 run mld_nav sim_world --ros-args --params-file ...).
sim_world:
  ros__parameters:
    scenario: mix_1           # a file path, or a name in config/scenarios
    seed: 0
    dynamic: true             # false freezes the moving obstacles
    mode: realtime            # realtime (scan rate) | lockstep (one step per /cmd_vel)
    cmd_timeout: 0.5          # [s] realtime: older commands stop the robot
    resend_period: 1.0        # [s] lockstep: re-send an unanswered observation
    cmd_vel_stamped: false
    min_recorders: 0          # recorders to wait for before t = 0
    obstacles_every: 1        # publish /sim/obstacles every N steps (0: never)
    odom_frame: odom
    base_frame: base_link
    scan_frame: base_scan

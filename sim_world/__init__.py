"""sim_world: a ROS-free simulated world (walls, static and moving obstacles, lidar, diff drive)."""

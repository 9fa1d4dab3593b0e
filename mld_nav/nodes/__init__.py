"""ROS 2 nodes of mld_nav: thin wrappers that translate messages and call the cores."""

"""msg_adapters: the only code that converts ROS messages to and from the core types."""

"""The world model: batched numpy state over robots and resources; no ROS, no clock, no I/O."""

"""The shared, ROS-free core of every allocator."""

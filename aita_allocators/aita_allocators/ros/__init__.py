"""The ROS 2 side shared by every node: the graph's names and QoS, message conversions, and
the per-robot allocator node. Imports rclpy; the core (``aita_allocators.core``) never does."""

"""The CAITA information centre as a ROS 2 node (the logic lives in aita_allocators)."""

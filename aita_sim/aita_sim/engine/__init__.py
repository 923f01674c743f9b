"""Engines that step the same world, radio and allocators: in-process here, ROS 2 in ``ros``."""

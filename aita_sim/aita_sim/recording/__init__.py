"""Turning the run into ROS 2 messages and writing them as a rosbag2 MCAP bag."""

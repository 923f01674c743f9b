"""The aita command and the ROS-side tooling: DDS containment, launcher, recorder, inspection."""

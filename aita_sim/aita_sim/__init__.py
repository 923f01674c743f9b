"""The swarm world: arena, Thymio kinematics, dependent tasks, radio medium; the in-process
engine; and the ROS 2 world and radio nodes."""

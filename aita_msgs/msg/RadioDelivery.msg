# What the radio delivered at one step, one message for the whole swarm: for every receiver
# the broadcast it kept (or none), and each delivered broadcast once.

# Step at which the packets are delivered (the step after they were sent).
uint32 step
# Per receiver (robot id): index into statuses of the broadcast it received, or -1.
int16[] packet
# The delivered broadcasts, each sender at most once (status.robot_id is the sender).
RobotStatus[] statuses

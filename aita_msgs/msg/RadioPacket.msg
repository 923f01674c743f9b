# One packet as the radio delivered it to one robot's inbox at one step.

# Step at which the packet was delivered.
uint32 step
# Robot whose inbox received it.
uint16 receiver_id
# False if nothing got through to this robot this step (status is then empty).
bool delivered
# The sender's broadcast (status.robot_id is the sender).
RobotStatus status

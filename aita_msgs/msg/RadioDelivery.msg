# What the radio delivered at one step, one message for the whole swarm: for every receiver
# the broadcast it kept (or none), and each delivered broadcast once.

# Step at which the packets are delivered (the step after they were sent).
uint32 step
# The run's seal (aita_allocators.ros.seal): a 16-byte nonce and a 16-byte keyed MAC of the
# message, made with the run's key. Receivers drop a message whose seal does not check;
# bags keep it zeroed. It stays right after `step` (CDR offsets 8..40).
uint8[32] seal
# Per receiver (robot id): row of statuses holding the broadcast it received, or -1.
int16[] packet
# The delivered broadcasts, each sender at most once (robot_id is the sender), sent at step - 1.
StatusRows statuses

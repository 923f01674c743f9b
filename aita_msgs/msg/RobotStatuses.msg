# The statuses of the robots one process hosts, for one step: one message per robot process
# per step instead of one per robot (each robot node still computes its own row).
# The recorder writes each robot's row to that robot's /robot_<i>/status in the bag.

# Simulation step the statuses refer to (first, at CDR offset 4: the recorder reads it raw).
uint32 step
# The run's seal (aita_allocators.ros.seal): a 16-byte nonce and a 16-byte keyed MAC of the
# message, made with the run's key. Receivers drop a message whose seal does not check;
# bags keep it zeroed. It stays right after `step` (CDR offsets 8..40).
uint8[32] seal
# One row per robot of the process, each from its own allocator.
StatusRows statuses

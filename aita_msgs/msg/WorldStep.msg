# The world announces each step: who is in the arena and where. The radio uses it for range
# and for which robots listen; the nest for its clock. Arrays are indexed by robot id.

# Simulation step.
uint32 step
# The run's seal (aita_allocators.ros.seal): a 16-byte nonce and a 16-byte keyed MAC of the
# message, made with the run's key. Receivers drop a message whose seal does not check;
# bags keep it zeroed. It stays right after `step` (CDR offsets 8..40).
uint8[32] seal
# Simulation time of the step.
builtin_interfaces/Time stamp
# True where the robot is in the arena and answering (it will broadcast and listen).
bool[] live
# Robot x positions (metres).
float64[] x
# Robot y positions (metres).
float64[] y

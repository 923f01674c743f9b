# The true demand and supply per task at a step, as the world knows them.

# Simulation step.
uint32 step
# The run's seal (aita_allocators.ros.seal): a 16-byte nonce and a 16-byte keyed MAC of the
# message, made with the run's key. Receivers drop a message whose seal does not check;
# bags keep it zeroed. It stays right after `step` (CDR offsets 8..40).
uint8[32] seal
# Simulation time of the step.
builtin_interfaces/Time stamp
# True demand per task [foraging, nest processing, cleaning], in resources.
float64[3] demand
# Robots working (TempWorker or CoreWorker, or working for non-AITA allocators) per task.
uint16[3] supply
# Resources fully processed (in the waste area) so far.
uint32 processed

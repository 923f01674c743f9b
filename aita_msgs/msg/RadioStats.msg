# The radio's counters for one step (every broadcast and CAITA leg passes through it).

# Simulation step the counters refer to.
uint32 step
# The run's seal (aita_allocators.ros.seal): a 16-byte nonce and a 16-byte keyed MAC of the
# message, made with the run's key. Receivers drop a message whose seal does not check;
# bags keep it zeroed. It stays right after `step` (CDR offsets 8..40).
uint8[32] seal
# Transmissions attempted (one broadcast counts once per potential receiver).
uint32 sent
# Transmissions lost to noise (p_noise).
uint32 lost
# Transmissions whose receiver was beyond comm_range.
uint32 out_of_range
# Transmissions that arrived but were dropped because the receiver already had a packet this step.
uint32 dropped_capacity
# Transmissions delivered.
uint32 delivered

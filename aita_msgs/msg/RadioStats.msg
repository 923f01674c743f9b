# The radio's counters for one step (every broadcast and CAITA leg passes through it).

# Simulation step the counters refer to.
uint32 step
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

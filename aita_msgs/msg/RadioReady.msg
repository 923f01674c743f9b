# The radio announces itself once it listens to the world's steps and the robots' statuses;
# the world starts (for allocators that talk) only on this sealed announcement. Announced
# again every second.

# Always 0 (announced before the first step).
uint32 step
# The run's seal (see WorldSensing).
uint8[32] seal
# The radio process's PID.
uint32 pid

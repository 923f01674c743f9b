# A robot process announces itself once it hears the world (and, for allocators that talk,
# the radio) and every robot node's own links are up; the world starts only when every robot
# of the run has been announced by a sealed message, so a foreign endpoint on the domain
# cannot make it start early. Announced again every second.

# Always 0 (announced before the first step).
uint32 step
# The run's seal (see WorldSensing).
uint8[32] seal
# The robot process's PID.
uint32 pid
# The robots the process hosts.
uint16[] robots

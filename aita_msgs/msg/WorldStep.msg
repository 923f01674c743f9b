# The world announces each step: who is in the arena and where. The radio uses it for range
# and for which robots listen; the nest for its clock. Arrays are indexed by robot id.

# Simulation step.
uint32 step
# Simulation time of the step.
builtin_interfaces/Time stamp
# True where the robot is in the arena and answering (it will broadcast and listen).
bool[] live
# Robot x positions (metres).
float64[] x
# Robot y positions (metres).
float64[] y

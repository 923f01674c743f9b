# The true demand and supply per task at a step, as the world knows them.

# Simulation step.
uint32 step
# Simulation time of the step.
builtin_interfaces/Time stamp
# True demand per task [foraging, nest processing, cleaning], in resources.
float64[3] demand
# Robots working (TempWorker or CoreWorker, or working for non-AITA allocators) per task.
uint16[3] supply
# Resources fully processed (in the waste area) so far.
uint32 processed

# What every robot senses at one step, one message for the whole swarm (row i is robot i):
# its pose and payload, the area it is in, its cumulative work. The world publishes it once
# per step; each robot takes its own row, the radio takes positions and who is live, the
# nest its clock.

# Area codes.
uint8 AREA_FORAGING = 0
uint8 AREA_DUMP = 1
uint8 AREA_TRANSIT = 2
uint8 AREA_WASTE = 3

# Simulation step of this sensing.
uint32 step
# The run's seal (aita_allocators.ros.seal): a 16-byte nonce and a 16-byte keyed MAC of the
# message, made with the run's key. Receivers drop a message whose seal does not check;
# bags keep it zeroed. It stays right after `step` (CDR offsets 8..40).
uint8[32] seal
# Simulation time of the step.
builtin_interfaces/Time stamp
# True while the nest is down (faults.nest_down_at until faults.nest_up_at): the radio cannot
# carry a report to it, so robots do not call the nest's service.
bool nest_down
# True where the robot is in the arena and answering (it broadcasts and listens); a robot
# that is not live only answers with its last assignment.
bool[] live
# True while the robot carries a resource.
bool[] carrying
# Area the robot is in (AREA_* constants).
uint8[] area
# The robots' poses (metres, radians).
float64[] x
float64[] y
float64[] theta
# Resources each robot has delivered so far, per task (cumulative), three per robot, flattened.
uint32[] work_done

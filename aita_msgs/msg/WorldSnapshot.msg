# Everything needed to redraw and analyse the world at one step. Arrays are indexed by
# robot id (robot_*) or resource id (resource_*); flat arrays keep serialization cheap.

# Resource stages.
uint8 STAGE_RAW = 0
uint8 STAGE_DUMPED = 1
uint8 STAGE_IN_TRANSIT = 2
uint8 STAGE_PROCESSED = 3

# Simulation step.
uint32 step
# The run's seal (aita_allocators.ros.seal): a 16-byte nonce and a 16-byte keyed MAC of the
# message, made with the run's key. Receivers drop a message whose seal does not check;
# bags keep it zeroed. It stays right after `step` (CDR offsets 8..40).
uint8[32] seal
# Simulation time of the step.
builtin_interfaces/Time stamp
# Robot x positions (metres).
float32[] robot_x
# Robot y positions (metres).
float32[] robot_y
# Robot headings (radians).
float32[] robot_theta
# Robot tasks (Assignment task constants).
int8[] robot_task
# Robot AITA states (Assignment state constants).
uint8[] robot_state
# True where the robot carries a resource.
bool[] robot_carrying
# False where the robot has been removed from the arena.
bool[] robot_active
# Distance each robot has travelled since the start (metres).
float32[] robot_distance
# Changes of each robot's activity since the start (the task it works, or idle): going idle
# and back counts twice.
uint32[] robot_activity_changes
# Changes of each robot's task label since the start, as the thesis counts task switches: a
# resting robot keeps its label, so going idle and back to the same task is no switch.
uint32[] robot_task_changes
# Resource x positions (metres; carried resources sit on their robot).
float32[] resource_x
# Resource y positions (metres).
float32[] resource_y
# Resource stages (STAGE_* constants).
uint8[] resource_stage

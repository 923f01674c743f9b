# A robot's task and AITA state after its allocator ran for one step. Its constants (tasks
# and AITA states) are shared by every message of this package; in the node set a robot's
# assignment travels inside its RobotStatus, and this message is `aita smoke`'s reply.

# Task indices, shared by every message of this package.
int8 NO_TASK = -1
int8 FORAGING = 0
int8 NEST_PROCESSING = 1
int8 CLEANING = 2

# AITA states (allocators without AITA states use RESTING for idle and CORE_WORKER for working).
uint8 RESTING = 0
uint8 FIRST_RESERVE = 1
uint8 SECOND_RESERVE = 2
uint8 TEMP_WORKER = 3
uint8 CORE_WORKER = 4

# Simulation step this assignment answers (the step of the sensing it was computed from).
uint32 step
# Robot the assignment is for (0-based index in the run's roster).
uint16 robot_id
# Task the robot works on, or NO_TASK.
int8 task
# AITA state of the robot (one of the constants above).
uint8 state
# True if the robot wants to walk home to report to the nest (CAITA).
bool go_home

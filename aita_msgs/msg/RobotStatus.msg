# A robot's one message per step: what it does (its assignment, which the world executes)
# and what it broadcasts over the radio (its status, its belief of the demand, and what it
# remembers of the other robots: DAITA gossip). The world, the radio and the recorder read it
# (in a RobotStatuses of the robot's process); the bag keeps it on /robot_<i>/status.
# Work counters are cumulative, never deltas, so merging a packet twice counts nothing twice.
#
# step, robot_id and live come first and stay first: the recorder reads them from the CDR
# bytes without deserialising (offsets 4, 8 and 10).

# Simulation step the status refers to (the step of the sensing it was computed from).
uint32 step
# Sender's robot id.
uint16 robot_id
# True if the robot was in the arena and answering this step (only live robots broadcast).
bool live
# Sender's current task (Assignment.NO_TASK when none).
int8 task
# Sender's AITA state (Assignment constants).
uint8 state
# True if the robot wants to walk home to report to the nest (CAITA).
bool go_home
# Sender's true pose in the arena (metres, radians), used by the radio for range.
geometry_msgs/Pose2D pose
# True while the sender carries a resource (it will not change task).
bool carrying
# Resources the sender has delivered so far, per task [foraging, nest processing, cleaning].
uint32[3] work_done
# Sender's belief of the demand per task.
float64[3] demand_belief
# Allocator-specific values, e.g. PSI's age x in the first entry; unused entries are 0.
# Fixed size on purpose: Fast CDR pads an *empty* float64 sequence to 8 bytes, which other
# CDR readers (rosbags, mcap) do not expect.
float64[4] allocator_data
# Gossip: ids of the other robots the sender remembers.
uint16[] known_ids
# Gossip: last known task of each robot in known_ids.
int8[] known_tasks
# Gossip: last known AITA state of each robot in known_ids.
uint8[] known_states
# Gossip: cumulative work of each robot in known_ids, three counters per robot, flattened.
uint32[] known_work
# Gossip: step at which each robot in known_ids was last heard of (first-hand).
uint32[] known_heard_step

# Robot statuses of one step as a table, one row per robot, in flat arrays: one message
# carries many robots' statuses (a message between processes, not a robot, is what a step
# costs). Row i means what one RobotStatus means (see there for each field); the bag keeps each
# robot's row as its own RobotStatus on /robot_<i>/status.
# Gossip: row i's entries are the next known_count[i] entries of the known_* arrays, after
# the entries of the rows before it.

# Per row.
uint16[] robot_id
bool[] live
int8[] task
uint8[] state
bool[] go_home
float64[] x
float64[] y
float64[] theta
bool[] carrying
# Three per row: work_done[3 * i .. 3 * i + 2] is row i's.
uint32[] work_done
# Three per row.
float64[] demand_belief
# Four per row (RobotStatus.allocator_data).
float64[] allocator_data
# Entries of each row's gossip table.
uint16[] known_count

# Per gossip entry.
uint16[] known_ids
int8[] known_tasks
uint8[] known_states
# Three per entry.
uint32[] known_work
uint32[] known_heard_step

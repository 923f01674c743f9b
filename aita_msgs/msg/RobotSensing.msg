# What one robot senses of the world at a step: its own pose and payload, the area it
# is in and the resources of its task it can see. Published by the world to that robot.

# Area codes.
uint8 AREA_FORAGING = 0
uint8 AREA_DUMP = 1
uint8 AREA_TRANSIT = 2
uint8 AREA_WASTE = 3

# Simulation step of this sensing.
uint32 step
# Robot the sensing belongs to.
uint16 robot_id
# The robot's pose (metres, radians).
geometry_msgs/Pose2D pose
# True while the robot carries a resource.
bool carrying
# Area the robot is in (AREA_* constants).
uint8 area
# Number of resources of the robot's current task within its sensing radius.
uint16 visible_resources
# Resources this robot has delivered so far, per task (cumulative).
uint32[3] work_done
# False once the robot has been removed from the arena (workforce experiments).
bool active
# True while the nest is down (faults.nest_down_at until faults.nest_up_at): the radio cannot
# carry a report to it, so the robot does not call the nest's service.
bool nest_down

"""Named salts of the world's random draws. Every draw of the world is keyed
(seed, ``Stream.WORLD``, robot or resource, step, index, salt): the salt says which decision
it feeds, so two decisions of one robot at one step never share a number."""
from __future__ import annotations

# A robot's heading at the start.
HEADING = 1
# A searcher's next waypoint in its task's area.
WAYPOINT = 2
# Where a returning worker reappears in the dump area.
RETURN_POINT = 3
# The drop point drawn when a robot picks a resource up.
DROP_POINT = 4
# A new drop point for a carrier whose drop point is unreachable for long.
REDRAW_DROP_POINT = 5
# How long a carrier waits at its drop point (stages.drop_wait).
DROP_WAIT = 6
# A random-walking forager's turn (robot.search: random_walk).
RANDOM_WALK = 7
# Robot placement at the start, plus the attempt number (rejection sampling).
ROBOT_PLACEMENT = 100
# Resource placement at the start, plus the attempt number.
RESOURCE_PLACEMENT = 10_000

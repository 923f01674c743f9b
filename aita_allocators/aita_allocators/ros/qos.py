"""QoS profiles of the node graph; which topic uses which is tabled in :mod:`.graph`."""
from __future__ import annotations

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

# Deep enough that a flood of junk on a robot's topic (the hostile-node test publishes at
# 100 Hz) cannot push the step's real sample out of a busy reader's history.
STATE = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST)
COUNTERS = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST)
LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
VIEWER = QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT)
# The recorder keeps up to this many messages per topic queued while it writes.
RECORDER = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST)

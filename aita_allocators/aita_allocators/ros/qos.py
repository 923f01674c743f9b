"""QoS profiles of the node graph; which topic uses which is tabled in :mod:`aita_allocators.graph`."""
from __future__ import annotations

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

STATE = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST)
# The lock step's topics (sensing, statuses, the radio's delivery): a history deep enough that
# a flood on the topic from anyone (a topic without keys shares one history among all its
# writers) cannot evict the step's sample before the callback takes it.
LOCKSTEP = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST)
COUNTERS = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST)
LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
# The run's own reader of a latched topic: a reader's history is shared by every writer, so a
# flood of forged samples (dropped by their seal) could evict the one real sample before it is
# read; 100 slots make that take a flood faster than the reader takes samples.
LATCHED_READER = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE,
                            durability=DurabilityPolicy.TRANSIENT_LOCAL)
VIEWER = QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT)
# The recorder keeps up to this many messages per topic queued while it writes.
RECORDER = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST)

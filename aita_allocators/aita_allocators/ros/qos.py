"""QoS profiles of the node graph; which topic uses which is tabled in :mod:`aita_allocators.graph`.

The run's own topics are transient local, writer and reader alike: a reader that matches a
writer late (discovery is not instant, and endpoint counts, which any process on the domain
can inflate, are no proof of a match) still receives what the writer sent before, from its
history. Start-up order then decides only when the run starts, never what it delivers.
"""
from __future__ import annotations

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

# Tools' topics that a late reader wants no history of (/clock).
STATE = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST)
# The lock step's topics (sensing, statuses, the radio's delivery): a history deep enough that
# a flood on the topic from anyone (a topic without keys shares one history among all its
# writers) cannot evict the step's sample before the callback takes it.
LOCKSTEP = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL)
# A reader of the lock step that must not replay a writer's history: a respawned nest would
# otherwise take the steps its predecessor already served (it announces once it hears the
# world instead, and the world resends its step until then).
LOCKSTEP_LIVE = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST)
# The per-step counts (demand/supply, the radio's and the nest's counts, the nest's view).
COUNTERS = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL)
LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
# The run's own reader of a latched topic: a reader's history is shared by every writer, so a
# flood of forged samples (dropped by their seal) could evict the one real sample before it is
# read; 100 slots make that take a flood faster than the reader takes samples.
LATCHED_READER = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE,
                            durability=DurabilityPolicy.TRANSIENT_LOCAL)
VIEWER = QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT)
# The recorder keeps up to this many messages per topic queued while it writes; transient
# local, so what it recorded late comes from the writers' histories.
RECORDER = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL)
# A live watcher of the run's topics (the Foxglove bridge): what comes from now on.
WATCHER = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST)

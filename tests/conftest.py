"""Test-session setup: DDS stays on loopback and this session gets its own ROS domain."""
from __future__ import annotations

from aita_tools import dds

# Set before any test imports rclpy; subprocesses started by tests inherit it.
# Kept at module level so the domain claim lasts for the whole session.
CONTAINMENT = dds.contain()

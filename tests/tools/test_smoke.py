"""Two separate processes exchange custom messages and one calls the other's report service."""
from __future__ import annotations

import subprocess
import sys

import pytest


@pytest.mark.ros
def test_smoke_node_set_exchanges_messages_and_a_report() -> None:
    result = subprocess.run([sys.executable, "-m", "aita_tools.cli", "smoke", "--messages", "25"],
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stdout + result.stderr
    assert "25/25 aita_msgs/RobotStatus answered with aita_msgs/Assignment" in result.stdout
    assert "Report answered: delivered=True task=1" in result.stdout

"""Fixtures of the tools' tests."""
from __future__ import annotations

from pathlib import Path

import pytest

from aita_tools.paths import CONFIG_DIR

# A sweep small enough for a test: 120 steps, 5 robots, two seeds (plus any extra groups).
TINY_SWEEP = """
extends: {default}
run: {{max_steps: 120, target_processed: null}}
record: {{status_every: 20, snapshot_every: 60}}
sweep:
  seeds: [0, 1]
  groups:
    - {{allocators: [daita, rnd], robots: [5]}}
{extra}"""


@pytest.fixture
def tiny_sweep(tmp_path: Path):
    """Write the tiny sweep config (with ``extra`` group lines) and return its path."""
    def write(extra: str = "") -> Path:
        path = tmp_path / "tiny.yaml"
        path.write_text(TINY_SWEEP.format(default=CONFIG_DIR / "default.yaml", extra=extra))
        return path
    return write

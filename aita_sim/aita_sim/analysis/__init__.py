"""Metrics of a run, computed from its bag alone (so any recorded run can be analysed again)."""

"""The report's pivot: allocators across settings, 'never' where no seed completed."""
from __future__ import annotations

from aita_tools.report_command import pivots


def row(allocator: str, setting: str, completion, mse: float) -> dict:
    return {"label": f"{allocator} x40{setting}", "allocator": allocator, "status": "ok", "completion_step": completion,
            "mean_squared_error": mse, "total_distance_m": 1.0, "task_switches_mean": 2.0}


def test_pivot_tables_put_each_allocator_and_setting_in_its_cell() -> None:
    rows = [row("a", "", 100, 1.0), row("a", "", 200, 3.0), row("a", " p=1", None, 5.0),
            row("b", "", 50, 7.0), row("b", " p=1", 60, 9.0), {"label": "b x40", "allocator": "b", "status": "failed"}]
    text = pivots(rows)
    assert "**S1** = x40; **S2** = x40 p=1" in text
    completion = text.split("### completion step")[1].split("###")[0]
    assert "| a | 150 | never |" in completion and "| b | 50 | 60 |" in completion
    assert "| a | 2.0 | 5.0 |" in text.split("### mean squared error")[1]


def test_no_pivot_for_a_single_setting() -> None:
    assert pivots([row("a", "", 1, 1.0), row("b", "", 2, 2.0)]) == ""

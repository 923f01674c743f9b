"""Colours and labels of the domain's things, one place for every figure and for the live
viewers' markers: tasks (the thesis' colours: forager red, nest processor green, cleaner
blue, idle black), resource stages, nest areas and allocators."""
from __future__ import annotations

import zlib
from functools import cache

from aita_allocators.core.vocabulary import N_TASKS, NO_TASK

TASK_COLOURS = ("#d62728", "#2ca02c", "#1f77b4")
TASK_LABELS = ("foraging", "nest processing", "cleaning")
# What a robot working on each task is called, and an idle one.
ROBOT_LABELS = {NO_TASK: "idle", 0: "forager", 1: "nest processor", 2: "cleaner"}
IDLE_COLOUR = "#444444"
ROBOT_COLOURS = {NO_TASK: "black", **dict(enumerate(TASK_COLOURS))}
# Resources: raw sand, dumped purple, in transit brown, processed cyan (apart from the task
# colours of the robots and from the areas they lie on).
STAGE_COLOURS = ("#c2a878", "#6a3d9a", "#8c3a0c", "#0fa3b5")
STAGE_LABELS = ("raw", "dumped", "in transit", "processed")
AREA_COLOURS = {"dump": "#9ecae1", "transit": "#f4a6c6", "waste": "#fdae6b"}
ALLOCATOR_COLOURS = {"caita": "#1f77b4", "daita": "#ff7f0e", "gta": "#2ca02c", "psi": "#d62728",
                     "rnd": "#9467bd", "threshold": "#8c564b"}
# Colours for allocators without one of their own, picked by a stable hash of the name.
_SPARE = ("#e377c2", "#7f7f7f", "#bcbd22", "#17becf", "#393b79", "#637939", "#8c6d31", "#843c39")

assert len(TASK_COLOURS) == len(TASK_LABELS) == N_TASKS


def allocator_colour(allocator: str) -> str:
    """The allocator's colour, the same in every process and every figure."""
    return ALLOCATOR_COLOURS.get(allocator, _SPARE[zlib.crc32(allocator.encode()) % len(_SPARE)])


@cache
def rgb(colour: str) -> tuple[float, float, float]:
    """A ``#rrggbb`` colour as three floats in [0, 1] (ROS markers)."""
    value = colour.lstrip("#")
    r, g, b = (int(value[i:i + 2], 16) / 255.0 for i in (0, 2, 4))
    return r, g, b


def robot_rgb(task: int, working: bool) -> tuple[float, float, float]:
    """The marker colour of a robot: its task's colour while it works, black otherwise."""
    return rgb(TASK_COLOURS[task]) if working and 0 <= task < N_TASKS else (0.0, 0.0, 0.0)

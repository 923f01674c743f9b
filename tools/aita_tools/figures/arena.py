"""Arena pictures: a snapshot (areas, resources by stage, robots by task) and a GIF of a run."""
from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from matplotlib.patches import Circle, Rectangle

from aita_allocators.core.vocabulary import is_working
from aita_sim.palette import AREA_COLOURS, ROBOT_COLOURS, ROBOT_LABELS, STAGE_COLOURS, STAGE_LABELS
from aita_tools.figures.canvas import plt


def _snapshots(bag: Path) -> list[Any]:
    from rosbags.highlevel import AnyReader

    from aita_allocators import graph as topics
    from aita_allocators.ros.validate import snapshot_problem
    from aita_tools.errors import UserError

    out = []
    try:
        with AnyReader([Path(bag)]) as reader:
            wanted = [c for c in reader.connections if c.topic == topics.SNAPSHOT]
            for connection, stamp, raw in reader.messages(connections=wanted):
                msg: Any = reader.deserialize(raw, connection.msgtype)
                problem = snapshot_problem(msg)
                if problem is not None:
                    # A bag may hold what a stranger published: name it, draw the others.
                    print(f"skipped the snapshot at {stamp / 1e9:.1f} s (step {msg.step}): {problem}",
                          file=sys.stderr)
                    continue
                out.append(msg)
    except UserError:
        raise
    except Exception as error:  # noqa: BLE001 - rosbags raises many kinds for a broken or foreign bag
        raise UserError(f"{bag}: cannot read the bag ({type(error).__name__}: {error})") from None
    if not out:
        raise UserError(f"{bag}: no world snapshots recorded")
    return sorted(out, key=lambda m: m.step)


def _arena(config_file: Path) -> dict[str, Any]:
    return yaml.safe_load(config_file.read_text())["arena"]


def draw(axis: Any, snap: Any, arena: dict[str, Any], dt: float, robot_radius: float) -> None:
    """Draw one snapshot on an axis."""
    s = arena["scale"]
    w, h, side = arena["width"] * s, arena["height"] * s, arena["area_size"] * s
    axis.add_patch(Rectangle((-w / 2, -h / 2), w, h, fill=False, lw=1.5))
    for name, colour in AREA_COLOURS.items():
        x, y = arena[name]
        axis.add_patch(Rectangle((x * s, y * s), side, side, color=colour, alpha=0.35, lw=0))
        axis.text(x * s + side / 2, y * s + side / 2, name, ha="center", va="center", fontsize=7, alpha=0.7)
    stage = np.asarray(snap.resource_stage)
    rx, ry = np.asarray(snap.resource_x), np.asarray(snap.resource_y)
    for code, colour in enumerate(STAGE_COLOURS):
        mask = stage == code
        axis.scatter(rx[mask], ry[mask], s=7, color=colour, lw=0, label=f"{STAGE_LABELS[code]} ({mask.sum()})")
    task = np.asarray(snap.robot_task)
    working = is_working(np.asarray(snap.robot_state))
    active = np.asarray(snap.robot_active, bool)
    for i in range(task.shape[0]):
        if not active[i]:
            continue
        kind = int(task[i]) if working[i] else -1
        axis.add_patch(Circle((snap.robot_x[i], snap.robot_y[i]), robot_radius * 1.6, color=ROBOT_COLOURS[kind]))
    for kind, colour in ROBOT_COLOURS.items():
        count = int(((np.where(working, task, -1) == kind) & active).sum())
        axis.scatter([], [], color=colour, s=30, label=f"{ROBOT_LABELS[kind]} ({count})")
    axis.set_xlim(-w / 2 - 0.1, w / 2 + 0.1)
    axis.set_ylim(-h / 2 - 0.1, h / 2 + 0.1)
    axis.set_aspect("equal")
    axis.set_xlabel("x (m)")
    axis.set_ylabel("y (m)")
    axis.set_title(f"step {snap.step} (t = {snap.step * dt:.0f} s)")


def arena_from_bag(bag: Path, path: Path, step: int | None = None) -> Path:
    """The arena at ``step`` (default: the last snapshot) as a PNG."""
    bag = Path(bag)
    config = yaml.safe_load((bag.parent / "config.yaml").read_text())
    snaps = _snapshots(bag)
    snap = snaps[-1] if step is None else min(snaps, key=lambda m: abs(m.step - step))
    fig, axis = plt.subplots(figsize=(9, 6.6))
    draw(axis, snap, config["arena"], config["run"]["dt"], config["robot"]["radius"])
    axis.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, markerscale=1.5, frameon=False)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def animation_from_bag(bag: Path, path: Path, fps: int, every: int) -> Path:
    """A GIF of the run from its snapshots (one frame per ``every`` snapshots)."""
    from matplotlib.animation import FuncAnimation, PillowWriter

    bag = Path(bag)
    config = yaml.safe_load((bag.parent / "config.yaml").read_text())
    snaps = _snapshots(bag)[::every]
    fig, axis = plt.subplots(figsize=(7.5, 5.5))

    def frame(i: int) -> None:
        axis.clear()
        draw(axis, snaps[i], config["arena"], config["run"]["dt"], config["robot"]["radius"])

    anim = FuncAnimation(fig, frame, frames=len(snaps))
    path.parent.mkdir(parents=True, exist_ok=True)
    anim.save(path, writer=PillowWriter(fps=fps))
    plt.close(fig)
    return path

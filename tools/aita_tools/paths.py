"""Where the project's files are: configs resolve against the working directory first, then
the checkout's ``configs/`` folder, so ``aita`` works from anywhere."""
from __future__ import annotations

from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parents[2]
CONFIG_DIR = REPO_ROOT / "configs"


def config_path(name: str | Path) -> Path:
    """A config file by path, or by name inside the project's configs folder."""
    path = Path(name)
    if path.is_file():
        return path
    for candidate in (CONFIG_DIR / path, CONFIG_DIR / path.name):
        if candidate.is_file():
            return candidate
    return path

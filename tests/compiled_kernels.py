"""Test helper: how many compiled signatures each of the project's numba kernels holds."""
from __future__ import annotations

import sys

import numba


def signatures() -> dict[str, int]:
    """Per kernel of the loaded ``aita_*`` modules (``module.name``), its compiled signatures."""
    out = {}
    for module in [m for key, m in list(sys.modules.items()) if key.startswith("aita_")]:
        for attr, value in vars(module).items():
            if isinstance(value, numba.core.registry.CPUDispatcher):
                out[f"{module.__name__}.{attr}"] = len(value.signatures)
    return out


def new_since(before: dict[str, int]) -> str:
    """The kernels compiled since ``before`` (space separated), or "none"."""
    new = sorted(k for k, v in signatures().items() if v > before.get(k, 0))
    return " ".join(new) if new else "none"

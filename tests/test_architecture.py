"""The import contract: packages depend leaf to root, modules form no cycle, the allocator
core and the world's physics import no ROS, no clock and no I/O, and every package's
package.xml and setup.py declare exactly what its code imports."""
from __future__ import annotations

import ast
import re
import sys
import xml.etree.ElementTree as ET
from functools import cache
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
# Leaf to root: a package may import only itself and the packages before it.
ORDER = ("aita_msgs", "aita_allocators", "aita_sim", "aita_nest", "aita_tools")
# Folder of each Python package (the ROS package name is the Python package name).
FOLDERS = {"aita_allocators": ROOT / "aita_allocators", "aita_sim": ROOT / "aita_sim",
           "aita_nest": ROOT / "aita_nest", "aita_tools": ROOT / "tools"}
ROS = {"rclpy", "aita_msgs", "std_msgs", "geometry_msgs", "visualization_msgs", "sensor_msgs", "rosgraph_msgs",
       "builtin_interfaces", "rcl_interfaces", "ament_index_python", "rosidl_runtime_py", "rosidl_parser"}
# Third-party imports: (rosdep key in package.xml, PyPI distribution in setup.py).
THIRD_PARTY = {"numpy": ("python3-numpy", "numpy"), "numba": ("python3-numba", "numba"),
               "yaml": ("python3-yaml", "pyyaml"), "rosbags": ("python3-rosbags", "rosbags"),
               "mcap": ("python3-mcap", "mcap"), "mcap_ros2": ("python3-mcap-ros2-support", "mcap-ros2-support"),
               "matplotlib": ("python3-matplotlib", "matplotlib"), "tqdm": ("python3-tqdm", "tqdm"),
               "dask": ("python3-dask", "dask"), "distributed": ("python3-distributed", "distributed"),
               "foxglove": ("python3-foxglove-sdk-pip", "foxglove-sdk")}
# The allocator core: imports nothing outside itself but numpy and numba.
CORE = ("aita_allocators.core", "aita_allocators.algorithms", "aita_allocators.model")
# Plain Python/numpy: no ROS, no clock, no I/O (functions of state, observations and a seeded generator).
PURE = (*CORE, "aita_allocators.graph", "aita_allocators.run_config", "aita_sim.world", "aita_sim.radio",
        "aita_sim.schedule", "aita_sim.nest", "aita_sim.palette")
IMPURE = {"time", "os", "io", "socket", "subprocess", "threading", "random", "datetime", "pathlib", "fcntl",
          "signal", "tempfile", "shutil"}


def _module_name(package: str, path: Path) -> str:
    relative = path.relative_to(FOLDERS[package]).with_suffix("")
    parts = list(relative.parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


@cache
def modules() -> dict[str, set[str]]:
    """Every project module and the absolute names it imports (anywhere in the file)."""
    out: dict[str, set[str]] = {}
    for package, folder in FOLDERS.items():
        for path in sorted((folder / package).rglob("*.py")):
            name = _module_name(package, path)
            is_package = path.name == "__init__.py"
            imported: set[str] = set()
            for node in ast.walk(ast.parse(path.read_text(), str(path))):
                if isinstance(node, ast.Import):
                    imported.update(alias.name for alias in node.names)
                elif isinstance(node, ast.ImportFrom):
                    base = node.module or ""
                    if node.level:
                        anchor = name.split(".")[: len(name.split(".")) - node.level + int(is_package)]
                        base = ".".join([*anchor, base] if base else anchor)
                    imported.add(base)
                    imported.update(f"{base}.{alias.name}" for alias in node.names)
            out[name] = imported
    return out


def _project_edges() -> dict[str, set[str]]:
    names = set(modules())
    return {m: {i for i in imports if i in names and i != m} for m, imports in modules().items()}


def _top(name: str) -> str:
    return name.split(".")[0]


def _within(name: str, prefixes: tuple[str, ...]) -> bool:
    return any(name == p or name.startswith(p + ".") for p in prefixes)


def test_packages_depend_leaf_to_root() -> None:
    wrong = sorted(f"{m} imports {i}" for m, imports in modules().items() for i in imports
                   if _top(i) in ORDER and ORDER.index(_top(i)) > ORDER.index(_top(m)))
    assert not wrong, "imports against the package order " + " < ".join(ORDER) + ":\n" + "\n".join(wrong)


def test_no_module_imports_itself_through_others() -> None:
    edges = _project_edges()
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    cycles: list[list[str]] = []
    sys.setrecursionlimit(10_000)

    def visit(v: str) -> None:  # Tarjan's strongly connected components
        index[v] = low[v] = len(index)
        stack.append(v)
        for w in edges[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                cycles.append(sorted(component))

    for v in sorted(edges):
        if v not in index:
            visit(v)
    assert not cycles, f"module cycles: {cycles}"


def test_the_allocator_core_imports_nothing_outside_itself() -> None:
    wrong = sorted(f"{m} imports {i}" for m, imports in modules().items() if _within(m, CORE) for i in imports
                   if _top(i) in ORDER and not _within(i, CORE))
    wrong += sorted(f"{m} imports {i}" for m, imports in modules().items() if _within(m, CORE) for i in imports
                    if _top(i) not in ORDER and _top(i) in THIRD_PARTY and _top(i) not in ("numpy", "numba"))
    assert not wrong, "\n".join(wrong)


def test_algorithms_and_physics_import_no_ros_no_clock_no_io() -> None:
    wrong = sorted(f"{m} imports {i}" for m, imports in modules().items() if _within(m, PURE) for i in imports
                   if _top(i) in ROS | IMPURE | {"rosbags", "mcap"} or ".ros." in f".{i}." or i.endswith(".ros"))
    assert not wrong, "\n".join(wrong)


def _declared(package: str) -> set[str]:
    tree = ET.parse(FOLDERS[package] / "package.xml")
    return {e.text.strip() for tag in ("depend", "exec_depend") for e in tree.iter(tag) if e.text}


def _imported_keys(package: str) -> set[str]:
    keys = set()
    for m, imports in modules().items():
        if _top(m) != package:
            continue
        for i in imports:
            top = _top(i)
            if top == package or top in sys.stdlib_module_names or top == "__future__":
                continue
            keys.add(THIRD_PARTY[top][0] if top in THIRD_PARTY else top)
    return keys


@pytest.mark.parametrize("package", sorted(FOLDERS))
def test_package_xml_declares_exactly_what_the_code_imports(package: str) -> None:
    unknown = {k for k in _imported_keys(package) if k not in ROS and k not in ORDER
               and k not in {v[0] for v in THIRD_PARTY.values()}}
    assert not unknown, f"{package} imports {sorted(unknown)}: add them to THIRD_PARTY with their keys"
    assert _declared(package) == _imported_keys(package)


@pytest.mark.parametrize("package", sorted(FOLDERS))
def test_setup_py_requires_exactly_the_third_party_imports(package: str) -> None:
    text = (FOLDERS[package] / "setup.py").read_text()
    match = re.search(r"install_requires=\[(.*?)\]", text, re.S)
    assert match, f"{package}/setup.py has no install_requires"
    required = set(re.findall(r'"([^"]+)"', match.group(1))) - {"setuptools"}
    pypi = {v[0]: v[1] for v in THIRD_PARTY.values()}
    wanted = {pypi[k] for k in _imported_keys(package) if k in pypi}
    assert required == wanted

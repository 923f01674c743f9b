"""ROS 2 ament_python package aita_allocators (also pip-installable, editable)."""
from setuptools import find_packages, setup

PACKAGE = "aita_allocators"

setup(
    name=PACKAGE,
    version="0.1.0",
    packages=find_packages(exclude=["test", "tests"]),
    package_data={"": ["*.xml", "*.yaml", "py.typed"]},
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + PACKAGE]),
        ("share/" + PACKAGE, ["package.xml"]),
    ],
    install_requires=["setuptools", "numba", "numpy", "pyyaml"],
    zip_safe=True,
    maintainer="AITA maintainers",
    maintainer_email="maintainers@aita.invalid",
    description=("Task allocators for robot swarms (AITA, CAITA, DAITA, RND, GTA, PSI, response threshold)"
                 " as pure Python, and the per-robot ROS 2 allocator node."),
    license="MIT",
    entry_points={"console_scripts": ["robot_node = aita_allocators.ros.robot_node:main"]},
)

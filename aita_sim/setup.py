"""ROS 2 ament_python package aita_sim (also pip-installable, editable)."""
from setuptools import find_packages, setup

PACKAGE = "aita_sim"

setup(
    name=PACKAGE,
    version="0.1.0",
    packages=find_packages(exclude=["test", "tests"]),
    package_data={"": ["*.xml", "*.yaml", "py.typed"]},
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + PACKAGE]),
        ("share/" + PACKAGE, ["package.xml"]),
    ],
    install_requires=["setuptools", "numba", "numpy", "pyyaml", "rosbags", "tqdm"],
    zip_safe=True,
    maintainer="AITA maintainers",
    maintainer_email="maintainers@aita.invalid",
    description=("The swarm world (arena, Thymio kinematics, dependent tasks, radio medium), the in-process"
                 " engine and the ROS 2 world and radio nodes."),
    license="MIT",
    entry_points={"console_scripts": ["world_node = aita_sim.ros.world_node:main",
                                      "radio_node = aita_sim.ros.radio_node:main"]},
)

"""ROS 2 ament_python package aita_tools (also pip-installable, editable)."""
from setuptools import find_packages, setup

PACKAGE = "aita_tools"

setup(
    name=PACKAGE,
    version="0.1.0",
    packages=find_packages(exclude=["test", "tests"]),
    package_data={"": ["*.xml", "*.yaml", "py.typed"]},
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + PACKAGE]),
        ("share/" + PACKAGE, ["package.xml"]),
    ],
    install_requires=["setuptools", "dask", "foxglove-sdk", "matplotlib", "mcap", "numpy", "pyyaml", "rosbags",
                      "tqdm"],
    zip_safe=True,
    maintainer="AITA maintainers",
    maintainer_email="maintainers@aita.invalid",
    description="The aita command: launcher, recorder, DDS containment, topic/node/bag inspection, benchmarks.",
    license="MIT",
    entry_points={"console_scripts": ["aita = aita_tools.cli:main", "recorder_node = aita_tools.recorder_node:main",
                                      "foxglove_bridge_node = aita_tools.foxglove_bridge_node:main",
                                      "remote_group = aita_tools.remote_group:main"]},
)

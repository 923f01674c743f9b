"""ROS 2 ament_python package aita_nest (also pip-installable, editable)."""
from setuptools import find_packages, setup

PACKAGE = "aita_nest"

setup(
    name=PACKAGE,
    version="0.1.0",
    packages=find_packages(exclude=["test", "tests"]),
    package_data={"": ["*.xml", "*.yaml", "py.typed"]},
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + PACKAGE]),
        ("share/" + PACKAGE, ["package.xml"]),
    ],
    install_requires=["setuptools"],
    zip_safe=True,
    maintainer="AITA maintainers",
    maintainer_email="maintainers@aita.invalid",
    description="The CAITA information centre as a ROS 2 node serving robots' reports.",
    license="MIT",
    entry_points={"console_scripts": ["nest_node = aita_nest.nest_node:main"]},
)

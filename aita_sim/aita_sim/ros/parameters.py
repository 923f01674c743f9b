"""The declared parameter every node of a run has: ``config_file``, the run folder's resolved
config, from which the node builds its validated experiment."""
from __future__ import annotations

from rclpy.node import Node

from aita_sim.config import Experiment, load_experiment_file


def declared_experiment(node: Node, config_file: str) -> Experiment:
    """Declare ``config_file`` on ``node`` (a parameter file may override it) and load it."""
    node.declare_parameter("config_file", config_file)
    return load_experiment_file(str(node.get_parameter("config_file").value))

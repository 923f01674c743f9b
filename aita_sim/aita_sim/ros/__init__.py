"""ROS 2 adapters of the world: the ``world`` node and the ``radio`` node."""

"""squeal_ros: online prediction of railway curve squeal (frequency-domain model + ROS 2)."""

__version__ = '0.1.0'

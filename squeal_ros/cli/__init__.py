"""Command-line tools of squeal_ros (no ROS needed)."""

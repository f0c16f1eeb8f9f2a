"""ROS 2 (rclpy) interface of squeal_ros: the ``squeal_predictor`` lifecycle node.

Modules:

* :mod:`.parameters`  - ROS parameter declarations generated from the model configuration
  schema, conversion of node parameters to a :class:`~squeal_ros.config.SquealConfig`, and
  the Markdown parameter table;
* :mod:`.conversions` - ``sensor_msgs/JointState`` <-> model inputs, predictions -> messages;
* :mod:`.diagnostics` - a small ``/diagnostics`` updater (no ``diagnostic_updater`` wheel);
* :mod:`.predictor_node` - :class:`SquealPredictorNode` and ``main``.

Importing this package does not import rclpy; the submodules do.
"""

__all__ = ['conversions', 'diagnostics', 'parameters', 'predictor_node']

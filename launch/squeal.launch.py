"""Launch one squeal_predictor (lifecycle node) per wheel namespace.

    ros2 launch squeal_ros squeal.launch.py namespace:=/car1/wheel1 \
        params_file:=/path/to/params.yaml use_sim_time:=true

Arguments: ``namespace`` (default ``''``), ``params_file`` (default: the installed
``config/benchmark.yaml``), ``use_sim_time`` (default ``false``), ``autostart`` (default
``true``: the node configures and activates itself; with ``false`` drive it with
``ros2 lifecycle set <node> configure|activate``).
"""

import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import LifecycleNode
from launch_ros.parameter_descriptions import ParameterValue


def _default_params_file():
    try:
        share = get_package_share_directory('squeal_ros')
    except Exception:  # not installed through colcon/ament: use the source tree
        share = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    return os.path.join(share, 'config', 'benchmark.yaml')


def generate_launch_description():
    namespace = LaunchConfiguration('namespace')
    params_file = LaunchConfiguration('params_file')
    use_sim_time = LaunchConfiguration('use_sim_time')
    autostart = LaunchConfiguration('autostart')
    return LaunchDescription([
        DeclareLaunchArgument('namespace', default_value='',
                              description='namespace of the predictor (one per wheel)'),
        DeclareLaunchArgument('params_file', default_value=_default_params_file(),
                              description='ROS 2 params file with the model parameters'),
        DeclareLaunchArgument('use_sim_time', default_value='false',
                              description='follow /clock (bag replay)'),
        DeclareLaunchArgument('autostart', default_value='true',
                              description='configure and activate at start-up'),
        LifecycleNode(
            package='squeal_ros',
            executable='squeal-predictor',
            name='squeal_predictor',
            namespace=namespace,
            output='screen',
            parameters=[params_file,
                        {'use_sim_time': ParameterValue(use_sim_time, value_type=bool),
                         'autostart': ParameterValue(autostart, value_type=bool)}],
        ),
    ])

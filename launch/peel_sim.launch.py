"""Launch the simulated peel graph (needs a full ROS 2 Jazzy install with launch_ros):

    ros2 launch peel_ros peel_sim.launch.py object:=cheese frequency_hz:=12.0 record:=true

sim_robot owns the clock (/clock); every other node runs with use_sim_time. The same graph without
launch_ros: ``python -m peel_ros.demo``.
"""
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.conditions import IfCondition
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node


def generate_launch_description():
    object_ = LaunchConfiguration("object")
    rtf = LaunchConfiguration("real_time_factor")
    camera_rate = LaunchConfiguration("camera_rate_hz")
    amplitude = LaunchConfiguration("amplitude_deg")
    linear = LaunchConfiguration("linear_amplitude_mm")
    freq = LaunchConfiguration("frequency_hz")
    record = LaunchConfiguration("record")
    bag = LaunchConfiguration("bag_path")
    sim_time = {"use_sim_time": True}
    return LaunchDescription([
        DeclareLaunchArgument("object", default_value="cheese", description="cheese, pancake, rigid or a YAML path"),
        DeclareLaunchArgument("real_time_factor", default_value="1.0", description="simulation speed cap (0 = none)"),
        DeclareLaunchArgument("camera_rate_hz", default_value="30.0", description="camera rate (sim time)"),
        DeclareLaunchArgument("amplitude_deg", default_value="12.0", description="A_p (deg)"),
        DeclareLaunchArgument("linear_amplitude_mm", default_value="3.0", description="B_p (mm)"),
        DeclareLaunchArgument("frequency_hz", default_value="12.0", description="omega_p / 2 pi (Hz)"),
        DeclareLaunchArgument("record", default_value="false", description="record a rosbag2 with the recorder node"),
        DeclareLaunchArgument("bag_path", default_value="", description="bag directory (default peel_bag_<date>)"),
        Node(package="peel_ros", executable="sim_robot", name="sim_robot", output="screen",
             parameters=[{"object": object_, "real_time_factor": rtf, "camera_rate_hz": camera_rate}]),
        Node(package="peel_ros", executable="trajectory_generator", name="trajectory_generator", output="screen",
             parameters=[sim_time, {"autostart": True, "amplitude_deg": amplitude, "linear_amplitude_mm": linear,
                                    "frequency_hz": freq}]),
        Node(package="peel_ros", executable="vision", name="vision", output="screen",
             parameters=[sim_time, {"object": object_}]),
        Node(package="peel_ros", executable="recorder", name="recorder", output="screen",
             parameters=[sim_time, {"bag_path": bag}], condition=IfCondition(record)),
    ])

"""ament_python package peel_ros (also pip-installable for the ROS-free tools)."""
from glob import glob

from setuptools import find_packages, setup

package_name = "peel_ros"

setup(
    name=package_name,
    version="0.1.0",
    packages=find_packages(exclude=["test", "bench"]),
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml"]),
        ("share/" + package_name + "/config", glob("config/*.yaml")),
        ("share/" + package_name + "/config/objects", glob("config/objects/*.yaml")),
        ("share/" + package_name + "/launch", glob("launch/*.py")),
        ("share/" + package_name + "/urdf", glob("urdf/*")),
    ],
    package_data={"peel_ros": ["assets/*"]},
    include_package_data=True,
    install_requires=["setuptools", "numpy", "pyyaml"],
    zip_safe=False,
    maintainer="peel_ros developers",
    maintainer_email="peel-ros@example.org",
    description="ROS 2 node suite for the pizza-peel manipulator",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            "peel = peel_ros.cli:main",
            "trajectory_generator = peel_ros.nodes.trajectory_generator:main",
            "sim_robot = peel_ros.nodes.sim_robot:main",
            "vision = peel_ros.nodes.vision_node:main",
            "recorder = peel_ros.nodes.recorder:main",
        ],
    },
)
